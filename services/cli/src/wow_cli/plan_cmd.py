"""``wow plan …``: the motion engine from the command line."""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import IO, Annotated

import numpy as np
import typer

plan_app = typer.Typer(no_args_is_help=True, help="Plan collision-free fleet motion.")


def write_trajectories(out: IO[str], t_s: np.ndarray, pos_m: np.ndarray, decimals: int = 4) -> None:
    """One JSON array per vessel of [t_s, x_m, y_m] samples, streamed so big fleets need little memory."""
    out.write("[")
    for v in range(pos_m.shape[0]):
        rows = np.column_stack([t_s, pos_m[v]]).round(decimals)
        out.write(("," if v else "") + json.dumps(rows.tolist(), separators=(",", ":")))
    out.write("]\n")


@plan_app.command("swap")
def swap(
    vessels: Annotated[int, typer.Option("--vessels", min=2, max=5000, help="Fleet size")] = 24,
    out: Annotated[Path | None, typer.Option("--out", help="Write trajectories here (JSON)")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON summary object")] = False,
    r_safe: Annotated[float, typer.Option(help="Required separation [m]")] = 1.0,
    rate_hz: Annotated[float, typer.Option(help="Output sample rate [Hz]", min=10.0)] = 10.0,
) -> None:
    """Plan the worst-case antipodal swap on a circle: every path crosses the centre."""
    from wow_planner.motion.scp.config import ScpConfig
    from wow_planner.motion.scp.solve import plan_transition
    from wow_planner.motion.swap import antipodal_swap

    scenario = antipodal_swap(vessels, r_safe_m=r_safe)
    res = plan_transition(
        scenario.start_m, scenario.end_m, scenario.duration_s, ScpConfig(r_safe_m=r_safe), out_rate_hz=rate_hz
    )
    if out is not None:
        with out.open("w") as fh:
            write_trajectories(fh, res.trajectory.t_s, res.trajectory.pos_m)
    summary = {
        "vessels": vessels,
        "elapsed_s": round(res.elapsed_s, 4),
        "min_separation_m": round(res.certificate.min_separation_m, 4),
        "max_speed_mps": round(res.certificate.max_speed_mps, 4),
        "max_accel_mps2": round(res.certificate.max_accel_mps2, 4),
        "method": "scp-decentralised-osqp",
        "verified": res.verified,
        "iterations": res.iterations,
        "duration_s": round(scenario.duration_s, 2),
        "radius_m": round(scenario.radius_m, 3),
    }
    if as_json:
        sys.stdout.write(json.dumps(summary) + "\n")
    else:
        for key, value in summary.items():
            typer.echo(f"{key:>18}: {value}")
    if not res.verified:
        raise typer.Exit(2)
