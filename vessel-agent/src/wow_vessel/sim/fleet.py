"""SITL for a fleet: N agents flying a show over simulated hulls, scored against ground truth.

The agents run exactly the code a boat runs (``VesselAgent``), driven at the boat's rates: the IMU and
actuation every physics step (100 Hz), fixes when the receiver delivers them, control at 10 Hz. Each boat
starts near its first pose with a heading nobody tells it, loads, arms and starts on a GPS time through
signed commands, and the show is scored only once it has started. Truth never reaches the agents.

Several agents share one process; ``workers`` splits the fleet over processes (one per core).
"""

from __future__ import annotations

import gc
import math
import multiprocessing
import os
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
from wow_proto.commands import ArmArgs, Command, StartAtArgs
from wow_proto.show_sampler import Show
from wow_proto.timebase import GpsSeconds
from wow_proto.vessel import REFERENCE_VESSEL

from wow_vessel.agent.core import AgentConfig, VesselAgent
from wow_vessel.agent.player import ShowPlayer
from wow_vessel.backend import SensorBatch
from wow_vessel.control.wave import WaveConfig
from wow_vessel.sim import testshow
from wow_vessel.sim.backend import SIM_GPS_EPOCH_S, SitlBackend, SitlFleet
from wow_vessel.sim.commander import Commander
from wow_vessel.sim.scenario import load_scenario

F64 = npt.NDArray[np.float64]
SIM_KEY = b"sitl-fleet-key"
STEPS_PER_TICK = 10


@dataclass(frozen=True)
class SimSpec:
    vessels: int
    scenario: str = "lake-moderate"
    duration_s: float | None = None
    """Show seconds to fly; None flies the whole show [s; show time]."""
    preroll_s: float = 30.0
    """Time before the start to find the heading and reach the first pose [s]."""
    seed: int = 0
    workers: int = 1
    keep_truth: bool = False
    wave_gain: float = WaveConfig.gain
    """Fraction of the wave band the agents cancel (0 = plain MPC, for comparison) [1]."""
    preshow_gain: float = WaveConfig.preshow_gain
    """The same while they wait loaded or armed for the start (WaveConfig.preshow_gain) [1]."""
    vectorised: bool = True
    """Step all hulls of a process as arrays (False steps each hull on its own, for comparison)."""
    nice: int = 0
    """Raise the worker processes' niceness by this much: a validation job on the shore machine must not
    starve what flies live (SITL agents, the services) [1]."""


@dataclass
class VesselScore:
    vessel_id: str
    pos_rmse_m: float
    heading_rmse_deg: float
    max_pos_err_m: float
    fallbacks: int


@dataclass
class SimReport:
    scenario: str
    vessels: int
    show_s: float
    pos_rmse_m: float
    heading_rmse_deg: float
    max_pos_err_m: float
    tick_p50_ms: float
    tick_p99_ms: float
    wall_s: float
    realtime_factor: float
    """Simulated seconds per wall-clock second of the simulation loop, pre-roll included and set-up (show
    decoding, process start) excluded; with several workers, of the slowest one [1]."""
    min_separation_m: float | None
    """Closest ground-truth approach of any two hulls (centre to centre) during the show; None when no two
    hulls were ever on the water together (a one-vessel show) [m]."""
    per_vessel: list[VesselScore]
    truth: dict[str, list[list[float]]] = field(default_factory=dict)
    """Per vessel: [t_s (show time), x_m, y_m, heading_rad] at 10 Hz."""


@dataclass
class _Part:
    scores: list[VesselScore]
    sq_pos: float
    sq_head: float
    samples: int
    ticks_s: list[float]
    positions: F64
    """(T, n, 2) ground-truth positions at 10 Hz during the show [m; ENU]."""
    truth: dict[str, list[list[float]]]
    sim_s: float
    loop_s: float = 0.0
    """Wall time of the simulation loop, set-up excluded [s]."""


class _Boat:
    def __init__(self, vid: str, agent: VesselAgent, backend: SitlBackend) -> None:
        self.vid, self.agent, self.backend = vid, agent, backend
        self.agent_s = 0.0
        """Agent compute since the last control tick [s]."""

    def sense(self, batch: SensorBatch) -> None:
        t0 = time.perf_counter()
        for s in batch.imu:
            self.agent.imu(s)
        for fix in batch.gnss:
            self.agent.gnss(fix)
        out = self.agent.actuation(batch.imu[-1].t_s if batch.imu else 0.0)
        self.agent_s += time.perf_counter() - t0
        self.backend.actuate(out)

    def control(self) -> float:
        """One 10 Hz control tick; returns the agent's compute for the whole tick period [s]."""
        t0 = time.perf_counter()
        self.agent.control(self.backend.clock(), self.backend.battery_soc())
        spent = time.perf_counter() - t0 + self.agent_s
        self.agent_s = 0.0
        return spent


