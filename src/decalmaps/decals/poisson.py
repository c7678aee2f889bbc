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

__all__ = ["eliminate", "dart_throw", "r_max_2d"]


def r_max_2d(area: float, n: int) -> float:
    """Largest possible minimum distance of ``n`` points on ``area`` (hexagonal packing)."""
    return float(np.sqrt(area / (2.0 * np.sqrt(3.0) * n)))


@njit(cache=True)
def _heap_down(heap, pos, w, k, size):
    while True:
        l = 2 * k + 1
        if l >= size:
            return
        c = l
        if l + 1 < size and w[heap[l + 1]] > w[heap[l]]:
            c = l + 1
        if w[heap[c]] <= w[heap[k]]:
            return
        a, b = heap[k], heap[c]
        heap[k], heap[c] = b, a
        pos[b], pos[a] = k, c
        k = c


@njit(cache=True)
def _eliminate_heap(n, offs, nbr, dist, n_keep, d_max):
    w = np.zeros(n)
    for i in range(n):
        for t in range(offs[i], offs[i + 1]):
            w[i] += (1.0 - dist[t] / d_max) ** 8
    # Lazy max-heap: each candidate's key is an upper bound of its weight (weights only
    # decrease). A top whose key is stale is re-keyed and sifted down instead of removed; a
    # top whose key is current is the true maximum. Decrements cost O(1) instead of O(log n).
    key = w.copy()
    heap = np.argsort(-key)
    pos = np.empty(n, np.int64)
    for k in range(n):
        pos[heap[k]] = k
    size = n
    alive = np.ones(n, np.bool_)
    while size > n_keep:
        top = heap[0]
        if key[top] != w[top]:
            key[top] = w[top]
            _heap_down(heap, pos, key, 0, size)
            continue
        alive[top] = False
        size -= 1
        last = heap[size]
        heap[0] = last
        pos[last] = 0
        _heap_down(heap, pos, key, 0, size)
        for t in range(offs[top], offs[top + 1]):
            j = nbr[t]
            if alive[j]:
                w[j] -= (1.0 - dist[t] / d_max) ** 8
    return np.flatnonzero(alive)


@njit(cache=True)
def _csr_from_pairs(n, pairs, points):
    deg = np.zeros(n + 1, np.int64)
    for k in range(pairs.shape[0]):
        deg[pairs[k, 0] + 1] += 1
        deg[pairs[k, 1] + 1] += 1
    offs = np.cumsum(deg)
    fill = offs[:-1].copy()
    nbr = np.empty(offs[n], np.int64)
    dist = np.empty(offs[n])
    for k in range(pairs.shape[0]):
        a, b = pairs[k, 0], pairs[k, 1]
        d = np.sqrt(
            (points[a, 0] - points[b, 0]) ** 2 + (points[a, 1] - points[b, 1]) ** 2 + (points[a, 2] - points[b, 2]) ** 2
        )
        nbr[fill[a]], dist[fill[a]] = b, d
        fill[a] += 1
        nbr[fill[b]], dist[fill[b]] = a, d
        fill[b] += 1
    return offs, nbr, dist


def _neighbours(points, d_max):
    """CSR lists of the neighbours closer than d_max (scipy's k-d tree does the search)."""
    from scipy.spatial import cKDTree

    pairs = cKDTree(points).query_pairs(d_max, output_type="ndarray")
    return _csr_from_pairs(len(points), pairs.astype(np.int64), points)


@njit(cache=True)
def _dart(points, radii, use_mean):
    n = points.shape[0]
    cell = radii.max()
    ix, span, order, ukeys, starts = _grid(points, cell)
    ncell = ukeys.shape[0]
    # reach: how many cells out a conflict can lie (radius up to cell)
    kept = np.zeros(n, np.bool_)
    for i in range(n):  # candidates arrive in random order already
        ok = True
        for dx in range(-1, 2):
            if not ok:
                break
            for dy in range(-1, 2):
                if not ok:
                    break
                for dz in range(-1, 2):
                    key = ((ix[i, 0] + dx) * span + (ix[i, 1] + dy)) * span + (ix[i, 2] + dz)
                    p = np.searchsorted(ukeys, key)
                    if p >= ncell or ukeys[p] != key:
                        continue
                    for t in range(starts[p], starts[p + 1]):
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
                    if not ok:
                        break
        kept[i] = ok
    return np.flatnonzero(kept)


def eliminate(points, n_keep: int, r_max: float) -> np.ndarray:
    """Indices of the ``n_keep`` candidates that sample elimination keeps."""
    pts = np.ascontiguousarray(points, dtype=np.float64)
    if n_keep >= len(pts):
        return np.arange(len(pts))
    d_max = 2.0 * float(r_max)
    offs, nbr, dist = _neighbours(pts, d_max)
    return _eliminate_heap(len(pts), offs, nbr, dist, int(n_keep), d_max)


def dart_throw(points, radii, *, conflict: str = "min") -> np.ndarray:
    """Indices of the candidates kept by dart throwing in the given (random) order."""
    pts = np.ascontiguousarray(points, dtype=np.float64)
    r = np.ascontiguousarray(np.broadcast_to(np.asarray(radii, np.float64), (len(pts),)))
    return _dart(pts, r, conflict == "mean")
