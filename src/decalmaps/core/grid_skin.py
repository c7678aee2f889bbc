"""The closed skin of a corner-point grid: the faces of the shown cells that nothing covers.

A face between two shown cells is hidden only where the neighbour across it really touches it.
In a corner-point grid two columns share the pillars of their common face, but across a fault
their cells slide along those pillars, so a cell's side face is covered by parts of several
neighbours, or by none. Each shared pillar face is therefore worked in its own plane, in
coordinates (s, depth) with s = 0 on the first pillar and 1 on the second: there every cell side
is a trapezoid bounded by s = 0, s = 1 and two straight lines (its top and bottom edges). The
pillar face is cut into vertical slabs at every s where two of these lines cross; inside a slab
the lines keep their order, so the part of a cell's side not covered by the shown cells across is
a set of trapezoids bounded by two of the lines, found by subtracting intervals at the slab's
middle. These pieces are the fault walls. Pillar faces whose two sides agree (no fault) take the
fast path: a face is shown whole when the cell across is hidden, else not at all.

Every triangle keeps the cell it belongs to (the Eclipse index, i fastest, then j, then k), so
cell data map exactly, and which of the cell's faces it lies on, so that it can be wound to
point out of its cell.
"""

from __future__ import annotations

import numpy as np

__all__ = ["skin_triangles", "FACE_CORNERS"]

#: the corners of each face as a cycle (corner = a + 2 b + 4 t: a along +i, b along +j, t = 1 at
#: the bottom), keyed by the axis (0 i, 1 j, 2 k) and side (0 low, 1 high)
FACE_CORNERS = {
    (0, 0): (0, 2, 6, 4),
    (0, 1): (1, 3, 7, 5),
    (1, 0): (0, 1, 5, 4),
    (1, 1): (2, 3, 7, 6),
    (2, 0): (0, 1, 3, 2),
    (2, 1): (4, 5, 7, 6),
}

# the side of a column pair's shared pillar face, per axis: corner ids of (P0 top, P1 top, P0
# bottom, P1 bottom) on the low column (A, its high side) and on the high column (B, its low
# side); the order of the depth lines, not a cycle (FACE_CORNERS holds the cycles)
_SHARED = {0: ((1, 3, 5, 7), (0, 2, 4, 6)), 1: ((2, 3, 6, 7), (0, 1, 4, 5))}


def _quad_tris(q):
    """(m, 4, 3) quads -> (2m, 3, 3) triangles, the two halves of a quad adjacent."""
    t = np.stack([q[:, [0, 1, 2]], q[:, [0, 2, 3]]], axis=1)
    return t.reshape(-1, 3, 3)


class _Collector:
    def __init__(self):
        self.tris, self.cells, self.axes, self.sides, self.fault, self.half = [], [], [], [], [], []

    def add(self, quads, cells, axis, side, fault):
        if len(quads):
            self.add_triangles(
                _quad_tris(np.asarray(quads, np.float64)), np.repeat(np.asarray(cells, np.int64), 2), axis, side, fault
            )

    def add_triangles(self, tris, cells, axis, side, fault, half=None):
        n = len(tris)
        self.tris.append(np.asarray(tris, np.float64).reshape(n, 3, 3))
        self.cells.append(np.asarray(cells, np.int64))
        self.axes.append(np.full(n, axis, np.int8))
        self.sides.append(np.full(n, side, np.int8))
        self.fault.append(np.full(n, fault, bool))
        self.half.append(np.arange(n, dtype=np.int8) % 2 if half is None else np.asarray(half, np.int8))


def _flat(i, j, k, dims):
    nx, ny, _ = dims
    return i + nx * (j + ny * k)


