"""A uniform-grid spatial hash for numba kernels (sub-layer split, Poisson sampling).

Points are binned into cubic cells; the cells are the distinct keys of a sort, so memory is
O(n) whatever the extent, and a cell is found by binary search. Neighbours closer than the cell
size lie in the 27 cells around a point's cell; the grid starts one cell below the minimum so
those cells never have negative coordinates. Kernels that visit every point's neighbourhood
(sample elimination, dart throwing over millions of candidates) renumber the points in cell
order and take :func:`column_ranges`: cells (x + dx, y + dy, z - 1 .. z + 1) have consecutive
keys, so the occupied ones among them are consecutive cells and their points one contiguous
run; a neighbourhood is 9 runs of memory, found once per cell, with no binary search.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["grid", "column_ranges"]


@njit(cache=True)
def _stable_argsort(keys):
    """``np.argsort(keys, kind="stable")`` of non-negative int64 keys by LSD radix sort, 11 bits a
    pass: numba's mergesort took 2.7 s for 4 M keys, three passes take a tenth of that."""
    n = keys.shape[0]
    order = np.arange(n)
    kmax = keys.max() if n else 0
    bits = 0
    while (kmax >> bits) > 0:
        bits += 1
    if bits == 0:
        return order
    cur_k, cur_o = keys.copy(), order
    nxt_k, nxt_o = np.empty_like(keys), np.empty_like(order)
    mask = (1 << 11) - 1
    count = np.empty(mask + 2, np.int64)
    for shift in range(0, bits, 11):
        count[:] = 0
        for i in range(n):
            count[((cur_k[i] >> shift) & mask) + 1] += 1
        for d in range(mask + 1):
            count[d + 1] += count[d]
        for i in range(n):
            d = (cur_k[i] >> shift) & mask
            p = count[d]
            count[d] = p + 1
            nxt_k[p], nxt_o[p] = cur_k[i], cur_o[i]
        cur_k, nxt_k = nxt_k, cur_k
        cur_o, nxt_o = nxt_o, cur_o
    return cur_o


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
    order = _stable_argsort(keys)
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
def column_ranges(span, ukeys, starts):
    """(n_cells, 9, 2) int32 (fewer than 2^31 points): for each cell of :func:`grid` and each (dx, dy) in {-1, 0, 1}^2, the
    half-open range of positions in the cell order (``order``) of the points in cells
    (x + dx, y + dy, z - 1 .. z + 1). Found by one merge per (dx, dy) rather than binary
    searches: ``ukeys[c] + offset`` grows with c, so a pointer only moves forward."""
    ncell = ukeys.shape[0]
    out = np.empty((ncell, 9, 2), np.int32)  # 72 bytes a cell: about one cache line
    m = 0
    for dx in range(-1, 2):
        for dy in range(-1, 2):
            off = (dx * span + dy) * span  # no wrap-around: grid() leaves a free cell on every side
            lo = 0
            hi = 0
            for c in range(ncell):
                q = ukeys[c] + off
                while lo < ncell and ukeys[lo] < q - 1:
                    lo += 1
                while hi < ncell and ukeys[hi] <= q + 1:
                    hi += 1
                out[c, m, 0] = starts[lo]
                out[c, m, 1] = starts[hi]
            m += 1
    return out
