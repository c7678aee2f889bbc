"""Poisson-disk sampling on surfaces: sample elimination, dart throwing, variable radius.

Three kernels, all over Euclidean distance in 3D between points on the surface:

* :func:`eliminate` - Yuksel's *sample elimination* (2015): from ``k * n`` uniform candidates,
  repeatedly remove the candidate with the largest crowding weight
  ``w_i = sum_j (1 - d_ij / (2 r_max)) ** 8`` over neighbours closer than ``2 r_max`` until ``n``
  remain. It hits a target count exactly, needs no radius, and gives blue-noise sets whose
  minimum distance is close to the densest packing for that count. Used for "by count".
* :func:`dart_throw` - candidates in random order, each kept iff no kept sample lies closer
  than its conflict distance (a uniform grid finds the neighbours). Used for "by radius" (the
  minimum distance is the radius by construction) and, with per-candidate radii, for
  importance-driven sampling where the conflict distance of i and j is ``min(r_i, r_j)``
  (default: a small-radius sample may sit close to a large-radius one, so dense regions are
  not thinned by their sparse neighbours) or ``(r_i + r_j) / 2``.

The kernels are compiled with numba because both are sequential greedy loops.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .spatial_hash import grid as _grid
from .spatial_hash import neighbour_cells as _neighbour_cells

__all__ = ["eliminate", "dart_throw", "r_max_2d"]


def r_max_2d(area: float, n: int) -> float:
    """Largest possible minimum distance of ``n`` points on ``area`` (hexagonal packing)."""
    return float(np.sqrt(area / (2.0 * np.sqrt(3.0) * n)))


@njit(cache=True)
def _sift_down(hk, hid, k, size):
    """Restore the 4-ary max-heap (keys ``hk``, ids ``hid``) below position k. Four children
    lie side by side (one cache line of keys), half the depth of a binary heap: the heap of
    millions of candidates is the elimination's memory-bound part."""
    key, ident = hk[k], hid[k]
    while True:
        first = 4 * k + 1
        if first >= size:
            break
        best, best_key = first, hk[first]
        for c in range(first + 1, min(first + 4, size)):
            if hk[c] > best_key:
                best, best_key = c, hk[c]
        if best_key <= key:
            break
        hk[k], hid[k] = best_key, hid[best]
        k = best
    hk[k], hid[k] = key, ident


@njit(cache=True)
def _dart(points, radii, use_mean):
    n = points.shape[0]
    cell = radii.max()  # every conflict distance is at most a cell: the 27 cells hold them all
    ix, span, order, ukeys, starts = _grid(points, cell)
    cell_of, nb = _neighbour_cells(ix, span, order, ukeys, starts)
    kept = np.zeros(n, np.bool_)
    for i in range(n):  # candidates arrive in random order already
        ok = True
        c = cell_of[i]
        for m in range(27):
            cc = nb[c, m]
            if cc < 0 or not ok:
                break
            for t in range(starts[cc], starts[cc + 1]):
                j = order[t]
                if not kept[j]:
                    continue
                lim = 0.5 * (radii[i] + radii[j]) if use_mean else min(radii[i], radii[j])
                d2 = 0.0
                for k in range(3):
                    e = points[j, k] - points[i, k]
                    d2 += e * e
                if d2 < lim * lim:
                    ok = False
                    break
        kept[i] = ok
    return np.flatnonzero(kept)


@njit(cache=True)
def _crowding_at(ti, i, sp, d_max, cell_of, nb, order, starts, alive, w, sign):
    """Over the alive neighbours j of candidate i (at ``sp[ti]``) closer than d_max: with sign 0, the sum of
    their terms (1 - d / d_max) ** 8; otherwise subtract each term from w[j]. ``sp`` holds the
    candidates in cell order (``sp[t]`` is candidate ``order[t]``), so a cell is read from
    contiguous memory."""
    total = 0.0
    c = cell_of[i]
    x, y, z = sp[ti, 0], sp[ti, 1], sp[ti, 2]
    for m in range(27):
        cc = nb[c, m]
        if cc < 0:
            break
        for t in range(starts[cc], starts[cc + 1]):
            j = order[t]
            if j == i or not alive[j]:
                continue
            d = np.sqrt((x - sp[t, 0]) ** 2 + (y - sp[t, 1]) ** 2 + (z - sp[t, 2]) ** 2)
            if d <= d_max:
                term = (1.0 - d / d_max) ** 8
                if sign == 0:
                    total += term
                else:
                    w[j] -= term
    return total


@njit(cache=True)
def _eliminate_grid(points, n_keep, d_max):
    """Sample elimination with the neighbours found in the spatial hash on the fly: memory
    O(n), where neighbour lists of millions of candidates (15 each) took gigabytes."""
    n = points.shape[0]
    ix, span, order, ukeys, starts = _grid(points, d_max)
    cell_of, nb = _neighbour_cells(ix, span, order, ukeys, starts)
    sp = np.empty((n, 3))
    rank = np.empty(n, np.int64)
    for t in range(n):
        sp[t] = points[order[t]]
        rank[order[t]] = t
    alive = np.ones(n, np.bool_)
    w = np.zeros(n)
    for t in range(n):  # in cell order: neighbouring work stays in cache
        i = order[t]
        w[i] = _crowding_at(t, i, sp, d_max, cell_of, nb, order, starts, alive, w, 0)
    # Lazy max-heap: each candidate's key is an upper bound of its weight (weights only
    # decrease). A top whose key is stale is re-keyed and sifted down instead of removed; a
    # top whose key is current is the true maximum. Decrements cost O(1) instead of O(log n).
    hid = np.argsort(-w)  # sorted descending: already a heap
    hk = w[hid]
    size = n
    while size > n_keep:
        top = hid[0]
        if hk[0] != w[top]:
            hk[0] = w[top]
            _sift_down(hk, hid, 0, size)
            continue
        alive[top] = False
        size -= 1
        hk[0], hid[0] = hk[size], hid[size]
        _sift_down(hk, hid, 0, size)
        _crowding_at(rank[top], top, sp, d_max, cell_of, nb, order, starts, alive, w, 1)
    return np.flatnonzero(alive)


def eliminate(points, n_keep: int, r_max: float) -> np.ndarray:
    """Indices of the ``n_keep`` candidates that sample elimination keeps."""
    pts = np.ascontiguousarray(points, dtype=np.float64)
    if n_keep >= len(pts):
        return np.arange(len(pts))
    return _eliminate_grid(pts, int(n_keep), 2.0 * float(r_max))


def dart_throw(points, radii, *, conflict: str = "min") -> np.ndarray:
    """Indices of the candidates kept by dart throwing in the given (random) order."""
    pts = np.ascontiguousarray(points, dtype=np.float64)
    r = np.ascontiguousarray(np.broadcast_to(np.asarray(radii, np.float64), (len(pts),)))
    return _dart(pts, r, conflict == "mean")
