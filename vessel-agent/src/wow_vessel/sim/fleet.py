"""SITL for a fleet: N agents flying a show over simulated hulls, scored against ground truth.

The agents run exactly the code a boat runs (``VesselAgent``), driven at the boat's rates: the IMU and
actuation every physics step (100 Hz), fixes when the receiver delivers them, control at 10 Hz. Each boat
starts near its first pose with a heading nobody tells it, loads, arms and starts on a GPS time through
signed commands, and the show is scored only once it has started. Truth never reaches the agents.

Several agents share one process; ``workers`` splits the fleet over processes (one per core).
"""

from __future__ import annotations

import math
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
from wow_vessel.sim import testshow
from wow_vessel.backend import SensorBatch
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
    """Simulated seconds per wall-clock second, pre-roll included [1]."""
    min_separation_m: float
    """Closest ground-truth approach of any two hulls (centre to centre) during the show [m]."""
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


class _Boat:
    def __init__(self, vid: str, agent: VesselAgent, backend: SitlBackend) -> None:
        self.vid, self.agent, self.backend = vid, agent, backend
        self.err_pos: list[float] = []
        self.err_head: list[float] = []
        self.truth: list[list[float]] = []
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
    positions: list[F64] = []
    total_ticks = round((spec.preroll_s + duration) * 10)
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
            positions.append(np.array([_score(b, show, t_show, spec.keep_truth) for b in boats]))
    return _summarise(boats, ticks, positions, spec.preroll_s + duration)


def _make_fleet(spec: SimSpec, show: Show, show_raw: bytes, indices: list[int]) -> tuple[SitlFleet, list[_Boat]]:
    rng = np.random.default_rng([spec.seed, *indices[:1]])
    poses = []
    for i in indices:
        first = show.state_at(show.vessel_ids[i], 0.0)
        offset = rng.uniform(-0.3, 0.3, 2)
        poses.append((first.x_m + float(offset[0]), first.y_m + float(offset[1]), float(rng.uniform(-math.pi, math.pi))))
    fleet = SitlFleet(load_scenario(spec.scenario), REFERENCE_VESSEL, poses, seed=spec.seed)
    boats = []
    for i, backend in zip(indices, fleet.backends, strict=True):
        vid = show.vessel_ids[i]
        agent = VesselAgent(AgentConfig(vessel_id=vid), REFERENCE_VESSEL, SIM_KEY)
        agent.load_show(show_raw, show.header.content_hash, backend.clock().gps_s)
        boats.append(_Boat(vid, agent, backend))
    return fleet, boats


def _broadcast(boats: list[_Boat], cmd: Command, now: GpsSeconds) -> None:
    for boat in boats:
        boat.agent.handle(cmd, now)


def _score(boat: _Boat, show: Show, t_show: float, keep: bool) -> F64:
    tr = boat.backend.truth()
    ref = show.state_at(boat.vid, t_show)
    boat.err_pos.append(math.hypot(tr.x_m - ref.x_m, tr.y_m - ref.y_m))
    boat.err_head.append(math.remainder(tr.heading_rad - ref.heading_rad, 2 * math.pi))
    if keep:
        boat.truth.append([round(t_show, 3), tr.x_m, tr.y_m, tr.heading_rad])
    return np.array([tr.x_m, tr.y_m])


def _summarise(boats: list[_Boat], ticks: list[float], positions: list[F64], sim_s: float) -> _Part:
    scores, sq_pos, sq_head, n = [], 0.0, 0.0, 0
    for b in boats:
        pe, he = np.asarray(b.err_pos), np.asarray(b.err_head)
        scores.append(
            VesselScore(
                b.vid,
                float(np.sqrt(np.mean(pe**2))),
                math.degrees(float(np.sqrt(np.mean(he**2)))),
                float(pe.max()),
                b.agent.fallbacks,
            )
        )
        sq_pos, sq_head, n = sq_pos + float(np.sum(pe**2)), sq_head + float(np.sum(he**2)), n + len(pe)
    truth = {b.vid: b.truth for b in boats if b.truth}
    return _Part(scores, sq_pos, sq_head, n, ticks, np.asarray(positions), truth, sim_s)


def min_separation_m(positions: F64) -> float:
    """Smallest centre distance between any two vessels over time; positions (T, n, 2)."""
    if positions.shape[1] < 2:
        return math.inf
    best = math.inf
    for frame in positions:
        d = np.hypot(frame[:, None, 0] - frame[None, :, 0], frame[:, None, 1] - frame[None, :, 1])
        np.fill_diagonal(d, np.inf)
        best = min(best, float(d.min()))
    return best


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
        with ProcessPoolExecutor(len(chunks)) as pool:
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
        realtime_factor=parts[0].sim_s / wall,
        min_separation_m=min_separation_m(positions),
        per_vessel=scores,
        truth=truth,
    )

