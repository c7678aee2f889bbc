"""Wells, horizons, faults and outlines as scene parts, in a grid skin's world coordinates.

Each object of a reservoir scene is a :class:`~decalmaps.scene.scene.Part` with its own layers,
placed by the skin's one transform (:func:`decalmaps.core.surface_io.to_world`: depth down times
``z_scale`` becomes z up), so wells pass through the cells the skin draws and horizons lie on
the layers they bound.

A well is a tube around its trajectory. Coloured by a log, the tube has a ring at every log
sample of the logged interval (where the log is defined) and carries the log as point data: a
continuous log is interpolated between rings exactly as between samples (:func:`log_at`), a
discrete one takes the nearest ring's code name. The hole above the logged interval is a plain
tube of its own (``hole_color``), so an undefined stretch is never drawn in a colour of the map.
A log scale (permeability) is the colour map's own ``norm="log"``, which interpolates in the
scale's space, so between samples the colour follows the log geometrically.
"""

from __future__ import annotations

import numpy as np

from ..core import shapes
from ..core.errors import DecalmapsError
from ..core.surface import Categorical, Surface
from ..core.surface_io import drape, horizon_surface, read_polygons, read_tsurf, to_world
from ..core.well_io import WellLog, read_well
from .layers import ColormapLayer, LabelLayer
from .scene import Part

__all__ = ["well_parts", "well_tube", "well_label_layer", "horizon_part", "fault_part", "polygon_parts", "NORMS"]

NORMS = ("linear", "log")


def _as_well(well) -> WellLog:
    return well if isinstance(well, WellLog) else read_well(well)


def _interval(well: WellLog, log: str | None, top: float | None):
    """Sample indices of the coloured interval (the log's defined run) and of the hole above."""
    start = 0 if top is None else int(np.searchsorted(well.tvd, float(top)))
    if top is not None and start >= well.n_samples - 1:
        raise DecalmapsError(f"well {well.name}: no trajectory below TVD {top:g}")
    if log is None:
        return None, np.arange(start, well.n_samples)
    defined = np.flatnonzero(np.isfinite(well.log(log)))
    if not len(defined):
        raise DecalmapsError(f"well {well.name}: log {log!r} has no defined sample")
    lo, hi = max(int(defined[0]), start), int(defined[-1])
    if hi - lo < 1:
        below = "" if top is None else f" below TVD {top:g}"
        raise DecalmapsError(f"well {well.name}: log {log!r} is defined at fewer than two samples{below}")
    return np.arange(lo, hi + 1), np.arange(start, lo + 1)


def well_tube(
    well,
    *,
    log: str | None = None,
    z_scale: float = 1.0,
    radius: float = 10.0,
    sides: int = 12,
    norm="linear",
    top: float | None = None,
):
    """The tube of a well below TVD ``top`` over the interval where ``log`` is defined, as a Surface with point
    data ``md``, ``tvd`` and the log (a discrete log as categories: its codes, their names and the
    undefined samples). ``radius`` is in world units (the skin's); ``norm`` is checked here and
    applied by the colour map of :func:`well_parts`."""
    w = _as_well(well)
    if norm not in NORMS:
        raise DecalmapsError(f"norm must be one of {', '.join(NORMS)}, got {norm!r}")
    rows, hole = _interval(w, log, top)
    rows = hole if rows is None else rows
    path = to_world(w.points()[rows], z_scale=z_scale)
    data = {"md": w.md[rows], "tvd": w.tvd[rows]}
    if log is not None:
        v = w.log(log)[rows]
        # codes as the grid's categories are (the same zone, the same code), NaN undefined
        data[log] = Categorical(v, w.codes[log]) if w.is_discrete(log) else v
    return shapes.tube(path, radius=radius, sides=sides, point_data=data)


