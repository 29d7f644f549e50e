"""Which commands a vessel obeys: addressed to it, signed with the fleet key, fresh, and never seen before.

A command's seq must grow per issuer, its expires_at must not have passed on the vessel's GPS clock, and
its nonce must be new. Anything else is rejected with the reason in its ack.
"""

from __future__ import annotations

from collections import OrderedDict

from wow_proto.commands import Command, verify_command
from wow_proto.timebase import GpsSeconds

NONCE_MEMORY = 4096
"""Nonces remembered for duplicate detection [1]."""


class CommandGate:
    def __init__(self, vessel_id: str, key: bytes) -> None:
        self.vessel_id, self.key = vessel_id, key
        self.last_seq: dict[str, int] = {}
        self._nonces: OrderedDict[str, None] = OrderedDict()

    def check(self, cmd: Command, now: GpsSeconds) -> str | None:
        """None when the command may run, else why not. Accepting records its seq and nonce."""
        reason = self._reason(cmd, now)
        if reason is None:
            self.last_seq[cmd.issuer] = cmd.seq
            self._nonces[cmd.nonce] = None
            while len(self._nonces) > NONCE_MEMORY:
                self._nonces.popitem(last=False)
        return reason

    def _reason(self, cmd: Command, now: GpsSeconds) -> str | None:
        if cmd.target.scope == "vessel" and cmd.target.vessel_id != self.vessel_id:
            return f"addressed to {cmd.target.vessel_id}, not {self.vessel_id}"
        if not verify_command(cmd, self.key):
            return "signature does not verify"
        if cmd.nonce in self._nonces:
            return "duplicate: nonce already seen"
        last = self.last_seq.get(cmd.issuer)
        if last is not None and cmd.seq <= last:
            return f"stale: seq {cmd.seq} does not grow past {last}"
        if cmd.expires_at_gps_s <= now:
            return f"expired at {cmd.expires_at_gps_s:.3f} (GPS now {now:.3f})"
        return None
