"""A uniform-grid spatial hash for numba kernels (sub-layer split, Poisson sampling).

Points are binned into cubic cells; the cells are the distinct keys of a sort, so memory is
O(n) whatever the extent, and a cell is found by binary search. Neighbours closer than the cell
size lie in the 27 cells around a point's cell; the grid starts one cell below the minimum so
those cells never have negative coordinates.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["grid"]


@njit(cache=True)
def grid(points, cell):
    """(cell coordinates (n, 3), key span, point order by cell, distinct keys, CSR starts)."""
    n = points.shape[0]
    ix = np.empty((n, 3), np.int64)
    lo = np.empty(3)
    for k in range(3):
        lo[k] = points[:, k].min() - cell
    for i in range(n):
        for k in range(3):
            ix[i, k] = np.int64((points[i, k] - lo[k]) / cell)
    span = np.int64(ix.max() + 3)
    keys = (ix[:, 0] * span + ix[:, 1]) * span + ix[:, 2]
    order = np.argsort(keys, kind="mergesort")
    skeys = keys[order]
    ncell = 1
    for i in range(1, n):
        if skeys[i] != skeys[i - 1]:
            ncell += 1
    ukeys = np.empty(ncell, np.int64)
    starts = np.empty(ncell + 1, np.int64)
    c = 0
    ukeys[0] = skeys[0]
    starts[0] = 0
    for i in range(1, n):
        if skeys[i] != skeys[i - 1]:
            c += 1
            ukeys[c] = skeys[i]
            starts[c] = i
    starts[ncell] = n
    return ix, span, order, ukeys, starts
