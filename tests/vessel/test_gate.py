"""Which commands a vessel obeys: stale, duplicate, expired, forged and misaddressed ones are refused."""

from __future__ import annotations

from hypothesis import given
from hypothesis import strategies as st
from wow_proto.commands import HoldArgs, LightsOffArgs
from wow_proto.timebase import GpsSeconds
from wow_vessel.agent.gate import CommandGate
from wow_vessel.sim.commander import Commander

KEY = b"k" * 32
NOW = GpsSeconds(1_450_000_000.0)


def test_a_fresh_signed_command_passes_once() -> None:
    gate, cmdr = CommandGate("vessel-01", KEY), Commander(KEY)
    cmd = cmdr.make(HoldArgs(), NOW, "vessel-01")
    assert gate.check(cmd, NOW) is None
    assert "duplicate" in (gate.check(cmd, NOW) or "")


def test_stale_seq_is_refused() -> None:
    gate, cmdr = CommandGate("vessel-01", KEY), Commander(KEY)
    first, second = cmdr.make(HoldArgs(), NOW), cmdr.make(HoldArgs(), NOW)
    assert gate.check(second, NOW) is None
    assert "stale" in (gate.check(first, NOW) or "")


def test_expired_forged_and_misaddressed_are_refused() -> None:
    gate, cmdr = CommandGate("vessel-01", KEY), Commander(KEY)
    assert "expired" in (gate.check(cmdr.make(HoldArgs(), NOW), GpsSeconds(NOW + 10)) or "")
    forged = Commander(b"x" * 32).make(HoldArgs(), NOW)
    assert "signature" in (gate.check(forged, NOW) or "")
    tampered = cmdr.make(HoldArgs(), NOW).model_copy(update={"issuer": "mallory"})
    assert "signature" in (gate.check(tampered, NOW) or "")
    assert "vessel-02" in (gate.check(cmdr.make(LightsOffArgs(), NOW, "vessel-02"), NOW) or "")
    assert gate.check(cmdr.make(LightsOffArgs(), NOW, "vessel-01"), NOW) is None


@given(st.lists(st.integers(min_value=0, max_value=50), min_size=1, max_size=40))
def test_accepted_seqs_strictly_grow(seqs: list[int]) -> None:
    """Whatever order commands arrive in, the accepted ones form a strictly increasing sequence."""
    gate, cmdr = CommandGate("vessel-01", KEY), Commander(KEY)
    accepted = []
    for seq in seqs:
        cmdr.seq = seq - 1
        cmd = cmdr.make(HoldArgs(), NOW)
        if gate.check(cmd, NOW) is None:
            accepted.append(cmd.seq)
    assert accepted == sorted(set(accepted)) and accepted[0] == seqs[0]
