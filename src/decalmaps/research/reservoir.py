"""The geological case study (paper Sec. 5.2): a corner-point reservoir grid as a surface.

Reads Eclipse binary output with the pure-Python ``resfo`` (an optional dependency: ``pip install
resfo``): the grid (GRIDHEAD, COORD, ZCORN, ACTNUM), static properties from INIT (PORO, PERMX,
PERMY, SATNUM) and a restart step (PRESSURE, SWAT). The surface is the boundary of the active
cells - every cell face whose neighbour is inactive or outside the grid - as quads (two
triangles each), with the cell's properties as cell data.

Flow model (the files store no velocities): per cell, the Darcy velocity of each phase
``v = -(k kr / mu) grad P`` in the layer's plane, with

* ``grad P`` from central differences of the pressure between the cell's active neighbours
  along the grid's i and j directions (one-sided at edges), projected on those directions;
* Corey relative permeabilities of exponent 2 on the normalised water saturation
  ``s = (S_w - S_wc) / (1 - S_wc - S_or)``, ``S_wc = S_or = 0.2``: ``kr_w = s^2``, ``kr_o = (1 - s)^2``;
* viscosities ``mu_w = 0.5 cP``, ``mu_o = 2 cP``, and ``k`` = PERMX along i, PERMY along j.

Units are the files' (metres, bar, mD); velocities are relative and used for direction, size
and opacity only.
"""

from __future__ import annotations

import numpy as np

from ..core.errors import DecalmapsError
from ..core.surface import Surface

__all__ = ["read_grid", "boundary_surface", "brugge"]

SWC, SOR, MU_W, MU_O = 0.2, 0.2, 0.5, 2.0


def _read(path) -> dict:
    try:
        import resfo
    except ImportError:
        raise DecalmapsError("reading Eclipse files needs resfo: pip install resfo") from None
    out = {}
    for kw, arr in resfo.read(str(path)):
        key = kw.strip() if isinstance(kw, str) else kw
        if key not in out:  # the first occurrence (restart files repeat some headers)
            out[key] = arr
    return out


def read_grid(egrid) -> dict:
    """Corner points of every cell, (nx, ny, nz, 8, 3) with corner = a + 2 b + 4 t (a: +i,
    b: +j, t: bottom), and ACTNUM (nx, ny, nz)."""
    g = _read(egrid)
    nx, ny, nz = (int(v) for v in g["GRIDHEAD"][1:4])
    coord = np.asarray(g["COORD"], np.float64).reshape(ny + 1, nx + 1, 6)
    zcorn = np.asarray(g["ZCORN"], np.float64).reshape(nz, 2, ny, 2, nx, 2)
    act = np.asarray(g["ACTNUM"]).reshape(nz, ny, nx).transpose(2, 1, 0) > 0
    corners = np.empty((nx, ny, nz, 8, 3))
    for t in (0, 1):
        for b in (0, 1):
            for a in (0, 1):
                z = zcorn[:, t, :, b, :, a].transpose(2, 1, 0)  # (nx, ny, nz)
                pil = coord[b : b + ny, a : a + nx].transpose(1, 0, 2)  # (nx, ny, 6): top and bottom points
                top, bot = pil[..., None, 0:3], pil[..., None, 3:6]
                dz = np.where(np.abs(bot[..., 2] - top[..., 2]) > 1e-12, bot[..., 2] - top[..., 2], 1.0)
                f = (z - top[..., 2]) / dz
                xy = top[..., :2] + f[..., None] * (bot[..., :2] - top[..., :2])
                corners[..., a + 2 * b + 4 * t, :2] = xy
                corners[..., a + 2 * b + 4 * t, 2] = z
    return {"dims": (nx, ny, nz), "corners": corners, "active": act}


# the six faces as corner indices, counter-clockwise seen from outside (z down in Eclipse:
# the right-hand rule is flipped when the surface is drawn with z up)
_FACES = {
    (-1, 0, 0): (0, 4, 6, 2),
    (1, 0, 0): (1, 3, 7, 5),
    (0, -1, 0): (0, 1, 5, 4),
    (0, 1, 0): (2, 6, 7, 3),
    (0, 0, -1): (0, 2, 3, 1),
    (0, 0, 1): (4, 5, 7, 6),
}


