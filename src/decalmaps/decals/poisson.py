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

from .spatial_hash import column_ranges as _column_ranges
from .spatial_hash import grid as _grid
from .spatial_hash import neighbour_cells as _neighbour_cells

__all__ = ["eliminate", "dart_throw", "r_max_2d"]


def r_max_2d(area: float, n: int) -> float:
    """Largest possible minimum distance of ``n`` points on ``area`` (hexagonal packing)."""
    return float(np.sqrt(area / (2.0 * np.sqrt(3.0) * n)))


@njit(cache=True)
def _sift_down(hk, hid, k, size):
    """Restore the 4-ary max-heap (keys ``hk``, ids ``hid``) below position k. Four children
    lie side by side (one cache line of keys), half the depth of a binary heap."""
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
def _crowding(sp, t, runs, d_max):
    """Sum over the candidates u != t closer than d_max of the terms (1 - d / d_max) ** 8.
    ``sp`` holds the candidates in cell order and ``runs`` the 9 runs of positions around the
    cell of t (spatial_hash.column_ranges)."""
    total = 0.0
    x, y, z = sp[t, 0], sp[t, 1], sp[t, 2]
    inv, lim = 1.0 / d_max, d_max * d_max
    for m in range(9):
        for u in range(runs[m, 0], runs[m, 1]):
            if u == t:
                continue
            d2 = (x - sp[u, 0]) ** 2 + (y - sp[u, 1]) ** 2 + (z - sp[u, 2]) ** 2
            if d2 <= lim:
                total += (1.0 - np.sqrt(d2) * inv) ** 8
    return total


@njit(cache=True)
def _remove(sp, t, runs, d_max, w):
    """Remove candidate t (weight -inf) and subtract the term it gave each alive neighbour."""
    w[t] = -np.inf
    x, y, z = sp[t, 0], sp[t, 1], sp[t, 2]
    inv, lim = 1.0 / d_max, d_max * d_max
    for m in range(9):
        for u in range(runs[m, 0], runs[m, 1]):
            if w[u] == -np.inf:
                continue
            d2 = (x - sp[u, 0]) ** 2 + (y - sp[u, 1]) ** 2 + (z - sp[u, 2]) ** 2
            if d2 <= lim:
                w[u] -= (1.0 - np.sqrt(d2) * inv) ** 8


@njit(cache=True)
def _heavier(w, u, t):
    """Whether u weighs more than t (on a tie: sits earlier); dead candidates weigh -inf."""
    return w[u] > w[t] or (w[u] == w[t] and u < t)


@njit(cache=True)
def _blocker(sp, t, runs, d_max, w):
    """An alive neighbour of t closer than d_max that is heavier than t, or -1 if t is a peak."""
    x, y, z = sp[t, 0], sp[t, 1], sp[t, 2]
    lim = d_max * d_max
    for m in range(9):
        for u in range(runs[m, 0], runs[m, 1]):
            if not _heavier(w, u, t):  # the weight first: most neighbours stop here
                continue
            if (x - sp[u, 0]) ** 2 + (y - sp[u, 1]) ** 2 + (z - sp[u, 2]) ** 2 <= lim:
                return u
    return -1


@njit(cache=True)
def _peel(sp, cell_at, runs, d_max, w, n_remove, levels):
    """Remove, in cell order, candidates that the greedy elimination is certain to remove;
    returns how many. See :func:`_eliminate_grid` for why the result is the same."""
    n = w.shape[0]
    live = np.arange(n)
    blocker = np.full(n, -1, np.int64)  # a neighbour seen heavier: while it stays so, no rescan
    removed = 0
    for _ in range(levels):
        need = n_remove - removed
        if need < 2 or need < n_remove // 200:
            break
        wl = w[live]
        theta = np.partition(wl, wl.shape[0] - need)[wl.shape[0] - need]  # the need-th largest
        elig = live[wl > theta]
        got_level = 0
        while elig.shape[0]:
            k = got = 0
            for e in elig:
                if not w[e] > theta:  # fell below the threshold (or was removed)
                    continue
                b = blocker[e]
                if b < 0 or not _heavier(w, b, e):
                    b = _blocker(sp, e, runs[cell_at[e]], d_max, w)
                    blocker[e] = b
                if b < 0:
                    _remove(sp, e, runs[cell_at[e]], d_max, w)
                    got += 1
                else:
                    elig[k] = e
                    k += 1
            elig = elig[:k]
            got_level += got
            if got <= k // 256:  # a tail of long chains: left to the heap
                break
        removed += got_level
        live = live[w[live] != -np.inf]
        if got_level < need // 8:
            break
    return removed


