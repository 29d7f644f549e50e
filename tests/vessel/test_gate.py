"""Which commands a vessel obeys: stale, duplicate, expired, forged and misaddressed ones are refused, and
the replay window outlives a restart."""

from __future__ import annotations

from pathlib import Path

from hypothesis import given
from hypothesis import strategies as st
from wow_proto.commands import Command, HoldArgs, LightsOffArgs
from wow_proto.timebase import GpsSeconds
from wow_vessel.agent.gate import (
    MAX_SEQ_AHEAD_S,
    CommandGate,
    FileReplayStore,
    ReplayStoreError,
    ReplayWindow,
    load_window,
)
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
        cmd = cmdr.make(HoldArgs(), NOW, seq=seq)
        if gate.check(cmd, NOW) is None:
            accepted.append(cmd.seq)
    assert accepted == sorted(set(accepted)) and accepted[0] == seqs[0]


def _restarted(path: Path) -> CommandGate:
    gate = CommandGate("vessel-01", KEY, FileReplayStore(path))
    gate.mark_start(GpsSeconds(NOW + 1))
    return gate


def test_a_captured_command_is_refused_after_a_restart(tmp_path: Path) -> None:
    """The finding: a still-valid lights_off replayed verbatim after the agent restarted was obeyed."""
    path = tmp_path / "replay.json"
    cmdr = Commander(KEY, lifetime_s=300.0)
    first = CommandGate("vessel-01", KEY, FileReplayStore(path))
    first.mark_start(GpsSeconds(NOW - 5))
    captured = cmdr.make(LightsOffArgs(), NOW, "vessel-01")
    assert first.check(captured, NOW) is None
    saved = load_window(path)
    assert saved is not None and saved.last_seq == captured.seq and captured.nonce in saved.nonces
    again = _restarted(path)
    assert "duplicate" in (again.check(captured, GpsSeconds(NOW + 2)) or "")
    later = cmdr.make(HoldArgs(), GpsSeconds(NOW + 3), "vessel-01")
    assert again.check(later, GpsSeconds(NOW + 3)) is None


def test_an_older_valid_command_is_stale_after_a_restart(tmp_path: Path) -> None:
    path = tmp_path / "replay.json"
    cmdr = Commander(KEY, lifetime_s=300.0)
    older, newer = cmdr.make(HoldArgs(), NOW), cmdr.make(HoldArgs(), NOW)
    gate = CommandGate("vessel-01", KEY, FileReplayStore(path))
    gate.mark_start(GpsSeconds(NOW - 5))
    assert gate.check(newer, NOW) is None
    assert "stale" in (_restarted(path).check(older, GpsSeconds(NOW + 2)) or "")


def test_lost_or_damaged_history_trusts_only_commands_issued_after_start(tmp_path: Path) -> None:
    path = tmp_path / "replay.json"
    cmdr = Commander(KEY, lifetime_s=300.0)
    before = cmdr.make(HoldArgs(), NOW)
    for content in (None, b"{not json", b'{"vessel_id": "vessel-09", "last_seq": 1}'):
        if content is None:
            path.unlink(missing_ok=True)
        else:
            path.write_bytes(content)
        gate = _restarted(path)
        assert "before this agent started" in (gate.check(before, GpsSeconds(NOW + 2)) or "")
        after = cmdr.make(HoldArgs(), GpsSeconds(NOW + 2))
        assert gate.check(after, GpsSeconds(NOW + 2)) is None


class _FullDisk:
    def load(self) -> ReplayWindow | None:
        return None

    def save(self, window: ReplayWindow) -> None:
        raise ReplayStoreError("disk full")


def test_a_command_whose_window_cannot_be_saved_does_not_run() -> None:
    gate, cmdr = CommandGate("vessel-01", KEY, _FullDisk()), Commander(KEY)
    gate.mark_start(GpsSeconds(NOW - 1))
    cmd = cmdr.make(HoldArgs(), NOW)
    assert "disk full" in (gate.check(cmd, NOW) or "")
    assert gate.last_seq is None  # nothing recorded: the same command may run once the disk is back


def test_a_far_future_seq_is_refused_and_cannot_lock_the_fleet_out() -> None:
    """The finding: seq 100000 from one issuer locked the operator out until restart. Seqs now count GPS
    milliseconds, so a small seq is simply old, and one far ahead of the clock is refused outright."""
    gate, cmdr = CommandGate("vessel-01", KEY), Commander(KEY)
    ahead = cmdr.make(HoldArgs(), NOW, seq=int((NOW + 10 * MAX_SEQ_AHEAD_S) * 1000))
    assert "ahead" in (gate.check(ahead, NOW) or "")
    rogue = Commander(KEY, issuer="mallory").make(HoldArgs(), NOW, seq=100_000)
    assert gate.check(rogue, NOW) is None
    operator = Commander(KEY, issuer="operator")
    assert gate.check(operator.make(HoldArgs(), NOW), NOW) is None


def test_seq_is_one_counter_per_vessel_across_issuers() -> None:
    gate = CommandGate("vessel-01", KEY)
    a, b = Commander(KEY, issuer="a"), Commander(KEY, issuer="b")
    first = a.make(HoldArgs(), NOW)
    second = b.make(HoldArgs(), GpsSeconds(NOW + 0.5))
    assert gate.check(second, NOW) is None
    assert "stale" in (gate.check(first, NOW) or "")


@given(st.lists(st.sampled_from(["accept", "restart", "replay"]), min_size=1, max_size=25))
def test_no_command_runs_twice_whatever_the_restarts(steps: list[str]) -> None:
    """Law: across any interleaving of new commands, restarts and replays of anything seen, each nonce is
    accepted at most once."""
    import tempfile

    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "replay.json"
        cmdr = Commander(KEY, lifetime_s=300.0)
        gate = CommandGate("vessel-01", KEY, FileReplayStore(path))
        gate.mark_start(GpsSeconds(NOW - 1))
        seen: list[Command] = []
        accepted: list[str] = []
        for i, step in enumerate(steps):
            now = GpsSeconds(NOW + i * 0.01)
            if step == "restart":
                gate = CommandGate("vessel-01", KEY, FileReplayStore(path))
                gate.mark_start(now)
                continue
            cmd = seen[i % len(seen)] if step == "replay" and seen else cmdr.make(HoldArgs(), now)
            seen.append(cmd)
            if gate.check(cmd, now) is None:
                accepted.append(cmd.nonce)
        assert len(accepted) == len(set(accepted))