def _fly_part(spec: SimSpec, show_raw: bytes, indices: list[int]) -> _Part:
    show = Show.from_bytes(show_raw)
    duration = spec.duration_s if spec.duration_s is not None else show.header.duration_s
    fleet, boats = _make_fleet(spec, show, show_raw, indices)
    start = GpsSeconds(SIM_GPS_EPOCH_S + spec.preroll_s)
    commander = Commander(SIM_KEY)
    ticks: list[float] = []
    times: list[float] = []
    poses: list[F64] = []
    total_ticks = round((spec.preroll_s + duration) * 10)
    # Everything built so far lives for the whole run: keep the collector from walking it every cycle.
    gc.collect()
    gc.freeze()
    t_loop = time.perf_counter()
    for tick in range(total_ticks + 1):
        now = boats[0].backend.clock().gps_s
        if tick == 10:
            _broadcast(boats, commander.make(ArmArgs(content_hash=show.header.content_hash), now), now)
        if tick == 20:
            _broadcast(boats, commander.make(StartAtArgs(start_gps_time_s=float(start)), now), now)
        spent = [boat.control() for boat in boats]
        if tick > 0:  # the first tick carries no IMU work
            ticks.extend(spent)
        for _ in range(STEPS_PER_TICK):
            for boat, batch in zip(boats, fleet.step(), strict=True):
                boat.sense(batch)
        t_show = fleet.t_s - spec.preroll_s
        if -1e-6 <= t_show <= duration + 1e-6:
            times.append(t_show)
            poses.append(fleet.truth_poses())
    loop_s = time.perf_counter() - t_loop
    gc.unfreeze()
    part = _summarise(boats, show, ticks, np.array(times), np.array(poses), spec)
    part.loop_s = loop_s
    return part


class _Hulls:
    """Hulls stepped one by one (each its own fleet of one): the straightforward way, for comparison."""

    def __init__(self, fleets: list[SitlFleet]) -> None:
        self.fleets = fleets
        self.backends = [f.backends[0] for f in fleets]

    def step(self) -> list[SensorBatch]:
        return [f.step()[0] for f in self.fleets]

    @property
    def t_s(self) -> float:
        return self.fleets[0].t_s

    def truth_poses(self) -> F64:
        return np.concatenate([f.truth_poses() for f in self.fleets])


def _make_fleet(
    spec: SimSpec, show: Show, show_raw: bytes, indices: list[int]
) -> tuple[SitlFleet | _Hulls, list[_Boat]]:
    rng = np.random.default_rng([spec.seed, *indices[:1]])
    poses = []
    for i in indices:
        first = show.state_at(show.vessel_ids[i], 0.0)
        offset = rng.uniform(-0.3, 0.3, 2)
        poses.append(
            (
                first.x_m + float(offset[0]),
                first.y_m + float(offset[1]),
                float(rng.uniform(-math.pi, math.pi)),
            )
        )
    scenario = load_scenario(spec.scenario)
    if spec.vectorised:
        fleet: SitlFleet | _Hulls = SitlFleet(scenario, REFERENCE_VESSEL, poses, seed=spec.seed)
    else:
        fleet = _Hulls(
            [SitlFleet(scenario, REFERENCE_VESSEL, [p], seed=spec.seed + k) for k, p in enumerate(poses)]
        )
    boats = []
    for i, backend in zip(indices, fleet.backends, strict=True):
        vid = show.vessel_ids[i]
        cfg = AgentConfig(vessel_id=vid, wave=WaveConfig(gain=spec.wave_gain, preshow_gain=spec.preshow_gain))
        agent = VesselAgent(cfg, REFERENCE_VESSEL, SIM_KEY)
        # The show was verified once for the whole process; on a boat, load_show verifies its own copy.
        agent.take_show(ShowPlayer(show, vid), backend.clock().gps_s)
        boats.append(_Boat(vid, agent, backend))
    return fleet, boats


def _broadcast(boats: list[_Boat], cmd: Command, now: GpsSeconds) -> None:
    for boat in boats:
        boat.agent.handle(cmd, now)


