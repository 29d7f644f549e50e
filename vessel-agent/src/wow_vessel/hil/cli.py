"""``wow-vessel hil``: the emulator's command line (the boat's devices under --device-root, SITL behind).

Alone, it presents the devices until stopped (for ``wow-vessel selftest`` or a hand-run agent). With
--broker it also plays the shore for one vessel, flies the show and prints the ground-truth score.
"""

from __future__ import annotations

import argparse
import json
import logging
import math
import os
import signal
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pymap3d
from wow_proto.hil import HilScore
from wow_proto.show_sampler import Show
from wow_proto.timebase import GpsSeconds

from wow_vessel.config import AgentFile
from wow_vessel.hil.emulator import FAULTS, Fault, HilBoat
from wow_vessel.hil.score import score
from wow_vessel.hil.shore import HilShore
from wow_vessel.pi.devices import DeviceMap
from wow_vessel.sim import testshow
from wow_vessel.sim.scenario import SCENARIOS

log = logging.getLogger("wow_vessel.hil")
WEEK_S = 604_800


def add_hil_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--device-root", type=Path, required=True, help="where to put the boat's /dev and /sys")
    p.add_argument("--scenario", choices=SCENARIOS, default="lake-moderate")
    p.add_argument("--config", type=Path, help="an agent.toml whose [devices] to emulate (default wiring)")
    p.add_argument("--show", type=Path, help="show file; default: the built-in test show for one vessel")
    p.add_argument("--duration", type=float, help="show seconds to fly (default: all of it)")
    p.add_argument(
        "--fault", action="append", default=[], metavar="NAME[@S]", help=f"one of {', '.join(FAULTS)}"
    )
    p.add_argument("--week-rollover-in", type=float, metavar="S", help="the receiver's GPS week ends S s in")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--broker", help="play the shore through this broker (mqtt://user:password@host:port)")
    p.add_argument("--vessel-id", default="vessel-01", help="the agent's vessel id")
    p.add_argument("--ready-timeout", type=float, default=120.0, help="wait this long for the agent [s]")
    p.add_argument(
        "--start-lead", type=float, default=25.0,
        help="from the agent's ready to the show's start, as SITL's 30 s pre-roll gives a boat after its "
        "first fix: the wait in which it settles its heading at the first pose [s]",
    )  # fmt: skip
    p.add_argument("--score-out", type=Path, help="write the score as JSON here")
    p.add_argument("--max-rmse-cm", type=float, help="exit 1 if the position RMSE is above this [cm]")
    p.add_argument("--max-rmse-deg", type=float, help="exit 1 if the heading RMSE is above this [°]")
    p.add_argument("--agent-config", type=Path, help="write an agent.toml for `wow-vessel run` against this")


def _devices(path: Path | None) -> DeviceMap:
    return AgentFile.load(path).devices if path else DeviceMap()


def _write_agent_config(path: Path, args: argparse.Namespace, show: Show) -> None:
    o = show.header.origin
    broker = args.broker or "mqtt://127.0.0.1:1883"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(
        "\n".join(
            [
                f'vessel_id = "{args.vessel_id}"',
                f'broker = "{broker}"',
                'backend = "pi"',
                f'show_dir = "{path.parent / "shows"}"',
                f"site_origin = {{ lat_deg = {o.lat_deg!r}, lon_deg = {o.lon_deg!r}, alt_m = {o.alt_m!r} }}",
                "",
            ]
        )
    )


def _week_shift(rollover_in_s: float | None) -> int:
    """Whole seconds to add to GPS time so that a week ends rollover_in_s from now (0: none)."""
    if rollover_in_s is None:
        return 0
    from wow_proto.timebase import gps_from_unix

    now = float(gps_from_unix(time.time()))
    return round(math.ceil(now / WEEK_S) * WEEK_S - now - rollover_in_s)


def cmd_hil(args: argparse.Namespace) -> int:
    try:
        faults = [Fault.parse(f) for f in args.fault]
        devices = _devices(args.config)
        raw = args.show.read_bytes() if args.show else testshow.build(1)
        show = Show.from_bytes(raw)
    except (ValueError, OSError) as exc:
        print(f"wow-vessel hil: {exc}", file=sys.stderr)
        return 2
    slot = show.vessel_ids[0]
    duration = min(args.duration or show.header.duration_s, show.header.duration_s)
    if args.agent_config:
        _write_agent_config(args.agent_config, args, show)
    first = show.state_at(slot, 0.0)
    rng = np.random.default_rng(args.seed)
    pose = (
        first.x_m + float(rng.uniform(-0.3, 0.3)),
        first.y_m + float(rng.uniform(-0.3, 0.3)),
        float(rng.uniform(-3, 3)),
    )
    boat = HilBoat(
        args.device_root, devices, show.header.origin, scenario=args.scenario, pose=pose, faults=faults,
        seed=args.seed, week_shift_s=_week_shift(args.week_rollover_in),
    )  # fmt: skip
    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    boat.start()
    physics = threading.Thread(target=boat.run, args=(stop,), daemon=True, name="hil-physics")
    physics.start()
    print(f"wow-vessel hil: devices under {args.device_root} ({args.scenario})", file=sys.stderr, flush=True)
    try:
        if args.broker is None:
            stop.wait()
            return 0
        return _fly(args, boat, show, raw, slot, duration, stop)
    finally:
        stop.set()
        physics.join(2)
        boat.close()


def _fly(
    args: argparse.Namespace,
    boat: HilBoat,
    show: Show,
    raw: bytes,
    slot: str,
    duration: float,
    stop: threading.Event,
) -> int:
    key = os.environ.get("WOW_FLEET_KEY")
    if not key:
        print("wow-vessel hil: the shore role needs WOW_FLEET_KEY (the agent's signing key)", file=sys.stderr)
        return 2
    o = show.header.origin
    base = pymap3d.geodetic2ecef(o.lat_deg, o.lon_deg, o.alt_m)
    shore = HilShore(args.broker, args.vessel_id, slot, raw, key.encode(), lambda: boat.gps_s, base)
    shore.start()
    try:
        shore.wait_ready(args.ready_timeout)
        start = shore.start_show(args.start_lead)
        end = start + duration + 0.5
        while boat.gps_s < end and not stop.is_set():
            time.sleep(0.1)
        result = score(boat.truth, show, slot, start, duration, args.scenario).model_copy(
            update={
                "ubx_frames": boat.ubx_frames,
                "rtcm_frames": len(boat.uart_in.rtcm),
                "pwm_reads": boat.pwm_reads,
                "faults_seen": sorted(shore.faults_seen),
            }
        )
    except (TimeoutError, RuntimeError, ValueError) as exc:
        print(f"wow-vessel hil: {exc}", file=sys.stderr)
        return 1
    finally:
        shore.close()
    _report(result, args, GpsSeconds(start))
    too_far = args.max_rmse_cm is not None and result.pos_rmse_m * 100 > args.max_rmse_cm
    too_turned = args.max_rmse_deg is not None and result.heading_rmse_deg > args.max_rmse_deg
    return 1 if too_far or too_turned else 0


def _report(r: HilScore, args: argparse.Namespace, start: GpsSeconds) -> None:
    print(
        f"HIL {r.scenario}: {r.show_s:.0f} s of show from GPS {float(start):.1f}, position RMSE "
        f"{r.pos_rmse_m * 100:.2f} cm, heading RMSE {r.heading_rmse_deg:.2f}°, "
        f"max {r.max_pos_err_m * 100:.1f} cm; "
        f"{r.ubx_frames} UBX frames out, {r.rtcm_frames} RTCM frames in, {r.pwm_reads} PWM reads; "
        f"faults seen: {', '.join(r.faults_seen) or 'none'}"
    )
    if args.score_out:
        args.score_out.write_text(json.dumps(r.model_dump(), indent=2))
