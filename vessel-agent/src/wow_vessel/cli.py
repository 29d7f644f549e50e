"""``wow-vessel``: the agent's own entry point, installed on the Pi without any shore package.

wow-vessel run --id vessel-01 --broker mqtt://shore:1883 [--backend pi|sitl] [--config agent.toml]
wow-vessel sim --vessels 24 --scenario lake-moderate [--show SHOW] [--duration S] [--json]
wow-vessel hil --device-root DIR --scenario lake-moderate [--broker URL] [--fault NAME[@S]]
wow-vessel selftest [--config agent.toml] [--device-root DIR] [--spin]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import logging
import os
import signal
import sys
import threading
import time
import zlib
from collections.abc import Callable
from pathlib import Path
from urllib.parse import urlsplit

from wow_proto.flight import verdict
from wow_proto.show_sampler import Show
from wow_proto.timebase import gps_from_unix
from wow_proto.vessel import REFERENCE_VESSEL

from wow_vessel.agent.core import AgentConfig, VesselAgent
from wow_vessel.agent.gate import REPLAY_FILE, FileReplayStore
from wow_vessel.config import DEFAULT_CONFIG, AgentFile
from wow_vessel.drivers.pwm import Channel, neutral_all
from wow_vessel.hil.cli import add_hil_args, cmd_hil
from wow_vessel.link import LinkConfig, VesselLink
from wow_vessel.pi.boat import PiBoat, ThrustWatch
from wow_vessel.pi.devices import open_devices
from wow_vessel.pi.selftest import run_all, spin, table
from wow_vessel.runtime import AgentRuntime
from wow_vessel.sim.backend import SIM_GPS_EPOCH_S, SitlFleet, SitlSource
from wow_vessel.sim.fleet import SimReport, SimSpec, run
from wow_vessel.sim.harness import FaultWatcher, TruthLog
from wow_vessel.sim.lte import LteEmulator, LteProfile, LteThread
from wow_vessel.sim.scenario import SCENARIOS, load_scenario

EX_CONFIG = 78
"""A device is missing or the configuration is wrong: restarting cannot fix either, and the unit's
RestartPreventExitStatus keeps systemd from hammering it."""

log = logging.getLogger("wow_vessel")


def _run_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--id", dest="vessel_id", help="vessel id (overrides the config file)")
    p.add_argument("--broker", help="mqtt://[user:password@]host:port (overrides the config file)")
    p.add_argument("--config", type=Path, help=f"agent config file (default {DEFAULT_CONFIG} if present)")
    p.add_argument("--backend", choices=("pi", "sitl"), help="hardware or simulation (default: the config's)")
    p.add_argument(
        "--device-root",
        type=Path,
        default=Path("/"),
        help="pi only: where /dev and /sys are (a HIL's directory)",
    )
    p.add_argument("--scenario", choices=SCENARIOS, help="SITL environment")
    p.add_argument("--speed", type=float, default=1.0, help="SITL only: × real time (0 = flat out)")
    p.add_argument("--x", type=float, default=0.0, help="SITL only: start east [m; local ENU]")
    p.add_argument("--y", type=float, default=0.0, help="SITL only: start north [m; local ENU]")
    p.add_argument("--duration", type=float, help="stop after this many seconds of agent time")
    p.add_argument(
        "--lte",
        choices=("on", "off"),
        default="on",
        help="SITL only: reach the broker through the LTE emulator (80–250 ms, jitter, loss)",
    )
    p.add_argument(
        "--blackout",
        action="append",
        default=[],
        metavar="START:END",
        help="SITL only: an LTE blackout window in seconds of agent time (repeatable)",
    )


def _sim_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--vessels", type=int, default=8)
    p.add_argument("--scenario", choices=SCENARIOS, default="lake-moderate")
    p.add_argument("--show", type=Path, help="show file; default: the built-in 5-minute test show")
    p.add_argument("--duration", type=float, help="show seconds to fly (default: all of it)")
    p.add_argument("--workers", type=int, default=1, help="processes (one per core)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    p.add_argument("--truth-out", type=Path, help="write ground truth [t_s, x_m, y_m, heading_rad] at 10 Hz")
    p.add_argument(
        "--allow-invalid",
        action="store_true",
        help="fly a show that breaks its own limits (its problems are printed first)",
    )


def _file_config(args: argparse.Namespace) -> AgentFile:
    path = args.config or (DEFAULT_CONFIG if DEFAULT_CONFIG.exists() else None)
    base: dict[str, object] = AgentFile.load(path).model_dump() if path else {}
    for key, value in (("vessel_id", args.vessel_id), ("broker", args.broker), ("backend", args.backend)):
        if value is not None:
            base[key] = value
    if args.scenario:
        base["scenario"] = args.scenario
    if "backend" not in base:
        if not args.scenario:
            raise ValueError("say which backend: --backend pi (the boat) or sitl, or backend in agent.toml")
        base["backend"] = "sitl"
    if "show_dir" not in base:
        base["show_dir"] = Path(os.environ.get("WOW_VESSEL_SHOW_DIR", ".wow-vessel/shows"))
    return AgentFile.model_validate(base)


def cmd_run(args: argparse.Namespace) -> int:
    try:
        conf = _file_config(args)
    except (ValueError, OSError) as exc:
        print(f"wow-vessel: bad configuration: {exc}", file=sys.stderr)
        return EX_CONFIG
    key = conf.secret(conf.fleet_key_file, os.environ.get("WOW_FLEET_KEY"))
    if not key:
        print("wow-vessel: no fleet signing key (fleet_key_file or WOW_FLEET_KEY)", file=sys.stderr)
        return EX_CONFIG
    agent = VesselAgent(
        AgentConfig(vessel_id=conf.vessel_id, home_x_m=conf.home_x_m, home_y_m=conf.home_y_m),
        REFERENCE_VESSEL,
        key.encode(),
        FileReplayStore(conf.state_dir() / REPLAY_FILE),
    )
    password = conf.secret(conf.mqtt_password_file, os.environ.get("WOW_MQTT_PASSWORD"))
    if conf.backend == "pi":
        try:
            assert conf.site_origin is not None  # the config's validator asks for it with the pi backend
            dev = open_devices(
                args.device_root, conf.devices, conf.site_origin, REFERENCE_VESSEL.thruster_max_n
            )
        except OSError as exc:
            print(f"wow-vessel: {exc}", file=sys.stderr)
            return EX_CONFIG
        boat = PiBoat(dev, ThrustWatch(REFERENCE_VESSEL.thruster_max_n, conf.devices.esc_amps_at_max))
        link = _link(conf, conf.broker, password)
        runtime = AgentRuntime(agent, boat, boat, link, show_dir=conf.show_dir)
        log.info(
            "vessel %s running on its devices (%s) against %s", conf.vessel_id, args.device_root, conf.broker
        )
        try:
            return _loop(runtime, link, args.duration, None, None)
        finally:
            boat.close()
    fleet = SitlFleet(
        load_scenario(conf.scenario),
        REFERENCE_VESSEL,
        [(args.x, args.y, 0.3)],
        seed=zlib.crc32(conf.vessel_id.encode()),  # stable across runs, unlike hash()
        gps_epoch_s=float(gps_from_unix(time.time())) if args.speed == 1.0 else SIM_GPS_EPOCH_S,
    )
    broker, lte = _through_lte(conf.broker, args, fleet) if args.lte == "on" else (conf.broker, None)
    link = _link(conf, broker, password)
    runtime = AgentRuntime(
        agent, fleet.backends[0], SitlSource(fleet, speed=args.speed), link, show_dir=conf.show_dir
    )
    log.info("vessel %s running (SITL %s) against %s", conf.vessel_id, conf.scenario, conf.broker)
    try:
        return _loop(runtime, link, args.duration, _harness(fleet, lte, conf.show_dir), lambda: fleet.t_s)
    finally:
        if lte is not None:
            lte.__exit__(None, None, None)


def _link(conf: AgentFile, broker: str, password: str | None) -> VesselLink:
    return VesselLink(
        LinkConfig(
            broker,
            conf.vessel_id,
            username=conf.mqtt_username or (conf.vessel_id if password else None),
            password=password,
        )
    )


def _loop(
    runtime: AgentRuntime,
    link: VesselLink,
    duration_s: float | None,
    harness: _Harness | None,
    sim_t: Callable[[], float] | None,
) -> int:
    """The agent's loop until SIGTERM/SIGINT (or duration_s of agent time), pinging systemd's watchdog."""
    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    link.start()
    _notify_systemd("READY=1")
    max_steps = None if duration_s is None else round(duration_s * 100)
    steps = 0
    try:
        while not stop.is_set() and (max_steps is None or steps < max_steps):
            runtime.step()
            steps += 1
            if harness is not None and sim_t is not None:
                harness.step(sim_t())
            if steps % 100 == 0:  # once a second: the unit's WatchdogSec restarts a stuck loop
                _notify_systemd("WATCHDOG=1")
    finally:
        link.stop()
        if harness is not None:
            harness.close()
    return 0


class _Harness:
    """SITL test-bench hooks on the loop: the fault file and the ground-truth log."""

    def __init__(self, faults: FaultWatcher, truth: TruthLog) -> None:
        self.faults, self.truth = faults, truth

    def step(self, sim_t_s: float) -> None:
        self.faults.poll(sim_t_s)
        self.truth.step(sim_t_s)

    def close(self) -> None:
        self.truth.close()


def _harness(fleet: SitlFleet, lte: LteThread | None, show_dir: Path | None) -> _Harness | None:
    """Beside the show directory: sim-faults.json (read) and truth.jsonl (written); none without one."""
    if show_dir is None:
        return None
    base = show_dir.parent
    backend = fleet.backends[0]
    faults = FaultWatcher(base / "sim-faults.json", backend, lte.emulator if lte else None)
    truth = TruthLog(base / "truth.jsonl", backend, lambda: fleet.gps_epoch_s + fleet.t_s)
    return _Harness(faults, truth)


def _through_lte(broker: str, args: argparse.Namespace, fleet: SitlFleet) -> tuple[str, LteThread | None]:
    """Start an LTE emulator in front of the broker; the agent connects to it instead."""
    parts = urlsplit(broker if "://" in broker else f"mqtt://{broker}")
    windows = []
    for w in args.blackout:
        start, _, end = w.partition(":")
        windows.append((float(start), float(end)))
    profile = LteProfile(blackouts=tuple(windows))
    emulator = LteEmulator(
        (parts.hostname or "127.0.0.1", parts.port or 1883), profile, clock=lambda: fleet.t_s
    )
    thread = LteThread(emulator)
    thread.__enter__()
    auth = f"{parts.username}:{parts.password}@" if parts.username else ""
    return f"mqtt://{auth}127.0.0.1:{emulator.port}", thread


def _notify_systemd(state: str) -> None:
    """sd_notify without a dependency: the unit's watchdog expects READY and WATCHDOG pings."""
    path = os.environ.get("NOTIFY_SOCKET")
    if not path:
        return
    import socket

    with socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM) as s:
        s.connect("\0" + path[1:] if path.startswith("@") else path)
        s.sendall(state.encode())


