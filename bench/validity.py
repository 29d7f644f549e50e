"""Is a valid show flyable? The example at every fleet size, checked on the curve the boats fly.

For each size: compile the example, then sample the stored curve with scipy's CubicHermiteSpline (the
reference: what a careful user would do to check a show, vectorised numpy on a dense sampling). The time
is the reference at 100 Hz (ten samples per interval) against ours (wow_proto.flight: exact or a proven
bound). The figures are compared with the reference at 1 kHz: it can only miss what happens between its
samples, so ours must never be below it ("sound"), and should be close ("ours − dense").

    uv run python -m bench.validity
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
from scipy.interpolate import CubicHermiteSpline
from wow_audio import documents
from wow_audio.analysis.pipeline import analyze
from wow_audio.synth import click_track
from wow_planner.compile.audio import AudioContext
from wow_planner.compile.compiler import Compiler
from wow_planner.example import example_project
from wow_proto.flight import Curves, figures
from wow_proto.show_codec import encode_show
from wow_proto.show_sampler import Show
from wow_proto.vessel import VesselConstants

from bench.common import machine, report, timeit

F64 = npt.NDArray[np.float64]
SIZES = (4, 6, 8, 12, 24)
TIMED_HZ = 100.0
TRUTH_HZ = 1000.0


def dense_check(show: Show, hull: VesselConstants, rate_hz: float) -> dict[str, float]:
    """The reference: the stored curve sampled at rate_hz, every figure from the samples."""
    x, vx, y, vy, psi, r = show.stacked_motion()
    knots = np.arange(x.shape[1]) / show.header.motion_rate_hz
    t = np.arange(0.0, knots[-1], 1.0 / rate_hz)
    pos = CubicHermiteSpline(knots, np.stack([x, y], -1), np.stack([vx, vy], -1), axis=1)
    head = CubicHermiteSpline(knots, psi, r, axis=1)(t)
    p, v, a = pos(t), pos(t, 1), pos(t, 2)
    speed = np.hypot(v[..., 0], v[..., 1])
    drag = hull.linear_damping_nspm + hull.quadratic_damping_ns2pm2 * speed
    force = hull.effective_mass_kg * a + drag[..., None] * v
    ratio = np.hypot(force[..., 0], force[..., 1]) / hull.force_capacity_n(
        np.arctan2(force[..., 1], force[..., 0]) - head
    )
    gap = np.inf
    for k in range(0, len(t), 2000):  # pairwise distances, a block of samples at a time
        blk = p[:, k : k + 2000]
        d = np.hypot(*(blk[:, None] - blk[None, :]).transpose(3, 0, 1, 2))
        d[np.arange(len(p)), np.arange(len(p))] = np.inf
        gap = min(gap, float(d.min()))
    return {
        "max_speed_mps": float(speed.max()),
        "max_accel_mps2": float(np.hypot(a[..., 0], a[..., 1]).max()),
        "max_thrust_ratio": float(ratio.max()),
        "min_separation_m": gap,
    }


def run() -> list[dict[str, object]]:
    print(f"machine: {machine()}", flush=True)
    y = click_track(180.0, sr=22050, stereo=False, second_half_pad=True)
    audio = AudioContext.from_analysis(documents.analysis("b" * 64, analyze(y, 22050)))
    rows = []
    for n in SIZES:
        proj = example_project("b" * 64)
        proj = proj.model_copy(update={"fleet": proj.fleet.model_copy(update={"vessel_count": n})})
        result = Compiler().compile(proj, audio)
        show = Show.from_bytes(encode_show(result.show))
        hull = proj.fleet.vessel
        ours = timeit(lambda: figures(Curves.of(show), show.vessel_ids, hull), repeat=5)  # noqa: B023
        ref = timeit(lambda: dense_check(show, hull, TIMED_HZ), repeat=5)  # noqa: B023
        f = figures(Curves.of(show), show.vessel_ids, hull)
        d = dense_check(show, hull, TRUTH_HZ)
        sound = (
            f.max_speed_mps >= d["max_speed_mps"] - 1e-9
            and f.max_accel_mps2 >= d["max_accel_mps2"] - 1e-9
            and (f.max_thrust_ratio or 0.0) >= d["max_thrust_ratio"] - 1e-9
            and (f.min_separation_m or np.inf) <= d["min_separation_m"] + 1e-9
        )
        rows.append(
            report(
                f"flown_curve_check_example_{n}v",
                ours["median_s"],
                ref["median_s"],
                valid=result.report.ok,
                violations=len(result.report.violations),
                ours_speed=round(f.max_speed_mps, 4),
                dense_speed=round(d["max_speed_mps"], 4),
                ours_accel=round(f.max_accel_mps2, 4),
                dense_accel=round(d["max_accel_mps2"], 4),
                ours_thrust=round(f.max_thrust_ratio or 0.0, 4),
                dense_thrust=round(d["max_thrust_ratio"], 4),
                ours_closest=round(f.min_separation_m or 0.0, 4),
                dense_closest=round(d["min_separation_m"], 4),
                sound=sound,
            )
        )
    return rows


if __name__ == "__main__":
    run()