def skin_triangles(corners: np.ndarray, shown: np.ndarray, *, tol: float | None = None) -> dict:
    """Triangles of the closed skin of the ``shown`` cells of a corner-point grid.

    Parameters
    ----------
    corners : (nx, ny, nz, 8, 3) array
        Cell corners (x, y, depth), corner = a + 2 b + 4 t.
    shown : (nx, ny, nz) bool array
        The cells the skin encloses (active, and inside any cut-away selection).
    tol : float, optional
        Depth differences up to ``tol`` count as equal (default: 1e-7 of the grid's extent).

    Returns
    -------
    dict with ``triangles`` (m, 3, 3) in the corners' coordinates, not yet oriented; ``cells``
    (m,) Eclipse cell index; ``axis`` (m,) 0 / 1 / 2 for i / j / k faces and ``side`` (m,) 0 / 1
    for the cell's low / high face along it; ``fault`` (m,) True on the pieces of faulted
    pillar faces.
    """
    corners = np.asarray(corners, np.float64)
    dims = shown.shape
    nx, ny, nz = dims
    if tol is None:
        tol = 1e-7 * max(float(np.ptp(corners.reshape(-1, 3), axis=0).max()), 1.0)
    out = _Collector()
    pad = np.zeros((nx + 2, ny + 2, nz + 2), bool)
    pad[1:-1, 1:-1, 1:-1] = shown
    faulted = {}
    for axis in (0, 1):
        _side_faces(corners, shown, axis, tol, out, faulted)
    # k faces: a column's cells stack on shared corners, so a k face is covered exactly when the
    # cell above (below) is shown
    for side, dk in ((0, -1), (1, 1)):
        ii, jj, kk = np.nonzero(shown & ~pad[1:-1, 1:-1, 1 + dk : 1 + dk + nz])
        _k_faces(corners, ii, jj, kk, side, faulted, out)
    if not out.tris:
        empty = np.zeros(0, np.int8)
        return {
            "triangles": np.zeros((0, 3, 3)),
            "cells": np.zeros(0, np.int64),
            "axis": empty,
            "side": empty,
            "fault": empty.astype(bool),
            "half": empty,
        }
    return {
        "triangles": np.concatenate(out.tris),
        "cells": np.concatenate(out.cells),
        "axis": np.concatenate(out.axes),
        "side": np.concatenate(out.sides),
        "fault": np.concatenate(out.fault),
        "half": np.concatenate(out.half),
    }


#: the edges of a k face's corner cycle (FACE_CORNERS[(2, side)]) as (axis of the pillar face it
#: lies on, column offset of the low column of that face, whether the cycle runs along +s)
_K_EDGES = {
    (0, 1): (1, (0, -1), True),  # b = 0: the j-low face, s along +a
    (1, 3): (0, (0, 0), True),  # a = 1: the i-high face, s along +b
    (3, 2): (1, (0, 0), False),  # b = 1: the j-high face, run from a = 1 to a = 0
    (2, 0): (0, (-1, 0), False),  # a = 0: the i-low face, run from b = 1 to b = 0
}


def _k_faces(corners, ii, jj, kk, side, faulted, out):
    """Top (side 0) or bottom (side 1) faces of cells ``ii, jj, kk``. An edge on a faulted
    pillar face takes the walls' vertices along it: the walls are laid out on the ruled surface
    between two pillars, where a cell's edge is curved when the pillars are not parallel, so the
    face follows the same points and the skin closes exactly (no sliver between face and wall)."""
    dims = corners.shape[:3]
    cycle = FACE_CORNERS[(2, side)]
    quads = corners[ii, jj, kk][:, list(cycle)]
    cells = _flat(ii, jj, kk, dims)
    refined = np.zeros(len(ii), bool)
    if faulted:
        for n, (i, j) in enumerate(zip(ii, jj)):
            refined[n] = any(_edge_key(i, j, a, b, side) in faulted for a, b in _pairs(cycle))
    out.add(quads[~refined], cells[~refined], 2, side, False)
    for n in np.flatnonzero(refined):
        i, j, k = int(ii[n]), int(jj[n]), int(kk[n])
        ring = []
        for c0, c1 in _pairs(cycle):
            ring.append(corners[i, j, k, c0])
            ring += _edge_points(corners, i, j, k, c0, c1, side, faulted)
        counts = [len(_edge_points(corners, i, j, k, a, b, side, faulted)) for a, b in _pairs(cycle)]
        _fan_halves(np.array(ring), counts, out, cells[n], side)