def report_dict(report: SimReport) -> dict[str, object]:
    out = dataclasses.asdict(report)
    out.pop("truth")
    return out


def cmd_sim(args: argparse.Namespace) -> int:
    if args.vessels < 1:
        print("wow-vessel sim: --vessels must be at least 1", file=sys.stderr)
        return 2
    try:
        show = args.show.read_bytes() if args.show else None
        checked = verdict(Show.from_bytes(show)) if show is not None else None
    except (OSError, ValueError) as exc:
        print(f"wow-vessel sim: {args.show}: not a show this can fly: {exc}", file=sys.stderr)
        return 2
    if checked is not None and not checked.ok:
        print(f"wow-vessel sim: {args.show} is not a valid show:", file=sys.stderr)
        for problem in checked.problems:
            print(f"  - {problem}", file=sys.stderr)
        if not args.allow_invalid:
            print("wow-vessel sim: refusing to fly it (--allow-invalid flies it anyway)", file=sys.stderr)
            return 2
    spec = SimSpec(
        vessels=args.vessels,
        scenario=args.scenario,
        duration_s=args.duration,
        seed=args.seed,
        workers=args.workers,
        keep_truth=args.truth_out is not None,
    )
    try:
        report = run(spec, show)
    except ValueError as exc:
        print(f"wow-vessel sim: {exc}", file=sys.stderr)
        return 2
    if args.truth_out:
        args.truth_out.write_text(
            json.dumps(
                {"rate_hz": 10, "columns": ["t_s", "x_m", "y_m", "heading_rad"], "vessels": report.truth}
            )
        )
    if args.json:
        print(json.dumps(report_dict(report), indent=2))
    else:
        _print_table(report)
    return 0


