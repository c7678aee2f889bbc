"""Mesh loading: a file, a meshio mesh or a PyVista PolyData becomes a :class:`Surface`.

meshio reads most formats; two common ones are read here instead because meshio fails on files
scientists really have: OBJ files whose ``vn`` count differs from the ``v`` count (meshio treats
normals as point data and rejects them) and VTK XML PolyData (``.vtp``), which meshio does not
read at all. Polygons with more than four corners are fan-triangulated.

Big meshes come as binary PLY and STL, where meshio spends seconds in Python loops (a ragged
list walked row by row, a sort of every corner). Those two are read here first, straight from
the bytes with numpy (and one compiled hash for STL's shared corners), but only when the file is
exactly what that path understands: anything else (another element, a ragged face list, a
short file, a non-finite coordinate) goes to meshio as before, so a broken file gets meshio's
message whichever path saw it first. Both paths give the same mesh: meshio's vertex order
(STL corners merged in order of first appearance), its point data, its faces.
"""

from __future__ import annotations

import base64
import os
import time
import warnings
import xml.etree.ElementTree as ET
import zlib
from pathlib import Path

import numpy as np
from numba import njit

from .errors import DecalmapsError
from .grid_io import GRID_SUFFIXES, read_grid
from .surface import Surface

__all__ = ["read_mesh", "as_surface"]


#: formats whose convention is +y up (graphics: scanned and modelled objects); others are +z up
Y_UP_SUFFIXES = (".obj", ".ply", ".off", ".gltf", ".glb")


def read_mesh(path, *, progress: bool = False) -> Surface:
    """Read a surface mesh file.

    Parameters
    ----------
    path : str or Path
        ``.obj`` and ``.vtp`` are read natively; reservoir grids (``.egrid``, ``.grid``,
        ``.grdecl``, ``.bgrdecl``, ``.roff``) become their closed skin with every property as
        cell data (:func:`decalmaps.core.grid_io.read_grid` for steps, cut-aways and depth
        exaggeration); every other extension goes through meshio.
    progress : bool
        Print what is being read, the counts read and the seconds spent (useful for big meshes).

    The surface's ``up`` is +y for OBJ, PLY, OFF and glTF files (their convention) and +z
    otherwise; :meth:`Surface.with_up` changes it.

    Examples
    --------
    >>> p = getfixture("tmp_path") / "triangle.obj"
    >>> _ = p.write_text("v 0 0 0\\nv 1 0 0\\nv 0 1 0\\nf 1 2 3\\n")
    >>> surf = read_mesh(p)
    >>> surf.n_faces, surf.up.tolist()  # OBJ files are +y up
    (1, [0.0, 1.0, 0.0])
    """
    p = Path(os.fspath(path))
    t0 = time.perf_counter()
    surface = _read(p, progress)
    if progress:
        print(
            f"decalmaps: {p.name}: {surface.n_vertices} vertices, {surface.n_faces} triangles "
            f"({time.perf_counter() - t0:.1f} s)",
            flush=True,
        )
    if p.suffix.lower() in Y_UP_SUFFIXES:
        surface = surface.with_up((0.0, 1.0, 0.0))
    return surface


#: what a parser of a broken file may raise; each becomes one DecalmapsError naming the file
_MALFORMED = (KeyError, TypeError, ValueError, IndexError, OverflowError, MemoryError, zlib.error, EOFError)