def well_parts(
    well,
    *,
    log: str | None = None,
    z_scale: float = 1.0,
    radius: float = 10.0,
    sides: int = 12,
    top: float | None = None,
    cmap=None,
    clim=None,
    norm="linear",
    color="#303030",
    hole_color="#606060",
) -> list:
    """A well as parts: the tube over the interval where ``log`` is defined, coloured by the log
    (``cmap``, ``clim``; ``norm="log"`` for permeability), and the hole above it from TVD
    ``top`` (default: the well's first sample) in ``hole_color``. Without ``log`` one tube from
    ``top`` to the end in ``color``.

    Parameters
    ----------
    well : WellLog, str or Path
        The well, or an RMS ASCII well file read with :func:`~decalmaps.core.well_io.read_well`.
    log : str, optional
        The log to colour the tube by; None (default) draws one plain tube.
    z_scale : float
        Vertical exaggeration of the world coordinates (the skin's); 1 by default.
    radius : float
        Tube radius in world units; 10 by default.
    sides : int
        Sides of the tube's cross-section; 12 by default.
    top : float, optional
        TVD the well is drawn from; its first sample by default.
    cmap : str or list of colours, optional
        Colour map of the log (the :class:`ColormapLayer` default if None).
    clim : (float, float), optional
        Log value range mapped to the colour map (raw values, also under ``norm="log"``, where
        it must be 0 < lo < hi); the data range by default.
    norm : {"linear", "log"}
        Scale of a continuous log; "linear" by default. Ignored for a discrete log.
    color : colour
        The tube's colour without ``log``, else the colour under its colour map; ``"#303030"``
        by default.
    hole_color : colour
        Colour of the hole above the logged interval (with ``log`` only); ``"#606060"`` by
        default.

    Examples
    --------
    Not run in the tests: it needs the Drogon files of the shared data.

    >>> parts = well_parts("55_33-A-1.rmswell", log="KLOGH", norm="log", z_scale=5, top=1500)  # doctest: +SKIP
    >>> [p.surface.n_vertices > 0 for p in parts]  # doctest: +SKIP
    [True, True]
    """
    w = _as_well(well)
    rows, hole = _interval(w, log, top)
    parts = []
    if len(hole) >= 2:
        path = to_world(w.points()[hole], z_scale=z_scale)
        if np.ptp(path, axis=0).max() > 0:
            tube = shapes.tube(path, radius=radius, sides=sides, point_data={"md": w.md[hole], "tvd": w.tvd[hole]})
            parts.append(Part(tube, surface_color=hole_color if log is not None else color))
    if log is not None:
        tube = well_tube(w, log=log, z_scale=z_scale, radius=radius, sides=sides, norm=norm, top=top)
        discrete = w.is_discrete(log)
        if norm == "log" and not discrete:
            if clim is None:  # a log's zeros (no permeability) drawn at the low end, not refused
                v = tube[log].values
                positive = v[np.isfinite(v) & (v > 0)]
                clim = (float(positive.min()), float(positive.max())) if positive.size else None
            elif not (float(clim[0]) > 0 and float(clim[1]) > float(clim[0])):
                raise DecalmapsError(f"clim of a log scale must be 0 < lo < hi, got {clim!r}")
        # the colour map interpolates in the scale's space: geometric between samples on a log one
        layer = ColormapLayer(log, cmap=cmap, clim=clim, norm="linear" if discrete else norm, nan_color="#bdbdbd")
        parts.append(Part(tube, layers=[layer], surface_color=color))
    return parts