def _pairs(cycle):
    return list(zip(cycle, cycle[1:] + cycle[:1]))


def _edge_key(i, j, c0, c1, side):
    """The faulted-face key of the edge c0 -> c1 of a k face of column (i, j), or None."""
    t = 4 * side
    axis, (di, dj), _ = _K_EDGES[(c0 - t, c1 - t)]
    return (axis, i + di, j + dj)


def _edge_points(corners, i, j, k, c0, c1, side, faulted) -> list:
    """Points inside the edge c0 -> c1 where the walls of its pillar face have vertices: on the
    ruled surface, at every break of the face's slabs, in the cycle's direction."""
    t = 4 * side
    axis, _, forward = _K_EDGES[(c0 - t, c1 - t)]
    entry = faulted.get(_edge_key(i, j, c0, c1, side))
    if entry is None:
        return []
    pillars, breaks = entry
    inner = breaks[(breaks > 1e-12) & (breaks < 1 - 1e-12)]
    if not len(inner):
        return []
    z0, z1 = (corners[i, j, k, c][2] for c in ((c0, c1) if forward else (c1, c0)))  # at s = 0 and s = 1
    pts = [
        (1 - s) * _on_pillar(pillars[0], z0 + s * (z1 - z0)) + s * _on_pillar(pillars[1], z0 + s * (z1 - z0))
        for s in inner
    ]
    return pts if forward else pts[::-1]


def _fan_halves(ring, counts, out, cell, side):
    """A k face whose edges carry extra points (``counts`` per edge of its cycle) as the two
    triangles of the plain quad, corners 0-1-2 and 0-2-3 of the cycle, each cut into a fan from
    its centroid so that every boundary point is a vertex and the diagonal 0-2 stays."""
    starts = np.concatenate([[0], np.cumsum(np.array(counts) + 1)])  # ring index of each corner
    c2 = int(starts[2])
    loops = (
        np.concatenate([ring[: c2 + 1], ring[:1]]),  # c0 .. c1 .. c2, back along the diagonal
        np.concatenate([ring[c2:], ring[:1], ring[c2 : c2 + 1]]),  # c2 .. c3 .. c0, back to c2
    )
    tris, half = [], []
    for h, (loop, corner_ids) in enumerate(zip(loops, ((0, 1, 2), (0, 2, 3)))):
        m = ring[[int(starts[c]) for c in corner_ids]].mean(axis=0)
        for p, q in zip(loop[:-1], loop[1:]):
            tris.append([m, p, q])
            half.append(h)
    out.add_triangles(np.array(tris), np.full(len(tris), cell, np.int64), 2, side, False, half)


