"""The geological case study (paper Sec. 5.2): the Brugge field's skin and its flow.

The grid and its properties come through :func:`decalmaps.core.grid_io.read_grid` (xtgeo and
resfo): the corner-point geometry, the INIT's PORO, PERMX, PERMY and SATNUM, and every restart
step's PRESSURE and SWAT. The surface is the grid's closed skin (:class:`~decalmaps.core.grid.GridSkin`:
the outer faces of the active cells and the fault walls), each triangle carrying its cell's
values.

Flow model (the files store no velocities): per cell, the Darcy velocity of each phase
``v = -(k kr / mu) grad P`` in the layer's plane, with

* ``grad P`` from central differences of the pressure between the cell's active neighbours
  along the grid's i and j directions (one-sided at edges), projected on those directions;
* Corey relative permeabilities of exponent 2 on the normalised water saturation
  ``s = (S_w - S_wc) / (1 - S_wc - S_or)``, ``S_wc = S_or = 0.2``: ``kr_w = s^2``, ``kr_o = (1 - s)^2``;
* viscosities ``mu_w = 0.5 cP``, ``mu_o = 2 cP``, and ``k`` = PERMX along i, PERMY along j.

Units are the files' (Brugge: feet, psia, mD); velocities are relative and used for direction,
size and opacity only.
"""

from __future__ import annotations

import numpy as np

from ..core.errors import DecalmapsError
from ..core.grid_io import read_grid
from ..core.surface import Surface

__all__ = ["brugge"]

SWC, SOR, MU_W, MU_O = 0.2, 0.2, 0.5, 2.0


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


def brugge(root, *, step: int = 10, z_scale: float = 5.0, grid=None) -> Surface:
    """The Brugge field's closed skin with ``rock`` (SATNUM), ``porosity``, ``permx``, ``swat``,
    ``pressure``, the phase velocities ``oil`` and ``water`` (vectors) and their magnitudes
    ``oil_speed`` and ``water_speed`` per face, besides every property of the files; and
    ``quad_half`` (0 or 1: which triangle of its face piece a triangle is). ``grid``: the
    :class:`~decalmaps.core.grid.ReservoirGrid` already read (for many steps)."""
    from pathlib import Path

    if grid is None:
        grid = read_grid(Path(root) / "BRUGGE_0000.EGRID")
    missing = [n for n in ("PORO", "PERMX", "PERMY", "SATNUM", "PRESSURE", "SWAT") if n not in grid.names]
    if missing:
        raise DecalmapsError(f"{grid.source}: {', '.join(missing)} missing (the INIT and restart files beside it?)")
    poro, permx, permy = grid.values("PORO"), grid.values("PERMX"), grid.values("PERMY")
    pressure, swat = grid.values("PRESSURE", step), grid.values("SWAT", step)
    centres = grid.centres()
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
        "rock": np.nan_to_num(grid.values("SATNUM")).astype(np.int32),
        "porosity": np.nan_to_num(poro),
        "permx": np.nan_to_num(permx),
        "swat": np.nan_to_num(swat),
        "pressure": np.nan_to_num(pressure),
        "oil": oil,
        "water": water,
        "oil_speed": np.linalg.norm(oil, axis=-1),
        "water_speed": np.linalg.norm(water, axis=-1),
    }
    skin = grid.skin(z_scale=z_scale, step=step)
    data = {name: skin.cell_values(v) for name, v in values.items()}
    data["quad_half"] = skin.half
    return skin.surface.with_data(cell_data=data)
