"""Contract tests: every model round-trips, every example validates, every artefact is fresh."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import jsonschema
import pytest
from pydantic import BaseModel, ValidationError
from wow_proto import gen
from wow_proto.examples import all_examples
from wow_proto.registry import MODELS

PROTO = Path(gen.__file__).resolve().parents[2]


def test_every_model_has_an_example() -> None:
    assert set(all_examples()) == set(MODELS)


@pytest.mark.parametrize("name", sorted(MODELS))
def test_example_round_trips_through_json(name: str) -> None:
    example = all_examples()[name]
    model = MODELS[name]
    again = model.model_validate_json(example.model_dump_json())
    assert again == example
    assert again.model_dump_json() == example.model_dump_json()


@pytest.mark.parametrize("name", sorted(MODELS))
def test_checked_in_example_validates_against_model_and_schema(name: str) -> None:
    raw = json.loads((PROTO / "examples" / f"{name}.json").read_text())
    MODELS[name].model_validate(raw)
    schema = json.loads((PROTO / "schemas" / f"{name}.json").read_text())
    jsonschema.Draft202012Validator.check_schema(schema)
    jsonschema.Draft202012Validator(schema).validate(raw)


def test_generated_artefacts_are_fresh() -> None:
    stale = [str(rel) for rel, text in gen.artefacts().items() if (PROTO / rel).read_text() != text]
    assert not stale, f"run `uv run python -m wow_proto.gen`; stale: {stale}"


@pytest.mark.parametrize("name", sorted(MODELS))
def test_unknown_fields_are_refused(name: str) -> None:
    raw: dict[str, Any] = json.loads(all_examples()[name].model_dump_json())
    raw["surprise"] = 1
    with pytest.raises(ValidationError, match="surprise"):
        MODELS[name].model_validate(raw)


def _is_numeric(spec: dict[str, Any]) -> bool:
    numeric = ("number", "integer")
    if any(v.get("type") in numeric for v in spec.get("anyOf", [spec])):
        return True
    return bool(spec.get("type") == "array" and spec.get("items", {}).get("type") in numeric)


def _numeric_properties(schema: dict[str, Any]) -> list[tuple[str, dict[str, Any]]]:
    found: list[tuple[str, dict[str, Any]]] = []
    defs = schema.get("$defs", {})
    for owner_name, owner in [("<root>", schema), *defs.items()]:
        for prop, spec in owner.get("properties", {}).items():
            if _is_numeric(spec):
                found.append((f"{owner_name}.{prop}", spec))
    return found


@pytest.mark.parametrize("name", sorted(MODELS))
def test_every_numeric_field_states_its_unit(name: str) -> None:
    schema = MODELS[name].model_json_schema()
    missing = [p for p, spec in _numeric_properties(schema) if "[" not in spec.get("description", "")]
    assert not missing, f"numeric fields without a [unit] in their description: {missing}"


def test_asyncapi_lists_every_topic_with_qos_retain_and_expiry() -> None:
    doc = json.loads((PROTO / "asyncapi.json").read_text())
    assert doc["asyncapi"].startswith("3.")
    for channel in doc["channels"].values():
        meta = channel["x-wow"]
        assert meta["qos"] in (0, 1, 2)
        assert isinstance(meta["retain"], bool)
        assert "messageExpiryInterval" in meta
        for ref in channel["messages"].values():
            name = ref["$ref"].rsplit("/", 1)[1]
            assert (PROTO / "schemas" / f"{name}.json").exists()


def test_models_are_immutable() -> None:
    example: BaseModel = all_examples()["Telemetry"]
    with pytest.raises(ValidationError):
        example.seq = 5  # type: ignore[attr-defined]


def _float_paths(node: Any, path: tuple[str | int, ...] = ()) -> list[tuple[str | int, ...]]:
    if isinstance(node, float):
        return [path]
    items = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else []
    return [found for key, child in items for found in _float_paths(child, (*path, key))]


def _with(node: Any, path: tuple[str | int, ...], value: float) -> Any:
    if not path:
        return value
    copy = dict(node) if isinstance(node, dict) else list(node)
    copy[path[0]] = _with(node[path[0]], path[1:], value)  # type: ignore[index]
    return copy


FLOATY = sorted(n for n in MODELS if _float_paths(json.loads(all_examples()[n].model_dump_json())))


def test_most_models_carry_a_float() -> None:
    assert len(FLOATY) > len(MODELS) // 2  # the law below must have something to hold


@pytest.mark.parametrize("name", FLOATY)
def test_nan_and_infinity_are_refused_in_every_float(name: str) -> None:
    """JSON has neither, but a body can spell them (`NaN`, `Infinity`) and pydantic reads both by default; a
    NaN compares false with every limit, so one in a position could pass a separation check."""
    raw = json.loads(all_examples()[name].model_dump_json())
    for path in _float_paths(raw)[:40]:
        for value in (float("nan"), float("inf"), float("-inf")):
            with pytest.raises(ValidationError, match="finite"):
                MODELS[name].model_validate_json(json.dumps(_with(raw, path, value)))


@pytest.mark.parametrize(
    ("field", "value"), [("x_m", 1e308), ("y_m", -2e5), ("surge_mps", 1e3), ("heading_rad", 1e300)]
)
def test_a_reported_state_past_any_boat_is_refused(field: str, value: float) -> None:
    """Finite, but the shore's deviation from the show would not be: a vessel cannot make it overflow."""
    raw = json.loads(all_examples()["Telemetry"].model_dump_json())
    raw["state"][field] = value
    with pytest.raises(ValidationError, match=f"state.{field}"):
        MODELS["Telemetry"].model_validate(raw)


