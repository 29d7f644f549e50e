"""Settings: env prefix per service, default secrets refused outside dev mode."""

from __future__ import annotations

import pytest
from pydantic import ValidationError
from wow_audio.settings import AudioSettings
from wow_planner.settings import PlannerSettings


def test_default_token_is_refused_outside_dev_mode(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv("WOW_AUDIO_DEV_MODE", raising=False)
    with pytest.raises(ValidationError, match="api_token"):
        AudioSettings()


def test_empty_token_is_refused_too() -> None:
    with pytest.raises(ValidationError):
        AudioSettings(api_token="")


def test_dev_mode_allows_default_secrets() -> None:
    assert AudioSettings(dev_mode=True).api_token.get_secret_value() == "wow-dev-token"


def test_each_service_reads_its_own_prefix(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("WOW_AUDIO_API_TOKEN", "audio-secret-token")
    monkeypatch.setenv("WOW_AUDIO_PORT", "9123")
    monkeypatch.setenv("WOW_AUDIO_SIGNING_KEY", "audio-signing-key-0123456789")
    monkeypatch.setenv("WOW_PLANNER_DEV_MODE", "true")
    audio = AudioSettings()
    assert audio.port == 9123
    assert audio.api_token.get_secret_value() == "audio-secret-token"
    planner = PlannerSettings()
    assert planner.port == 8702
    assert planner.dev_mode


def test_mqtt_password_must_be_set_when_a_user_is() -> None:
    with pytest.raises(ValidationError, match="mqtt_password"):
        AudioSettings(api_token="real-token-123", mqtt_username="wow-shore")