def _side_faces(corners, shown, axis, tol, out, faulted):
    """The i (axis 0) or j (axis 1) sides: whole faces where the pillar face conforms, the
    slab decomposition where it is faulted; ``faulted`` gets (pillar lines, slab breaks) of each
    faulted pillar face, keyed (axis, low column's i, j), for the k faces that meet it."""
    dims = shown.shape
    n = dims[axis]
    lo_sl = [slice(None)] * 3
    hi_sl = [slice(None)] * 3
    lo_sl[axis], hi_sl[axis] = slice(0, n - 1), slice(1, n)
    lo_sl, hi_sl = tuple(lo_sl), tuple(hi_sl)
    # the grid's outer sides: whole faces of shown cells
    for side, index in ((0, 0), (1, n - 1)):
        ii, jj, kk = np.nonzero(_edge(dims, axis, index) & shown)
        out.add(corners[ii, jj, kk][:, list(FACE_CORNERS[(axis, side)])], _flat(ii, jj, kk, dims), axis, side, False)
    if n < 2:
        return
    ca, cb = _SHARED[axis]
    a = corners[lo_sl][..., list(ca), :]  # (.., nz, 4, 3): the low column's high side
    b = corners[hi_sl][..., list(cb), :]
    conform = np.all(np.abs(a - b) <= tol, axis=(2, 3, 4))  # per column pair
    sa, sb = shown[lo_sl], shown[hi_sl]
    offset = np.zeros(3, np.int64)
    offset[axis] = 1
    for mine, other, shift, side in ((sa, sb, 0, 1), (sb, sa, 1, 0)):
        ii, jj, kk = np.nonzero(mine & ~other & conform[..., None])
        ii, jj, kk = ii + shift * offset[0], jj + shift * offset[1], kk + shift * offset[2]
        out.add(corners[ii, jj, kk][:, list(FACE_CORNERS[(axis, side)])], _flat(ii, jj, kk, dims), axis, side, False)
    # faulted pillar faces: the slab decomposition, column pair by column pair
    for p, q in zip(*np.nonzero(~conform & (sa.any(axis=2) | sb.any(axis=2)))):
        lo = [p, q]
        hi = [p, q]
        hi[axis] += 1
        ca_xyz = corners[lo[0], lo[1]][:, list(ca), :]  # (nz, 4, 3)
        cb_xyz = corners[hi[0], hi[1]][:, list(cb), :]
        pillars = _pillar_lines(ca_xyz[sa[p, q]], cb_xyz[sb[p, q]])
        faulted[(axis, int(p), int(q))] = (
            pillars,
            slab_breaks(ca_xyz[..., 2], cb_xyz[..., 2], sa[p, q], sb[p, q], tol),
        )
        for side_cells, side, s_mine, s_other, z_mine, z_other in (
            (lo, 1, sa[p, q], sb[p, q], ca_xyz[..., 2], cb_xyz[..., 2]),
            (hi, 0, sb[p, q], sa[p, q], cb_xyz[..., 2], ca_xyz[..., 2]),
        ):
            pieces = wall_pieces(z_mine, z_other, s_mine, s_other, tol)
            if not pieces:
                continue
            ks = np.array([pc[0] for pc in pieces])
            quads = np.array([_to_xyz(pillars, pc[1:]) for pc in pieces])
            out.add(quads, _flat(side_cells[0], side_cells[1], ks, dims), axis, side, True)


def _edge(dims, axis, index):
    m = np.zeros(dims, bool)
    sel = [slice(None)] * 3
    sel[axis] = index
    m[tuple(sel)] = True
    return m


def _pillar_lines(a_xyz, b_xyz):
    """The two pillars of a shared face as (top point, bottom point), from the shown cells'
    corners on them (a hidden cell's corners may be anything)."""
    lines = []
    for col in (0, 1):
        pts = np.concatenate([a_xyz[:, [col, col + 2]].reshape(-1, 3), b_xyz[:, [col, col + 2]].reshape(-1, 3)])
        lines.append((pts[np.argmin(pts[:, 2])], pts[np.argmax(pts[:, 2])]))
    return lines


def _on_pillar(line, z):
    top, bot = line
    dz = bot[2] - top[2]
    f = (z - top[2]) / dz if dz > 0 else 0.0
    return np.array([top[0] + f * (bot[0] - top[0]), top[1] + f * (bot[1] - top[1]), z])


def _to_xyz(pillars, piece):
    """A slab piece (s_l, s_r, lower line, upper line) as a quad in the pillars' coordinates."""
    s_l, s_r, (lu, lv), (hu, hv) = piece
    pts = []
    for s, (u, v) in ((s_l, (lu, lv)), (s_r, (lu, lv)), (s_r, (hu, hv)), (s_l, (hu, hv))):
        z = u + s * (v - u)
        pts.append((1 - s) * _on_pillar(pillars[0], z) + s * _on_pillar(pillars[1], z))
    return pts


