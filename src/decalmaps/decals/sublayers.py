"""Algorithm 1 of the paper: split decal spheres into sub-layers of non-intersecting spheres.

Algorithm 1 repeatedly takes the first remaining sphere and, scanning the rest in index order,
adds every sphere that intersects none already taken. That is exactly first-fit graph colouring
in index order: sphere i gets the smallest sub-layer not used by an earlier sphere it
intersects (proof: both put sphere i in sub-layer k iff it is in none of 1..k-1 and no earlier
sphere of sub-layer k intersects it). First-fit needs only the earlier neighbours of each
sphere, which a uniform grid (spatial hash) finds in the cells around it: O(n) for bounded density instead of the O(n^2) tests of the
literal algorithm. The kernel is compiled with numba because it is inherently sequential.

Intersection criteria (``criterion``):

* ``"overlap"`` (default): spheres i, j intersect iff ``|c_i - c_j| < R_i + R_j`` (the true one).
* ``"paper"``: iff ``|c_i - c_j| < (R_i + R_j) / 2`` (``< R`` for equal radii), the test that
  reproduces the paper's Table 1 counts; spheres of one sub-layer may then overlap (by up to R),
  and decals in such an overlap are lost to one another in the sub-layer pipeline.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..core.errors import DecalmapsError
from .spatial_hash import grid

__all__ = ["split", "split_reference", "CRITERIA"]

CRITERIA = {"overlap": 1.0, "paper": 0.5}


@njit(cache=True)
def _first_fit(points, radii, factor, cell):
    n = points.shape[0]
    ix, span, order, ukeys, starts = grid(points, cell)
    ncell = ukeys.shape[0]
    # coordinates in cell order, so the inner loop reads memory sequentially
    sp = np.empty((n, 4))
    for t in range(n):
        j = order[t]
        sp[t, 0], sp[t, 1], sp[t, 2], sp[t, 3] = points[j, 0], points[j, 1], points[j, 2], radii[j]
    inv = np.empty(n, np.int64)
    for t in range(n):
        inv[order[t]] = t
    label_s = np.full(n, -1, np.int64)  # labels in cell order
    stamp = np.full(n + 1, -1, np.int64)  # stamp[k] == i: sub-layer k used by a neighbour of i
    for i in range(n):
        xi, yi, zi, ri = points[i, 0], points[i, 1], points[i, 2], radii[i]
        for dx in range(-1, 2):
            for dy in range(-1, 2):
                for dz in range(-1, 2):
                    key = ((ix[i, 0] + dx) * span + (ix[i, 1] + dy)) * span + (ix[i, 2] + dz)
                    pos = np.searchsorted(ukeys, key)
                    if pos >= ncell or ukeys[pos] != key:
                        continue
                    for t in range(starts[pos], starts[pos + 1]):
                        j = order[t]
                        if j >= i:
                            break  # later spheres are not labelled yet
                        lim = factor * (ri + sp[t, 3])
                        ddx = sp[t, 0] - xi
                        ddy = sp[t, 1] - yi
                        ddz = sp[t, 2] - zi
                        if ddx * ddx + ddy * ddy + ddz * ddz < lim * lim:
                            stamp[label_s[t]] = i
        k = 0
        while stamp[k] == i:
            k += 1
        label_s[inv[i]] = k
    return label_s[inv]


def _check(points, radius, criterion):
    if criterion not in CRITERIA:
        raise DecalmapsError(f"criterion must be one of {tuple(CRITERIA)}, got {criterion!r}")
    pts = np.ascontiguousarray(points, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise DecalmapsError(f"centres must have shape (n, 3), got {pts.shape}")
    if not np.isfinite(pts).all():
        raise DecalmapsError("centres contain NaN or inf")
    r = np.ascontiguousarray(np.broadcast_to(np.asarray(radius, dtype=np.float64), (len(pts),)))
    if not np.isfinite(r).all() or (r <= 0).any():
        raise DecalmapsError("radius must be finite and > 0")
    return pts, r


def split(points, radius, *, criterion: str = "overlap") -> np.ndarray:
    """Sub-layer label (0-based) of each sphere, identical to the paper's Algorithm 1.

    Parameters
    ----------
    points : (n, 3) array
        Sphere centres in index order (the order Algorithm 1 scans).
    radius : float or (n,) array
    criterion : {"overlap", "paper"}

    Examples
    --------
    >>> split([[0, 0, 0], [0.5, 0, 0], [3, 0, 0]], 0.5).tolist()
    [0, 1, 0]
    """
    pts, r = _check(points, radius, criterion)
    if len(pts) == 0:
        return np.zeros(0, np.int64)
    factor = CRITERIA[criterion]
    # cells of the largest intersection distance, searched one cell out (finer cells with a
    # wider reach were measured slower: more cell look-ups outweigh fewer candidates)
    cell = max(2.0 * factor * float(r.max()), 1e-300)
    return _first_fit(pts, r, factor, cell)


def split_reference(points, radius, *, criterion: str = "overlap") -> np.ndarray:
    """A literal O(n^2) transcription of Algorithm 1, for testing :func:`split`."""
    pts, r = _check(points, radius, criterion)
    factor = CRITERIA[criterion]
    remaining = list(range(len(pts)))
    label = np.full(len(pts), -1, np.int64)
    i = -1
    while remaining:
        i += 1
        layer = [remaining.pop(0)]
        rest = []
        for s in remaining:
            hit = any(np.linalg.norm(pts[s] - pts[t]) < factor * (r[s] + r[t]) for t in layer)
            (rest if hit else layer).append(s)
        remaining = rest
        label[layer] = i
    return label
