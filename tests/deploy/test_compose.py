"""docker-compose.yml validates with Debian's docker-compose client, and the generated configs are fresh."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path
from typing import Any

import pytest
import yaml
from wow_cli.stack.acl import DEPLOY_FILES
from wow_cli.stack.plan import BODY_LIMITS_MB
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
    assert "--appendfsync always" in cmd  # an acknowledged write survives a kill -9 of Redis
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
    for name, text in DEPLOY_FILES.items():
        assert (REPO / "deploy" / "mosquitto" / name).read_text() == text, name


def test_fleet_listener_binds_client_ids_and_only_it_is_published(compose: dict[str, Any]) -> None:
    conf = (REPO / "deploy" / "mosquitto" / "mosquitto.conf").read_text()
    fleet = conf.split("# fleet listener", 1)[1]
    assert "use_username_as_clientid true" in fleet and "per_listener_settings true" in conf
    ports = [
        str(p.get("published") if isinstance(p, dict) else p)
        for p in compose["services"]["mosquitto"]["ports"]
    ]
    assert all("1883" not in p for p in ports) and any("1884" in p for p in ports)


def test_redis_needs_a_password_kept_off_its_command_line(compose: dict[str, Any]) -> None:
    redis = compose["services"]["redis"]
    assert "requirepass" in " ".join(redis["command"]) and "--requirepass" not in " ".join(redis["command"])
    for svc in SERVICES:
        env = compose["services"][svc.name]["environment"]
        url = next(v for k, v in env.items() if k.endswith("_REDIS_URL"))
        assert url.startswith("redis://:") and "@redis:6379" in url


def test_make_passwd_gives_every_vessel_its_own_password(tmp_path: Path) -> None:
    env = tmp_path / ".env"
    env.write_text("WOW_MQTT_SHORE_PASSWORD=a\nWOW_MQTT_OPERATOR_PASSWORD=b\nWOW_MQTT_RTK_PASSWORD=c\n")
    work = tmp_path / "mosquitto"
    shutil.copytree(REPO / "deploy" / "mosquitto", work)
    secrets = tmp_path / "secrets"
    run = subprocess.run(
        ["bash", str(work / "make-passwd.sh"), "vessel-01", "vessel-02"],
        env={"PATH": "/usr/bin:/bin:/usr/sbin", "ENV_FILE": str(env), "SECRETS_DIR": str(secrets)},
        capture_output=True,
        text=True,
        check=False,
    )
    assert run.returncode == 0, run.stderr
    pw = [(secrets / v / "mqtt-password").read_text() for v in ("vessel-01", "vessel-02")]
    assert pw[0] != pw[1] and all(len(p) >= 20 for p in pw)
    for f in (work / "passwd-fleet", work / "passwd-shore", secrets / "vessel-01" / "mqtt-password"):
        assert f.stat().st_mode & 0o777 == 0o600, f
    users = [line.split(":")[0] for line in (work / "passwd-fleet").read_text().splitlines()]
    assert users == ["vessel-01", "vessel-02"]
    assert all(p not in run.stdout + run.stderr for p in pw)


def test_proxy_routes_every_service() -> None:
    caddy = (REPO / "deploy" / "caddy" / "Caddyfile").read_text()
    for svc in SERVICES:
        assert f"handle_path /api/{svc.name}/*" in caddy
        assert f"reverse_proxy {svc.name}:{svc.port}" in caddy
        route = caddy.split(f"handle_path /api/{svc.name}/*", 1)[1].split("reverse_proxy", 1)[0]
        assert f"max_size {BODY_LIMITS_MB[svc.name]}MB" in route, svc.name