def wall_pieces(z_mine, z_other, shown_mine, shown_other, tol):
    """The parts of one column's side faces that the other column's shown cells leave bare.

    ``z_mine`` / ``z_other``: (nz, 4) depths of each cell's side corners (P0 top, P1 top, P0
    bottom, P1 bottom) on the shared pillars. Returns ``(k, s_l, s_r, lower, upper)`` pieces:
    cell ``k`` of this column is bare between s_l and s_r from the line ``lower`` to the line
    ``upper`` (each a pair of depths at s = 0 and s = 1).

    >>> z = np.array([[0.0, 0.0, 1.0, 1.0]])
    >>> [(k, l, u) for k, _, _, l, u in wall_pieces(z, z + 0.5, [True], [True], 1e-9)]
    [(0, (0.0, 0.0), (0.5, 0.5))]
    """
    z_mine, z_other = np.asarray(z_mine, np.float64), np.asarray(z_other, np.float64)
    mine = np.flatnonzero(shown_mine)
    if not len(mine):
        return []
    other = np.flatnonzero(shown_other)
    U, V = _lines(z_mine, z_other, shown_mine, shown_other)
    breaks = _breaks(U, V, tol)
    m = len(U) // 2
    top_m, bot_m = np.arange(len(mine)), m + np.arange(len(mine))
    top_o, bot_o = len(mine) + np.arange(len(other)), m + len(mine) + np.arange(len(other))
    pieces = []
    for s_l, s_r in zip(breaks[:-1], breaks[1:]):
        sm = 0.5 * (s_l + s_r)
        val = U + sm * (V - U)
        blocks = _union([(val[a], val[b], a, b) for a, b in zip(top_o, bot_o)], tol)
        for k, lo_id, hi_id in zip(mine, top_m, bot_m):
            if val[hi_id] - val[lo_id] <= tol:
                continue
            for lower, upper in _subtract(val, lo_id, hi_id, blocks, tol):
                pieces.append(
                    (
                        int(k),
                        float(s_l),
                        float(s_r),
                        (float(U[lower]), float(V[lower])),
                        (float(U[upper]), float(V[upper])),
                    )
                )
    return pieces


def _lines(z_a, z_b, shown_a, shown_b):
    """The top and bottom lines of the shown cells of both columns, as depths at s = 0 (U) and
    s = 1 (V): the tops of both columns' shown cells, then their bottoms; hidden cells play no
    part (their corners may be anything)."""
    zs = np.concatenate(
        [np.asarray(z_a, np.float64)[np.flatnonzero(shown_a)], np.asarray(z_b, np.float64)[np.flatnonzero(shown_b)]]
    )
    return np.concatenate([zs[:, 0], zs[:, 2]]), np.concatenate([zs[:, 1], zs[:, 3]])


def _breaks(U, V, tol) -> np.ndarray:
    """0, 1 and every s in between where two of the lines cross: the slabs' edges."""
    du, dv = U[:, None] - U[None, :], V[:, None] - V[None, :]
    cross = (du * dv < 0) & (np.abs(du - dv) > tol)
    with np.errstate(divide="ignore", invalid="ignore"):
        s = du[cross] / (du[cross] - dv[cross])
    return np.unique(np.concatenate([[0.0, 1.0], s[(s > 1e-12) & (s < 1 - 1e-12)]]))


def slab_breaks(z_a, z_b, shown_a, shown_b, tol) -> np.ndarray:
    """The slab edges (s in 0..1) of a faulted pillar face between two columns, the same from
    either side: where the wall pieces of both columns have their vertical edges."""
    return _breaks(*_lines(z_a, z_b, shown_a, shown_b), tol)


def _union(intervals, tol):
    """Merge (lo, hi, lo_line, hi_line) intervals that overlap or touch; sorted by depth."""
    merged = []
    for lo, hi, lo_id, hi_id in sorted(i for i in intervals if i[1] - i[0] > tol):
        if merged and lo <= merged[-1][1] + tol:
            if hi > merged[-1][1]:
                merged[-1] = (merged[-1][0], hi, merged[-1][2], hi_id)
        else:
            merged.append((lo, hi, lo_id, hi_id))
    return merged


def _subtract(val, lo_id, hi_id, blocks, tol):
    """The parts of [lo_id, hi_id] (lines, valued at the slab's middle) outside the blocks, as
    (lower line, upper line) pairs."""
    out, cur = [], lo_id
    for lo, hi, b_lo, b_hi in blocks:
        if hi <= val[cur] + tol:
            continue
        if lo >= val[hi_id] - tol:
            break
        if lo > val[cur] + tol:
            out.append((cur, b_lo))
        if hi >= val[hi_id] - tol:
            return out
        cur = b_hi
    if val[hi_id] > val[cur] + tol:
        out.append((cur, hi_id))
    return out