def _read(p: Path, progress: bool) -> Surface:
    if not p.exists():
        raise DecalmapsError(f"mesh file not found: {p}")
    if p.is_dir():
        raise DecalmapsError(f"{p} is a folder, not a mesh file")
    t0 = time.perf_counter()
    if progress:
        print(f"decalmaps: reading {p} ({p.stat().st_size / 1e6:.1f} MB)", flush=True)
    suffix = p.suffix.lower()
    try:
        try:
            if suffix == ".obj":
                return _read_obj(p)
            if suffix == ".vtp":
                return _read_vtp(p)
            if suffix in GRID_SUFFIXES:  # a reservoir grid: its closed skin, every property as cell data
                return read_grid(p).skin().surface
        except _MALFORMED as exc:
            if isinstance(exc, DecalmapsError):
                raise
            raise DecalmapsError(f"{p}: malformed file ({type(exc).__name__}: {exc})") from None
        import meshio

        mesh = None
        try:
            mesh = _read_fast(p, suffix)
        except _MALFORMED as exc:  # a file the fast path misjudged: meshio names what is wrong with it
            if isinstance(exc, DecalmapsError):
                raise
            mesh = None
        try:
            if mesh is None:
                mesh = meshio.read(p)
        except (Exception, SystemExit) as exc:  # meshio raises many types (even exits); name the file
            text = str(exc).strip()
            if not text or text.lstrip("-").isdigit():  # an exit code or a bare number says nothing
                text = f"meshio could not parse it ({type(exc).__name__}{': ' + text if text else ''})"
            raise DecalmapsError(f"could not read mesh file {p}: {text}") from None
        if progress:
            print(
                f"decalmaps: read {len(mesh.points)} vertices, {_n_cells(mesh)} faces "
                f"({time.perf_counter() - t0:.1f} s); checking the surface",
                flush=True,
            )
        try:
            return from_meshio(mesh, name=str(p))
        except _MALFORMED as exc:
            if isinstance(exc, DecalmapsError):
                raise
            raise DecalmapsError(f"{p}: malformed mesh ({type(exc).__name__}: {exc})") from None
    except DecalmapsError as exc:
        if str(p) in str(exc):
            raise
        raise DecalmapsError(f"{p}: {exc}") from exc


