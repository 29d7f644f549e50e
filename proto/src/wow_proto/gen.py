"""Generate the checked-in artefacts: JSON Schemas, the AsyncAPI document and example payloads.

Run ``python -m wow_proto.gen`` after changing a model; a test fails while the artefacts are stale.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

from pydantic import BaseModel

from wow_proto import PROTO_VERSION
from wow_proto.examples import all_examples
from wow_proto.registry import MODELS
from wow_proto.topics import TOPIC_SPECS, TopicSpec

PROTO_ROOT = Path(__file__).resolve().parents[2]


def _dump(obj: Any) -> str:
    return json.dumps(obj, indent=2, sort_keys=False, ensure_ascii=False) + "\n"


def schema_of(model: type[BaseModel]) -> dict[str, Any]:
    schema = model.model_json_schema(mode="validation")
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    schema["$id"] = f"https://wayofwater.dev/proto/v1/{model.__name__}.json"
    return schema


def _channel(spec: TopicSpec) -> dict[str, Any]:
    params = {
        p: {"description": f"{p} (see proto ids)"}
        for p in ("vessel_id", "service", "kind")
        if f"{{{p}}}" in spec.template
    }
    name = spec.payload.__name__
    channel: dict[str, Any] = {
        "address": spec.template,
        "description": spec.summary,
        "messages": {name: {"$ref": f"#/components/messages/{name}"}},
        "x-wow": {
            "qos": spec.qos,
            "retain": spec.retain,
            "messageExpiryInterval": spec.message_expiry_s,
            "publisher": spec.publisher,
            "subscribers": spec.subscribers,
        },
    }
    if params:
        channel["parameters"] = params
    return channel


def asyncapi() -> dict[str, Any]:
    channels = {spec.kind.value: _channel(spec) for spec in TOPIC_SPECS.values()}
    payloads = {spec.payload.__name__ for spec in TOPIC_SPECS.values()}
    messages = {
        name: {"name": name, "contentType": "application/json", "payload": {"$ref": f"schemas/{name}.json"}}
        for name in sorted(payloads)
    }
    operations = {
        f"{spec.kind.value}": {
            "action": "send",
            "channel": {"$ref": f"#/channels/{spec.kind.value}"},
            "summary": f"{spec.publisher} publishes; QoS {spec.qos}, retain {spec.retain}",
            "bindings": {"mqtt": {"qos": spec.qos, "retain": spec.retain}},
        }
        for spec in TOPIC_SPECS.values()
    }
    return {
        "asyncapi": "3.0.0",
        "info": {"title": "Way of Water MQTT interface", "version": PROTO_VERSION},
        "defaultContentType": "application/json",
        "servers": {"broker": {"host": "localhost:1883", "protocol": "mqtt", "protocolVersion": "5"}},
        "channels": channels,
        "operations": operations,
        "components": {"messages": messages},
    }


def artefacts() -> dict[Path, str]:
    """Relative path → file content, for every generated file."""
    out: dict[Path, str] = {}
    for name, model in MODELS.items():
        out[Path("schemas") / f"{name}.json"] = _dump(schema_of(model))
    for name, example in all_examples().items():
        out[Path("examples") / f"{name}.json"] = _dump(json.loads(example.model_dump_json()))
    out[Path("asyncapi.json")] = _dump(asyncapi())
    return out


def write(root: Path = PROTO_ROOT) -> list[Path]:
    written = []
    for rel, text in artefacts().items():
        path = root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        if not path.exists() or path.read_text() != text:
            path.write_text(text)
            written.append(rel)
    return written


if __name__ == "__main__":
    changed = write()
    print(f"{len(changed)} artefact(s) updated", file=sys.stderr)