def well_label_layer(wells, on: Surface, *, z_scale: float = 1.0, size: float, offset=(0.0, 0.0), depth=None, **kw):
    """The wells' names as a label layer on the surface ``on`` (a horizon, the skin): each at the
    point of ``on`` nearest to where the well reaches TVD ``depth`` (default: the surface's
    shallowest depth), moved by ``offset`` (x, y, world units).

    Parameters
    ----------
    wells : iterable of WellLog, str or Path
        The wells, or RMS ASCII well files; each label is the well's name.
    on : Surface
        The surface the labels lie on, in world coordinates.
    z_scale : float
        Vertical exaggeration of the world coordinates (the surface's); 1 by default.
    size : float
        Label size in world units (:class:`LabelLayer`'s ``size``); required.
    offset : (float, float)
        x, y shift of each label in world units; (0, 0) by default.
    depth : float, optional
        TVD at which each well is labelled (a well whose TVD range does not include it, at its
        last sample); the surface's shallowest depth by default.
    **kw
        Passed on to :class:`LabelLayer` (``color``, ``halo``, ...).
    """
    ws = [_as_well(w) for w in wells]
    if depth is None:
        depth = -float(on.vertices[:, 2].max()) / float(z_scale)
    at = []
    for w in ws:
        md = np.interp(float(depth), w.tvd, w.md) if w.tvd[0] <= depth <= w.tvd[-1] else w.md[-1]
        p = np.array([np.interp(md, w.md, w.x) + offset[0], np.interp(md, w.md, w.y) + offset[1], depth])
        at.append(to_world(p[None], z_scale=z_scale)[0])
    return LabelLayer([w.name for w in ws], at=np.array(at), size=size, **kw)


def horizon_part(
    horizon, *, z_scale: float = 1.0, cmap="viridis_r", clim=None, color=None, opacity: float = 1.0, inside=None
):
    """A horizon (Irap / ZMAP file or xtgeo RegularSurface) as a part coloured by depth
    (``cmap``; reversed by default, so shallow is bright), or plain ``color``; ``inside``: only
    within this (n, 2) x, y polygon.

    Parameters
    ----------
    horizon : str, Path or xtgeo RegularSurface
        The horizon, read with :func:`~decalmaps.core.surface_io.read_horizon` if a path.
    z_scale : float
        Vertical exaggeration of the world coordinates (the skin's); 1 by default.
    cmap : str or list of colours
        Colour map of the depth; ``"viridis_r"`` by default.
    clim : (float, float), optional
        Depth range mapped to the colour map; the data range by default.
    color : colour, optional
        A plain colour instead of the colour map (``cmap``, ``clim`` and ``opacity`` are then
        unused); None by default.
    opacity : float
        Opacity of the depth colour map; 1 by default.
    inside : (n, 2) array or callable, optional
        Keep only the part within this x, y polygon, as in
        :func:`~decalmaps.core.surface_io.horizon_surface`; the whole horizon by default.
    """
    surf = horizon_surface(horizon, z_scale=z_scale, inside=inside)
    if color is not None:
        return Part(surf, surface_color=color)
    return Part(surf, layers=[ColormapLayer("depth", cmap=cmap, clim=clim, opacity=opacity)])


def fault_part(path, *, z_scale: float = 1.0, color="#c62828"):
    """A GOCAD TSurf fault face as a part in its own colour (point data ``depth``).

    Parameters
    ----------
    path : str or Path
        The GOCAD TSurf file.
    z_scale : float
        Vertical exaggeration of the world coordinates (the skin's); 1 by default.
    color : colour
        The fault's colour; ``"#c62828"`` (red) by default.
    """
    v, t, _ = read_tsurf(path)
    surf = Surface(to_world(v, z_scale=z_scale), t, point_data={"depth": v[:, 2]})
    return Part(surf.with_up((0.0, 0.0, 1.0)), surface_color=color)


def polygon_parts(path, *, z_scale: float = 1.0, radius: float = 10.0, color="black", horizon=None) -> list:
    """Each polyline of a polygon file as a thin tube part; ``horizon``: drape it on that
    horizon first (outlines are often written at z = 0), pieces off the horizon left out.

    Parameters
    ----------
    path : str or Path
        The RMS / Irap ASCII polygon file.
    z_scale : float
        Vertical exaggeration of the world coordinates (the skin's); 1 by default.
    radius : float
        Tube radius in world units; 10 by default.
    color : colour
        The tubes' colour; ``"black"`` by default.
    horizon : str, Path or xtgeo RegularSurface, optional
        The horizon to drape the polylines on; None (default) keeps the file's depths.
    """
    parts = []
    for line in read_polygons(path):
        pts = drape(line, horizon) if horizon is not None else line
        ok = np.isfinite(pts).all(axis=1)
        # a run of defined points is one tube (a gap where the horizon has no value splits it)
        for run in np.split(np.arange(len(pts)), np.flatnonzero(np.diff(ok.astype(int)) != 0) + 1):
            if ok[run[0]] and len(run) >= 2:
                tube = shapes.tube(to_world(pts[run], z_scale=z_scale), radius=radius, sides=8, caps=False)
                parts.append(Part(tube, surface_color=color))
    if not parts:
        raise DecalmapsError(f"{path}: no polyline with two or more defined points")
    return parts