def _print_table(r: SimReport) -> None:
    print(f"{r.vessels} vessels, {r.scenario}, {r.show_s:.0f} s of show, {r.realtime_factor:.2f}× real time")
    print(
        f"fleet: position RMSE {r.pos_rmse_m * 100:.2f} cm, heading RMSE {r.heading_rmse_deg:.2f}°, "
        f"max {r.max_pos_err_m * 100:.1f} cm, min separation "
        + ("none (one vessel)" if r.min_separation_m is None else f"{r.min_separation_m:.2f} m")
    )
    print(f"control tick p50 {r.tick_p50_ms:.2f} ms, p99 {r.tick_p99_ms:.2f} ms")
    for v in r.per_vessel:
        print(
            f"  {v.vessel_id}: {v.pos_rmse_m * 100:.2f} cm, {v.heading_rmse_deg:.2f}°, "
            f"max {v.max_pos_err_m * 100:.1f} cm"
        )


def _neutral_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--device-root", type=Path, default=Path("/"), help="where /sys lives (/ on the boat)")
    p.add_argument("--chip", type=int, default=0, help="PWM chip of the ESCs")
    p.add_argument("--channels", default="0,1,2,3", help="PWM channels of the ESCs, comma-separated")


def cmd_neutral(args: argparse.Namespace) -> int:
    """Neutral to every ESC that exists: the unit's ExecStopPost, when the agent may already be gone."""
    channels = [Channel(args.chip, int(c)) for c in args.channels.split(",") if c.strip()]
    failed = neutral_all(args.device_root, channels)
    for f in failed:
        print(f"wow-vessel neutral: {f}", file=sys.stderr)
    return 1 if failed else 0