@njit(cache=True)
def _tile_max(w, b, tile):
    """(largest weight, its position) among positions [b * tile, (b + 1) * tile), first on ties."""
    lo = b * tile
    hi = min(lo + tile, w.shape[0])
    best, at = w[lo], lo
    for u in range(lo + 1, hi):
        if w[u] > best:
            best, at = w[u], u
    return best, at


#: candidates (consecutive in cell order) under one key of the elimination's heap: a tile's
#: weights are 8 cache lines, and the heap over the tiles is small enough to stay in cache
TILE = 64
#: most thresholds of the peeling phase (0: the heap alone, as the tests compare)
LEVELS = 12


@njit(cache=True)
def _eliminate_grid(points, n_keep, d_max, tile, levels):
    """Sample elimination over a spatial hash of cell size d_max, in cell order throughout.

    The candidates are renumbered in cell order once, so a neighbourhood is 9 contiguous runs of
    positions and weights (dead candidates have weight -inf).

    Most removals are found without the heap, in cell order, where neighbourhoods stay in cache
    (removing the global maximum visits them in random order: memory bound). Weights only
    decrease, and a removal changes only its neighbours' weights, so a candidate whose weight is
    the largest among its neighbours (a peak) keeps that weight until the greedy order reaches
    it: the greedy process removes it at that weight. It removes it at all when that weight is
    above the weight theta of its last removal; theta is at most the ``need``-th largest weight
    now (need = removals left), since each removed candidate weighs at least its removal weight.
    So peaks above that threshold are removed, in any order, repeatedly; then a lower threshold.

    The rest goes through a max-heap of tiles of ``tile`` consecutive candidates, keyed by an
    upper bound of their largest weight: a top whose key is stale is re-keyed from a scan of its
    tile and sifted down; a top whose key is current holds the true maximum, which is removed.
    A heap of one key per candidate (millions) missed the cache on every level of every sift."""
    n = points.shape[0]
    ix, span, order, ukeys, starts = _grid(points, d_max)
    runs = _column_ranges(span, ukeys, starts)
    sp = np.empty((n, 3))
    cell_at = np.empty(n, np.int32)
    for c in range(ukeys.shape[0]):
        for t in range(starts[c], starts[c + 1]):
            sp[t] = points[order[t]]
            cell_at[t] = c
    w = np.zeros(n)
    for t in range(n):
        w[t] = _crowding(sp, t, runs[cell_at[t]], d_max)
    n_remove = n - n_keep
    n_remove -= _peel(sp, cell_at, runs, d_max, w, n_remove, levels)
    n_tiles = (n + tile - 1) // tile
    tk = np.empty(n_tiles)
    for b in range(n_tiles):
        tk[b] = _tile_max(w, b, tile)[0]
    hid = np.argsort(-tk)  # sorted descending: already a heap
    hk = tk[hid]
    for _ in range(n_remove):
        while True:
            best, at = _tile_max(w, hid[0], tile)
            if best == hk[0]:
                break
            hk[0] = best
            _sift_down(hk, hid, 0, n_tiles)
        _remove(sp, at, runs[cell_at[at]], d_max, w)
        hk[0] = _tile_max(w, hid[0], tile)[0]
        _sift_down(hk, hid, 0, n_tiles)
    kept = np.empty(n_keep, np.int64)
    k = 0
    for t in range(n):
        if w[t] != -np.inf:
            kept[k] = order[t]
            k += 1
    return np.sort(kept)


def eliminate(points, n_keep: int, r_max: float) -> np.ndarray:
    """Indices of the ``n_keep`` candidates that sample elimination keeps."""
    pts = np.ascontiguousarray(points, dtype=np.float64)
    if n_keep >= len(pts):
        return np.arange(len(pts))
    return _eliminate_grid(pts, int(n_keep), 2.0 * float(r_max), TILE, LEVELS)


def dart_throw(points, radii, *, conflict: str = "min") -> np.ndarray:
    """Indices of the candidates kept by dart throwing in the given (random) order."""
    pts = np.ascontiguousarray(points, dtype=np.float64)
    r = np.ascontiguousarray(np.broadcast_to(np.asarray(radii, np.float64), (len(pts),)))
    return _dart(pts, r, conflict == "mean")
