"""A uniform-grid spatial hash for numba kernels (sub-layer split, Poisson sampling).

Points are binned into cubic cells; the cells are the distinct keys of a sort, so memory is
O(n) whatever the extent, and a cell is found by binary search. Neighbours closer than the cell
size lie in the 27 cells around a point's cell; the grid starts one cell below the minimum so
those cells never have negative coordinates. :func:`neighbour_cells` looks those 27 up once per
cell instead of once per query: kernels that visit every point's neighbourhood (sample
elimination, dart throwing over millions of candidates) then do no binary search at all.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["grid", "neighbour_cells"]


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


@njit(cache=True)
def neighbour_cells(ix, span, order, ukeys, starts):
    """(cell of each point (n,), the occupied cells among each cell's 27 (n_cells, 27), -1 padded
    at the end) for the grid of :func:`grid`."""
    n, ncell = ix.shape[0], ukeys.shape[0]
    cell_of = np.empty(n, np.int64)
    nb = np.full((ncell, 27), -1, np.int32)  # cells are fewer than points, and those fit in memory
    for c in range(ncell):
        for t in range(starts[c], starts[c + 1]):
            cell_of[order[t]] = c
        i = order[starts[c]]  # any point of the cell gives the cell's coordinates
        m = 0
        for dx in range(-1, 2):
            for dy in range(-1, 2):
                for dz in range(-1, 2):
                    key = ((ix[i, 0] + dx) * span + (ix[i, 1] + dy)) * span + (ix[i, 2] + dz)
                    p = np.searchsorted(ukeys, key)
                    if p < ncell and ukeys[p] == key:
                        nb[c, m] = p
                        m += 1
    return cell_of, nb
