"""Which commands a vessel obeys: addressed to it, signed with the fleet key, fresh, and never seen before.

A command's seq must grow past every seq this vessel has accepted (one counter per vessel, whoever issued
it), must not claim a time far ahead of the vessel's GPS clock, its expires_at must not have passed, and its
nonce must be new. Anything else is rejected with the reason in its ack.

The replay window (the highest seq and the nonces of commands not yet expired) is written to the vessel's
own storage before a command is obeyed, and read back at start, so a captured command cannot be replayed
after a restart. With a store but no readable window (first boot, lost or damaged file) the history is
unknown, so only commands issued after this agent started are trusted.
"""

from __future__ import annotations

import contextlib
import os
from collections import OrderedDict
from pathlib import Path
from typing import Protocol

from pydantic import BaseModel, ConfigDict, Field, ValidationError
from wow_proto.commands import SEQ_PER_S, Command, verify_command
from wow_proto.timebase import GpsSeconds

REPLAY_FILE = "replay.json"
"""The window's file name in the agent's state directory."""
NONCE_MEMORY = 4096
"""Nonces remembered for duplicate detection [1]; past this the oldest go (seq still blocks them)."""
NONCE_GRACE_S = 120.0
"""Nonces are kept this long past their command's expiry [s], against a GPS clock that steps back."""
MAX_SEQ_AHEAD_S = 60.0
"""A seq more than this ahead of the vessel's GPS clock [s] is refused: it would lock every later command
out until the clock caught up with it."""


class ReplayWindow(BaseModel):
    """What the gate must remember across restarts. Stored as JSON on the vessel's own storage."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    vessel_id: str
    last_seq: int | None = Field(default=None, ge=0, description="Highest seq accepted [1]")
    nonces: dict[str, float] = Field(
        default_factory=dict, description="Nonce → its command's expiry [s; GPS time]"
    )


class ReplayStoreError(RuntimeError):
    """The window could not be written (the command must then not run)."""


class ReplayStore(Protocol):
    def load(self) -> ReplayWindow | None:
        """The saved window, or None when there is none or it cannot be read."""
        ...

    def save(self, window: ReplayWindow) -> None:
        """Persist the window durably before returning; raise ReplayStoreError when that fails."""
        ...


class FileReplayStore:
    """The window in one JSON file, replaced atomically (write, fsync, rename, fsync the directory)."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def load(self) -> ReplayWindow | None:
        try:
            return ReplayWindow.model_validate_json(self.path.read_bytes())
        except (OSError, ValidationError, ValueError):
            return None

    def save(self, window: ReplayWindow) -> None:
        tmp = self.path.with_name(f".{self.path.name}.part")
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
            with os.fdopen(fd, "wb") as fh:
                fh.write(window.model_dump_json().encode())
                fh.flush()
                os.fsync(fh.fileno())
            tmp.replace(self.path)
            _fsync_dir(self.path.parent)
        except OSError as exc:
            raise ReplayStoreError(f"cannot record the replay window in {self.path}: {exc}") from exc


def _fsync_dir(path: Path) -> None:
    with contextlib.suppress(OSError):  # not every filesystem lets a directory be opened for fsync
        fd = os.open(path, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


def load_window(path: Path) -> ReplayWindow | None:
    """The window saved at path (for tools and tests)."""
    return FileReplayStore(path).load()


class CommandGate:
    def __init__(self, vessel_id: str, key: bytes, store: ReplayStore | None = None) -> None:
        self.vessel_id, self.key, self.store = vessel_id, key, store
        self.last_seq: int | None = None
        self._nonces: OrderedDict[str, float] = OrderedDict()
        self.trusted_from_gps_s: GpsSeconds | None = None
        """Commands issued before this are refused: set when the store holds no window (unknown history)."""
        self._history_unknown = False
        if store is not None:
            window = store.load()
            if window is None or window.vessel_id != vessel_id:
                self._history_unknown = True
            else:
                self.last_seq = window.last_seq
                self._nonces = OrderedDict(sorted(window.nonces.items(), key=lambda kv: kv[1]))

    def mark_start(self, now: GpsSeconds) -> None:
        """The agent starts at GPS time now: with no saved window, trust only commands issued from here."""
        if self._history_unknown and self.trusted_from_gps_s is None:
            self.trusted_from_gps_s = now

    def check(self, cmd: Command, now: GpsSeconds) -> str | None:
        """None when the command may run, else why not. Accepting records (and persists) seq and nonce."""
        self.mark_start(now)
        reason = self._reason(cmd, now)
        if reason is not None:
            return reason
        return self._record(cmd, now)

    def _record(self, cmd: Command, now: GpsSeconds) -> str | None:
        nonces = OrderedDict(self._nonces)
        nonces[cmd.nonce] = cmd.expires_at_gps_s
        for nonce, expires in list(nonces.items()):
            if expires + NONCE_GRACE_S < now:
                del nonces[nonce]
        while len(nonces) > NONCE_MEMORY:
            nonces.popitem(last=False)
        if self.store is not None:
            window = ReplayWindow(vessel_id=self.vessel_id, last_seq=cmd.seq, nonces=dict(nonces))
            try:
                self.store.save(window)
            except ReplayStoreError as exc:
                return f"not run: {exc}"
        self.last_seq, self._nonces = cmd.seq, nonces
        return None

    def _reason(self, cmd: Command, now: GpsSeconds) -> str | None:
        return self._identity(cmd) or self._freshness(cmd, now)

    def _identity(self, cmd: Command) -> str | None:
        if cmd.target.scope == "vessel" and cmd.target.vessel_id != self.vessel_id:
            return f"addressed to {cmd.target.vessel_id}, not {self.vessel_id}"
        if not verify_command(cmd, self.key):
            return "signature does not verify"
        if cmd.nonce in self._nonces:
            return "duplicate: nonce already seen"
        return None

    def _freshness(self, cmd: Command, now: GpsSeconds) -> str | None:
        if self.last_seq is not None and cmd.seq <= self.last_seq:
            return f"stale: seq {cmd.seq} does not grow past {self.last_seq}"
        if cmd.seq > (now + MAX_SEQ_AHEAD_S) * SEQ_PER_S:
            return f"seq {cmd.seq} is more than {MAX_SEQ_AHEAD_S:.0f} s ahead of GPS now ({now:.3f})"
        if cmd.expires_at_gps_s <= now:
            return f"expired at {cmd.expires_at_gps_s:.3f} (GPS now {now:.3f})"
        floor = self.trusted_from_gps_s
        if floor is not None and cmd.issued_at_gps_s < floor:
            return f"issued at {cmd.issued_at_gps_s:.3f}, before this agent started ({floor:.3f}), no history"
        return None
