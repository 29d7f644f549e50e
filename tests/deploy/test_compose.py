"""docker-compose.yml validates with Debian's docker-compose client, and the generated configs are fresh."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path
from typing import Any

import pytest
import yaml
from wow_cli.stack.acl import DEPLOY_CONF, render_acl
from wow_cli.stack.services import SERVICES

REPO = Path(__file__).resolve().parents[2]


def _config() -> dict[str, Any]:
    exe = shutil.which("docker-compose")
    assert exe, "docker-compose (Debian package) is required; deploy/scripts/system-deps.sh installs it"
    out = subprocess.run(
        [exe, "-f", str(REPO / "docker-compose.yml"), "config"],
        capture_output=True,
        text=True,
        cwd=REPO,
        check=False,
    )
    assert out.returncode == 0, out.stderr
    loaded: dict[str, Any] = yaml.safe_load(out.stdout)
    return loaded


@pytest.fixture(scope="module")
def compose() -> dict[str, Any]:
    return _config()


def test_every_service_is_present_with_a_healthcheck(compose: dict[str, Any]) -> None:
    services = compose["services"]
    expected = {"mosquitto", "redis", "proxy", *(s.name for s in SERVICES)}
    assert set(services) == expected
    assert all("healthcheck" in spec for spec in services.values())


def test_services_wait_for_healthy_dependencies(compose: dict[str, Any]) -> None:
    for svc in SERVICES:
        deps = compose["services"][svc.name]["depends_on"]
        assert deps["mosquitto"]["condition"] == "service_healthy"
        assert deps["redis"]["condition"] == "service_healthy"
    assert all(
        d["condition"] == "service_healthy" for d in compose["services"]["proxy"]["depends_on"].values()
    )


def test_redis_keeps_an_aof_on_a_volume(compose: dict[str, Any]) -> None:
    redis = compose["services"]["redis"]
    cmd = " ".join(redis["command"])
    assert "--appendonly yes" in cmd
    assert "--appendfsync everysec" in cmd
    assert any(
        str(v).split(":")[1:2] == ["/data"] or (isinstance(v, dict) and v.get("target") == "/data")
        for v in redis["volumes"]
    )


def test_broker_refuses_anonymous_and_uses_the_acl() -> None:
    conf = (REPO / "deploy" / "mosquitto" / "mosquitto.conf").read_text()
    assert "allow_anonymous false" in conf
    assert "acl_file" in conf
    assert "password_file" in conf


def test_generated_mosquitto_files_are_fresh() -> None:
    assert (REPO / "deploy" / "mosquitto" / "acl").read_text() == render_acl()
    assert (REPO / "deploy" / "mosquitto" / "mosquitto.conf").read_text() == DEPLOY_CONF


def test_proxy_routes_every_service() -> None:
    caddy = (REPO / "deploy" / "caddy" / "Caddyfile").read_text()
    for svc in SERVICES:
        assert f"handle_path /api/{svc.name}/*" in caddy
        assert f"reverse_proxy {svc.name}:{svc.port}" in caddy
