"""Signed commands out, acks in, every step audited.

Each command gets the next seq from Redis (one counter, never below GPS time in ms, so a restart never
reuses one and a vessel can refuse a seq from the future), a fresh nonce and an
expiry on GPS time, and is signed with the fleet key before it goes out. Acks are matched by nonce and
kept with their command; issue and acks both land in a capped Redis stream, the audit.
"""

from __future__ import annotations

import asyncio
import contextlib
import math
import secrets
from collections.abc import AsyncIterator, Awaitable, Callable
from datetime import UTC, datetime
from typing import Any

from wow_kit.context import ServiceContext
from wow_kit.problems import ProblemError
from wow_proto import topics
from wow_proto.commands import Ack, AckResult, Command, CommandKind, CommandTarget, next_seq, sign_command
from wow_proto.operator import AuditEntry, CommandRecord, CommandRequest
from wow_proto.timebase import gps_from_unix
from wow_proto.topics import TopicKind

from wow_operator.settings import OperatorSettings

RECORD_TTL_S = 7 * 24 * 3600
CONFIRM_S = 2.0
"""How long the broker has to acknowledge a command before the operator says it did not take it [s]."""
_NEXT_SEQ_LUA = """
local floor = tonumber(ARGV[1])
local cur = tonumber(redis.call('GET', KEYS[1]) or '0')
local nxt = math.max(cur, floor) + 1
redis.call('SET', KEYS[1], string.format('%d', nxt))
return nxt
"""


