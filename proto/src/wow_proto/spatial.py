"""Which vessels are near each other, without looking at every pair: a uniform-grid spatial hash.

Positions are binned into square cells per time sample; only vessels in the same or adjacent cells become
candidate pairs. Cost grows with the number of close pairs, not with N².
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

F64 = npt.NDArray[np.float64]
I64 = npt.NDArray[np.int64]
DENSE_LIMIT = 48
"""Below this many vessels, checking all pairs with numpy is faster than hashing."""
_OFFSETS = ((0, 0), (1, -1), (1, 0), (1, 1), (0, 1))
"""Half of the 3×3 neighbourhood, so each pair of cells is visited once."""


def candidate_pairs(pos_m: F64, radius_m: float) -> tuple[I64, I64, I64]:
    """(i, j, k) with i < j such that vessels i and j may be within radius_m at sample k.

    Every pair that is within radius_m is returned; a few farther pairs may be too.
    pos_m has shape (N, K, 2).
    """
    n = pos_m.shape[0]
    if n < 2:
        empty = np.empty(0, dtype=np.int64)
        return empty, empty, empty
    if n <= DENSE_LIMIT:
        return _dense(pos_m, radius_m)
    return _hashed(pos_m, radius_m)


def _dense(pos_m: F64, radius_m: float) -> tuple[I64, I64, I64]:
    # One vessel against all later ones per step: slices, not a gathered (pairs, K, 2) copy.
    n = pos_m.shape[0]
    x, y = np.ascontiguousarray(pos_m[..., 0]), np.ascontiguousarray(pos_m[..., 1])
    r2 = radius_m * radius_m
    out_i, out_j, out_k = [], [], []
    for i in range(n - 1):
        dx, dy = x[i + 1 :] - x[i], y[i + 1 :] - y[i]
        jj, kk = np.nonzero(dx * dx + dy * dy <= r2)
        out_i.append(np.full(len(jj), i, dtype=np.int64))
        out_j.append(jj.astype(np.int64) + i + 1)
        out_k.append(kk.astype(np.int64))
    return np.concatenate(out_i), np.concatenate(out_j), np.concatenate(out_k)


def _hashed(pos_m: F64, radius_m: float) -> tuple[I64, I64, I64]:
    n, k = pos_m.shape[:2]
    cell = np.floor(pos_m / radius_m).astype(np.int64)
    cell -= cell.reshape(-1, 2).min(axis=0)
    span = int(cell.max()) + 3
    vessel = np.repeat(np.arange(n, dtype=np.int64), k)
    sample = np.tile(np.arange(k, dtype=np.int64), n)
    cx, cy = cell[..., 0].ravel(), cell[..., 1].ravel()
    key = (sample * span + cx) * span + cy
    order = np.argsort(key, kind="stable")
    sorted_key = key[order]
    out_i, out_j, out_k = [], [], []
    for dx, dy in _OFFSETS:
        probe = (sample * span + cx + dx) * span + cy + dy
        lo = np.searchsorted(sorted_key, probe, side="left")
        hi = np.searchsorted(sorted_key, probe, side="right")
        counts = hi - lo
        src = np.repeat(np.arange(len(key)), counts)
        offs = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
        dst = order[np.repeat(lo, counts) + offs]
        a, b = vessel[src], vessel[dst]
        keep = a < b if (dx, dy) == (0, 0) else a != b
        out_i.append(np.minimum(a, b)[keep])
        out_j.append(np.maximum(a, b)[keep])
        out_k.append(sample[src][keep])
    i, j, kk = (np.concatenate(x) for x in (out_i, out_j, out_k))
    d = pos_m[i, kk] - pos_m[j, kk]
    near = np.einsum("pc,pc->p", d, d) <= radius_m * radius_m
    return i[near], j[near], kk[near]


def segment_closest(d0: F64, d1: F64) -> tuple[F64, F64]:
    """Closest distance of d(u) = d0 + u·(d1 − d0), u ∈ [0, 1], and the u where it happens. Shapes (P, 2)."""
    e = d1 - d0
    ee = np.einsum("pc,pc->p", e, e)
    u = np.where(ee > 1e-18, np.clip(-np.einsum("pc,pc->p", d0, e) / np.maximum(ee, 1e-18), 0.0, 1.0), 0.0)
    closest = d0 + u[:, None] * e
    return np.hypot(closest[:, 0], closest[:, 1]), u


def chord_pairs(pos_m: F64, radius_m: float) -> tuple[I64, I64, I64, F64]:
    """Pairs (i, j) that may come within radius_m over interval k (samples k to k+1), and the closest
    approach of their chords over it [m]: (i, j, k, distance). pos_m has shape (N, K, 2)."""
    step = np.diff(pos_m, axis=1)
    reach = float(np.max(np.hypot(step[..., 0], step[..., 1]))) if step.size else 0.0
    i, j, k = candidate_pairs(pos_m, radius_m + reach)
    last = pos_m.shape[1] - 1
    if last == 0:
        return i, j, k, np.hypot(*(pos_m[i, k] - pos_m[j, k]).T)
    k = np.where(k == last, last - 1, k)
    dist, _ = segment_closest(pos_m[i, k] - pos_m[j, k], pos_m[i, k + 1] - pos_m[j, k + 1])
    return i, j, k, dist
