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
    sample = np.tile(np.arange(k, dtype=np.int64), n)
    key = (sample * span + cell[..., 0].ravel()) * span + cell[..., 1].ravel()
    order = np.argsort(key, kind="stable")
    # Occupied cells once each, with where their points start in `order` and how many there are: the
    # neighbour lookups then search the cells, not every point, and the needles come already sorted.
    cells, first, count = np.unique(key[order], return_index=True, return_counts=True)
    flat = pos_m.reshape(-1, 2)[order]
    x, y = np.ascontiguousarray(flat[:, 0]), np.ascontiguousarray(flat[:, 1])
    r2 = radius_m * radius_m
    out_a, out_b = [], []
    for dx, dy in _OFFSETS:
        src, dst = _neighbour_cells(cells, dx * span + dy)
        a, b = _cell_products(first[src], count[src], first[dst], count[dst])
        if (dx, dy) == (0, 0):  # within a cell, each pair once and no point with itself
            a, b = a[a < b], b[a < b]
        # The distance first: two thirds of the candidates from 3 × 3 cells are outside the circle.
        ddx, ddy = x[a] - x[b], y[a] - y[b]
        near = ddx * ddx + ddy * ddy <= r2
        out_a.append(a[near])
        out_b.append(b[near])
    a, b = order[np.concatenate(out_a)], order[np.concatenate(out_b)]
    va, vb = a // k, b // k
    return np.minimum(va, vb), np.maximum(va, vb), a % k


def _neighbour_cells(cells: I64, shift: int) -> tuple[I64, I64]:
    """Indices (into the sorted, unique `cells`) of each occupied cell and of its occupied neighbour
    at key + shift."""
    idx = np.minimum(np.searchsorted(cells, cells + shift), len(cells) - 1)
    src = np.nonzero(cells[idx] == cells + shift)[0]
    return src, idx[src]


def _cell_products(first_a: I64, count_a: I64, first_b: I64, count_b: I64) -> tuple[I64, I64]:
    """Every point of cell a against every point of cell b, per cell pair: positions into the sorted
    points."""
    per = count_a * count_b
    pair = np.repeat(np.arange(len(per)), per)
    within = np.arange(int(per.sum())) - np.repeat(np.cumsum(per) - per, per)
    width = count_b[pair]
    return first_a[pair] + within // width, first_b[pair] + within % width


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
