"""Turn ``wow up`` options into the list of processes to run and the URLs to print."""

from __future__ import annotations

import json
import socket
import sys
from dataclasses import dataclass, field
from pathlib import Path

from wow_proto.ids import vessel_ids

from wow_cli.stack.acl import SHORE_USER
from wow_cli.stack.credentials import StackCredentials, load_or_create, write_secret
from wow_cli.stack.ports import listener, pick_port
from wow_cli.stack.servers import ServerPlan, plan_broker, plan_redis, with_password
from wow_cli.stack.services import GATEWAY, SERVICES
from wow_cli.stack.supervisor import ProcessSpec, always_ready, http_ready

BODY_LIMITS_MB = {"audio": 201, "planner": 64, "showstore": 256, "telemetry": 1, "operator": 4}
"""What the gateway lets through to each service [MB]: each service's own limit (audio: its 200 MB upload
plus the form around it), so an oversize upload is refused at the gateway, before it is sent on."""
SIM_TOKEN_HOLDERS = ("WOW_OPERATOR_", "WOW_SHOWSTORE_")
"""The SITL worker (in the operator) writes verdicts and the show store checks them: no one else holds it."""


@dataclass(frozen=True)
class UpOptions:
    data_dir: Path
    mqtt_url: str | None = None
    """External broker; None starts an embedded one."""
    redis_url: str | None = None
    """External Redis; None starts an embedded one."""
    gateway_port: int = GATEWAY.port
    web_dir: Path | None = None
    host: str = "127.0.0.1"
    vessels: int = 0
    """Simulated vessels (SITL agents) to run against the stack's broker [1]."""
    scenario: str = "calm"


@dataclass
class StackPlan:
    infra: list[ProcessSpec] = field(default_factory=list)
    services: list[ProcessSpec] = field(default_factory=list)
    urls: dict[str, str] = field(default_factory=dict)
    mqtt_url: str = ""
    """The shore listener (services, operator tools)."""
    fleet_mqtt_url: str = ""
    """The vessels' listener."""
    redis_url: str = ""
    """Without credentials: what is printed."""
    redis_client_url: str = ""
    """With the password: what services get in their environment."""
    broker_flavour: str = "external"
    redis_flavour: str = "external"
    creds: StackCredentials | None = None
    listeners: list[socket.socket] = field(default_factory=list)
    """The services' listening sockets, held for as long as the stack runs (`close`)."""

    def close(self) -> None:
        for sock in self.listeners:
            sock.close()
        self.listeners.clear()


def plan_stack(opts: UpOptions) -> StackPlan:
    data = opts.data_dir.resolve()
    creds = load_or_create(data / "credentials.json", vessel_ids(opts.vessels))
    taken: set[int] = set()
    plan = StackPlan(creds=creds)
    broker = _broker(opts, data, creds, taken)
    plan.mqtt_url = broker.url if broker else str(opts.mqtt_url)
    plan.fleet_mqtt_url = (broker.fleet_url or broker.url) if broker else str(opts.mqtt_url)
    plan.broker_flavour = broker.flavour if broker else "external"
    mqtt_auth = broker.authenticated if broker else False
    redis = (
        None
        if opts.redis_url
        else plan_redis(data / "redis", pick_port(16379, taken), password=creds.redis_password)
    )
    plan.redis_url = redis.url if redis else str(opts.redis_url)
    plan.redis_client_url = with_password(plan.redis_url, redis.password if redis else None)
    plan.redis_flavour = redis.flavour if redis else "external"
    plan.infra = [s.spec for s in (broker, redis) if s is not None]
    upstreams: dict[str, str] = {}
    socks = {svc.name: listener(svc.port, taken) for svc in SERVICES}
    plan.listeners += socks.values()
    ports = {name: int(sock.getsockname()[1]) for name, sock in socks.items()}
    for svc in SERVICES:
        port = ports[svc.name]
        env = _service_env(
            svc.env_prefix, port=port, plan=plan, creds=creds, data_dir=data / svc.name, mqtt_auth=mqtt_auth
        )
        env[svc.env_prefix + "LISTEN_FD"] = str(socks[svc.name].fileno())
        for neighbour in ("audio", "showstore", "telemetry"):  # each service reads the ones it needs
            env[f"{svc.env_prefix}{neighbour.upper()}_URL"] = f"http://127.0.0.1:{ports[neighbour]}"
        argv = [sys.executable, "-m", svc.module]
        ready = http_ready(f"http://127.0.0.1:{port}/readyz")
        log = data / "logs" / f"{svc.name}.log"
        inherit = (socks[svc.name].fileno(),)
        plan.services.append(ProcessSpec(svc.name, argv, ready, env, log, pass_fds=inherit))
        upstreams[svc.name] = f"http://127.0.0.1:{port}"
        plan.urls[svc.name] = f"http://127.0.0.1:{port}"
    plan.services += _vessels(opts, plan, data, creds, mqtt_auth)
    gw_sock = listener(opts.gateway_port, taken, host=opts.host)
    plan.listeners.append(gw_sock)
    gw_port = int(gw_sock.getsockname()[1])
    plan.services.append(_gateway(gw_sock, upstreams, opts, data, creds))
    plan.urls = {
        "studio": f"http://127.0.0.1:{gw_port}/",
        **plan.urls,
        "mqtt": plan.mqtt_url,
        "mqtt-fleet": plan.fleet_mqtt_url,
        "redis": plan.redis_url,
    }
    (data / "logs").mkdir(parents=True, exist_ok=True)
    return plan


