"""Turn ``wow up`` options into the list of processes to run and the URLs to print."""

from __future__ import annotations

import json
import sys
from dataclasses import dataclass, field
from pathlib import Path

from wow_cli.stack.acl import SHORE_USER
from wow_cli.stack.credentials import StackCredentials, load_or_create
from wow_cli.stack.ports import pick_port
from wow_cli.stack.servers import ServerPlan, plan_broker, plan_redis
from wow_cli.stack.services import GATEWAY, SERVICES
from wow_cli.stack.supervisor import ProcessSpec, http_ready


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


@dataclass
class StackPlan:
    infra: list[ProcessSpec] = field(default_factory=list)
    services: list[ProcessSpec] = field(default_factory=list)
    urls: dict[str, str] = field(default_factory=dict)
    mqtt_url: str = ""
    redis_url: str = ""
    broker_flavour: str = "external"
    redis_flavour: str = "external"
    creds: StackCredentials | None = None


def plan_stack(opts: UpOptions) -> StackPlan:
    data = opts.data_dir.resolve()
    creds = load_or_create(data / "credentials.json")
    taken: set[int] = set()
    plan = StackPlan(creds=creds)
    broker = _broker(opts, data, creds, taken)
    plan.mqtt_url = broker.url if broker else str(opts.mqtt_url)
    plan.broker_flavour = broker.flavour if broker else "external"
    mqtt_auth = broker.authenticated if broker else False
    redis = None if opts.redis_url else plan_redis(data / "redis", pick_port(16379, taken))
    plan.redis_url = redis.url if redis else str(opts.redis_url)
    plan.redis_flavour = redis.flavour if redis else "external"
    plan.infra = [s.spec for s in (broker, redis) if s is not None]
    upstreams: dict[str, str] = {}
    for svc in SERVICES:
        port = pick_port(svc.port, taken)
        env = _service_env(
            svc.env_prefix, port=port, plan=plan, creds=creds, data_dir=data / svc.name, mqtt_auth=mqtt_auth
        )
        argv = [sys.executable, "-m", svc.module]
        ready = http_ready(f"http://127.0.0.1:{port}/readyz")
        plan.services.append(ProcessSpec(svc.name, argv, ready, env, data / "logs" / f"{svc.name}.log"))
        upstreams[svc.name] = f"http://127.0.0.1:{port}"
        plan.urls[svc.name] = f"http://127.0.0.1:{port}"
    gw_port = pick_port(opts.gateway_port, taken)
    plan.services.append(_gateway(gw_port, upstreams, opts, data, creds))
    plan.urls = {"studio": f"http://127.0.0.1:{gw_port}/", **plan.urls, "mqtt": plan.mqtt_url}
    (data / "logs").mkdir(parents=True, exist_ok=True)
    return plan


def _broker(opts: UpOptions, data: Path, creds: StackCredentials, taken: set[int]) -> ServerPlan | None:
    if opts.mqtt_url:
        return None
    return plan_broker(data / "mqtt", pick_port(18830, taken), creds, vessel_ids=[])


def _service_env(
    prefix: str, *, port: int, plan: StackPlan, creds: StackCredentials, data_dir: Path, mqtt_auth: bool
) -> dict[str, str]:
    env = {
        "DEV_MODE": "true",
        "PORT": str(port),
        "HOST": "127.0.0.1",
        "MQTT_URL": plan.mqtt_url,
        "REDIS_URL": plan.redis_url,
        "API_TOKEN": creds.api_token,
        "SIGNING_KEY": creds.signing_key,
        "DATA_DIR": str(data_dir),
    }
    if mqtt_auth:
        env |= {"MQTT_USERNAME": SHORE_USER, "MQTT_PASSWORD": creds.shore_password}
    return {prefix + k: v for k, v in env.items()}


def _gateway(
    port: int, upstreams: dict[str, str], opts: UpOptions, data: Path, creds: StackCredentials
) -> ProcessSpec:
    p = GATEWAY.env_prefix
    env = {
        p + "DEV_MODE": "true",
        p + "PORT": str(port),
        p + "HOST": opts.host,
        p + "UPSTREAMS": json.dumps(upstreams),
        p + "API_TOKEN": creds.api_token,
        p + "MQTT_URL": "",
        p + "REDIS_URL": "",
    }
    if opts.web_dir:
        env[p + "WEB_DIR"] = str(opts.web_dir)
    argv = [sys.executable, "-m", GATEWAY.module]
    return ProcessSpec(
        "gateway", argv, http_ready(f"http://127.0.0.1:{port}/readyz"), env, data / "logs" / "gateway.log"
    )
