"""Surface: a triangle mesh with per-vertex (point) and per-face (cell) attributes.

Design decisions:

* The caller's arrays are copied on the way in; nothing a user passes is ever modified.
* Quads are split into two triangles (0-1-2 and 0-2-3); ``face_origin`` keeps, for each
  triangle, the index of the face the user gave, so per-face data and picking speak in the
  user's numbering.
* Degenerate triangles (repeated indices or zero area) are dropped with one warning that counts
  them; their cell data go with them.
* Normals, when not given, are area-weighted vertex normals (the sum of unnormalised face
  normals), which is what VTK and PyVista compute too.
* Attributes are classified once: float arrays of shape (n,) are ``scalar``, (n, 3) are
  ``vector``, integer / bool / string arrays are ``categorical`` (strings become integer codes
  with the labels kept in ``categories``).
* Categories are integer codes, never interpolated; a name per code is optional (given as
  strings, with :class:`Categorical`, or read from a grid file). Undefined values (NaN, masked
  entries, codes marked undefined) are code :data:`UNDEFINED` (-1): a category of their own,
  drawn in the layer's ``nan_color`` and named "undefined", never an error. Codes stay the
  user's (non-contiguous codes keep their numbers), so a colour, a legend entry and a tooltip
  all speak of the code the file or the user gave.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from typing import Mapping

import numpy as np
from numba import njit

from .errors import DecalmapsError
from .limits import MAX_CATEGORIES

__all__ = ["Attribute", "Categorical", "Surface", "UNDEFINED"]

#: the code of undefined values in a categorical attribute
UNDEFINED = -1


@dataclass(frozen=True)
class Attribute:
    """One named data array on a surface.

    Attributes
    ----------
    values : ndarray
        float32 (n,) for scalar, float32 (n, 3) for vector, int32 (n,) for categorical.
    association : {"point", "cell"}
        Per vertex or per (user) face.
    kind : {"scalar", "vector", "categorical"}
    categories : tuple of str, optional
        The name of each code of a categorical attribute, indexed by code (``""`` for a code
        without a name); empty when no code has a name. Undefined entries have the code
        :data:`UNDEFINED` (-1) in ``values`` and no slot here: :meth:`label` names them.
    """

    values: np.ndarray
    association: str
    kind: str
    categories: tuple = field(default=())

    @property
    def undefined(self) -> np.ndarray:
        """(n,) bool: the undefined entries (code -1 of a categorical, NaN of a scalar)."""
        if self.kind == "categorical":
            return self.values == UNDEFINED
        v = self.values if self.values.ndim == 1 else self.values[:, 0]
        return np.isnan(v)

    @property
    def codes(self) -> tuple:
        """The defined codes of a categorical attribute: those in the data and those named, sorted."""
        if self.kind != "categorical":
            return ()
        present = np.unique(self.values[self.values != UNDEFINED])
        named = [c for c, name in enumerate(self.categories) if name]
        return tuple(int(c) for c in np.union1d(present, np.asarray(named, dtype=np.int64)))

    def label(self, code) -> str:
        """What a legend or tooltip prints for ``code``: its name, the code, or "undefined".

        >>> Attribute(np.array([0, 2, -1], np.int32), "cell", "categorical", ("SHALE", "", "SAND")).label(2)
        'SAND'
        """
        c = int(code)
        if c == UNDEFINED:
            return "undefined"
        name = self.categories[c] if 0 <= c < len(self.categories) else ""
        return name or str(c)


class Categorical:
    """Integer codes with optional names, for ``point_data`` / ``cell_data``.

    Parameters
    ----------
    codes : array_like
        Whole numbers >= 0 (any integer or float dtype). NaN, masked entries of a masked array
        and the codes in ``undefined`` become undefined (code -1).
    names : mapping of int to str, or sequence of str, optional
        A name per code (``{0: "SHALE", 5: "SAND"}``; a sequence is indexed by code). Codes may
        be non-contiguous; a code without a name prints as its number.
    undefined : int or sequence of int
        Codes that mean "no value" (e.g. -999); they become undefined whatever ``names`` says.

    Examples
    --------
    >>> import numpy as np
    >>> c = Categorical([0, 2, -999], {0: "SHALE", 2: "SAND"}, undefined=-999)
    >>> c.codes.tolist(), c.names
    ([0, 2, -1], ('SHALE', '', 'SAND'))
    """

    def __init__(self, codes, names=None, *, undefined=()):
        mask = np.ma.getmaskarray(codes) if np.ma.isMaskedArray(codes) else None
        arr = np.asarray(np.ma.getdata(codes) if mask is not None else codes)
        if arr.ndim != 1 or arr.dtype.kind not in "iubf":
            raise DecalmapsError(f"Categorical codes must be a 1-D array of whole numbers, got {arr.dtype} {arr.shape}")
        v = arr.astype(np.float64)
        bad = np.isnan(v) if mask is None else (mask | np.isnan(v))
        bad |= np.isin(v, np.atleast_1d(np.asarray(undefined, dtype=np.float64)))
        ok = v[~bad]
        if ok.size and not np.all(ok == np.round(ok)):
            raise DecalmapsError("Categorical codes must be whole numbers (or NaN for undefined)")
        if ok.size and (ok.min() < 0 or ok.max() >= MAX_CATEGORIES):
            worst = ok.min() if ok.min() < 0 else ok.max()
            raise DecalmapsError(
                f"Categorical code {worst:g} is outside 0..{MAX_CATEGORIES - 1}; mark fill codes with undefined="
            )
        self.codes = np.where(bad, UNDEFINED, np.nan_to_num(v)).astype(np.int32)
        self.names = _names_by_code(names)


def _names_by_code(names) -> tuple:
    """``names`` (mapping code -> name, or a sequence by code) as a tuple indexed by code."""
    if names is None:
        return ()
    if isinstance(names, Mapping):
        items = {}
        for code, name in names.items():
            if isinstance(code, bool) or not isinstance(code, (int, np.integer)) or not 0 <= code < MAX_CATEGORIES:
                raise DecalmapsError(f"category names: code {code!r} must be an integer in 0..{MAX_CATEGORIES - 1}")
            items[int(code)] = "" if name is None else str(name)
        out = [""] * (max(items) + 1 if items else 0)
        for code, name in items.items():
            out[code] = name
    elif isinstance(names, (str, bytes)):
        raise DecalmapsError(f"category names must be a mapping code -> name or a sequence, got {names!r}")
    else:
        out = ["" if n is None else str(n) for n in names]
    return tuple(out) if any(out) else ()


def _classify(name: str, values, n_expected: int, association: str) -> Attribute:
    if isinstance(values, Attribute):  # kept as it is (with_data passes the others through)
        if values.association != association or len(values.values) != n_expected:
            raise DecalmapsError(f"{association}_data[{name!r}]: an Attribute of another surface")
        return values
    if isinstance(values, Categorical):
        if len(values.codes) != n_expected:
            what = "vertices" if association == "point" else "faces"
            raise DecalmapsError(
                f"{association}_data[{name!r}] has length {len(values.codes)}, but the surface has {n_expected} {what}"
            )
        return Attribute(values.codes.copy(), association, "categorical", values.names)
    arr = np.asarray(values)
    if arr.ndim == 0 or arr.shape[0] != n_expected:
        what = "vertices" if association == "point" else "faces"
        got = "a scalar" if arr.ndim == 0 else f"length {arr.shape[0]}"
        raise DecalmapsError(f"{association}_data[{name!r}] has {got}, but the surface has {n_expected} {what}")
    categories: tuple = ()
    if arr.dtype.kind in "USO":
        labels, codes = np.unique(arr.astype(str), return_inverse=True)
        return Attribute(codes.astype(np.int32), association, "categorical", tuple(labels))
    if arr.dtype.kind in "iub":
        if arr.ndim != 1:
            raise DecalmapsError(
                f"{association}_data[{name!r}]: integer (categorical) data must be 1-D, got shape {arr.shape}"
            )
        if arr.size and (int(arr.min()) < 0 or int(arr.max()) >= MAX_CATEGORIES):
            bad = int(arr.min()) if int(arr.min()) < 0 else int(arr.max())
            raise DecalmapsError(
                f"{association}_data[{name!r}]: category code {bad} is outside 0..{MAX_CATEGORIES - 1}; "
                "use codes 0, 1, 2, ... (pass the labels as strings, or Categorical(codes, names, "
                "undefined=...) for fill codes)"
            )
        return Attribute(arr.astype(np.int32), association, "categorical", categories)
    if arr.dtype.kind != "f":
        raise DecalmapsError(f"{association}_data[{name!r}] has unsupported dtype {arr.dtype}")
    if arr.ndim == 1:
        kind = "scalar"
    elif arr.ndim == 2 and arr.shape[1] == 3:
        kind = "vector"
    elif arr.ndim == 2 and arr.shape[1] == 1:
        arr, kind = arr[:, 0], "scalar"
    else:
        raise DecalmapsError(f"{association}_data[{name!r}] must have shape (n,) or (n, 3), got {arr.shape}")
    if np.isinf(arr).any():
        raise DecalmapsError(f"{association}_data[{name!r}] contains inf")
    # NaN is legal in scalar data (drawn with nan_color); it is rejected where it would
    # propagate into geometry (vector fields used for orientation are checked there).
    return Attribute(np.array(arr, dtype=np.float32), association, kind, categories)


class Surface:
    """A triangle surface with attributes.

    Parameters
    ----------
    vertices : array_like, shape (n, 3)
        Vertex positions (world units).
    faces : array_like, shape (m, 3) or (m, 4)
        Triangle or quad vertex indices; quads are split into two triangles.
    normals : array_like, shape (n, 3), optional
        Per-vertex normals; area-weighted normals are computed when omitted.
    point_data, cell_data : mapping of str to array_like, optional
        Per-vertex and per-face attributes (names as in PyVista).
    up : (3,) array_like, optional
        The surface's up direction, the default up of cameras that frame it; +z when not given.
        :func:`~decalmaps.read_mesh` sets +y for the formats whose convention it is (OBJ, PLY,
        OFF: scanned and modelled objects), so a scanned model stands on its feet.
    trusted_winding : bool
        The caller vouches that neighbouring faces already wind consistently (a mesh from a
        writer that guarantees it), so the orientation check and repair are skipped. Off by
        default: a face whose winding disagrees with its neighbours' is flipped, with a warning
        that counts them. With it on, such a face keeps its winding and its normal.

    Examples
    --------
    >>> import numpy as np, decalmaps as dm
    >>> s = dm.Surface(np.eye(3), [[0, 1, 2]], point_data={"t": [0.0, 0.5, 1.0]})
    >>> s.n_faces, s["t"].kind
    (1, 'scalar')
    """

    def __init__(
        self,
        vertices,
        faces,
        *,
        normals=None,
        point_data: Mapping | None = None,
        cell_data: Mapping | None = None,
        up=None,
        trusted_winding: bool = False,
    ):
        up = (0.0, 0.0, 1.0) if up is None else up
        up_arr = np.asarray(up, dtype=np.float64)
        if up_arr.shape != (3,) or not np.isfinite(up_arr).all() or not np.any(up_arr):
            raise DecalmapsError(f"up must be a non-zero (x, y, z), got {up!r}")
        self._up = up_arr / np.linalg.norm(up_arr)
        try:
            v = np.array(vertices, dtype=np.float64, copy=True)
        except (TypeError, ValueError) as exc:
            raise DecalmapsError(f"vertices must be an (n, 3) array of numbers ({exc})") from None
        if v.ndim != 2 or v.shape[1] != 3:
            raise DecalmapsError(f"vertices must have shape (n, 3), got {v.shape}")
        if v.shape[0] == 0:
            raise DecalmapsError("the surface is empty: vertices has no rows")
        bad = ~np.isfinite(v).all(axis=1)
        if bad.any():
            raise DecalmapsError(f"vertices contain NaN or inf at {int(bad.sum())} rows (first: {int(np.argmax(bad))})")
        try:
            f = np.asarray(faces)
        except (TypeError, ValueError):
            raise DecalmapsError(
                "faces must be an (m, 3) or (m, 4) array: every face needs the same number of "
                "corners (split polygons, or read the file with read_mesh)"
            ) from None
        if f.dtype == object:
            raise DecalmapsError("faces must be an (m, 3) or (m, 4) array of integer indices; got ragged rows")
        if f.size == 0:
            raise DecalmapsError("the surface is empty: faces has no rows")
        if f.dtype.kind not in "iu":
            if f.dtype.kind == "f" and np.all(np.isfinite(f)) and np.all(f == np.round(f)):
                f = f.astype(np.int64)
            else:
                raise DecalmapsError(f"faces must hold integer indices, got dtype {f.dtype}")
        f = np.array(f, dtype=np.int64, copy=True)
        if f.ndim != 2 or f.shape[1] not in (3, 4):
            raise DecalmapsError(f"faces must have shape (m, 3) or (m, 4), got {f.shape}")
        lo, hi = int(f.min()), int(f.max())
        if lo < 0 or hi >= v.shape[0]:
            bad_val = lo if lo < 0 else hi
            raise DecalmapsError(f"faces index vertex {bad_val}, out of range for {v.shape[0]} vertices")
        n_user_faces = f.shape[0]
        if f.shape[1] == 4:
            tris = np.concatenate([f[:, [0, 1, 2]], f[:, [0, 2, 3]]])
            origin = np.concatenate([np.arange(n_user_faces)] * 2)
            order = np.argsort(origin, kind="stable")  # keep both halves of a quad adjacent
            tris, origin = tris[order], origin[order]
        else:
            tris, origin = f, np.arange(n_user_faces)

        # one compiled pass: raw normals and the degenerate test, without (m, 3) temporaries
        fn = np.empty((len(tris), 3))
        degenerate = _face_geometry(v, tris, fn)
        n_degenerate = int(np.count_nonzero(degenerate))
        if n_degenerate == len(tris):
            raise DecalmapsError(f"the surface is empty: all {len(tris)} triangles are degenerate")
        if n_degenerate:
            warnings.warn(
                f"dropped {n_degenerate} degenerate triangles (zero area or repeated vertices)",
                stacklevel=2,
            )
            keep = ~degenerate
            tris, origin, fn = tris[keep], origin[keep], fn[keep]

        if trusted_winding:
            flipped = 0
        else:
            tris, fn, flipped = _orient_consistently(tris, fn, v.shape[0])
        if flipped:
            warnings.warn(
                f"made the face orientation consistent: flipped {flipped} of {len(tris)} triangles whose "
                "winding disagreed with their neighbours' (their normals pointed the other way)",
                stacklevel=2,
            )
        self._vertices = v
        self._faces = tris
        self._face_origin = origin
        self._n_user_faces = n_user_faces
        self._face_normals_raw = fn

        if normals is None:
            vn = _vertex_normals(v.shape[0], tris, fn)
        else:
            vn = np.array(normals, dtype=np.float64, copy=True)
            if vn.shape != v.shape:
                raise DecalmapsError(f"normals must have shape {v.shape}, got {vn.shape}")
            if not np.isfinite(vn).all():
                raise DecalmapsError("normals contain NaN or inf")
            length = np.linalg.norm(vn, axis=1, keepdims=True)
            if (length == 0).any():
                raise DecalmapsError(f"normals has {int((length == 0).sum())} zero-length rows")
            vn /= length
        self._normals = vn

        self._attributes: dict[str, Attribute] = {}
        for name, values in (point_data or {}).items():
            self._attributes[str(name)] = _classify(str(name), values, v.shape[0], "point")
        for name, values in (cell_data or {}).items():
            if str(name) in self._attributes:
                raise DecalmapsError(f"attribute {name!r} given both as point_data and cell_data")
            self._attributes[str(name)] = _classify(str(name), values, n_user_faces, "cell")

    # ------------------------------------------------------------------ accessors
    @property
    def vertices(self) -> np.ndarray:
        """(n, 3) float64 vertex positions (a read-only view)."""
        return _readonly(self._vertices)

    @property
    def faces(self) -> np.ndarray:
        """(m, 3) int64 triangle indices after quad splitting and degenerate removal."""
        return _readonly(self._faces)

    @property
    def face_origin(self) -> np.ndarray:
        """(m,) index of the user's face that each triangle came from."""
        return _readonly(self._face_origin)

    @property
    def normals(self) -> np.ndarray:
        """(n, 3) unit vertex normals."""
        return _readonly(self._normals)

    @property
    def up(self) -> np.ndarray:
        """Unit up direction: the default ``up`` of :meth:`Camera.fit`."""
        return self._up.copy()

    def with_up(self, up) -> "Surface":
        """The same surface with another up direction (shares the arrays)."""
        new = Surface.__new__(Surface)
        new.__dict__.update(self.__dict__)
        u = np.asarray(up, dtype=np.float64)
        if u.shape != (3,) or not np.isfinite(u).all() or not np.any(u):
            raise DecalmapsError(f"up must be a non-zero (x, y, z), got {up!r}")
        new._up = u / np.linalg.norm(u)
        return new

    @property
    def data_coords(self):
        """The world -> data map of the surface's coordinates (:class:`~decalmaps.core.coords.
        DataCoords`): what a picked point is in the file's own coordinates and unit."""
        from .coords import DataCoords

        return getattr(self, "_data_coords", None) or DataCoords()

    def with_data_coords(self, coords) -> "Surface":
        """The same surface (sharing the arrays) whose world coordinates map to the data's by
        ``coords`` (a :class:`~decalmaps.core.coords.DataCoords`)."""
        from .coords import DataCoords

        if not isinstance(coords, DataCoords):
            raise DecalmapsError(f"data_coords must be a DataCoords, got {type(coords).__name__}")
        new = Surface.__new__(Surface)
        new.__dict__.update(self.__dict__)
        new._data_coords = coords
        return new

    def with_missing_hint(self, hint: str) -> "Surface":
        """The same surface (sharing the arrays), whose "no attribute" errors add ``hint``: what
        its reader looked for and did not find (a grid's INIT file), and the fix."""
        new = Surface.__new__(Surface)
        new.__dict__.update(self.__dict__)
        new._missing_hint = str(hint)
        return new

    @property
    def n_vertices(self) -> int:
        """Number of vertices."""
        return self._vertices.shape[0]

    @property
    def n_faces(self) -> int:
        """Number of triangles."""
        return self._faces.shape[0]

    @property
    def attributes(self) -> dict[str, Attribute]:
        """The point and cell attributes by name (a copy of the mapping)."""
        return dict(self._attributes)

    def __getitem__(self, name: str) -> Attribute:
        try:
            return self._attributes[name]
        except KeyError:
            known = ", ".join(sorted(self._attributes)) or "none"
            hint = getattr(self, "_missing_hint", "")
            raise DecalmapsError(
                f"the surface has no attribute {name!r} (known: {known}){'; ' + hint if hint else ''}"
            ) from None

    def __contains__(self, name: str) -> bool:
        return name in self._attributes

    @property
    def face_areas(self) -> np.ndarray:
        """(m,) triangle areas."""
        return 0.5 * np.linalg.norm(self._face_normals_raw, axis=1)

    @property
    def face_normals(self) -> np.ndarray:
        """(m, 3) unit triangle normals (right-hand rule on the index order)."""
        fn = self._face_normals_raw
        return fn / np.linalg.norm(fn, axis=1, keepdims=True)

    @property
    def area(self) -> float:
        """Total area of the triangles."""
        return float(self.face_areas.sum())

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """The minimum and maximum corners of the axis-aligned bounding box."""
        return self._vertices.min(axis=0), self._vertices.max(axis=0)

    @property
    def center(self) -> np.ndarray:
        """Centre of the bounding box."""
        lo, hi = self.bounds
        return 0.5 * (lo + hi)

    @property
    def radius(self) -> float:
        """Radius of the bounding sphere around :attr:`center`."""
        return float(np.linalg.norm(self._vertices - self.center, axis=1).max())

    def triangle_values(self, name: str) -> np.ndarray:
        """Per-triangle values of a cell attribute (expanded through ``face_origin``)."""
        att = self[name]
        if att.association != "cell":
            raise DecalmapsError(f"attribute {name!r} is per point, not per cell")
        return att.values[self._face_origin]

    def with_data(self, *, point_data: Mapping | None = None, cell_data: Mapping | None = None) -> "Surface":
        """A new surface with the same geometry and these attributes added (or replaced)."""
        pd = {k: a for k, a in self._attributes.items() if a.association == "point"}
        cd = {k: a for k, a in self._attributes.items() if a.association == "cell"}
        for k in point_data or {}:
            cd.pop(k, None)  # an attribute replaced by one of the other association
        for k in cell_data or {}:
            pd.pop(k, None)
        pd.update(point_data or {})
        cd.update(cell_data or {})
        new = Surface.__new__(Surface)
        new.__dict__.update(self.__dict__)
        new._attributes = {}
        for name, values in pd.items():
            new._attributes[name] = _classify(name, values, self.n_vertices, "point")
        for name, values in cd.items():
            new._attributes[name] = _classify(name, values, self._n_user_faces, "cell")
        return new

    def __repr__(self) -> str:
        names = ", ".join(f"{k}:{a.association}/{a.kind}" for k, a in self._attributes.items())
        return f"Surface({self.n_vertices} vertices, {self.n_faces} triangles; {names or 'no attributes'})"


