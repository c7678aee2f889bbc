"""ReservoirGrid: a corner-point grid with static and per-step cell properties, and its skin.

Conventions, fixed here once (docs/reservoir.md):

* Cells are ``(i, j, k)``, zero-based in arrays of shape ``(nx, ny, nz)``. The flat *cell index*
  is Eclipse's: i fastest, then j, then k (``c = i + nx * (j + ny * k)``). Every reader puts its
  file's values in this order, whatever the file's own (ROFF stores k fastest).
* Coordinates are the file's: x, y in its length unit (``units``), depth positive down. The skin
  is drawn z up: ``z = -depth * z_scale``.
* An undefined value is NaN, never a fill value (-999 in ROFF, 1e33 in xtgeo, the 0 GRDECL
  writers put in inactive cells; every inactive cell is undefined):
  a colour map draws it in its ``nan_color``. Discrete properties (codes such as SATNUM) stay
  integer categories on the skin, with the names of their codes where the file has them
  (``code_names``); an undefined cell is the category's undefined entry.
* Cut-away ranges are 1-based and inclusive, like Eclipse's BOX keyword.
"""

from __future__ import annotations

import numpy as np

from .coords import DataCoords
from .errors import DecalmapsError
from .filters import code_mask, where_mask
from .grid_skin import FACE_CORNERS, skin_triangles
from .limits import MAX_CATEGORIES
from .surface import Categorical, Surface

__all__ = ["ReservoirGrid", "GridSkin", "corners_from_coord_zcorn"]

#: xtgeo's fill value for undefined cells; a value within UNDEF_TOLERANCE of it (relative, so
#: float32 storage still matches) is no data. Other large finite values, +-1e38 included, are data
UNDEF = 1e33
UNDEF_TOLERANCE = 1e-3
#: kept for readers of the old rule: the magnitude from which a value may be a fill value
UNDEF_LIMIT = UNDEF * (1 - UNDEF_TOLERANCE)


def corners_from_coord_zcorn(coord, zcorn, dims) -> np.ndarray:
    """Cell corners (nx, ny, nz, 8, 3) from Eclipse's COORD (pillars) and ZCORN (depths).

    >>> coord = np.array([[x, y, 0, x, y, 1] for y in (0, 1) for x in (0, 1)], float)
    >>> corners_from_coord_zcorn(coord, [0.0] * 4 + [2.0] * 4, (1, 1, 1))[0, 0, 0, 7].tolist()
    [1.0, 1.0, 2.0]
    """
    nx, ny, nz = (int(d) for d in dims)
    coord = np.asarray(coord, np.float64).reshape(ny + 1, nx + 1, 6)
    zcorn = np.asarray(zcorn, np.float64).reshape(nz, 2, ny, 2, nx, 2)
    corners = np.empty((nx, ny, nz, 8, 3))
    for t in (0, 1):
        for b in (0, 1):
            for a in (0, 1):
                z = zcorn[:, t, :, b, :, a].transpose(2, 1, 0)  # (nx, ny, nz)
                pil = coord[b : b + ny, a : a + nx].transpose(1, 0, 2)[:, :, None, :]
                top, bot = pil[..., 0:3], pil[..., 3:6]
                dz = bot[..., 2] - top[..., 2]
                f = (z - top[..., 2]) / np.where(np.abs(dz) > 1e-12, dz, 1.0)
                c = corners[..., a + 2 * b + 4 * t, :]
                c[..., :2] = top[..., :2] + f[..., None] * (bot[..., :2] - top[..., :2])
                c[..., 2] = z
    return corners


def _range(value, n, name):
    if value is None:
        return 0, n - 1
    try:
        first, last = (int(v) for v in value)
    except (TypeError, ValueError):
        raise DecalmapsError(f"{name}: expected (first, last), got {value!r}") from None
    if not 1 <= first <= last <= n:
        raise DecalmapsError(f"{name}: ({first}, {last}) is not a range within 1..{n} (1-based, inclusive)")
    return first - 1, last - 1


