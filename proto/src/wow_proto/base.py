"""The base model every wire message derives from, and unit-carrying field helpers."""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel, ConfigDict


class WowModel(BaseModel):
    """A strict, immutable wire model: unknown fields are an error, never silently dropped."""

    model_config = ConfigDict(
        extra="forbid",
        frozen=True,
        # JSON has no NaN or Infinity, yet pydantic reads both from a body by default; a NaN position
        # compares false with every limit, so one could pass a separation check it breaks.
        allow_inf_nan=False,
        populate_by_name=False,
        ser_json_bytes="base64",
        val_json_bytes="base64",
        use_attribute_docstrings=True,
    )

    def to_json_bytes(self) -> bytes:
        """The canonical wire form: compact JSON in field order (deterministic for equal models)."""
        return self.model_dump_json().encode()

    @classmethod
    def from_json_bytes(cls, raw: bytes | str) -> Any:
        return cls.model_validate_json(raw)