@njit(cache=True)
def _face_geometry(v, tris, fn):
    """Raw face normals into ``fn`` and the degenerate mask: repeated corners, or an area that
    vanishes relative to the triangle's longest edge (one far vertex must not make every other
    triangle look degenerate). The arithmetic is numpy's ``cross`` and ``norm`` term by term."""
    m = tris.shape[0]
    degenerate = np.empty(m, np.bool_)
    for f in range(m):
        a, b, c = tris[f, 0], tris[f, 1], tris[f, 2]
        e1x, e1y, e1z = v[b, 0] - v[a, 0], v[b, 1] - v[a, 1], v[b, 2] - v[a, 2]
        e2x, e2y, e2z = v[c, 0] - v[a, 0], v[c, 1] - v[a, 1], v[c, 2] - v[a, 2]
        nx = e1y * e2z - e1z * e2y
        ny = e1z * e2x - e1x * e2z
        nz = e1x * e2y - e1y * e2x
        fn[f, 0], fn[f, 1], fn[f, 2] = nx, ny, nz
        area2 = np.sqrt(nx * nx + ny * ny + nz * nz)
        e3x, e3y, e3z = v[a, 0] - v[c, 0], v[a, 1] - v[c, 1], v[a, 2] - v[c, 2]
        f2x, f2y, f2z = v[c, 0] - v[b, 0], v[c, 1] - v[b, 1], v[c, 2] - v[b, 2]
        edge2 = max(e1x * e1x + e1y * e1y + e1z * e1z, f2x * f2x + f2y * f2y + f2z * f2z)
        edge2 = max(edge2, e3x * e3x + e3y * e3y + e3z * e3z)
        repeated = a == b or b == c or a == c
        # "not >" so that a NaN area (overflow) counts as degenerate
        degenerate[f] = repeated or not (area2 > 1e-12 * edge2)
    return degenerate