@pytest.mark.parametrize(
    ("path", "value"),
    [
        (("tracks", "motion", 0, "params", "x_m"), 1e9),
        (("tracks", "motion", 0, "params", "phase"), 1e300),
        (("tracks", "motion", 0, "params", "rotation_rad"), -1e300),
    ],
)
def test_a_project_number_past_any_show_is_refused_on_the_wire(
    path: tuple[str | int, ...], value: float
) -> None:
    """Finite, but what the planner computes from it need not be: refused where the document is read."""
    raw = json.loads(all_examples()["Project"].model_dump_json())
    with pytest.raises(ValidationError, match=str(path[-1])):
        MODELS["Project"].model_validate(_with(raw, path, value))


@pytest.mark.parametrize(
    ("model", "path", "value"),
    [
        ("VesselStatus", ("home_x_m",), 1e9),
        ("VesselStatus", ("home_y_m",), -1e9),
        ("Telemetry", ("battery", "current_a"), 1e300),
    ],
)
def test_a_vessel_cannot_report_a_home_or_a_current_past_any_boat(
    model: str, path: tuple[str | int, ...], value: float
) -> None:
    raw = json.loads(all_examples()[model].model_dump_json())
    with pytest.raises(ValidationError, match=str(path[-1])):
        MODELS[model].model_validate(_with(raw, path, value))


AUTHORED = [
    "Project", "GridMap", "CompileRequest", "VideoRequest", "PreviewRequest", "ValidateRequest",
    "FormationPreviewRequest", "TransitionPreviewRequest", "CsvImportRequest",
]  # fmt: skip
"""What an author's client writes: the project document and the requests built from it."""


def _unbounded_numbers(node: Any, defs: dict[str, Any], at: str, seen: set[str]) -> list[str]:
    """Every number or integer schema under node (through $ref, properties, items, tuples, unions and
    maps) that lacks a lower or an upper bound; an enum or a constant bounds itself."""
    if not isinstance(node, dict):
        return []
    ref = node.get("$ref")
    if isinstance(ref, str):
        name = ref.rsplit("/", 1)[-1]
        return [] if name in seen else _unbounded_numbers(defs[name], defs, name, seen | {name})
    found: list[str] = []
    if node.get("type") in ("number", "integer") and "enum" not in node and "const" not in node:
        low = "minimum" in node or "exclusiveMinimum" in node
        high = "maximum" in node or "exclusiveMaximum" in node
        if not (low and high):
            found.append(at)
    for key, sub in node.get("properties", {}).items():
        found += _unbounded_numbers(sub, defs, f"{at}.{key}", seen)
    for key in ("items", "additionalProperties"):
        found += _unbounded_numbers(node.get(key), defs, f"{at}[]", seen)
    for key in ("prefixItems", "anyOf", "oneOf", "allOf"):
        for sub in node.get(key, []):
            found += _unbounded_numbers(sub, defs, at, seen)
    return found


@pytest.mark.parametrize("name", AUTHORED)
def test_every_number_an_author_sends_is_bounded_both_ways(name: str) -> None:
    """A finite number can still be one no show has (a modulator depth of 1e300, a 1e9 s stagger): the
    planner's arithmetic on it need not stay finite. Each is refused where the document is read."""
    schema = MODELS[name].model_json_schema()
    loose = sorted(set(_unbounded_numbers(schema, schema.get("$defs", {}), name, set())))
    assert not loose, f"numbers without both bounds: {loose}"


@pytest.mark.parametrize(
    ("path", "value"),
    [
        (("tracks", "intensity", 0, "params", "chain", 0, "gain"), 1e300),
        (("fleet", "vessel", "mass_kg"), 1e30),
        (("fleet", "vessel", "thruster_angle_rad"), 0.0),
        (("fleet", "origin", "alt_m"), 1e9),
    ],
)
def test_a_stage_or_a_hull_past_any_show_is_refused(path: tuple[str | int, ...], value: float) -> None:
    raw = json.loads(all_examples()["Project"].model_dump_json())
    with pytest.raises(ValidationError, match=str(path[-1])):
        MODELS["Project"].model_validate(_with(raw, path, value))