def _faces_from_polygons(polys: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Fan-triangulate polygons; returns triangles and the polygon index of each."""
    tris, origin = [], []
    for size in sorted({len(q) for q in polys}):
        idx = [i for i, q in enumerate(polys) if len(q) == size]
        block = np.array([polys[i] for i in idx], dtype=np.int64)
        if size < 3:
            continue
        for k in range(1, size - 1):
            tris.append(block[:, [0, k, k + 1]])
            origin.append(np.array(idx))
    if not tris:
        raise DecalmapsError("no polygons with three or more corners")
    t, o = np.concatenate(tris), np.concatenate(origin)
    order = np.argsort(o, kind="stable")
    return t[order], o[order]


def _read_obj(p: Path) -> Surface:
    fast = _read_obj_fast(p)
    if fast is not None:
        return fast
    return _read_obj_careful(p)


def _read_obj_fast(p: Path) -> Surface | None:
    """The vertices and faces of an OBJ file in two compiled passes over its bytes, or None when
    a line needs the careful reader's judgement (its messages name the line)."""
    buf = np.fromfile(p, dtype=np.uint8)
    counts = _scan_obj(buf, np.zeros(0, np.uint8), np.zeros(0, np.int64), np.zeros(0, np.int64))
    if counts[0] < 0 or counts[1] == 0 or counts[3] == 0:
        return None
    text = np.empty(counts[0], np.uint8)
    corners = np.empty(counts[2], np.int64)
    sizes = np.empty(counts[3], np.int64)
    _scan_obj(buf, text, corners, sizes)
    del buf
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # numpy warns (not raises) where the numbers end early
        try:
            coords = np.fromstring(text.tobytes(), dtype=np.float64, sep=" ")
        except (ValueError, DeprecationWarning):
            return None  # a token float() may still take (1_000) or must name the line
    if len(coords) != 3 * counts[1]:
        return None
    verts = coords.reshape(-1, 3)
    if np.all(sizes == sizes[0]) and sizes[0] in (3, 4):
        return Surface(verts, corners.reshape(-1, int(sizes[0])))
    return Surface(verts, _fan(corners, sizes))


def _fan(corners: np.ndarray, sizes: np.ndarray) -> np.ndarray:
    """Polygons given flat (corners, sizes) as triangles (0, k, k + 1), in polygon order."""
    start = np.concatenate([[0], np.cumsum(sizes)[:-1]])
    n_tri = sizes - 2
    poly = np.repeat(np.arange(len(sizes)), n_tri)
    k = np.arange(n_tri.sum()) - np.repeat(np.cumsum(n_tri) - n_tri, n_tri) + 1
    first = start[poly]
    return np.column_stack([corners[first], corners[first + k], corners[first + k + 1]])


@njit(cache=True)
def _scan_obj(buf, text, corners, sizes):
    """One pass over an OBJ file's bytes: ``v`` lines' first three tokens into ``text`` (space
    separated, for numpy's float parser), ``f`` lines' vertex indices (0-based, negative ones
    resolved) into ``corners`` and their counts into ``sizes``. With empty outputs it only
    counts: (text bytes, vertices, corners, faces); text bytes -1 where the careful reader must
    look (a short vertex line, a bad or zero index, a face of fewer than 3 corners)."""
    fill = sizes.shape[0] > 0
    n, i = buf.shape[0], 0
    n_text, n_v, n_c, n_f = 0, 0, 0, 0
    while i < n:
        end = i
        while end < n and buf[end] != 10 and buf[end] != 13:  # \n or \r ends a line
            end += 1
        if end - i >= 2 and buf[i + 1] == 32 and (buf[i] == 118 or buf[i] == 102):  # "v " or "f "
            j = i + 2
            if buf[i] == 118:
                for _ in range(3):
                    while j < end and (buf[j] == 32 or buf[j] == 9 or buf[j] == 11 or buf[j] == 12):
                        j += 1
                    if j == end:
                        return -1, 0, 0, 0
                    while j < end and not (buf[j] == 32 or buf[j] == 9 or buf[j] == 11 or buf[j] == 12):
                        if fill:
                            text[n_text] = buf[j]
                        n_text += 1
                        j += 1
                    if fill:
                        text[n_text] = 32
                    n_text += 1
                n_v += 1
            else:
                count = 0
                while True:
                    while j < end and (buf[j] == 32 or buf[j] == 9 or buf[j] == 11 or buf[j] == 12):
                        j += 1
                    if j == end:
                        break
                    sign = 1
                    if buf[j] == 45 or buf[j] == 43:  # - or +
                        sign = -1 if buf[j] == 45 else 1
                        j += 1
                    value, digits = 0, 0
                    while j < end and 48 <= buf[j] <= 57:
                        value = value * 10 + (buf[j] - 48)
                        digits += 1
                        j += 1
                    if digits == 0 or digits > 15 or (j < end and buf[j] != 47 and buf[j] != 32 and buf[j] != 9):
                        return -1, 0, 0, 0
                    while j < end and not (buf[j] == 32 or buf[j] == 9 or buf[j] == 11 or buf[j] == 12):
                        j += 1  # the texture / normal indices after "/"
                    if value == 0:
                        return -1, 0, 0, 0
                    index = value - 1 if sign > 0 else n_v - value
                    if index < 0:
                        return -1, 0, 0, 0
                    if fill:
                        corners[n_c] = index
                    n_c += 1
                    count += 1
                if count < 3:
                    return -1, 0, 0, 0
                if fill:
                    sizes[n_f] = count
                n_f += 1
        i = end + 1
    return n_text, n_v, n_c, n_f


def _read_obj_careful(p: Path) -> Surface:
    verts, polys = [], []
    with open(p, "r", errors="replace") as fh:
        for lineno, line in enumerate(fh, 1):
            if line.startswith("v "):
                parts = line.split()
                try:
                    verts.append([float(parts[1]), float(parts[2]), float(parts[3])])
                except (IndexError, ValueError):
                    raise DecalmapsError(f"{p}:{lineno}: bad vertex line {line.strip()!r}") from None
            elif line.startswith("f "):
                try:
                    idx = [int(tok.split("/")[0]) for tok in line.split()[1:]]
                except ValueError:
                    raise DecalmapsError(f"{p}:{lineno}: bad face line {line.strip()!r}") from None
                if len(idx) < 3:
                    raise DecalmapsError(f"{p}:{lineno}: a face needs at least 3 corners, got {line.strip()!r}")
                if 0 in idx:
                    raise DecalmapsError(f"{p}:{lineno}: vertex index 0 in {line.strip()!r}; OBJ indices start at 1")
                # negative indices count back from the vertices read so far (OBJ spec)
                face = [i - 1 if i > 0 else len(verts) + i for i in idx]
                bad = [i for i, k in zip(idx, face) if k < 0 or (i < 0 and k >= len(verts))]
                if bad:
                    raise DecalmapsError(f"{p}:{lineno}: relative index {bad[0]} reaches before the first vertex")
                polys.append(face)
    if not verts or not polys:
        raise DecalmapsError(f"{p}: no vertices or no faces")
    fixed = [np.array(q) for q in polys]
    sizes = {len(q) for q in fixed}
    if sizes in ({3}, {4}):
        return Surface(np.array(verts), np.array(fixed))
    tris, _ = _faces_from_polygons(fixed)
    return Surface(np.array(verts), tris)


_VTK_TYPES = {
    "Int8": np.int8,
    "UInt8": np.uint8,
    "Int16": np.int16,
    "UInt16": np.uint16,
    "Int32": np.int32,
    "UInt32": np.uint32,
    "Int64": np.int64,
    "UInt64": np.uint64,
    "Float32": np.float32,
    "Float64": np.float64,
}


def _read_vtp(p: Path) -> Surface:
    raw = p.read_bytes()
    # The appended block is raw binary after '<AppendedData encoding="raw">' and '_'; the XML
    # parser cannot take it, so cut it off first.
    app_tag = raw.find(b"<AppendedData")
    appended = b""
    encoding = "raw"
    if app_tag >= 0:
        tag_end = raw.find(b">", app_tag)
        head = raw[app_tag:tag_end]
        if b'encoding="base64"' in head:
            encoding = "base64"
        start = raw.find(b"_", tag_end) + 1
        end = raw.rfind(b"</AppendedData>")
        appended = raw[start:end]
        xml_text = raw[:app_tag] + b"</VTKFile>"
    else:
        xml_text = raw
    try:
        root = ET.fromstring(xml_text)
    except ET.ParseError as exc:
        raise DecalmapsError(f"{p}: not a VTK XML file ({exc})") from None
    if root.get("type") != "PolyData":
        raise DecalmapsError(f"{p}: VTK XML type is {root.get('type')!r}, expected 'PolyData'")
    header_t = np.uint64 if root.get("header_type", "UInt32") == "UInt64" else np.uint32
    compressed = root.get("compressor") is not None
    little = root.get("byte_order", "LittleEndian") == "LittleEndian"

    def decode_block(buf: bytes) -> bytes:
        hsize = np.dtype(header_t).itemsize
        if not compressed:
            n = int(np.frombuffer(buf[:hsize], dtype=header_t)[0])
            return buf[hsize : hsize + n]
        nblocks = int(np.frombuffer(buf[:hsize], dtype=header_t)[0])
        hdr = np.frombuffer(buf[: hsize * (3 + nblocks)], dtype=header_t)
        sizes = hdr[3:]
        pos = hsize * (3 + nblocks)
        out = b""
        for s in sizes:
            out += zlib.decompress(buf[pos : pos + int(s)])
            pos += int(s)
        return out

    def read_array(el) -> np.ndarray:
        if el.get("type") not in _VTK_TYPES:
            raise DecalmapsError(f"{p}: DataArray {el.get('Name')!r} has unsupported type {el.get('type')!r}")
        dtype = np.dtype(_VTK_TYPES[el.get("type")])
        if not little:
            dtype = dtype.newbyteorder(">")
        ncomp = int(el.get("NumberOfComponents", "1"))
        fmt = el.get("format", "ascii")
        if fmt == "ascii":
            data = np.array((el.text or "").split(), dtype=dtype)
        elif fmt == "binary":
            data = np.frombuffer(decode_block(base64.b64decode((el.text or "").strip())), dtype=dtype)
        else:
            off = int(el.get("offset"))
            if encoding == "raw":
                data = np.frombuffer(decode_block(appended[off:]), dtype=dtype)
            else:
                data = np.frombuffer(decode_block(base64.b64decode(appended.strip()[off:])), dtype=dtype)
        return data.reshape(-1, ncomp) if ncomp > 1 else data

    piece = root.find("PolyData/Piece")
    if piece is None:
        raise DecalmapsError(f"{p}: no PolyData/Piece element")
    pts_el = piece.find("Points/DataArray")
    polys_el = piece.find("Polys")
    if pts_el is None or polys_el is None:
        raise DecalmapsError(f"{p}: no Points or no Polys")
    points = read_array(pts_el).astype(np.float64)
    arrays = {a.get("Name"): a for a in polys_el.findall("DataArray")}
    if "connectivity" not in arrays or "offsets" not in arrays:
        raise DecalmapsError(f"{p}: Polys lacks its connectivity or offsets array")
    conn = read_array(arrays["connectivity"]).astype(np.int64)
    offsets = read_array(arrays["offsets"]).astype(np.int64)
    if offsets.size == 0 or np.any(np.diff(offsets) < 1) or offsets[0] < 1 or offsets[-1] != len(conn):
        raise DecalmapsError(
            f"{p}: Polys offsets do not describe the connectivity array "
            f"({len(conn)} indices; offsets must rise and end at {len(conn)})"
        )
    if conn.size and (conn.min() < 0 or conn.max() >= len(points)):
        raise DecalmapsError(
            f"{p}: Polys connectivity indexes point {int(conn.max() if conn.max() >= len(points) else conn.min())}, "
            f"out of range for {len(points)} points"
        )
    starts = np.concatenate([[0], offsets[:-1]])
    sizes = offsets - starts
    if np.all(sizes == 3):
        faces = conn.reshape(-1, 3)
    elif np.all(sizes == 4):
        faces = conn.reshape(-1, 4)
    else:
        faces, _ = _faces_from_polygons([conn[s:e] for s, e in zip(starts, offsets)])
    point_data, normals = {}, None
    pd_el = piece.find("PointData")
    normals_name = pd_el.get("Normals") if pd_el is not None else None
    for a in pd_el.findall("DataArray") if pd_el is not None else []:
        if a.get("type") not in _VTK_TYPES:
            warnings.warn(f"{p}: skipped point data {a.get('Name')!r} of type {a.get('type')!r}", stacklevel=3)
            continue
        arr = read_array(a)
        if a.get("Name") == normals_name and arr.shape == points.shape:
            normals = arr
        elif arr.ndim == 1 or arr.shape[1] in (1, 3):
            point_data[a.get("Name")] = arr
    cell_data = {}
    cd_el = piece.find("CellData")
    for a in cd_el.findall("DataArray") if cd_el is not None else []:
        if a.get("type") not in _VTK_TYPES:
            warnings.warn(f"{p}: skipped cell data {a.get('Name')!r} of type {a.get('type')!r}", stacklevel=3)
            continue
        arr = read_array(a)
        if len(arr) == len(offsets) and (arr.ndim == 1 or arr.shape[1] in (1, 3)):
            cell_data[a.get("Name")] = arr
    if faces.shape[0] != len(offsets) and cell_data:
        warnings.warn(
            f"{p}: polygons with more than four corners were split; their cell data were dropped", stacklevel=3
        )
        cell_data = {}
    return Surface(points, faces, normals=normals, point_data=point_data, cell_data=cell_data)


# ---------------------------------------------------------------------- fast binary readers
def _read_fast(p: Path, suffix: str):
    """A ``meshio.Mesh`` read straight from the bytes, or None where meshio must read the file."""
    if suffix == ".ply":
        return _read_ply(p)
    if suffix == ".stl":
        return _read_stl(p)
    return None


def _n_cells(mesh) -> int:
    return sum(len(c.data) for c in mesh.cells)


#: PLY scalar types (the spec's names and the sized aliases) as numpy type codes
_PLY_TYPES = {
    "char": "i1",
    "int8": "i1",
    "uchar": "u1",
    "uint8": "u1",
    "short": "i2",
    "int16": "i2",
    "ushort": "u2",
    "uint16": "u2",
    "int": "i4",
    "int32": "i4",
    "uint": "u4",
    "uint32": "u4",
    "float": "f4",
    "float32": "f4",
    "double": "f8",
    "float64": "f8",
}
_PLY_FORMATS = {b"ascii": None, b"binary_little_endian": "<", b"binary_big_endian": ">"}


def _ply_header(fh):
    """(format, vertex count, [(name, type)], face count, count type, index type), or None when
    the header is not the plain vertex + triangle/quad layout this reader takes."""
    if fh.readline().strip() != b"ply":
        return None
    fmt, elements = None, []
    for _ in range(10_000):  # a header is a few lines; a binary blob with no end_header is not one
        words = fh.readline().split()
        if not words or words[0] in (b"comment", b"obj_info"):
            continue
        if words[0] == b"end_header":
            break
        if words[0] == b"format" and len(words) == 3 and words[1] in _PLY_FORMATS and words[2] == b"1.0":
            fmt = words[1]
        elif words[0] == b"element" and len(words) == 3 and words[2].isdigit():
            elements.append((words[1], int(words[2]), []))
        elif words[0] == b"property" and elements:
            elements[-1][2].append(words[1:])
        else:
            return None
    else:
        return None
    if fmt is None or [e[0] for e in elements] != [b"vertex", b"face"]:
        return None
    (_, nv, vprops), (_, nf, fprops) = elements
    if nv == 0 or nf == 0 or len(fprops) != 1 or len(fprops[0]) != 4:
        return None
    kind, count_t, index_t, name = fprops[0]
    if kind != b"list" or name != b"vertex_indices" or count_t not in (b"uchar", b"uint8", b"int", b"uint"):
        return None
    if index_t.decode() not in ("int", "int32", "uint", "uint32"):
        return None
    props = []
    for prop in vprops:
        if len(prop) != 2 or prop[0].decode() not in _PLY_TYPES:
            return None
        props.append((prop[1].decode(), _PLY_TYPES[prop[0].decode()]))
    names = [n for n, _ in props]
    if len(set(names)) != len(names) or not {"x", "y", "z"} <= set(names):
        return None
    return fmt, nv, props, nf, _PLY_TYPES[count_t.decode()], _PLY_TYPES[index_t.decode()]


def _mesh(points, faces, point_data):
    import meshio

    k = faces.shape[1]
    return meshio.Mesh(points, [("triangle" if k == 3 else "quad", faces)], point_data=point_data)


#: a PLY header longer than this is not one (comments included, they are a few lines)
_PLY_HEADER_MAX = 1 << 20


def _read_ply(p: Path):
    with open(p, "rb") as fh:
        start = fh.read(_PLY_HEADER_MAX)
        if start.startswith(b"ply") and b"end_header" not in start:
            # meshio's reader would wait for end_header forever at the end of the file
            raise DecalmapsError(f"{p}: the PLY header ends without 'end_header' (is the file cut short?)")
        fh.seek(0)
        head = _ply_header(fh)
        if head is None:
            return None
        fmt, nv, props, nf, count_t, index_t = head
        body = fh.read()
    if fmt == b"ascii":
        return _read_ply_ascii(body, nv, props, nf)
    order = _PLY_FORMATS[fmt]
    vtype = np.dtype([(n, order + t) for n, t in props])
    if len(body) < nv * vtype.itemsize + np.dtype(count_t).itemsize:
        return None
    vert = np.frombuffer(body, dtype=vtype, count=nv)
    rest = memoryview(body)[nv * vtype.itemsize :]
    k = int(np.frombuffer(rest, dtype=order + count_t, count=1)[0])  # every face as long as the first?
    if k not in (3, 4):
        return None
    ftype = np.dtype([("n", order + count_t), ("i", order + index_t, (k,))])
    if len(rest) < nf * ftype.itemsize:
        return None
    rec = np.frombuffer(rest, dtype=ftype, count=nf)
    if not np.all(rec["n"] == k):
        return None  # a ragged list: meshio walks it
    points = np.column_stack([vert["x"], vert["y"], vert["z"]])
    point_data = {n: vert[n] for n, _ in props if n not in ("x", "y", "z")}
    return _mesh(points, rec["i"], point_data)


def _read_ply_ascii(body: bytes, nv: int, props, nf: int):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # numpy warns (not raises) where the numbers end early
        try:
            numbers = np.fromstring(body, dtype=np.float64, sep=" ")
        except (ValueError, DeprecationWarning):
            return None
    n_vert = nv * len(props)
    if len(numbers) <= n_vert or (len(numbers) - n_vert) % nf:
        return None
    vert = numbers[:n_vert].reshape(nv, len(props))
    rows = numbers[n_vert:].reshape(nf, -1)
    k = rows.shape[1] - 1
    if k not in (3, 4) or not np.all(rows[:, 0] == k):
        return None
    names = [n for n, _ in props]
    for j, (_, t) in enumerate(props):  # integer properties must hold whole numbers
        if np.dtype(t).kind in "iu" and not np.all(vert[:, j] == np.round(vert[:, j])):
            return None
    points = vert[:, [names.index("x"), names.index("y"), names.index("z")]]
    point_data = {n: vert[:, j].astype(t) for j, (n, t) in enumerate(props) if n not in ("x", "y", "z")}
    return _mesh(points, rows[:, 1:].astype(np.int64), point_data)


#: a binary STL facet: normal, three corners, attribute byte count
_STL_FACET = np.dtype([("normal", "<f4", (3,)), ("facet", "<f4", (3, 3)), ("attr", "<u2")])


def _read_stl(p: Path):
    size = p.stat().st_size
    if size < 84:
        return None
    with open(p, "rb") as fh:
        fh.seek(80)
        n = int(np.frombuffer(fh.read(4), dtype="<u4")[0])
        if n == 0 or 84 + 50 * n != size:  # meshio's test for binary; ASCII STL goes to meshio
            return None
        corners = np.fromfile(fh, dtype=_STL_FACET, count=n)["facet"].reshape(-1, 3)
    if not np.isfinite(corners).all():
        return None  # meshio keeps every NaN corner apart; the surface then names them
    size = 1 << int(2 * len(corners) - 1).bit_length()  # a power of two, at most half full
    table = np.full(size, -1, np.int32 if len(corners) < 2**31 else np.int64)
    first, inverse = _merge_corners(np.ascontiguousarray(corners).view(np.uint32), table)
    return _mesh(corners[first], inverse.reshape(-1, 3), {})


@njit(cache=True)
def _merge_corners(bits, table):
    """Merge equal corners (by value: -0 equals +0), in order of first appearance.

    An open-addressing hash over the float bit patterns: linear in the corner count, where a
    sort of every corner costs seconds at millions of triangles. Returns the first occurrence
    of each distinct corner and each corner's index among them; ``table`` is the (power of two,
    all -1) hash table."""
    n = bits.shape[0]
    mask = table.shape[0] - 1
    first = np.empty(n, np.int64)
    inverse = np.empty(n, np.int64)
    n_unique = 0
    for i in range(n):
        x, y, z = np.int64(bits[i, 0]), np.int64(bits[i, 1]), np.int64(bits[i, 2])
        x = 0 if x == 0x80000000 else x
        y = 0 if y == 0x80000000 else y
        z = 0 if z == 0x80000000 else z
        h = (x * 73856093) ^ (y * 19349663) ^ (z * 83492791)
        h ^= h >> 17
        slot = h & mask
        while True:
            j = table[slot]
            if j < 0:
                table[slot] = n_unique
                first[n_unique] = i
                inverse[i] = n_unique
                n_unique += 1
                break
            r = first[j]
            rx, ry, rz = np.int64(bits[r, 0]), np.int64(bits[r, 1]), np.int64(bits[r, 2])
            rx = 0 if rx == 0x80000000 else rx
            ry = 0 if ry == 0x80000000 else ry
            rz = 0 if rz == 0x80000000 else rz
            if rx == x and ry == y and rz == z:
                inverse[i] = j
                break
            slot = (slot + 1) & mask
    return first[:n_unique].copy(), inverse


def from_meshio(mesh, *, name: str = "mesh") -> Surface:
    """Convert a ``meshio.Mesh`` (its triangle and quad cells) to a :class:`Surface`."""
    blocks = [(i, c) for i, c in enumerate(mesh.cells) if c.type in ("triangle", "quad")]
    if not blocks:
        types = ", ".join(sorted({c.type for c in mesh.cells})) or "none"
        raise DecalmapsError(f"{name}: no triangle or quad cells (cell types: {types})")
    if len({c.type for _, c in blocks}) > 1:
        # mixed triangles and quads: split quads here so one (m, 3) array results
        faces = []
        for _, c in blocks:
            d = np.asarray(c.data)
            if c.type == "quad":
                d = np.concatenate([d[:, [0, 1, 2]], d[:, [0, 2, 3]]])
            faces.append(d)
        faces = np.concatenate(faces)
        cell_data = {}
        if mesh.cell_data:
            warnings.warn(f"{name}: mixed triangle and quad blocks; their cell data were dropped", stacklevel=3)
    else:
        faces = np.asarray(blocks[0][1].data)
        if len(blocks) > 1:
            faces = np.concatenate([np.asarray(c.data) for _, c in blocks])
        cell_data = {}
        for key, per_block in mesh.cell_data.items():
            parts = [np.asarray(per_block[i]) for i, _ in blocks]
            arr = np.concatenate(parts)
            if arr.ndim == 1 or (arr.ndim == 2 and arr.shape[1] in (1, 3)):
                cell_data[key] = arr
    point_data = {
        k: np.asarray(v)
        for k, v in mesh.point_data.items()
        if np.asarray(v).ndim == 1 or np.asarray(v).shape[1] in (1, 3)
    }
    normals = None
    for key in ("Normals", "normals", "obj:vn"):
        if key in point_data and point_data[key].shape == mesh.points[:, :3].shape:
            normals = point_data.pop(key)
            break
    pts = np.asarray(mesh.points, dtype=np.float64)
    if pts.shape[1] == 2:
        pts = np.column_stack([pts, np.zeros(len(pts))])
    return Surface(pts, faces, normals=normals, point_data=point_data, cell_data=cell_data)


def as_surface(obj) -> Surface:
    """Accept a :class:`Surface`, a path, a meshio mesh or a PyVista PolyData.

    Parameters
    ----------
    obj : Surface, str, Path, meshio.Mesh or pyvista.PolyData
        A path is read by :func:`read_mesh`; a surface is returned as it is.
    """
    if isinstance(obj, Surface):
        return obj
    if isinstance(obj, (str, os.PathLike)):
        return read_mesh(obj)
    if hasattr(obj, "cells") and hasattr(obj, "points") and hasattr(obj, "cell_data"):
        return from_meshio(obj)
    if hasattr(obj, "faces") and hasattr(obj, "points") and hasattr(obj, "point_data"):
        # PyVista PolyData: faces is a flat [n, i0, ..., n, ...] array
        if hasattr(obj, "triangulate"):
            obj = obj.triangulate()
        flat = np.asarray(obj.faces)
        faces = flat.reshape(-1, 4)[:, 1:]
        pd = {k: np.asarray(obj.point_data[k]) for k in obj.point_data.keys()}
        cd = {k: np.asarray(obj.cell_data[k]) for k in obj.cell_data.keys()}
        return Surface(np.asarray(obj.points), faces, point_data=pd, cell_data=cd)
    raise DecalmapsError(f"cannot make a surface from {type(obj).__name__}")
