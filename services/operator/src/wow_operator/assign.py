"""Which physical vessel flies which show slot.

Greedy nearest-neighbour within a tolerance is the drone-show practice: all vessel–slot pairs are taken
closest first, each vessel and slot once, so one misplaced boat only loses its own slot instead of shifting
a whole row along. LSAP (scipy's linear_sum_assignment) minimises the total distance instead, for fleets laid
out loosely. CAPT minimises the total squared distance: with it, straight-line transits that all leave and
arrive together never bring two hulls closer than their ends are (Turpin, Michael & Kumar, 2014), which is
what ``go_to_start`` flies. Pairs beyond the tolerance are refused whichever method.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linear_sum_assignment
from scipy.spatial.distance import cdist
from wow_proto.operator import Assignment, AssignRequest, Pairing


def assign(req: AssignRequest) -> Assignment:
    v = np.array([(p.x_m, p.y_m) for p in req.vessels])
    s = np.array([(p.x_m, p.y_m) for p in req.slots])
    d = cdist(v, s)
    if req.method == "greedy":
        pairs = _greedy(d, req.tolerance_m)
    else:
        pairs = _lsap(d * d if req.method == "capt" else d, d, req.tolerance_m)
    out = [
        Pairing(vessel_id=req.vessels[i].id, slot_id=req.slots[j].id, distance_m=float(d[i, j]))
        for i, j in pairs
    ]
    used_v, used_s = {i for i, _ in pairs}, {j for _, j in pairs}
    return Assignment(
        pairs=sorted(out, key=lambda p: p.slot_id),
        unassigned_vessels=[p.id for i, p in enumerate(req.vessels) if i not in used_v],
        unfilled_slots=[p.id for j, p in enumerate(req.slots) if j not in used_s],
        total_m=float(sum(p.distance_m for p in out)),
    )


def _greedy(d: np.ndarray, tolerance_m: float) -> list[tuple[int, int]]:
    # Only pairs within the tolerance are candidates, and the walk ends once one side is used up.
    flat = np.flatnonzero(d.ravel() <= tolerance_m)
    order = flat[np.argsort(d.ravel()[flat], kind="stable")]
    free_v, free_s = np.ones(d.shape[0], bool), np.ones(d.shape[1], bool)
    most = min(d.shape)
    pairs: list[tuple[int, int]] = []
    for k in order:
        i, j = divmod(int(k), d.shape[1])
        if free_v[i] and free_s[j]:
            free_v[i] = free_s[j] = False
            pairs.append((i, j))
            if len(pairs) == most:
                break
    return pairs


def _lsap(cost: np.ndarray, d: np.ndarray, tolerance_m: float) -> list[tuple[int, int]]:
    rows, cols = linear_sum_assignment(cost)
    return [(int(i), int(j)) for i, j in zip(rows, cols, strict=True) if d[i, j] <= tolerance_m]
