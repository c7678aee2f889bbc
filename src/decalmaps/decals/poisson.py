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

The kernels are compiled with numba because both are sequential greedy loops. Both renumber
the candidates in the cell order of a spatial hash, so that a neighbourhood is a few contiguous
runs of memory. The elimination's greedy order (global maximum first) visits the surface in
random order, which at millions of candidates misses the cache on every step; most of its
removals are found instead in cell order, as candidates heavier than all their neighbours
above a threshold the greedy order is proven to pass (see :func:`eliminate`): the same sets,
10^6 samples from 4 M candidates in about 5 CPU seconds instead of 35-44.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .spatial_hash import column_ranges as _column_ranges
from .spatial_hash import grid as _grid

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
    """Dart throwing in the candidates' order, decided in cell order.

    Candidate i is kept iff no kept candidate before it (in the given order) conflicts with it:
    its fate depends only on its earlier neighbours. Taking the candidates in their order visits
    the surface at random (a cache miss each); instead, sweeps in cell order decide every
    candidate whose earlier neighbours are all decided - rejected at once when one of them is
    kept - until none is left (a few sweeps: chains of ever earlier neighbours are short). The
    same set as the sequential loop, by construction."""
    n = points.shape[0]
    cell = radii.max()  # every conflict distance is at most a cell: the 9 runs hold them all
    ix, span, order, ukeys, starts = _grid(points, cell)
    runs = _column_ranges(span, ukeys, starts)
    # positions, radii and cells in cell order, so that a neighbourhood is contiguous memory
    sp = np.empty((n, 3))
    sr = np.empty(n)
    cell_at = np.empty(n, np.int32)
    for c in range(ukeys.shape[0]):
        for t in range(starts[c], starts[c + 1]):
            sp[t], sr[t], cell_at[t] = points[order[t]], radii[order[t]], c
    state = np.zeros(n, np.int8)  # 0 undecided, 1 kept, 2 rejected
    todo = np.arange(n)
    while todo.shape[0]:
        k = 0
        for t in todo:
            x, y, z, r = sp[t, 0], sp[t, 1], sp[t, 2], sr[t]
            fate = 1
            for m in range(9):
                for u in range(runs[cell_at[t], m, 0], runs[cell_at[t], m, 1]):
                    if state[u] == 2 or order[u] >= order[t]:
                        continue
                    lim = 0.5 * (r + sr[u]) if use_mean else min(r, sr[u])
                    if (x - sp[u, 0]) ** 2 + (y - sp[u, 1]) ** 2 + (z - sp[u, 2]) ** 2 < lim * lim:
                        if state[u] == 1:
                            fate = 2
                            break
                        fate = 0  # an undecided earlier neighbour: wait for it
                if fate == 2:
                    break
            if fate:
                state[t] = fate
            else:
                todo[k] = t
                k += 1
        todo = todo[:k]
    out = np.empty((state == 1).sum(), np.int64)
    k = 0
    for t in range(n):
        if state[t] == 1:
            out[k] = order[t]
            k += 1
    return np.sort(out)


@njit(cache=True)
def _term(dx, dy, dz, d_max):
    """(1 - d / d_max) ** 8: the crowding one neighbour at (dx, dy, dz) adds, in the
    reference's arithmetic, so that weights are the same to the bit."""
    return (1.0 - np.sqrt(dx**2 + dy**2 + dz**2) / d_max) ** 8


@njit(cache=True)
def _remove(sp, t, nbr, nstart, d_max, w):
    """Remove candidate t (weight -inf) and subtract the term it gave each alive neighbour."""
    w[t] = -np.inf
    x, y, z = sp[t, 0], sp[t, 1], sp[t, 2]
    for k in range(nstart[t], nstart[t + 1]):
        u = nbr[k]
        if w[u] != -np.inf:
            w[u] -= _term(x - sp[u, 0], y - sp[u, 1], z - sp[u, 2], d_max)


@njit(cache=True)
def _heavier(w, u, t):
    """Whether u weighs more than t (on a tie: sits earlier); dead candidates weigh -inf."""
    return w[u] > w[t] or (w[u] == w[t] and u < t)


@njit(cache=True)
def _blocker(t, nbr, nstart, w):
    """An alive neighbour of t heavier than t, or -1 if t is a peak."""
    for k in range(nstart[t], nstart[t + 1]):
        if _heavier(w, nbr[k], t):
            return nbr[k]
    return -1