def _selftest_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--config", type=Path, help=f"agent config file (default {DEFAULT_CONFIG} if present)")
    p.add_argument("--device-root", type=Path, default=Path("/"), help="where /dev and /sys are")
    p.add_argument("--spin", action="store_true", help="also blip each thruster (asks for a typed SPIN)")


def cmd_selftest(args: argparse.Namespace) -> int:
    """One row per device; exit 1 when any is missing or failed, 2 when the spin was not confirmed."""
    path = args.config or (DEFAULT_CONFIG if DEFAULT_CONFIG.exists() else None)
    try:
        conf = AgentFile.load(path) if path else None
    except (ValueError, OSError) as exc:
        print(f"wow-vessel selftest: bad configuration: {exc}", file=sys.stderr)
        return EX_CONFIG
    if conf is None or conf.site_origin is None:
        print("wow-vessel selftest: needs an agent.toml with site_origin and [devices]", file=sys.stderr)
        return EX_CONFIG
    checks = run_all(args.device_root, conf.devices, conf.site_origin)
    if args.spin:
        # The prompt goes to stderr: stdout is the table, for the crew's log.
        prompt = "The four thrusters will spin one after another. Clear the propellers, then type SPIN: "
        print(prompt, end="", file=sys.stderr, flush=True)
        if sys.stdin.readline().strip() != "SPIN":
            print("\nwow-vessel selftest: not confirmed; nothing spun", file=sys.stderr)
            print(table(checks))
            return 2
        checks += spin(args.device_root, conf.devices)
    print(table(checks))
    return 0 if all(c.ok for c in checks) else 1


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="wow-vessel", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    _run_args(sub.add_parser("run", help="run one agent, as on a boat"))
    _sim_args(sub.add_parser("sim", help="fly a fleet in SITL and score it against ground truth"))
    _neutral_args(sub.add_parser("neutral", help="write neutral to every thruster ESC (ExecStopPost)"))
    add_hil_args(sub.add_parser("hil", help="emulate this boat's devices at the wire, fed by SITL physics"))
    _selftest_args(sub.add_parser("selftest", help="probe every device at the dock (and blip the thrusters)"))
    return parser


def main(argv: list[str] | None = None) -> int:
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(name)s %(levelname)s %(message)s")
    args = build_parser().parse_args(argv)
    commands = {
        "run": cmd_run,
        "sim": cmd_sim,
        "neutral": cmd_neutral,
        "hil": cmd_hil,
        "selftest": cmd_selftest,
    }
    return commands[args.command](args)


if __name__ == "__main__":
    raise SystemExit(main())
