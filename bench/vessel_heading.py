"""The heading a boat starts its show with: one vessel, lake-moderate, heading and position RMSE over the
show's first 90 s, one run per seed, the hull waiting at its first pose for the pre-roll first.

Ours: while loaded or armed the hull rides the waves (`WaveConfig.preshow_gain` = 0), so the compass-less
filter keeps seeing its heading. Reference: the same agent cancelling the wave band the whole time, as it
does during the show (`SimSpec.preshow_gain` = `WaveConfig.gain`). Both fly the same seeds. The goal
(issue 5): heading RMSE ≤ 1.0° and position RMSE ≤ 3 cm in lake-moderate.

`uv run python -m bench.vessel_heading [--preroll S] [--seeds A:B]`; with `--fleet`, the whole test show
instead, 24 vessels, in lake-moderate and calm (SITL's own 30 s pre-roll).
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime
import statistics

from wow_vessel.control.wave import WaveConfig
from wow_vessel.sim import fleet

from bench.common import machine

SHOW_S = 90.0


def fly(spec: fleet.SimSpec, preshow_gain: float) -> tuple[float, float]:
    """(position RMSE [cm], heading RMSE [°]) of one run."""
    r = fleet.run(dataclasses.replace(spec, preshow_gain=preshow_gain))
    return r.pos_rmse_m * 100.0, r.heading_rmse_deg


def whole_fleet() -> None:
    """24 vessels, the whole show, both sides."""
    for scenario in ("lake-moderate", "calm"):
        spec = fleet.SimSpec(vessels=24, scenario=scenario)
        o, r = fly(spec, 0.0), fly(spec, WaveConfig.gain)
        print(
            f"{scenario}, 24 vessels, whole show: ours {o[0]:.2f} cm / {o[1]:.3f}°, "
            f"reference {r[0]:.2f} cm / {r[1]:.3f}°; heading ours / reference {o[1] / r[1]:.2f}",
            flush=True,
        )


def summary(name: str, rows: list[tuple[float, float]]) -> float:
    pos, head = zip(*rows, strict=True)
    over = sum(h > 1.0 for h in head)
    print(
        f"{name:9s} heading RMSE median {statistics.median(head):.3f}° mean {statistics.mean(head):.3f}° "
        f"max {max(head):.3f}° (over 1°: {over} of {len(head)}); position {min(pos):.2f}–{max(pos):.2f} cm",
        flush=True,
    )
    return float(statistics.median(head))


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--preroll", type=float, default=30.0, help="[s] before the show starts")
    p.add_argument("--seeds", default="8:27", help="A:B, the seeds A to B-1")
    p.add_argument("--fleet", action="store_true", help="24 vessels, the whole show, two scenarios")
    a = p.parse_args()
    if a.fleet:
        print(f"vessel_heading --fleet: {datetime.date.today()}, {machine()}", flush=True)
        whole_fleet()
        return
    first, last = (int(x) for x in a.seeds.split(":"))
    print(f"vessel_heading: 1 vessel, lake-moderate, {SHOW_S:.0f} s of show after {a.preroll:.0f} s, "
          f"seeds {first}-{last - 1}; {datetime.date.today()}, {machine()}", flush=True)  # fmt: skip
    ours, ref = [], []
    for seed in range(first, last):
        spec = fleet.SimSpec(vessels=1, preroll_s=a.preroll, duration_s=SHOW_S, seed=seed)
        o, r = fly(spec, 0.0), fly(spec, WaveConfig.gain)
        ours.append(o)
        ref.append(r)
        print(
            f"  seed {seed:3d}: ours {o[0]:.2f} cm / {o[1]:.3f}°   reference {r[0]:.2f} cm / {r[1]:.3f}°",
            flush=True,
        )
    m_ours, m_ref = summary("ours", ours), summary("reference", ref)
    print(f"median heading RMSE, ours / reference: {m_ours / m_ref:.2f}", flush=True)


if __name__ == "__main__":
    main()
