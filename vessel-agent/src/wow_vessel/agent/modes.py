"""The mode machine: idle → loaded → armed → running → finished, plus hold, abort and return-to-shore.

Pure: which command may move which mode where. The agent applies the side effects.
"""

from __future__ import annotations

from wow_proto.commands import CommandKind
from wow_proto.telemetry import VesselMode as M

_ACTIVE = {M.LOADED, M.ARMED, M.RUNNING, M.HOLD, M.FINISHED}
_ANY = set(M)

ALLOWED: dict[CommandKind, tuple[set[M], M | None]] = {
    # kind: (modes it is accepted in, the mode it leads to; None keeps the mode)
    CommandKind.LOAD_SHOW: ({M.IDLE, M.LOADED, M.FINISHED, M.ABORTED}, M.LOADED),
    CommandKind.GO_TO_START: ({M.LOADED}, None),
    CommandKind.ARM: ({M.LOADED}, M.ARMED),
    CommandKind.START_AT: ({M.ARMED}, None),
    CommandKind.HOLD: ({M.RUNNING, M.ARMED, M.RETURNING}, M.HOLD),
    CommandKind.RESUME: ({M.HOLD}, None),
    CommandKind.ABORT: (_ACTIVE | {M.RETURNING, M.FAULT}, M.ABORTED),
    CommandKind.RETURN_TO_SHORE: (_ANY - {M.IDLE}, M.RETURNING),
    CommandKind.LIGHTS_OFF: (_ANY, None),
    CommandKind.LIGHTS_ON: (_ANY, None),
    CommandKind.SET_PARAM: (_ANY, None),
}


def transition(mode: M, kind: CommandKind) -> tuple[M | None, str | None]:
    """(next mode, None) when allowed, else (None, reason)."""
    accepted_in, target = ALLOWED[kind]
    if mode not in accepted_in:
        return None, f"{kind.value} is not accepted in mode {mode.value}"
    return (target or mode), None