@njit(cache=True)
def _vertex_normals(n, tris, fn):
    """Area-weighted vertex normals (the sum of raw face normals), unit length; a vertex no face
    uses gets +z rather than NaN. Summed corner by corner in face order, as ``np.add.at`` does."""
    vn = np.zeros((n, 3))
    for k in range(3):
        for f in range(tris.shape[0]):
            i = tris[f, k]
            vn[i, 0] += fn[f, 0]
            vn[i, 1] += fn[f, 1]
            vn[i, 2] += fn[f, 2]
    for i in range(n):
        length = np.sqrt(vn[i, 0] * vn[i, 0] + vn[i, 1] * vn[i, 1] + vn[i, 2] * vn[i, 2])
        if length > 0:
            vn[i, 0] /= length
            vn[i, 1] /= length
            vn[i, 2] /= length
        else:
            vn[i, 2] = 1.0
    return vn


@njit(cache=True)
def _manifold_neighbours(tris, n_vertices, half, upper, nbr):
    """Per face and corner k, the face across edge (k, k+1) when exactly two faces share that
    edge (-1 otherwise), and whether the two traverse it the same way (one of them is flipped).

    Edges are bucketed by their lower vertex (a counting sort, O(m)); a bucket holds the few
    edges of one vertex, matched by their upper vertex, so the whole pass is linear. ``half``
    and ``upper`` (3 m,) and ``nbr`` (m, 3, all -1) are the caller's, int32 where the counts
    allow: the pass is memory bound."""
    m = tris.shape[0]
    start = np.zeros(n_vertices + 1, np.int64)
    for f in range(m):
        for k in range(3):
            start[min(tris[f, k], tris[f, (k + 1) % 3]) + 1] += 1
    for i in range(n_vertices):
        start[i + 1] += start[i]
    fill = start[:-1].copy()
    # per half-edge 3 f + k, grouped by lower vertex: its id, upper vertex and direction, side
    # by side so that matching within a bucket reads contiguous memory
    forward = np.empty(3 * m, np.bool_)
    for f in range(m):
        for k in range(3):
            a, b = tris[f, k], tris[f, (k + 1) % 3]
            lo = min(a, b)
            t = fill[lo]
            half[t], upper[t], forward[t] = 3 * f + k, max(a, b), a < b
            fill[lo] = t + 1
    same = np.zeros((m, 3), np.bool_)
    for lo in range(n_vertices):
        s, e = start[lo], start[lo + 1]
        for p in range(s, e):
            partner, count = -1, 0
            for q in range(s, e):
                if upper[q] == upper[p]:
                    count += 1
                    if q != p:
                        partner = q
            if count == 2:
                hp = half[p]
                nbr[hp // 3, hp % 3] = half[partner] // 3
                same[hp // 3, hp % 3] = forward[p] == forward[partner]
    return nbr, same


@njit(cache=True)
def _flip_by_patch(nbr, same):
    """Breadth-first over manifold edges from the lowest unvisited face: a face is flipped iff
    its parent is, xor they traverse their edge the same way; per patch the majority's winding
    is kept (a tie keeps the root's)."""
    m = nbr.shape[0]
    flip = np.zeros(m, np.bool_)
    seen = np.zeros(m, np.bool_)
    queue = np.empty(m, np.int64)
    tail = 0
    for root in range(m):
        if seen[root]:
            continue
        first = tail
        head = tail
        queue[tail] = root
        tail += 1
        seen[root] = True
        n_flipped = 0
        while head < tail:
            f = queue[head]
            head += 1
            for k in range(3):
                g = nbr[f, k]
                if g >= 0 and not seen[g]:
                    seen[g] = True
                    flip[g] = flip[f] != same[f, k]
                    n_flipped += flip[g]
                    queue[tail] = g
                    tail += 1
        if 2 * n_flipped > tail - first:
            for t in range(first, tail):
                flip[queue[t]] = not flip[queue[t]]
    return flip


def _orient_consistently(tris: np.ndarray, fn: np.ndarray, n_vertices: int):
    """Flip triangles so that neighbours sharing an edge traverse it in opposite directions.

    Per connected patch (faces joined by manifold edges) the winding that keeps most faces is
    kept; non-orientable patches (a Moebius strip) keep what the breadth-first tree gives.
    Returns the triangles, their raw normals (both modified in place when a face flips; the
    caller owns them) and the number flipped.
    """
    m = len(tris)
    small = 3 * m < 2**31 and n_vertices < 2**31
    index = np.int32 if small else np.int64
    half, upper = np.empty(3 * m, index), np.empty(3 * m, index)
    nbr = np.full((m, 3), -1, index)
    nbr, same = _manifold_neighbours(tris, n_vertices, half, upper, nbr)
    del half, upper
    if not same.any():
        return tris, fn, 0
    flip = _flip_by_patch(nbr, same)
    n = int(np.count_nonzero(flip))
    if n:
        tris[flip] = tris[flip][:, ::-1]
        fn[flip] = -fn[flip]
    return tris, fn, n


def _readonly(a: np.ndarray) -> np.ndarray:
    view = a.view()
    view.flags.writeable = False
    return view
