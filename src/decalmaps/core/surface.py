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

        fn = np.cross(v[tris[:, 1]] - v[tris[:, 0]], v[tris[:, 2]] - v[tris[:, 0]])
        area2 = np.linalg.norm(fn, axis=1)
        # zero area relative to the triangle's own size: one far vertex must not make every
        # other triangle look degenerate
        edge2 = np.max([np.sum((v[tris[:, i]] - v[tris[:, (i + 1) % 3]]) ** 2, axis=1) for i in range(3)], axis=0)
        repeated = (tris[:, 0] == tris[:, 1]) | (tris[:, 1] == tris[:, 2]) | (tris[:, 0] == tris[:, 2])
        with np.errstate(over="ignore", invalid="ignore"):
            degenerate = repeated | ~(area2 > 1e-12 * edge2)
        if degenerate.all():
            raise DecalmapsError(f"the surface is empty: all {len(tris)} triangles are degenerate")
        if degenerate.any():
            warnings.warn(
                f"dropped {int(degenerate.sum())} degenerate triangles (zero area or repeated vertices)",
                stacklevel=2,
            )
            tris, origin, fn = tris[~degenerate], origin[~degenerate], fn[~degenerate]

        tris, fn, flipped = _orient_consistently(tris, fn)
        if flipped:
            warnings.warn(
                f"made the face orientation consistent: flipped {flipped} of {len(tris)} triangles whose "
                "winding disagreed with their neighbours' (their normals pointed the other way)",
                stacklevel=2,
            )
        self._vertices = v
        self._faces = tris.astype(np.int64)
        self._face_origin = origin.astype(np.int64)
        self._n_user_faces = n_user_faces
        self._face_normals_raw = fn

        if normals is None:
            vn = np.zeros_like(v)
            for k in range(3):
                np.add.at(vn, tris[:, k], fn)
            length = np.linalg.norm(vn, axis=1, keepdims=True)
            # isolated vertices get +z rather than NaN; no face uses them
            vn = np.where(length > 0, vn / np.where(length > 0, length, 1), [0.0, 0.0, 1.0])
        else:
            vn = np.array(normals, dtype=np.float64, copy=True)
            if vn.shape != v.shape:
                raise DecalmapsError(f"normals must have shape {v.shape}, got {vn.shape}")
            if not np.isfinite(vn).all():
                raise DecalmapsError("normals contain NaN or inf")
            length = np.linalg.norm(vn, axis=1, keepdims=True)
            if (length == 0).any():
                raise DecalmapsError(f"normals has {int((length == 0).sum())} zero-length rows")
            vn = vn / length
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


def _orient_consistently(tris: np.ndarray, fn: np.ndarray):
    """Flip triangles so that neighbours sharing an edge traverse it in opposite directions.

    Per connected patch (faces joined by manifold edges) the winding that keeps most faces is
    kept; non-orientable patches (a Moebius strip) keep what the BFS tree gives. Returns the
    triangles, their raw normals and the number flipped.
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import breadth_first_order, connected_components

    m = len(tris)
    a, b = tris, np.roll(tris, -1, axis=1)
    lo, hi = np.minimum(a, b).ravel(), np.maximum(a, b).ravel()
    forward = (a < b).ravel()
    face = np.repeat(np.arange(m), 3)
    order = np.lexsort((hi, lo))
    lo, hi, forward, face = lo[order], hi[order], forward[order], face[order]
    same = (lo[1:] == lo[:-1]) & (hi[1:] == hi[:-1])
    # an edge shared by exactly two faces (manifold): a pair (i, i+1) not part of a longer run
    run_start = np.concatenate([[True], ~same])
    run_id = np.cumsum(run_start) - 1
    run_len = np.bincount(run_id)
    pair = same & (run_len[run_id[:-1]] == 2)
    i = np.flatnonzero(pair)
    if i.size == 0:
        return tris, fn, 0
    f1, f2 = face[i], face[i + 1]
    disagree = (forward[i] == forward[i + 1]).astype(np.int8)  # same direction: one of them is flipped
    if not disagree.any():
        return tris, fn, 0
    graph = coo_matrix((np.ones(len(i)), (f1, f2)), shape=(m, m)).tocsr()
    graph = graph + graph.T
    n_comp, comp = connected_components(graph, directed=False)
    lookup = {}
    for x, y, d in zip(f1.tolist(), f2.tolist(), disagree.tolist()):
        lookup[(x, y)] = lookup[(y, x)] = d
    flip = np.zeros(m, bool)
    seen = np.zeros(m, bool)
    for root in range(m):
        if seen[root]:
            continue
        nodes, pred = breadth_first_order(graph, root, directed=False, return_predecessors=True)
        seen[nodes] = True
        for node in nodes[1:]:
            parent = pred[node]
            flip[node] = flip[parent] ^ bool(lookup[(parent, node)])
        if flip[nodes].sum() * 2 > len(nodes):  # keep the majority's winding
            flip[nodes] = ~flip[nodes]
    n = int(flip.sum())
    if n:
        tris = tris.copy()
        tris[flip] = tris[flip][:, ::-1]
        fn = fn.copy()
        fn[flip] = -fn[flip]
    return tris, fn, n


def _readonly(a: np.ndarray) -> np.ndarray:
    view = a.view()
    view.flags.writeable = False
    return view
