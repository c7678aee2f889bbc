"""Wells from files: a trajectory (x, y, TVD, MD) with logs, and the grid cells it passes through.

RMS ASCII wells are read through xtgeo (the ``reservoir`` extra), the library the files are
written with; what comes back is plain numpy (:class:`WellLog`), so the rest of decalmaps never
touches a DataFrame. Depth is TVD positive down, as the grid's (docs/reservoir.md); undefined log
samples (RMS's -999) are NaN. A discrete log keeps its code names (``codes``: {code: name}).

The cells a well passes through are found here, not by xtgeo, so that they hold for any grid
decalmaps reads (EGRID, GRDECL, ROFF) and any trajectory: the trajectory is sampled along MD,
each sample is located in its column (the point in the column's pillar quad at that depth) and
then in its layer (between the cell's top and bottom faces, bilinear in the quad), and every
change of cell between two samples is refined by bisection on MD. The test compares the list
with xtgeo's own ray tracer (``Well.get_cell_intersections``) on Drogon.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import DecalmapsError
from .las_io import LasLogs, is_las, read_las

__all__ = ["WellLog", "read_well", "merge_las", "well_cells", "log_at", "locate_cells"]


@dataclass(frozen=True)
class WellLog:
    """A well trajectory and its logs, sample by sample.

    Attributes
    ----------
    name : str
    x, y : (n,) float64
        East and north, in the file's length unit.
    tvd : (n,) float64
        True vertical depth, positive down (the grid's depth).
    md : (n,) float64
        Measured depth along the hole, increasing.
    logs : dict of str to (n,) float64
        Every log, NaN where undefined (discrete logs hold their codes as floats).
    codes : dict of str to {int: str}
        The code names of each discrete log (``{"Zone": {1: "Valysar", ...}}``).
    source : str
    units : dict of str to str
        The unit of a log where the file gives one (LAS files do; RMS wells do not).
    """

    name: str
    x: np.ndarray
    y: np.ndarray
    tvd: np.ndarray
    md: np.ndarray
    logs: dict = field(default_factory=dict)
    codes: dict = field(default_factory=dict)
    source: str = "well"
    units: dict = field(default_factory=dict)

    @property
    def n_samples(self) -> int:
        """The number of samples along the trajectory."""
        return len(self.md)

    def is_discrete(self, name: str) -> bool:
        """Whether the log ``name`` is discrete (has code names in ``codes``)."""
        return name in self.codes

    def log(self, name: str) -> np.ndarray:
        """One log's samples (a copy); an unknown name is an error listing the logs."""
        if name not in self.logs:
            raise DecalmapsError(f"{self.source}: well {self.name} has no log {name!r} (logs: {', '.join(self.logs)})")
        return self.logs[name].copy()

    def points(self) -> np.ndarray:
        """(n, 3) x, y, TVD."""
        return np.column_stack([self.x, self.y, self.tvd])

    def __repr__(self):
        return f"WellLog({self.name!r}, {self.n_samples} samples, MD {self.md[0]:g}..{self.md[-1]:g}, logs: {', '.join(self.logs)})"


def read_well(path, *, md_log: str | None = None, logs=()) -> WellLog:
    """Read a well: an RMS ASCII well (``.rmswell``) with its logs, or a LAS file whose curves
    hold the trajectory (X, Y, TVD); ``logs`` adds the curves of LAS files along measured depth.

    Parameters
    ----------
    path : str or Path
    md_log : str, optional
        The log that holds measured depth (default: the file's ``MDepth`` / ``MD`` log if it has
        one, else MD is computed along the trajectory from its first sample).
    logs : str, Path or sequence of them
        LAS files of the same well, indexed by measured depth in the trajectory's unit: their
        curves are added (:func:`merge_las`).

    Examples
    --------
    Not run in the tests: it needs the Drogon files of the shared data.

    >>> w = read_well("55_33-A-1.rmswell")  # doctest: +SKIP
    >>> w.codes["Zone"][1], float(log_at(w, "PHIT", [1700.0])[0])  # doctest: +SKIP
    ('Valysar', 0.29)
    """
    p = Path(path)
    if not p.is_file():
        raise DecalmapsError(f"well file not found: {p}")
    well = _las_well(p) if is_las(p) else _rms_well(p, md_log)
    for las in [logs] if isinstance(logs, (str, Path)) else list(logs):
        well = merge_las(well, read_las(las))
    return well


#: curve names a LAS file may give its trajectory in (first found wins)
_LAS_TRAJECTORY = {
    "x": ("X", "EASTING", "X_LOC", "XCOORD", "E"),
    "y": ("Y", "NORTHING", "Y_LOC", "YCOORD", "N"),
    "tvd": ("TVD", "TVDSS", "TVD_SS"),
}


def _las_well(p: Path) -> WellLog:
    """A LAS file that carries its own trajectory as curves."""
    las = read_las(p)
    upper = {k.upper(): k for k in las.curves}
    cols = {}
    for axis, names in _LAS_TRAJECTORY.items():
        name = next((upper[n] for n in names if n in upper), None)
        if name is None:
            raise DecalmapsError(
                f"{p}: a LAS file read as a well needs its trajectory as curves ({axis.upper()}: one of "
                f"{', '.join(names)}); to add its logs to a trajectory, read_well(TRAJECTORY, logs={p.name!r}) "
                f"or --well TRAJECTORY+{p.name}"
            )
        cols[axis] = las.curves[name]
    ok = np.isfinite(cols["x"]) & np.isfinite(cols["y"]) & np.isfinite(cols["tvd"])
    if ok.sum() < 2:
        raise DecalmapsError(f"{p}: fewer than two samples with a position")
    used = {upper[n] for names in _LAS_TRAJECTORY.values() for n in names if n in upper}
    return WellLog(
        name=las.well or p.stem,
        x=cols["x"][ok],
        y=cols["y"][ok],
        tvd=cols["tvd"][ok],
        md=las.index[ok],
        logs={n: v[ok] for n, v in las.curves.items() if n not in used},
        source=str(p),
        units={n: u for n, u in las.units.items() if n in las.curves and n not in used and u},
    )


def merge_las(well: WellLog, las: LasLogs) -> WellLog:
    """``well`` with the curves of ``las`` added, sampled at the union of both files' measured
    depths inside the trajectory (positions and the well's own logs are interpolated at the LAS
    depths, the LAS curves at the well's; outside a file's depths its logs are NaN).

    A curve named like one of the well's logs keeps the well's and comes in as ``NAME.las``
    (``NAME.las2``, ... for later files of the same name).

    Parameters
    ----------
    well : WellLog
    las : LasLogs
        From :func:`~decalmaps.core.las_io.read_las`; its index is measured depth in the well's unit.
    """
    inside = las.index[(las.index >= well.md[0]) & (las.index <= well.md[-1])]
    if not len(inside):
        raise DecalmapsError(
            f"{las.source}: its depths {las.index[0]:g}..{las.index[-1]:g} ({las.index_name}) miss well "
            f"{well.name}'s measured depths {well.md[0]:g}..{well.md[-1]:g}: not the same well, or another depth unit?"
        )
    md = np.union1d(well.md, inside)
    pts = _at_md(well, md)
    logs = {name: log_at(well, name, md) for name in well.logs}
    probe = WellLog(las.well, las.index, las.index, las.index, las.index, dict(las.curves), source=las.source)
    units = dict(well.units)
    for name in las.curves:
        key, n = name, 1
        while key in logs:  # a name taken (by the well, or an earlier LAS run): the next free one
            key, n = f"{name}.las" if n == 1 else f"{name}.las{n}", n + 1
        logs[key] = log_at(probe, name, md)
        if las.units.get(name):
            units[key] = las.units[name]
    return WellLog(well.name, pts[:, 0], pts[:, 1], pts[:, 2], md, logs, dict(well.codes), well.source, units)


def _rms_well(p: Path, md_log: str | None) -> WellLog:
    from .grid_io import _need

    xtgeo = _need("xtgeo")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # xtgeo's pandas deprecations are not the user's
            w = xtgeo.well_from_file(str(p), fformat="rms_ascii")
            df = w.get_dataframe()
            names = list(w.lognames)
            codes = {n: {int(k): str(v) for k, v in w.get_logrecord(n).items()} for n in names if w.isdiscrete(n)}
    except (OSError, ValueError, KeyError, IndexError, RuntimeError) as exc:
        raise DecalmapsError(f"{p}: not a readable RMS ASCII well ({type(exc).__name__}: {exc})") from None
    cols = {c: np.asarray(df[c], np.float64) for c in df.columns}
    x, y, tvd = cols[w.xname], cols[w.yname], cols[w.zname]
    if md_log is None:
        md_log = next((n for n in ("MDepth", "MD", "M_DEPTH", "DEPTH_MD") if n in names), None)
    if md_log is not None:
        if md_log not in cols:
            raise DecalmapsError(f"{p}: no log {md_log!r} for measured depth (logs: {', '.join(names)})")
        md = cols[md_log]
    else:
        step = np.linalg.norm(np.diff(np.column_stack([x, y, tvd]), axis=0), axis=1)
        md = np.concatenate([[0.0], np.cumsum(step)])
    ok = np.isfinite(x) & np.isfinite(y) & np.isfinite(tvd) & np.isfinite(md)
    if ok.sum() < 2:
        raise DecalmapsError(f"{p}: fewer than two samples with a position and a measured depth")
    if np.any(np.diff(md[ok]) < 0):
        raise DecalmapsError(f"{p}: measured depth ({md_log or 'computed'}) decreases along the well")
    logs = {n: cols[n][ok] for n in names if n != md_log}
    return WellLog(
        name=str(w.name),
        x=x[ok],
        y=y[ok],
        tvd=tvd[ok],
        md=md[ok],
        logs=logs,
        codes={n: c for n, c in codes.items() if n in logs},
        source=str(p),
    )


def log_at(well: WellLog, name: str, md) -> np.ndarray:
    """A log at measured depths ``md``: linear between samples for a continuous log, the nearest
    sample's code for a discrete one; NaN outside the samples or next to an undefined one.

    Parameters
    ----------
    well : WellLog
    name : str
        The log; an unknown name is an error listing the well's logs.
    md : float or array_like of float
        Measured depths to sample the log at, in the well's MD unit.
    """
    v = well.log(name)
    md = np.asarray(md, np.float64)
    s = well.md
    pos = np.clip(np.searchsorted(s, md, side="right") - 1, 0, len(s) - 2)
    f = (md - s[pos]) / np.where(s[pos + 1] > s[pos], s[pos + 1] - s[pos], 1.0)
    if well.is_discrete(name):
        out = np.where(f < 0.5, v[pos], v[pos + 1])
    else:
        out = (1 - f) * v[pos] + f * v[pos + 1]
    return np.where((md >= s[0]) & (md <= s[-1]), out, np.nan)


def _at_md(well: WellLog, md: np.ndarray) -> np.ndarray:
    """(n, 3) trajectory points (x, y, TVD) at measured depths ``md`` (linear between samples)."""
    return np.column_stack([np.interp(md, well.md, c) for c in (well.x, well.y, well.tvd)])


class _Locator:
    """The cell of a point: its column by the pillar quad at the point's depth, then its layer."""

    def __init__(self, grid):
        from scipy.spatial import cKDTree

        c = grid.corners  # (nx, ny, nz, 8, 3), corner = a + 2 b + 4 t
        self.grid = grid
        self.nz = c.shape[2]
        # the column's four pillar lines, from the top corners of its first layer to the bottom
        # corners of its last (the cells' corners lie on these lines)
        self.top = c[:, :, 0, 0:4, :].reshape(-1, 4, 3)
        self.bot = c[:, :, -1, 4:8, :].reshape(-1, 4, 3)
        self.z_top = c[:, :, :, 0:4, 2].reshape(-1, self.nz, 4)  # per column, layer, corner
        self.z_bot = c[:, :, :, 4:8, 2].reshape(-1, self.nz, 4)
        mid = 0.5 * (self.top + self.bot).mean(axis=1)
        self.tree = cKDTree(mid[:, :2])
        self.ny = c.shape[1]
        self.k_near = min(9, len(mid))
        flat = c.reshape(-1, 3)
        self.lo, self.hi = flat.min(axis=0), flat.max(axis=0)

    def _quad(self, col, z):
        """(n, 4, 2) the pillar quads of columns ``col`` at depths ``z``."""
        top, bot = self.top[col], self.bot[col]
        dz = bot[..., 2] - top[..., 2]
        f = np.where(np.abs(dz) > 1e-9, (z[:, None] - top[..., 2]) / np.where(np.abs(dz) > 1e-9, dz, 1.0), 0.0)
        return top[..., :2] + f[..., None] * (bot[..., :2] - top[..., :2])

    @staticmethod
    def _bilinear_inverse(q, p):
        """(u, v) with p = bilinear(q; u, v), q corners (00, 10, 01, 11); Newton from the middle."""
        u = np.full(len(p), 0.5)
        v = np.full(len(p), 0.5)
        a, b, c, d = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
        for _ in range(12):
            r = (
                (1 - u)[:, None] * (1 - v)[:, None] * a
                + u[:, None] * (1 - v)[:, None] * b
                + (1 - u)[:, None] * v[:, None] * c
                + u[:, None] * v[:, None] * d
                - p
            )
            du = (1 - v)[:, None] * (b - a) + v[:, None] * (d - c)
            dv = (1 - u)[:, None] * (c - a) + u[:, None] * (d - b)
            det = du[:, 0] * dv[:, 1] - du[:, 1] * dv[:, 0]
            det = np.where(np.abs(det) > 1e-300, det, 1e-300)
            u = u - (r[:, 0] * dv[:, 1] - r[:, 1] * dv[:, 0]) / det
            v = v - (du[:, 0] * r[:, 1] - du[:, 1] * r[:, 0]) / det
        return u, v

    def locate(self, pts: np.ndarray) -> np.ndarray:
        """The Eclipse index of the cell holding each point (x, y, depth), -1 outside the grid;
        points outside the grid's bounding box are not searched."""
        out = np.full(len(pts), -1, np.int64)
        near = np.flatnonzero(np.all((pts >= self.lo) & (pts <= self.hi), axis=1))
        if len(near):
            out[near] = self._locate(pts[near])
        return out

    def _locate(self, pts: np.ndarray) -> np.ndarray:
        n = len(pts)
        out = np.full(n, -1, np.int64)
        _, cand = self.tree.query(pts[:, :2], k=self.k_near)
        cand = cand.reshape(n, -1)
        col = np.full(n, -1, np.int64)
        uv = np.zeros((n, 2))
        best = np.full(n, np.inf)
        eps = 1e-9
        for m in range(cand.shape[1]):
            c = cand[:, m]
            u, v = self._bilinear_inverse(self._quad(c, pts[:, 2]), pts[:, :2])
            miss = np.maximum.reduce([-u, u - 1, -v, v - 1, np.zeros(n)])
            take = (miss <= eps) & (miss < best) & np.isfinite(u) & np.isfinite(v)
            col[take], best[take] = c[take], miss[take]
            uv[take] = np.column_stack([u, v])[take]
        found = np.flatnonzero(col >= 0)
        if not len(found):
            return out
        u, v = np.clip(uv[found, 0], 0, 1), np.clip(uv[found, 1], 0, 1)
        w = np.column_stack([(1 - u) * (1 - v), u * (1 - v), (1 - u) * v, u * v])  # (m, 4)
        top = np.einsum("mkc,mc->mk", self.z_top[col[found]], w)
        bot = np.einsum("mkc,mc->mk", self.z_bot[col[found]], w)
        z = pts[found, 2][:, None]
        inside = (top <= z) & (z < bot)
        k = np.argmax(inside, axis=1)
        hit = inside[np.arange(len(found)), k]
        ij = col[found]
        i, j = ij // self.ny, ij % self.ny
        nx = self.grid.dims[0]
        out[found[hit]] = (i + nx * (j + self.ny * k))[hit]
        return out


def locate_cells(grid, points) -> np.ndarray:
    """The Eclipse index of the cell holding each (x, y, depth) point, -1 outside the grid
    (inactive cells included: test ``grid.active`` for them).

    Not run in the tests: it needs the Drogon files of the shared data.

    >>> grid.cell_ijk(locate_cells(grid, [[462588.5, 5934081.0, 1700.0]]))  # doctest: +SKIP
    (array([31]), array([32]), array([28]))
    """
    pts = np.asarray(points, np.float64).reshape(-1, 3)
    return _Locator(grid).locate(pts)


def well_cells(grid, well: WellLog, *, step: float = 0.1, active_only: bool = True, tol: float = 1e-4) -> dict:
    """The cells a well passes through, in order along it.

    Parameters
    ----------
    grid : ReservoirGrid
    well : WellLog
    step : float
        The trajectory is sampled every ``step`` of MD (in the well's length unit); a cell the
        well crosses over less than this may be missed.
    active_only : bool
        List active cells only (the well still passes through inactive ones).
    tol : float
        MD accuracy of the entry and exit points (bisection).

    Returns
    -------
    dict of arrays, one entry per traversal: ``I``, ``J``, ``K`` (1-based, as the grid's
    ranges and xtgeo count), ``cell`` (the Eclipse index), ``md_in`` and ``md_out``.

    Examples
    --------
    Not run in the tests: it needs the Drogon files of the shared data.

    >>> cells = well_cells(grid, read_well("55_33-A-1.rmswell"))  # doctest: +SKIP
    >>> int(cells["K"][0]), round(float(cells["md_in"][0]), 1)  # doctest: +SKIP
    (1, 1644.9)
    """
    step = float(step)
    if not (np.isfinite(step) and step > 0):
        raise DecalmapsError(f"step must be a positive number, got {step}")
    loc = _Locator(grid)
    md0, md1 = float(well.md[0]), float(well.md[-1])
    md = np.append(np.arange(md0, md1, step), md1)
    cell = loc.locate(_at_md(well, md))
    change = np.flatnonzero(cell[1:] != cell[:-1])
    # each change of cell lies between two samples: bisect on MD to the boundary
    lo, hi = md[change].copy(), md[change + 1].copy()
    c_lo = cell[change]
    while len(lo) and np.max(hi - lo) > tol:
        mid = 0.5 * (lo + hi)
        same = loc.locate(_at_md(well, mid)) == c_lo
        lo, hi = np.where(same, mid, lo), np.where(same, hi, mid)
    edges = 0.5 * (lo + hi)
    starts = np.concatenate([[md0], edges])
    ends = np.concatenate([edges, [md1]])
    ids = np.concatenate([[cell[0]], cell[change + 1]])
    keep = ids >= 0
    if active_only:
        keep &= grid.active.ravel(order="F")[np.maximum(ids, 0)]
    ids, starts, ends = ids[keep], starts[keep], ends[keep]
    i, j, k = grid.cell_ijk(ids)
    return {"I": i + 1, "J": j + 1, "K": k + 1, "cell": ids, "md_in": starts, "md_out": ends}