def grid_code_names(grid, path) -> dict:
    """The code names the zone and region filters look names up in: the grid's own
    (``grid.code_names``) where its reader kept them, else a ROFF file's read with xtgeo."""
    from pathlib import Path

    from ..core.surface_io import read_code_names

    own = getattr(grid, "code_names", None)
    if own:
        return own
    with open(Path(path), "rb") as fh:
        roff = fh.read(8) in (b"roff-bin", b"roff-asc")
    return read_code_names(path) if roff else {}


def _well_spec(item):
    """A spec's well: ``"FILE[+LAS...][:LOG[:NORM]]"`` or a table -> a dict of :func:`well_parts`
    keywords, the file and the LAS files whose logs join it."""
    if isinstance(item, str):
        file, _, rest = item.partition(":")
        log, _, norm = rest.partition(":")
        file, *las = file.split("+")
        return {"file": file, "logs": las, "log": log or None, "norm": norm or "linear"}
    return item.model_dump()


def grid_extras(g, root, skin: Surface, *, z_scale: float = 1.0, field: str = "surface.grid") -> tuple[list, list]:
    """The parts and label layers a spec's grid table asks for (``wells``, ``horizons``,
    ``faults``, ``outlines``), in the skin's world coordinates; relative paths from ``root``.
    Wells are named on the skin at their tops; tubes and outlines are sized from the skin.
    ``z_scale``: the vertical exaggeration the skin is drawn with (the builder's, maybe automatic)."""
    from pathlib import Path

    def path_of(name):
        p = Path(name)
        return p if p.is_absolute() else Path(root) / p

    size = float(np.ptp(skin.vertices[:, :2], axis=0).max())
    parts, layers, wells = [], [], []
    for i, item in enumerate(g.wells):
        kw = _well_spec(item)
        if kw["norm"] not in NORMS:
            raise DecalmapsError(f"{field}.wells.{i}: norm must be one of {', '.join(NORMS)}, got {kw['norm']!r}")
        try:
            w = read_well(path_of(kw.pop("file")), logs=[path_of(x) for x in kw.pop("logs", None) or ()])
            kw["radius"] = kw.get("radius") or 0.004 * size
            if kw.get("top") is None:  # from a little above the grid's top
                kw["top"] = -float(skin.vertices[:, 2].max()) / z_scale - 0.02 * size / z_scale
            parts += well_parts(w, z_scale=z_scale, **kw)
        except DecalmapsError as exc:
            raise DecalmapsError(f"{field}.wells.{i}: {exc}") from None
        wells.append(w)
    for i, name in enumerate(g.horizons):
        try:
            parts.append(horizon_part(path_of(name), z_scale=z_scale, opacity=1.0))
        except DecalmapsError as exc:
            raise DecalmapsError(f"{field}.horizons.{i}: {exc}") from None
    for i, name in enumerate(g.faults):
        try:
            parts.append(fault_part(path_of(name), z_scale=z_scale))
        except DecalmapsError as exc:
            raise DecalmapsError(f"{field}.faults.{i}: {exc}") from None
    horizon = path_of(g.horizons[0]) if g.horizons else None
    for i, name in enumerate(g.outlines):
        try:
            parts += polygon_parts(path_of(name), z_scale=z_scale, radius=0.0015 * size, horizon=horizon)
        except DecalmapsError as exc:
            raise DecalmapsError(f"{field}.outlines.{i}: {exc}") from None
    if wells:
        layers.append(well_label_layer(wells, skin, z_scale=z_scale, size=0.025 * size, offset=(0.02 * size, 0.0)))
    return parts, layers
