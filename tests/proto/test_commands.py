"""Commands: signatures, target rules and the envelope's own consistency."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st
from pydantic import ValidationError
from wow_proto.commands import (
    AbortArgs,
    Command,
    CommandKind,
    CommandTarget,
    HoldArgs,
    sign_command,
    verify_command,
)
from wow_proto.examples import command

KEY = b"k" * 32


def _cmd(seq: int = 1) -> Command:
    return Command(
        target=CommandTarget.vessel("vessel-01"),
        kind=CommandKind.ABORT,
        seq=seq,
        issued_at_gps_s=100.0,
        expires_at_gps_s=130.0,
        nonce="00112233445566778899",
        issuer="operator",
        args=AbortArgs(),
    )


def test_signature_verifies_and_detects_tampering() -> None:
    signed = sign_command(_cmd(), KEY)
    assert verify_command(signed, KEY)
    assert not verify_command(signed, b"other-key")
    tampered = signed.model_copy(update={"seq": 2})
    assert not verify_command(tampered, KEY)
    assert not verify_command(_cmd(), KEY)


@given(st.integers(min_value=0, max_value=2**40))
def test_signature_survives_the_wire(seq: int) -> None:
    signed = sign_command(_cmd(seq), KEY)
    assert verify_command(Command.model_validate_json(signed.model_dump_json()), KEY)


def test_kind_must_match_args() -> None:
    with pytest.raises(ValidationError, match="does not match"):
        Command(**{**_cmd().model_dump(), "args": HoldArgs()})


def test_expiry_must_follow_issue() -> None:
    with pytest.raises(ValidationError, match="expires_at"):
        Command(**{**_cmd().model_dump(), "expires_at_gps_s": 90.0})


def test_target_scope_rules() -> None:
    with pytest.raises(ValidationError):
        CommandTarget(scope="vessel")
    with pytest.raises(ValidationError):
        CommandTarget(scope="fleet", vessel_id="vessel-01")


def test_example_command_is_signed() -> None:
    from wow_proto.examples import EXAMPLE_KEY

    assert verify_command(command(), EXAMPLE_KEY)