def _summarise(
    boats: list[_Boat], show: Show, ticks: list[float], times: F64, truth: F64, spec: SimSpec
) -> _Part:
    """Score the recorded ground truth (T, n, 3: x, y, heading) against the show, vessel by vessel."""
    scores, sq_pos, sq_head = [], 0.0, 0.0
    for k, b in enumerate(boats):
        ref = show.motion_at(b.vid, times)
        pe = np.hypot(truth[:, k, 0] - ref["x_m"], truth[:, k, 1] - ref["y_m"])
        he = np.remainder(truth[:, k, 2] - ref["heading_rad"] + math.pi, 2 * math.pi) - math.pi
        scores.append(
            VesselScore(
                b.vid,
                float(np.sqrt(np.mean(pe**2))),
                math.degrees(float(np.sqrt(np.mean(he**2)))),
                float(pe.max()),
                b.agent.fallbacks,
            )
        )
        sq_pos, sq_head = sq_pos + float(np.sum(pe**2)), sq_head + float(np.sum(he**2))
    kept = {}
    if spec.keep_truth:
        for k, b in enumerate(boats):
            rows = np.column_stack([np.round(times, 3), truth[:, k, :]])
            kept[b.vid] = rows.tolist()
    positions = truth[:, :, :2]
    sim_s = spec.preroll_s + float(times[-1]) if len(times) else spec.preroll_s
    return _Part(scores, sq_pos, sq_head, len(times) * len(boats), ticks, positions, kept, sim_s)


def min_separation_m(positions: F64) -> float | None:
    """Smallest centre distance between any two vessels over time; positions (T, n, 2), NaN where a
    vessel has no sample at that time. None when no two vessels share a time: nothing to separate (an
    infinity would be no distance, and JSON has none)."""
    best = math.inf
    if positions.shape[1] >= 2:
        for frame in positions:
            d = np.hypot(frame[:, None, 0] - frame[None, :, 0], frame[:, None, 1] - frame[None, :, 1])
            np.fill_diagonal(d, np.inf)
            d = d[~np.isnan(d)]
            if d.size:
                best = min(best, float(d.min()))
    return None if math.isinf(best) else best


def run(spec: SimSpec, show_raw: bytes | None = None) -> SimReport:
    raw = show_raw if show_raw is not None else testshow.build(spec.vessels)
    count = len(Show.from_bytes(raw).vessel_ids)
    if spec.vessels > count:
        raise ValueError(f"the show has {count} vessels; cannot fly {spec.vessels}")
    chunks = [c.tolist() for c in np.array_split(np.arange(spec.vessels), max(1, spec.workers)) if len(c)]
    t0 = time.perf_counter()
    if len(chunks) == 1:
        parts = [_fly_part(spec, raw, chunks[0])]
    else:
        # Fresh interpreters, not forks: a fork would drag the caller's heap (and its GC work) along.
        with ProcessPoolExecutor(
            len(chunks),
            mp_context=multiprocessing.get_context("spawn"),
            initializer=os.nice,
            initargs=(spec.nice,),
        ) as pool:
            parts = list(pool.map(_fly_part, [spec] * len(chunks), [raw] * len(chunks), chunks))
    wall = time.perf_counter() - t0
    return _merge(spec, parts, wall)


def _merge(spec: SimSpec, parts: list[_Part], wall: float) -> SimReport:
    scores = [s for p in parts for s in p.scores]
    n = max(1, sum(p.samples for p in parts))
    ticks = np.array([t for p in parts for t in p.ticks_s])
    positions = np.concatenate([p.positions for p in parts], axis=1)
    truth = {k: v for p in parts for k, v in p.truth.items()}
    return SimReport(
        scenario=spec.scenario,
        vessels=spec.vessels,
        show_s=positions.shape[0] / 10.0,
        pos_rmse_m=math.sqrt(sum(p.sq_pos for p in parts) / n),
        heading_rmse_deg=math.degrees(math.sqrt(sum(p.sq_head for p in parts) / n)),
        max_pos_err_m=max(s.max_pos_err_m for s in scores),
        tick_p50_ms=float(np.percentile(ticks, 50) * 1e3),
        tick_p99_ms=float(np.percentile(ticks, 99) * 1e3),
        wall_s=wall,
        realtime_factor=parts[0].sim_s / max(p.loop_s for p in parts),
        min_separation_m=min_separation_m(positions),
        per_vessel=scores,
        truth=truth,
    )