@njit(cache=True)
def _peel(sp, nbr, nstart, d_max, w, n_remove, levels):
    """Remove, in cell order, candidates that the greedy elimination is certain to remove;
    returns how many. See :func:`eliminate` for why the result is the same."""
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
                    b = _blocker(e, nbr, nstart, w)
                    blocker[e] = b
                if b < 0:
                    _remove(sp, e, nbr, nstart, d_max, w)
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
def _weights(points, d_max):
    """The candidates in cell order of a grid of cell size d_max (positions, original index),
    their neighbours closer than d_max (CSR, int32 positions: some 15 a candidate, scanned
    once here from the 9 runs around its cell instead of on every visit) and their initial
    crowding weights ``sum (1 - d / d_max) ** 8`` over those neighbours."""
    n = points.shape[0]
    ix, span, order, ukeys, starts = _grid(points, d_max)
    runs = _column_ranges(span, ukeys, starts)
    sp = np.empty((n, 3))
    for t in range(n):
        sp[t] = points[order[t]]
    w = np.zeros(n)
    nstart = np.empty(n + 1, np.int64)
    nbr = np.empty(16 * n + 64, np.int32)
    k = 0
    for c in range(ukeys.shape[0]):
        for t in range(starts[c], starts[c + 1]):
            nstart[t] = k
            x, y, z = sp[t, 0], sp[t, 1], sp[t, 2]
            total = 0.0
            for m in range(9):
                for u in range(runs[c, m, 0], runs[c, m, 1]):
                    if u == t:
                        continue
                    dx, dy, dz = x - sp[u, 0], y - sp[u, 1], z - sp[u, 2]
                    d2 = dx**2 + dy**2 + dz**2
                    if d2 > d_max * d_max * (1.0 + 1e-9):  # most are far: no square root
                        continue
                    d = np.sqrt(d2)
                    if d > d_max:  # the reference's test
                        continue
                    total += (1.0 - d / d_max) ** 8  # as _term computes it: _remove takes it back
                    if k == nbr.shape[0]:  # denser than a surface: grow
                        nbr = np.concatenate((nbr, np.empty(nbr.shape[0], np.int32)))
                    nbr[k] = u
                    k += 1
            w[t] = total
    nstart[n] = k
    return sp, order, nbr[:k], nstart, w


@njit(cache=True)
def _heap_phase(sp, nbr, nstart, d_max, w, n_remove, tile):
    """Remove the ``n_remove`` heaviest candidates in the greedy order (global maximum first)."""
    n = w.shape[0]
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
        _remove(sp, at, nbr, nstart, d_max, w)
        hk[0] = _tile_max(w, hid[0], tile)[0]
        _sift_down(hk, hid, 0, n_tiles)


def eliminate(points, n_keep: int, r_max: float, *, levels: int = LEVELS, progress=None) -> np.ndarray:
    """Indices (ascending) of the ``n_keep`` candidates that sample elimination keeps.

    Sample elimination over a spatial hash of cell size ``d_max = 2 r_max``, in cell order
    throughout: the candidates are renumbered in cell order once, so a neighbourhood is 9
    contiguous runs of positions and weights (dead candidates weigh -inf).

    Most removals are found without a heap, in cell order, where neighbourhoods stay in cache
    (removing the global maximum visits them in random order: memory bound). Weights only
    decrease, and a removal changes only its neighbours' weights, so a candidate that weighs
    more than each of its neighbours (a peak) keeps its weight until the greedy order reaches
    it, and the greedy order removes it at that weight - if that is not below theta, the weight
    of the last removal. theta is at most the ``need``-th largest weight now (``need`` removals
    left; each of them weighs at least its removal weight). So the peaks above that weight are
    removed, in any order, until none is left; then the threshold of what remains
    (``levels`` of them at most). The result is the greedy order's, up to exact ties.

    The rest goes through a max-heap of tiles of :data:`TILE` consecutive candidates keyed by an
    upper bound of their largest weight: a top whose key is stale is re-keyed from a scan of its
    tile and sifted down; a top whose key is current holds the true maximum, which is removed.
    (A heap of one key per candidate, millions, missed the cache on every level of every sift.)
    ``levels=0`` is the heap alone. ``progress(message)`` is called between the stages.
    """
    pts = np.ascontiguousarray(points, dtype=np.float64)
    if n_keep >= len(pts):
        return np.arange(len(pts))
    say = progress or (lambda msg: None)
    d_max = 2.0 * float(r_max)
    if len(pts) >= 2**31:
        raise ValueError("sample elimination: more than 2^31 candidates")
    sp, order, nbr, nstart, w = _weights(pts, d_max)
    say(f"weights of {len(pts)} candidates")
    n_remove = len(pts) - int(n_keep)
    peeled = _peel(sp, nbr, nstart, d_max, w, n_remove, int(levels))
    say(f"{peeled} of {n_remove} removals in cell order")
    _heap_phase(sp, nbr, nstart, d_max, w, n_remove - peeled, TILE)
    return np.sort(order[w != -np.inf])


def dart_throw(points, radii, *, conflict: str = "min") -> np.ndarray:
    """Indices of the candidates kept by dart throwing in the given (random) order."""
    pts = np.ascontiguousarray(points, dtype=np.float64)
    r = np.ascontiguousarray(np.broadcast_to(np.asarray(radii, np.float64), (len(pts),)))
    return _dart(pts, r, conflict == "mean")
