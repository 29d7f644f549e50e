"""A minimal signed-command issuer for SITL and tests: what the operator service does, without its state."""

from __future__ import annotations

import secrets
from dataclasses import dataclass

from wow_proto.commands import Command, CommandArgs, CommandKind, CommandTarget, next_seq, sign_command
from wow_proto.timebase import GpsSeconds

COMMAND_LIFETIME_S = 5.0


@dataclass
class Commander:
    key: bytes
    issuer: str = "sitl"
    seq: int = 0
    lifetime_s: float = COMMAND_LIFETIME_S

    def make(
        self, args: CommandArgs, now: GpsSeconds, vessel_id: str | None = None, *, seq: int | None = None
    ) -> Command:
        """A fresh, signed command for one vessel, or for the fleet when vessel_id is None; numbered as the
        operator numbers them (``next_seq``) unless a test names the seq."""
        self.seq = next_seq(self.seq, now) if seq is None else seq
        target = CommandTarget.vessel(vessel_id) if vessel_id else CommandTarget.fleet()
        cmd = Command(
            target=target,
            kind=CommandKind(args.kind),
            seq=self.seq,
            issued_at_gps_s=float(now),
            expires_at_gps_s=float(now) + self.lifetime_s,
            nonce=secrets.token_hex(16),
            issuer=self.issuer,
            args=args,
        )
        return sign_command(cmd, self.key)