def _broker(opts: UpOptions, data: Path, creds: StackCredentials, taken: set[int]) -> ServerPlan | None:
    if opts.mqtt_url:
        return None
    shore_port = pick_port(18830, taken)
    fleet_port = pick_port(18831, taken)
    return plan_broker(data / "mqtt", shore_port, creds, vessel_ids(opts.vessels), fleet_port=fleet_port)


def _vessels(
    opts: UpOptions, plan: StackPlan, data: Path, creds: StackCredentials, mqtt_auth: bool
) -> list[ProcessSpec]:
    """One SITL vessel agent per vessel, each its own process as on a boat, 3 m apart near the origin.
    Each reads its broker password and the fleet key from 0600 files in its own directory, as on a boat:
    no secret on a command line or in the environment of another vessel."""
    specs = []
    for i, vid in enumerate(vessel_ids(opts.vessels)):
        config = write_vessel_files(
            data / "vessels" / vid,
            vid,
            plan.fleet_mqtt_url,
            creds.vessel_passwords[vid] if mqtt_auth else None,
            creds.signing_key,
            opts.scenario,
        )
        x, y = 3.0 * (i % 8) - 10.5, -12.0 - 3.0 * (i // 8)
        argv = [sys.executable, "-m", "wow_vessel.cli", "run", "--config", str(config)]
        argv += ["--x", str(x), "--y", str(y)]
        specs.append(ProcessSpec(vid, argv, always_ready, {}, data / "logs" / f"{vid}.log"))
    return specs


def write_vessel_files(
    home: Path, vessel_id: str, broker: str, password: str | None, fleet_key: str, scenario: str
) -> Path:
    """agent.toml, mqtt-password and fleet-key for one SITL vessel (the secrets 0600). Returns the config."""
    home.mkdir(parents=True, exist_ok=True)
    lines = [
        f'vessel_id = "{vessel_id}"',
        f'broker = "{broker}"',
        f'fleet_key_file = "{home / "fleet-key"}"',
        f'show_dir = "{home / "shows"}"',
        'backend = "sitl"',
        f'scenario = "{scenario}"',
    ]
    write_secret(home / "fleet-key", fleet_key + "\n")
    if password is not None:
        write_secret(home / "mqtt-password", password + "\n")
        lines.insert(2, f'mqtt_password_file = "{home / "mqtt-password"}"')
    config = home / "agent.toml"
    config.write_text("\n".join(lines) + "\n")
    return config


def _service_env(
    prefix: str, *, port: int, plan: StackPlan, creds: StackCredentials, data_dir: Path, mqtt_auth: bool
) -> dict[str, str]:
    env = {
        "DEV_MODE": "true",
        "PORT": str(port),
        "HOST": "127.0.0.1",
        "MQTT_URL": plan.mqtt_url,
        "REDIS_URL": plan.redis_client_url,
        "API_TOKEN": creds.api_token,
        "AUTHOR_TOKEN": creds.author_token,
        "VIEWER_TOKEN": creds.viewer_token,
        "SIGNING_KEY": creds.signing_key,
        "DATA_DIR": str(data_dir),
    }
    if prefix in SIM_TOKEN_HOLDERS:
        env["SIM_TOKEN"] = creds.sim_token
    if mqtt_auth:
        env |= {"MQTT_USERNAME": SHORE_USER, "MQTT_PASSWORD": creds.shore_password}
    return {prefix + k: v for k, v in env.items()}


def _gateway(
    sock: socket.socket, upstreams: dict[str, str], opts: UpOptions, data: Path, creds: StackCredentials
) -> ProcessSpec:
    p = GATEWAY.env_prefix
    port = int(sock.getsockname()[1])
    env = {
        p + "DEV_MODE": "true",
        p + "PORT": str(port),
        p + "LISTEN_FD": str(sock.fileno()),
        p + "HOST": opts.host,
        p + "UPSTREAMS": json.dumps(upstreams),
        p + "BODY_LIMITS_MB": json.dumps(BODY_LIMITS_MB),
        p + "API_TOKEN": creds.api_token,
        p + "MQTT_URL": "",
        p + "REDIS_URL": "",
    }
    if opts.web_dir:
        env[p + "WEB_DIR"] = str(opts.web_dir)
    argv = [sys.executable, "-m", GATEWAY.module]
    ready = http_ready(f"http://127.0.0.1:{port}/readyz")
    return ProcessSpec("gateway", argv, ready, env, data / "logs" / "gateway.log", pass_fds=(sock.fileno(),))