def boundary_surface(grid: dict, cell_values: dict, *, z_scale: float = 1.0) -> Surface:
    """The boundary of the active cells as a surface (z up, depths times ``z_scale``), each
    quad carrying its cell's values (``cell_values``: name -> (nx, ny, nz[, 3]) arrays)."""
    act, corners = grid["active"], grid["corners"]
    nx, ny, nz = grid["dims"]
    padded = np.zeros((nx + 2, ny + 2, nz + 2), bool)
    padded[1:-1, 1:-1, 1:-1] = act
    verts, quads, cells = [], [], []
    for (di, dj, dk), idx in _FACES.items():
        neighbour = padded[1 + di : 1 + di + nx, 1 + dj : 1 + dj + ny, 1 + dk : 1 + dk + nz]
        ii, jj, kk = np.nonzero(act & ~neighbour)
        c = corners[ii, jj, kk][:, list(idx)]  # (m, 4, 3)
        base = sum(len(v) for v in verts)
        verts.append(c.reshape(-1, 3))
        quads.append(base + np.arange(4 * len(ii)).reshape(-1, 4))
        cells.append(np.column_stack([ii, jj, kk]))
    if not quads:
        raise DecalmapsError("the grid has no active cells")
    v = np.concatenate(verts)
    v = np.column_stack([v[:, 0], v[:, 1], -v[:, 2] * z_scale])
    q = np.concatenate(quads)[:, ::-1]  # z flipped: reverse the winding to keep normals outward
    ijk = np.concatenate(cells)
    data = {name: vals[ijk[:, 0], ijk[:, 1], ijk[:, 2]] for name, vals in cell_values.items()}
    v = v - np.array([v[:, 0].mean(), v[:, 1].mean(), 0.0])  # centre the field (metres) for the camera
    return Surface(v, q, cell_data=data)


def _scatter(active, values):
    """Active-cell values (Eclipse order: i fastest, then j, then k) to an (nx, ny, nz) array,
    NaN where inactive."""
    nx, ny, nz = active.shape
    flat = np.full(nx * ny * nz, np.nan)
    flat[active.transpose(2, 1, 0).ravel()] = np.asarray(values, np.float64)
    return flat.reshape(nz, ny, nx).transpose(2, 1, 0)


def _gradient(field, centres, axis):
    """Projected gradient component of ``field`` along grid ``axis`` (central differences
    between active neighbours), as a 3-vector per cell."""
    fwd = np.roll(field, -1, axis=axis)
    bwd = np.roll(field, 1, axis=axis)
    cf = np.roll(centres, -1, axis=axis)
    cb = np.roll(centres, 1, axis=axis)
    n = field.shape[axis]
    idx = np.arange(n)
    shape = [1, 1, 1]
    shape[axis] = n
    edge_hi = (idx == n - 1).reshape(shape)
    edge_lo = (idx == 0).reshape(shape)
    fwd_ok = ~np.isnan(fwd) & ~edge_hi
    bwd_ok = ~np.isnan(bwd) & ~edge_lo
    f1 = np.where(fwd_ok, fwd, field)
    f0 = np.where(bwd_ok, bwd, field)
    c1 = np.where(fwd_ok[..., None], cf, centres)
    c0 = np.where(bwd_ok[..., None], cb, centres)
    d = c1 - c0
    dd = np.sum(d * d, axis=-1)
    g = np.where(dd > 0, (f1 - f0) / np.where(dd > 0, dd, 1.0), 0.0)
    return np.nan_to_num(g)[..., None] * d


def brugge(root, *, step: int = 10, z_scale: float = 5.0) -> Surface:
    """The Brugge field's active-cell boundary with ``rock`` (SATNUM), ``porosity``, ``permx``,
    ``swat``, ``pressure`` and the phase velocities ``oil`` and ``water`` (vectors) and their
    magnitudes ``oil_speed`` and ``water_speed``, per face."""
    from pathlib import Path

    root = Path(root)
    grid = read_grid(root / "BRUGGE_0000.EGRID")
    init = _read(root / "BRUGGE_0000.INIT")
    rst = _read(root / f"BRUGGE_0000.X{step:04d}")
    act = grid["active"]
    n_act = int(act.sum())
    for name, arr in (("PORO", init), ("PERMX", init), ("SATNUM", init), ("PRESSURE", rst), ("SWAT", rst)):
        if name not in arr or len(arr[name]) != n_act:
            raise DecalmapsError(f"{root}: {name} missing or not one value per active cell ({n_act})")
    poro = _scatter(act, init["PORO"])
    permx = _scatter(act, init["PERMX"])
    permy = _scatter(act, init["PERMY"])
    rock = _scatter(act, init["SATNUM"])
    pressure = _scatter(act, rst["PRESSURE"])
    swat = _scatter(act, rst["SWAT"])
    centres = grid["corners"].mean(axis=3)
    gx = _gradient(pressure, centres, 0)
    gy = _gradient(pressure, centres, 1)
    s = np.clip((np.nan_to_num(swat) - SWC) / (1 - SWC - SOR), 0.0, 1.0)
    mob_w, mob_o = s * s / MU_W, (1 - s) ** 2 / MU_O
    k_grad = np.nan_to_num(permx)[..., None] * gx + np.nan_to_num(permy)[..., None] * gy
    water, oil = -mob_w[..., None] * k_grad, -mob_o[..., None] * k_grad
    # z up on the surface
    water[..., 2] *= -z_scale
    oil[..., 2] *= -z_scale
    values = {
        "rock": np.nan_to_num(rock).astype(np.int32),
        "porosity": np.nan_to_num(poro),
        "permx": np.nan_to_num(permx),
        "swat": np.nan_to_num(swat),
        "pressure": np.nan_to_num(pressure),
        "oil": oil,
        "water": water,
        "oil_speed": np.linalg.norm(oil, axis=-1),
        "water_speed": np.linalg.norm(water, axis=-1),
    }
    return boundary_surface(grid, values, z_scale=z_scale)
