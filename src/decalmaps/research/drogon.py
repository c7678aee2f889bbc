"""Drogon, Equinor's synthetic field, as a reservoir engineer would show it: the grid's zones
(named), a cut-away that opens the block in front of the wells, the top of the Therys zone as a
horizon inside the cut (coloured by depth), the four wells as tubes coloured by permeability
(KLOGH, log scale) over their logged interval and named on the top of the grid, the F5 fault
face and the field outline draped on the top reservoir. Depth is exaggerated 6x.

The files come through :mod:`.datasets` (``reservoir/drogon/...``); the camera is set here
explicitly (from the south-east, above the cut), not fitted.
"""

from __future__ import annotations

import numpy as np

from ..core.grid_io import read_grid
from ..core.well_io import read_well, well_cells
from ..scene.camera import Camera
from ..scene.layers import ColormapLayer
from ..scene.scene import Lighting, Scene
from ..scene.subsurface import fault_part, grid_code_names, horizon_part, polygon_parts, well_label_layer, well_parts
from .datasets import data_path

__all__ = ["drogon_scene", "DROGON_WELLS", "CREDIT"]

CREDIT = "Drogon: Equinor (synthetic field), via the xtgeo test data"
DROGON_WELLS = ("55_33-1", "55_33-A-1", "55_33-A-2", "55_33-A-3")
#: the block cut away (1-based, inclusive): the south-east of the field, where the wells stand
CUT = {"i_range": (30, 46), "j_range": (1, 36)}


def _file(name):
    return data_path(f"reservoir/drogon/{name}")


def drogon_scene(
    *,
    z_scale: float = 5.0,
    log: str = "KLOGH",
    distance: float = 6500.0,
    elevation: float = 28.0,
    label_size: float = 180.0,
) -> Scene:
    """The Drogon scene (see the module docstring); ``log``: the well log the tubes show;
    ``distance`` (world units) and ``elevation`` (degrees) place the camera."""
    grid = read_grid(_file("simgrid_with_region_zone_attr.roff"))
    names = grid_code_names(grid, _file("simgrid_with_region_zone_attr.roff"))
    skin = grid.skin(z_scale=z_scale, cut=True, **CUT)
    zone = skin.cell_values(grid.values("Zone"))
    labels = np.array([names.get("Zone", {}).get(int(z), str(int(z))) for z in zone], dtype=object)
    surf = skin.surface.with_data(cell_data={"zone": labels})
    top = float(-surf.vertices[:, 2].max() / z_scale)  # the grid's shallowest depth
    parts = []
    for w in DROGON_WELLS:
        parts += well_parts(
            _file(f"{w}.rmswell"),
            log=log,
            norm="log" if log.upper().startswith("K") else "linear",
            cmap="plasma",
            clim=(0.1, 3000.0) if log.upper().startswith("K") else None,
            z_scale=z_scale,
            radius=30.0,
            sides=12,
            top=top - 40.0,
        )
    # the horizon over the columns cut away: their outline on the map
    (i0, i1), (j0, j1) = ((a - 1, b - 1) for a, b in (CUT["i_range"], CUT["j_range"]))
    c = grid.corners
    outline = np.array([c[i0, j0, 0, 0, :2], c[i1, j0, 0, 1, :2], c[i1, j1, 0, 3, :2], c[i0, j1, 0, 2, :2]])
    floor = horizon_part(_file("04_basevolantis.gri"), z_scale=z_scale, cmap="Greys", inside=outline)
    parts.append(floor)
    parts.append(fault_part(_file("F5.ts"), z_scale=z_scale, color="#b71c1c"))
    parts += polygon_parts(
        _file("drogon_boundary.pol"), z_scale=z_scale, radius=14.0, color="#1a1a1a", horizon=_file("01_topvolantis.gri")
    )
    # names on the top of the grid, or for wells standing in the cut on its floor (the horizon)
    files = {w: _file(f"{w}.rmswell") for w in DROGON_WELLS}
    (ci0, ci1), (cj0, cj1) = CUT["i_range"], CUT["j_range"]
    in_cut = {}
    for w, f in files.items():
        first = well_cells(grid, read_well(f))  # the column the well enters the grid in
        in_cut[w] = bool(len(first["I"])) and ci0 <= first["I"][0] <= ci1 and cj0 <= first["J"][0] <= cj1
    label_kw = dict(z_scale=z_scale, size=label_size, offset=(-120.0, 160.0), zoom=None, color="black")
    on_top = [f for w, f in files.items() if not in_cut[w]]
    on_floor = [f for w, f in files.items() if in_cut[w]]
    layers = [ColormapLayer("zone", cmap="Pastel2")]
    if on_top:
        layers.append(well_label_layer(on_top, surf, **label_kw))
    if on_floor:
        floor.layers.append(well_label_layer(on_floor, floor.surface, depth=None, **label_kw))
    # look into the cut from its open corner (high I, low J: north-east), from above
    i_hat = c[i1, j0, 0, 1] - c[i0, j0, 0, 0]
    j_hat = c[i0, j1, 0, 2] - c[i0, j0, 0, 0]
    i_hat, j_hat = (v[:2] / np.linalg.norm(v[:2]) for v in (i_hat, j_hat))
    wells_xy = np.array([read_well(f).points()[-1, :2] for f in files.values()]).mean(axis=0)
    target = np.array([*wells_xy, -(top + 80.0) * z_scale])  # the wells, in the reservoir
    out = np.append(0.9 * i_hat - j_hat, 0.0)
    out /= np.linalg.norm(out)
    camera = Camera(
        position=target + distance * (np.cos(np.radians(elevation)) * out + [0, 0, np.sin(np.radians(elevation))]),
        target=target,
        up=(0.0, 0.0, 1.0),
        fov=30.0,
    )
    return Scene(
        surf,
        layers=layers,
        parts=parts,
        camera=camera,
        background="white",
        lighting=Lighting(ambient=0.4, diffuse=0.6, specular=0.1),
    )