class CommandDesk:
    def __init__(self, ctx: ServiceContext, settings: OperatorSettings) -> None:
        self.ctx, self.settings = ctx, settings
        self.key = settings.signing_key.get_secret_value().encode()
        self._acked: dict[str, asyncio.Event] = {}
        self.fleet_members: Callable[[], Awaitable[list[str]]] | None = None
        """Who is online (set by the show flow, which reads telemetry); fleet commands target them."""

    def _k(self, *parts: str) -> str:
        return self.settings.redis_key(*parts)

    async def issue(self, req: CommandRequest, who: str) -> Command:
        """Sign, record and send a command; 503 when the broker does not take it within CONFIRM_S (it
        may still go out when the broker recovers: its expiry on GPS time, checked by every vessel, and
        the MQTT message expiry keep it from running late)."""
        mqtt = self.ctx.mqtt
        if mqtt is None or not mqtt.connected:
            raise ProblemError(503, "Broker unreachable", "commands cannot be sent without the MQTT broker")
        self.ctx.require_redis()
        now = float(gps_from_unix(self.ctx.clock.wall_s()))
        target = CommandTarget.vessel(req.vessel_id) if req.vessel_id else CommandTarget.fleet()
        cmd = sign_command(
            Command(
                target=target,
                kind=CommandKind(req.args.kind),
                seq=await self._next_seq(now),
                issued_at_gps_s=now,
                expires_at_gps_s=now + req.lifetime_s,
                nonce=secrets.token_hex(16),
                issuer=self.settings.issuer,
                args=req.args,
            ),
            self.key,
        )
        targets = [req.vessel_id] if req.vessel_id else await self._fleet_targets()
        record = CommandRecord(command=cmd, targets=targets)
        await self._store(record)
        await self._audit(who, "issued", cmd, None, None)
        topic = topics.cmd(req.vessel_id) if req.vessel_id else topics.fleet_cmd()
        confirm_s = min(CONFIRM_S, req.lifetime_s)
        delivered = await mqtt.publish_confirmed(
            topic, cmd, timeout_s=confirm_s, expiry_s=math.ceil(req.lifetime_s)
        )
        await self._mark_delivered(cmd.nonce, delivered)
        if not delivered:
            await self._audit(who, "undelivered", cmd, None, f"broker silent for {confirm_s:.1f} s")
            raise ProblemError(
                503,
                "Broker did not take the command",
                f"no acknowledgement from the broker within {confirm_s:.1f} s; nothing is known to have "
                f"reached a vessel. Vessels refuse it after {cmd.expires_at_gps_s:.3f} (GPS). "
                f"GET /v1/commands/{cmd.nonce} shows what, if anything, answered.",
            )
        return cmd

    async def _fleet_targets(self) -> list[str]:
        """The vessels a fleet command should hear from: those online now (empty when unknown)."""
        if self.fleet_members is None:
            return []
        try:
            return sorted(await self.fleet_members())
        except ProblemError:
            return []

    async def _store(self, record: CommandRecord) -> None:
        key = self._k("cmd", record.command.nonce)
        await self.ctx.require_redis().set(key, record.model_dump_json(), ex=RECORD_TTL_S)

    async def _mark_delivered(self, nonce: str, delivered: bool) -> None:
        record = await self.record(nonce)
        if record is not None:
            await self._store(record.model_copy(update={"delivered": delivered}))

    async def _next_seq(self, now_gps_s: float) -> int:
        """One counter for every operator process: the next seq, never below GPS time in ms (next_seq),
        so a lost Redis or a second operator still numbers past what every vessel has seen."""
        floor = next_seq(0, now_gps_s) - 1
        raw = await self.ctx.require_redis().eval(_NEXT_SEQ_LUA, 1, self._k("seq"), floor)
        return int(raw)

    async def on_ack(self, topic: str, ack: Ack) -> None:
        where = topics.parse_topic(topic)
        if not isinstance(where, topics.VesselTopic) or where.vessel_id != ack.vessel_id:
            raise topics.TopicError(f"ack from {ack.vessel_id} on {topic}")
        redis = self.ctx.require_redis()
        raw = await redis.get(self._k("cmd", ack.nonce))
        if raw is None:
            return  # not ours (another operator, or long expired)
        record = CommandRecord.model_validate_json(raw)
        record = record.model_copy(update={"acks": [*record.acks, ack]})
        await self._store(record)
        await self._audit(ack.vessel_id, "ack", record.command, ack.result.value, ack.reason)
        event = self._acked.get(ack.nonce)
        if event is not None:
            event.set()

    async def record(self, nonce: str) -> CommandRecord | None:
        raw = await self.ctx.require_redis().get(self._k("cmd", nonce))
        return CommandRecord.model_validate_json(raw) if raw else None

    async def wait_ack(self, nonce: str, timeout_s: float) -> CommandRecord:
        """Wait until every target has answered (anything), or time runs out."""
        return await self._wait(nonce, timeout_s, lambda r: r.complete)

    async def wait_final(
        self, nonce: str, timeout_s: float, accepted_is_final: bool = False
    ) -> CommandRecord:
        """Wait until the command's ack says how it ended (completed, rejected or failed) or time runs out.

        accepted_is_final: a start_at is done when accepted; a load_show only when the fetch completed.
        """
        final = {AckResult.COMPLETED, AckResult.REJECTED, AckResult.FAILED}
        if accepted_is_final:
            final.add(AckResult.ACCEPTED)
        return await self._wait(nonce, timeout_s, lambda r: any(a.result in final for a in r.acks))

    async def _wait(
        self, nonce: str, timeout_s: float, done: Callable[[CommandRecord], bool]
    ) -> CommandRecord:
        event = self._acked.setdefault(nonce, asyncio.Event())
        deadline = self.ctx.clock.monotonic_s() + timeout_s
        try:
            while True:
                event.clear()  # before the read: an ack landing after it sets the event again
                record = await self.record(nonce)
                if record is None:
                    raise ProblemError(404, "No such command", f"no command with nonce {nonce}")
                left = deadline - self.ctx.clock.monotonic_s()
                if done(record) or left <= 0:
                    return record
                with contextlib.suppress(TimeoutError):
                    await asyncio.wait_for(event.wait(), left)
        finally:
            self._acked.pop(nonce, None)

    async def _audit(
        self, who: str, event: str, cmd: Command, result: str | None, reason: str | None
    ) -> None:
        entry = AuditEntry(
            at=datetime.fromtimestamp(self.ctx.clock.wall_s(), UTC),
            who=who,
            event=event,
            kind=cmd.kind.value,
            target=cmd.target.vessel_id or "fleet",
            seq=cmd.seq,
            nonce=cmd.nonce,
            result=result,
            reason=reason,
        )
        await self.ctx.require_redis().xadd(
            self._k("audit"),
            {"entry": entry.model_dump_json()},
            maxlen=self.settings.audit_max,
            approximate=True,
        )

    async def audit(self, limit: int) -> list[AuditEntry]:
        rows: Any = await self.ctx.require_redis().xrevrange(self._k("audit"), count=limit)
        return [AuditEntry.model_validate_json(fields[b"entry"]) for _, fields in rows]


def lifespan_hook(settings: OperatorSettings):  # type: ignore[no-untyped-def]
    @contextlib.asynccontextmanager
    async def hook(ctx: ServiceContext) -> AsyncIterator[None]:
        desk = CommandDesk(ctx, settings)
        ctx.extras["desk"] = desk
        if ctx.mqtt is not None:
            ctx.mqtt.route(topics.all_vessels(TopicKind.ACK), Ack, desk.on_ack, name="ack")
        yield

    return hook
