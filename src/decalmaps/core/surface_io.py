"""Horizons, fault surfaces and outlines from files, in a grid skin's world coordinates.

A reservoir scene draws several surfaces in one space: the grid's skin, horizons, fault faces,
the field's outline. They all start in the files' coordinates (x east, y north, depth positive
down) and reach the scene through one transform, the skin's: ``world = (x, y, -depth * z_scale)``
(:func:`to_world`; :func:`from_world` inverts it), so a horizon drawn with a skin of
``z_scale=5`` lies exactly where the skin's cells are.

* Irap binary / ASCII grids and ZMAP (any format xtgeo's ``surface_from_file`` reads): every
  node becomes a vertex (the grid may be rotated: xtgeo gives each node's x, y), each grid cell
  two triangles; a triangle with an undefined node is dropped. Point data ``depth`` holds the
  node's depth in the file's unit, unscaled.
* GOCAD TSurf (``.ts``): read here (xtgeo has no reader): VRTX / PVRTX / ATOM vertices, TRGL
  triangles; ``ZPOSITIVE Elevation`` files are turned into depths.
* The code names of a ROFF file's discrete properties (Zone: Valysar, Therys, ...), for the
  zone and region filters (:mod:`decalmaps.core.filters`).
* Polygons (RMS / Irap ASCII, through xtgeo): a list of (n, 3) polylines x, y, depth; an
  outline with no depths (z = 0) can be draped on a horizon (:func:`drape`).
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from .errors import DecalmapsError
from .surface import Surface

__all__ = [
    "to_world",
    "from_world",
    "read_horizon",
    "horizon_surface",
    "read_tsurf",
    "read_polygons",
    "drape",
    "read_code_names",
]


def to_world(points, *, z_scale: float = 1.0) -> np.ndarray:
    """(n, 3) file coordinates (x, y, depth down) -> a skin's world coordinates (z up, depth
    times ``z_scale``), as :meth:`~decalmaps.core.grid.ReservoirGrid.skin` draws them.

    >>> to_world([[1.0, 2.0, 100.0]], z_scale=5).tolist()
    [[1.0, 2.0, -500.0]]
    """
    p = np.array(points, dtype=np.float64).reshape(-1, 3)
    p[:, 2] *= -float(z_scale)
    return p


def from_world(points, *, z_scale: float = 1.0) -> np.ndarray:
    """The inverse of :func:`to_world`: world coordinates -> (x, y, depth)."""
    p = np.array(points, dtype=np.float64).reshape(-1, 3)
    p[:, 2] /= -float(z_scale)
    return p


def _xtgeo():
    from .grid_io import _need

    return _need("xtgeo")


def read_horizon(path):
    """An xtgeo ``RegularSurface`` from an Irap / ZMAP file (the format from the file)."""
    p = Path(path)
    if not p.is_file():
        raise DecalmapsError(f"horizon file not found: {p}")
    xtgeo = _xtgeo()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return xtgeo.surface_from_file(str(p))
    except (OSError, ValueError, KeyError, IndexError, RuntimeError, EOFError) as exc:
        raise DecalmapsError(f"{p}: not a readable horizon grid (Irap, ZMAP) ({type(exc).__name__}: {exc})") from None


def horizon_surface(horizon, *, z_scale: float = 1.0, inside=None) -> Surface:
    """A horizon as a triangulated :class:`Surface` in world coordinates, point data ``depth``.

    ``horizon``: a path (read with :func:`read_horizon`) or an xtgeo ``RegularSurface``. Each
    grid cell with four defined nodes gives two triangles; with three, one; undefined nodes and
    the vertices only they used are dropped. ``inside``: an (n, 2) polygon (x, y), or a function
    of the nodes' (n, 3) x, y, depth returning a bool per node; only the triangles whose nodes
    all lie inside are kept (a horizon shown in a cut-away).

    Not run in the tests: it needs the Drogon files of the shared data.

    >>> s = horizon_surface("01_topvolantis.gri", z_scale=5)  # doctest: +SKIP
    >>> float(s["depth"].values.min())  # doctest: +SKIP
    1557.69...
    """
    rs = read_horizon(horizon) if isinstance(horizon, (str, Path)) else horizon
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        xs, ys = rs.get_xy_values()
    x, y = np.ma.getdata(xs).astype(np.float64), np.ma.getdata(ys).astype(np.float64)
    z = np.ma.filled(np.ma.asarray(rs.values, np.float64), np.nan)
    ok = np.isfinite(z) & ~np.ma.getmaskarray(xs) & (np.abs(z) < 9.9e32)
    nc, nr = z.shape
    idx = np.arange(nc * nr).reshape(nc, nr)
    a, b = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel()
    c, d = idx[:-1, 1:].ravel(), idx[1:, 1:].ravel()
    tris = np.concatenate([np.column_stack([a, b, d]), np.column_stack([a, d, c])])
    good = ok.ravel()
    if callable(inside):
        sel = np.zeros(good.shape, bool)
        nodes = np.column_stack([x.ravel(), y.ravel(), z.ravel()])[good]
        sel[good] = np.asarray(inside(nodes), bool).reshape(-1)
        good = good & sel
    elif inside is not None:
        from matplotlib.path import Path as Polygon

        poly = np.asarray(inside, np.float64)
        if poly.ndim != 2 or poly.shape[1] != 2 or len(poly) < 3:
            raise DecalmapsError(f"inside: expected an (n >= 3, 2) polygon or a function, got shape {poly.shape}")
        good = good & Polygon(poly).contains_points(np.column_stack([x.ravel(), y.ravel()]))
    tris = tris[good[tris].all(axis=1)]
    if not len(tris):
        raise DecalmapsError(f"{getattr(rs, 'filesrc', 'horizon')}: no cell of the horizon has defined nodes")
    used = np.unique(tris)
    remap = np.full(nc * nr, -1, np.int64)
    remap[used] = np.arange(len(used))
    depth = z.ravel()[used]
    verts = to_world(np.column_stack([x.ravel()[used], y.ravel()[used], depth]), z_scale=z_scale)
    surf = Surface(verts, remap[tris], point_data={"depth": depth})
    return surf.with_up((0.0, 0.0, 1.0))


def read_tsurf(path) -> tuple[np.ndarray, np.ndarray, str]:
    """A GOCAD TSurf file: (vertices (n, 3) x, y, depth, triangles (m, 3), name).

    Several TFACE sections are one surface; ATOM lines repeat an earlier vertex. A file whose
    ``ZPOSITIVE`` is ``Elevation`` holds elevations, turned into depths here.
    """
    p = Path(path)
    if not p.is_file():
        raise DecalmapsError(f"TSurf file not found: {p}")
    try:
        lines = p.read_text(encoding="utf-8", errors="replace").splitlines()
    except OSError as exc:
        raise DecalmapsError(f"{p}: cannot read ({exc})") from None
    if not lines or not lines[0].strip().upper().startswith("GOCAD TSURF"):
        raise DecalmapsError(f"{p}: not a GOCAD TSurf file (first line {lines[0][:40]!r})" if lines else f"{p}: empty")
    ids, pts, tris, name, sign = {}, [], [], p.stem, 1.0
    for n, line in enumerate(lines, 1):
        w = line.split()
        if not w:
            continue
        key = w[0].upper()
        try:
            if key in ("VRTX", "PVRTX"):
                ids[int(w[1])] = len(pts)
                pts.append([float(w[2]), float(w[3]), float(w[4])])
            elif key == "ATOM":
                ids[int(w[1])] = ids[int(w[2])]
            elif key == "TRGL":
                tris.append([ids[int(w[1])], ids[int(w[2])], ids[int(w[3])]])
            elif key == "ZPOSITIVE":
                sign = -1.0 if w[1].lower().startswith("elev") else 1.0
            elif line.strip().startswith("name:"):
                name = line.split(":", 1)[1].strip() or name
        except (IndexError, ValueError, KeyError):
            raise DecalmapsError(f"{p}: line {n}: cannot read {line.strip()[:60]!r}") from None
    if not tris:
        raise DecalmapsError(f"{p}: no triangles (TRGL)")
    v = np.array(pts, np.float64)
    v[:, 2] *= sign
    return v, np.array(tris, np.int64), name


def read_polygons(path) -> list[np.ndarray]:
    """The polylines of an RMS / Irap ASCII polygon file (xtgeo), each (n, 3) x, y, depth."""
    p = Path(path)
    if not p.is_file():
        raise DecalmapsError(f"polygon file not found: {p}")
    xtgeo = _xtgeo()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            poly = xtgeo.polygons_from_file(str(p))
            df = poly.get_dataframe()
            cols = [poly.xname, poly.yname, poly.zname]
            pid = np.asarray(df[poly.pname])
            xyz = np.column_stack([np.asarray(df[c], np.float64) for c in cols])
    except (OSError, ValueError, KeyError, IndexError, RuntimeError) as exc:
        raise DecalmapsError(f"{p}: not a readable polygon file ({type(exc).__name__}: {exc})") from None
    return [xyz[pid == k] for k in dict.fromkeys(pid.tolist())]


def drape(polyline, horizon) -> np.ndarray:
    """A polyline's depths replaced by a horizon's at its x, y (NaN where the horizon has none)."""
    rs = read_horizon(horizon) if isinstance(horizon, (str, Path)) else horizon
    p = np.array(polyline, np.float64).reshape(-1, 3)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        p[:, 2] = [np.nan if (v := rs.get_value_from_xy((x, y))) is None else v for x, y in p[:, :2]]
    return p


def read_code_names(path) -> dict:
    """The code names of a ROFF file's discrete properties, ``{property: {code: name}}`` (names
    that are empty in the file are left out), read with xtgeo."""
    xtgeo = _xtgeo()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            props = xtgeo.gridproperties_from_file(str(Path(path)), fformat="roff", names="all")
    except (OSError, ValueError, KeyError, IndexError, RuntimeError) as exc:
        raise DecalmapsError(f"{path}: cannot read the code names ({type(exc).__name__}: {exc})") from None
    out = {}
    for p in props:
        if p.isdiscrete:
            named = {int(k): str(v) for k, v in (p.codes or {}).items() if str(v).strip()}
            if named:
                out[p.name] = named
    return out