class ReservoirGrid:
    """A corner-point grid and its cell properties.

    Parameters
    ----------
    corners : (nx, ny, nz, 8, 3) array
        Corner points (x, y, depth) of each cell, corner = a + 2 b + 4 t (a: +i, b: +j, t: 1 at
        the bottom).
    active : (nx, ny, nz) bool array
    properties : mapping of name to array
        Static properties: (nx, ny, nz), or flat in Eclipse order over all cells or over the
        active cells only.
    steps : mapping of name to (T, ...) arrays
        Per-step (dynamic) properties, each step shaped as a static one.
    step_labels : sequence of str, optional
        A label per step (the report date).
    discrete : iterable of str
        The names of code properties (SATNUM, FACIES, ...).
    code_names : mapping of str to {code: name}, optional
        The names of the codes of discrete properties (``{"FACIES": {0: "SHALE", ...}}``).
    units : str
        The length unit of the coordinates ("metres", "feet").
    property_units : mapping of name to str
    source : str
        Where the grid came from (named in errors).

    Examples
    --------
    >>> import numpy as np
    >>> coord = np.array([[x, y, 0, x, y, 1] for y in range(3) for x in range(3)], float)
    >>> zcorn = np.repeat([0.0, 1.0], 16)  # 2 x 2 x 1 cells, one metre thick
    >>> grid = ReservoirGrid.from_eclipse(coord, zcorn, np.ones(4), (2, 2, 1), properties={"PORO": [0.1, 0.2, 0.3, 0.4]})
    >>> grid.dims, float(grid.values("PORO")[1, 0, 0]), grid.cell_index(1, 1, 0)
    ((2, 2, 1), 0.2, 3)
    >>> grid.skin().surface.n_faces  # 16 outer quads, two triangles each
    32
    """

    def __init__(
        self,
        corners,
        active,
        *,
        properties=None,
        steps=None,
        step_labels=None,
        discrete=(),
        code_names=None,
        units: str = "",
        property_units=None,
        source: str = "grid",
    ):
        self.source = str(source)
        c = np.array(corners, dtype=np.float64)
        if c.ndim != 5 or c.shape[3:] != (8, 3):
            raise DecalmapsError(f"{self.source}: corners must have shape (nx, ny, nz, 8, 3), got {c.shape}")
        act = np.asarray(active)
        if act.shape != c.shape[:3]:
            raise DecalmapsError(f"{self.source}: active has shape {act.shape}, the grid is {c.shape[:3]}")
        self.active = act.astype(bool)
        if not np.isfinite(c[self.active]).all():
            raise DecalmapsError(f"{self.source}: an active cell has a NaN or infinite corner")
        self.corners = c
        self.units = units
        self.property_units = dict(property_units or {})
        self.discrete = frozenset(discrete)
        self.code_names = {str(k): dict(v) for k, v in (code_names or {}).items()}
        self.properties = {str(k): self._cells(v, str(k)) for k, v in (properties or {}).items()}
        self.steps: dict[str, np.ndarray] = {}
        for name, per_step in (steps or {}).items():
            per_step = list(per_step)
            self.steps[str(name)] = np.stack([self._cells(v, f"{name}[{t}]") for t, v in enumerate(per_step)])
        #: companion files a reader looked for and did not find: {"init" | "restart": the words
        #: of the error, with the fix}; named in the errors of what they would have held
        self.missing: dict = {}
        n_steps = {len(v) for v in self.steps.values()}
        if len(n_steps) > 1:
            raise DecalmapsError(f"{self.source}: per-step properties have different step counts {sorted(n_steps)}")
        self.n_steps = n_steps.pop() if n_steps else 0
        labels = [str(x) for x in step_labels] if step_labels is not None else [str(t) for t in range(self.n_steps)]
        if len(labels) != self.n_steps:
            raise DecalmapsError(f"{self.source}: {len(labels)} step labels for {self.n_steps} steps")
        self.step_labels = labels

    @classmethod
    def from_eclipse(cls, coord, zcorn, actnum, dims, **kwargs) -> "ReservoirGrid":
        """A grid from Eclipse's COORD, ZCORN and ACTNUM arrays and its (nx, ny, nz)."""
        nx, ny, nz = (int(d) for d in dims)
        sizes = {"COORD": (np.size(coord), (nx + 1) * (ny + 1) * 6), "ZCORN": (np.size(zcorn), 8 * nx * ny * nz)}
        sizes["ACTNUM"] = (np.size(actnum), nx * ny * nz)
        for name, (got, want) in sizes.items():
            if got != want:
                raise DecalmapsError(
                    f"{kwargs.get('source', 'grid')}: {name} has {got} values, {want} for {nx} x {ny} x {nz}"
                )
        active = np.asarray(actnum).reshape(nz, ny, nx).transpose(2, 1, 0) > 0
        return cls(corners_from_coord_zcorn(coord, zcorn, (nx, ny, nz)), active, **kwargs)

    # ------------------------------------------------------------------ cells
    @property
    def dims(self) -> tuple:
        return tuple(int(d) for d in self.active.shape)

    @property
    def n_cells(self) -> int:
        return int(self.active.size)

    @property
    def n_active(self) -> int:
        return int(self.active.sum())

    def cell_index(self, i, j, k):
        """The Eclipse index of cell (i, j, k) (zero-based): i fastest, then j, then k."""
        nx, ny, _ = self.dims
        return i + nx * (j + ny * k)

    def cell_ijk(self, index):
        """(i, j, k) of Eclipse cell indices."""
        nx, ny, _ = self.dims
        index = np.asarray(index)
        return index % nx, (index // nx) % ny, index // (nx * ny)

    def _cells(self, values, name) -> np.ndarray:
        """A property as (nx, ny, nz) float64, NaN where undefined."""
        arr = np.ma.asarray(values)
        if arr.dtype.kind not in "biuf":
            raise DecalmapsError(f"{self.source}: property {name} holds {arr.dtype} values, not numbers")
        data = np.ma.filled(arr.astype(np.float64), np.nan)
        nx, ny, nz = self.dims
        if data.shape == self.dims:
            out = data.copy()
        elif data.ndim == 1 and data.size == self.n_cells:
            out = data.reshape(nz, ny, nx).transpose(2, 1, 0).copy()
        elif data.ndim == 1 and data.size == self.n_active:
            flat = np.full(self.n_cells, np.nan)
            flat[self.active.transpose(2, 1, 0).ravel()] = data
            out = flat.reshape(nz, ny, nx).transpose(2, 1, 0)
        else:
            raise DecalmapsError(
                f"{self.source}: property {name} has shape {data.shape}; expected {self.dims}, "
                f"{self.n_cells} values (every cell) or {self.n_active} (the active cells)"
            )
        # inactive cells have no values (GRDECL writers fill them with 0)
        with np.errstate(invalid="ignore"):
            fill = np.abs(np.abs(out) / UNDEF - 1.0) <= UNDEF_TOLERANCE
        out[~np.isfinite(out) | fill | ~self.active] = np.nan
        return out

    @property
    def names(self) -> list:
        """Every property name, static then per-step."""
        return [*self.properties, *(n for n in self.steps if n not in self.properties)]

    def values(self, name: str, step: int | None = None) -> np.ndarray:
        """A property as (nx, ny, nz) float64 (NaN undefined); per-step ones at ``step``
        (default 0)."""
        if name in self.properties and (step is None or name not in self.steps):
            return self.properties[name]
        if name in self.steps:
            return self.steps[name][self._step(step)]
        hint = "".join(f"; {m}" for m in self.missing.values())
        raise DecalmapsError(
            f"{self.source}: no property {name!r} (properties: {', '.join(self.names) or 'none'}){hint}"
        )

    def _step(self, step):
        if step is None:
            return 0
        if not self.n_steps:
            hint = f"; {self.missing['restart']}" if "restart" in self.missing else ""
            raise DecalmapsError(f"{self.source}: step {step} asked for, but the grid has no per-step properties{hint}")
        k = int(step)
        if not 0 <= k < self.n_steps:
            raise DecalmapsError(f"{self.source}: step {step} outside 0..{self.n_steps - 1}")
        return k

    def centres(self) -> np.ndarray:
        """(nx, ny, nz, 3) cell centres (the mean of the corners; x, y, depth)."""
        return self.corners.mean(axis=3)

    def select(
        self,
        *,
        i_range=None,
        j_range=None,
        k_range=None,
        box=None,
        cut: bool = False,
        where=None,
        zones=None,
        regions=None,
        code_names=None,
    ) -> np.ndarray:
        """The cells a skin encloses: the active cells inside the I / J / K ranges (1-based,
        inclusive) whose centre lies in ``box`` ((x0, y0, depth0), (x1, y1, depth1)), or with
        ``cut`` the active cells outside that selection (a cut-away); of those, the cells where
        ``where`` holds (``"PORO > 0.2 and ..."``) and whose Zone / Region is one of ``zones`` /
        ``regions`` (names or codes; :mod:`decalmaps.core.filters`). ``cut`` inverts the ranges
        and the box only, never the filters."""
        inside = np.zeros(self.dims, bool)
        (i0, i1), (j0, j1), (k0, k1) = (
            _range(r, n, name)
            for r, n, name in zip((i_range, j_range, k_range), self.dims, ("i_range", "j_range", "k_range"))
        )
        inside[i0 : i1 + 1, j0 : j1 + 1, k0 : k1 + 1] = True
        if box is not None:
            try:
                lo, hi = np.sort(np.asarray(box, np.float64).reshape(2, 3), axis=0)
            except ValueError:
                raise DecalmapsError(f"box: expected ((x0, y0, depth0), (x1, y1, depth1)), got {box!r}") from None
            c = self.centres()
            inside &= np.all((c >= lo) & (c <= hi), axis=-1)
        elif cut and all(r is None for r in (i_range, j_range, k_range)):
            raise DecalmapsError("cut: give the cells to cut away (i_range, j_range, k_range or box)")
        shown = self.active & (~inside if cut else inside)
        if where is not None or zones is not None or regions is not None:
            if where is not None:
                shown &= where_mask(self, where)
            if zones is not None:
                shown &= code_mask(self, zones, kind="zone", code_names=code_names)
            if regions is not None:
                shown &= code_mask(self, regions, kind="region", code_names=code_names)
        if not shown.any():
            raise DecalmapsError(f"{self.source}: the selection leaves no active cell to draw")
        return shown

    def skin(self, *, z_scale: float = 1.0, step: int | None = None, **selection) -> "GridSkin":
        """The closed skin of the active cells (or of a :meth:`select` ion): their outer faces
        and the fault walls, z up with depths times ``z_scale``, properties at ``step``."""
        z_scale = float(z_scale)
        if not (np.isfinite(z_scale) and z_scale > 0):
            raise DecalmapsError(f"z_scale must be a positive number, got {z_scale}")
        if not self.active.any():
            raise DecalmapsError(f"{self.source}: the grid has no active cells")
        return GridSkin(self, self.select(**selection), z_scale=z_scale, step=self._step(step))

    def __repr__(self):
        nx, ny, nz = self.dims
        steps = f", {self.n_steps} steps" if self.n_steps else ""
        return (
            f"ReservoirGrid({nx} x {ny} x {nz}, {self.n_active} active, properties: "
            f"{', '.join(self.names) or 'none'}{steps}; {self.source})"
        )


def _outward(grid, raw, z_scale):
    """Per triangle, its cell's axis direction (low face centre -> high face centre), signed by
    the side the triangle lies on, in the skin's coordinates."""
    i, j, k = grid.cell_ijk(raw["cells"])
    c = grid.corners[i, j, k] * np.array([1.0, 1.0, -z_scale])  # (m, 8, 3)
    out = np.empty((len(c), 3))
    for axis in range(3):
        rows = raw["axis"] == axis
        lo = c[rows][:, list(FACE_CORNERS[(axis, 0)])].mean(axis=1)
        hi = c[rows][:, list(FACE_CORNERS[(axis, 1)])].mean(axis=1)
        out[rows] = hi - lo
    # a cell pinched to zero thickness (Drogon has active ones) has no axis of its own: its top
    # and bottom faces coincide, and both point along its column, down for the bottom face
    k_rows = np.flatnonzero(raw["axis"] == 2)
    size = np.linalg.norm(c[k_rows, 1] - c[k_rows, 0], axis=1) + np.linalg.norm(c[k_rows, 2] - c[k_rows, 0], axis=1)
    flat = k_rows[np.linalg.norm(out[k_rows], axis=1) <= 1e-9 * np.maximum(size, 1e-300)]
    if len(flat):
        pillar = grid.corners[i[flat], j[flat], -1, 4:8].mean(axis=1) - grid.corners[i[flat], j[flat], 0, 0:4].mean(
            axis=1
        )
        pillar *= np.array([1.0, 1.0, -z_scale])
        none = np.linalg.norm(pillar, axis=1) <= 0
        pillar[none] = (0.0, 0.0, -1.0)
        out[flat] = pillar
    return out * np.where(raw["side"] == 1, 1.0, -1.0)[:, None]


class GridSkin:
    """The skin of a grid's shown cells: the triangles, the cell of each, and the surface.

    Attributes
    ----------
    grid : ReservoirGrid
    cells : (m,) int64
        The Eclipse index of the cell each surface face (triangle) belongs to.
    fault : (m,) bool
        True on the pieces of faulted pillar faces (the fault walls).
    axis : (m,) int8
        0, 1, 2: the face is an i, j or k side of its cell.
    half : (m,) int32
        0 or 1: the first or second triangle of its quad (a face or a piece of a fault wall).
    surface : Surface
        z up, every property at ``step`` as cell data, and ``I``, ``J``, ``K`` (1-based).
    """

    def __init__(self, grid: ReservoirGrid, shown, *, z_scale: float, step: int):
        self.grid, self.z_scale, self.step = grid, z_scale, step
        raw = skin_triangles(grid.corners, shown)
        tris = raw["triangles"].copy()
        tris[..., 2] *= -z_scale
        n = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
        edge2 = np.max([np.sum((tris[:, a] - tris[:, (a + 1) % 3]) ** 2, axis=1) for a in range(3)], axis=0)
        keep = np.linalg.norm(n, axis=1) > 1e-9 * edge2
        # wound outwards: along the cell's own axis from its low face to its high face (robust
        # for skewed cells, where the direction to the cell's centre is not)
        inward = np.sum(n * _outward(grid, raw, z_scale), axis=1) < 0
        tris[inward] = tris[inward][:, [0, 2, 1]]
        self.triangles = tris[keep]
        self.cells, self.fault, self.axis = raw["cells"][keep], raw["fault"][keep], raw["axis"][keep]
        self.half = raw["half"][keep].astype(np.int32)  # which triangle of its quad
        self._geometry = Surface(self.triangles.reshape(-1, 3), np.arange(3 * len(self.triangles)).reshape(-1, 3))
        self.surface = self.surface_at(step)

    @property
    def n_faces(self) -> int:
        return len(self.cells)

    def cell_values(self, values) -> np.ndarray:
        """A (nx, ny, nz) array at each face's cell."""
        i, j, k = self.grid.cell_ijk(self.cells)
        return np.asarray(values)[i, j, k]

    def _face_data(self, name, values):
        v = self.cell_values(values)
        if name in self.grid.discrete:
            ok = v[np.isfinite(v)]
            if np.all(ok == np.round(ok)) and (ok.size == 0 or (ok.min() >= 0 and ok.max() < MAX_CATEGORIES)):
                return Categorical(v, self.grid.code_names.get(name))
        return v

    def surface_at(self, step: int) -> Surface:
        """The skin with every static property and the per-step ones at ``step``."""
        g = self.grid
        data = {name: self._face_data(name, vals) for name, vals in g.properties.items()}
        if g.n_steps:
            k = g._step(step)
            data.update({name: self._face_data(name, vals[k]) for name, vals in g.steps.items()})
        for axis, name in enumerate("IJK"):
            data.setdefault(name, g.cell_ijk(self.cells)[axis].astype(np.float64) + 1)
        # a picked point maps back to the file's East, North, depth (before the exaggeration)
        surface = self._geometry.with_data(cell_data=data).with_data_coords(
            DataCoords.grid(z_scale=self.z_scale, units=g.units)
        )
        hint = "; ".join(g.missing.values())
        return surface.with_missing_hint(hint) if hint else surface

    def step_data(self, names=None) -> dict:
        """Per-step properties on the faces, ``{name: (T, m)}``, for a
        :class:`~decalmaps.Timeline` (labels: ``grid.step_labels``)."""
        names = list(self.grid.steps) if names is None else list(names)
        missing = [n for n in names if n not in self.grid.steps]
        if missing:
            raise DecalmapsError(f"{self.grid.source}: {', '.join(missing)} not per-step properties")
        return {n: np.stack([_plain(self._face_data(n, v)) for v in self.grid.steps[n]]) for n in names}

    def wall_area(self) -> float:
        """The area of the fault walls (in the skin's coordinates, depth exaggerated)."""
        t = self.triangles[self.fault]
        return float(0.5 * np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1).sum())


def _plain(values):
    """Per-step arrays are stacked: codes as int32, or floats with NaN where some are undefined."""
    if not isinstance(values, Categorical):
        return values
    c = values.codes
    return c if (c >= 0).all() else np.where(c < 0, np.nan, c.astype(np.float64))
