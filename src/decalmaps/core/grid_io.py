"""Reservoir grid readers: Eclipse EGRID / GRID with INIT and restarts, GRDECL, ROFF.

Through the libraries the field writes these files with (the ``reservoir`` extra): xtgeo reads
the corner-point geometry of EGRID, GRDECL (ASCII and binary) and ROFF (binary and ASCII) grids
and the properties of GRDECL and ROFF files; resfo (which xtgeo itself reads Eclipse files
with) reads the INIT file, the restarts (unified UNRST, or one Xnnnn file per report step, which
xtgeo's restart reader does not take) and the old GRID format (per-cell CORNERS, which xtgeo does
not read). docs/reservoir.md says why these and not others.

The format comes from the file's first bytes, so any file name works; a grid's INIT and restart
files are found beside it by name (CASE.EGRID -> CASE.INIT, CASE.UNRST or CASE.X0000, ...). Every
property is put in Eclipse cell order with NaN for undefined values (ROFF's -999, xtgeo's 1e33,
inactive cells). Discrete properties (ROFF's int and byte arrays, Eclipse integer keywords,
GRDECL's ``*NUM``) stay codes, with the names of their codes where the file has them (ROFF's
code names, which xtgeo reads as ``GridProperty.codes``); Eclipse and GRDECL files carry none.
A file that cannot be read gives one :class:`DecalmapsError` naming it.
"""

from __future__ import annotations

import contextlib
import gc
import os
import re
import tempfile
import warnings
from pathlib import Path

import numpy as np

from .errors import DecalmapsError
from .grid import ReservoirGrid

__all__ = ["read_grid", "is_grid_file", "GRID_SUFFIXES"]

#: suffixes read_mesh hands to read_grid (read_grid itself sniffs the content)
GRID_SUFFIXES = (".egrid", ".grid", ".grdecl", ".bgrdecl", ".roff", ".roffasc", ".roffbin")

#: Eclipse keywords of the right length that are not cell properties
_NOT_PROPERTIES = frozenset(
    "INTEHEAD LOGIHEAD DOUBHEAD SEQNUM TABDIMS TAB IGRP SGRP XGRP ZGRP IWEL SWEL XWEL ZWEL ICON "
    "SCON XCON DLYTIM HIDDEN REGDIMS REGRPT FIPFAMNA STARTSOL ENDSOL FILEHEAD GRIDHEAD MAPAXES "
    "MAPUNITS GRIDUNIT COORD ZCORN ACTNUM CORSNUM HOSTNUM SPECGRID COORDS CORNERS DIMENS RADIAL "
    "ENDGRID NNC1 NNC2 NNCHEAD NNCL NNCG ECHO NOECHO".split()
)
#: GRDECL keywords that describe the grid, not a property
_GRDECL_GRID = frozenset("SPECGRID COORD ZCORN ACTNUM MAPAXES MAPUNITS GRIDUNIT GDORIENT COORDSYS ECHO NOECHO".split())
_LENGTH_UNITS = {"METRES": "metres", "FEET": "feet", "CM": "cm"}
#: GRDECL keywords without a record
_NO_RECORD = frozenset("ECHO NOECHO".split())
_UNIT_SYSTEMS = {1: "METRIC", 2: "FIELD", 3: "LAB", 4: "PVT-M"}
_UNITS = {  # (METRIC, FIELD, LAB) units of common Eclipse keywords
    "PRESSURE": ("bar", "psia", "atm"),
    "PERMX": ("mD", "mD", "mD"),
    "PERMY": ("mD", "mD", "mD"),
    "PERMZ": ("mD", "mD", "mD"),
    "DEPTH": ("m", "ft", "cm"),
    "TOPS": ("m", "ft", "cm"),
    "DX": ("m", "ft", "cm"),
    "DY": ("m", "ft", "cm"),
    "DZ": ("m", "ft", "cm"),
    "PORV": ("rm3", "rb", "rcc"),
    "PORO": ("fraction",) * 3,
    "NTG": ("fraction",) * 3,
    "SWAT": ("fraction",) * 3,
    "SOIL": ("fraction",) * 3,
    "SGAS": ("fraction",) * 3,
}


def _need(module: str):
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError:
        raise DecalmapsError(
            f"reading reservoir grids needs {module}: pip install 'decalmaps[reservoir]' (xtgeo, resfo)"
        ) from None


def is_grid_file(path) -> bool:
    """Whether ``path`` names a grid by its suffix (EGRID, GRID, GRDECL, BGRDECL, ROFF)."""
    return Path(os.fspath(path)).suffix.lower() in GRID_SUFFIXES


# ---------------------------------------------------------------------- what a file holds
def _kind(path: Path) -> str:
    """egrid | grid | bgrdecl | grdecl | roff | init | unrst | restart, from the content."""
    if not path.exists():
        raise DecalmapsError(f"grid file not found: {path}")
    if path.is_dir():
        raise DecalmapsError(f"{path} is a folder, not a grid file")
    with open(path, "rb") as fh:
        head = fh.read(4096)
    if not head:
        raise DecalmapsError(f"{path}: the file is empty")
    if head.startswith((b"roff-bin", b"roff-asc")):
        return "roff"
    if head[:4] == b"\x00\x00\x00\x10":  # an unformatted Fortran record of 16 bytes: a keyword header
        first = head[4:12].decode("ascii", "replace").strip()
        if first in ("FILEHEAD", "GRIDHEAD"):
            return "egrid"
        if first == "SPECGRID":
            return "bgrdecl"
        if first == "SEQNUM":
            return "unrst"
        keywords = _eclipse_keywords(path)
        if "CORNERS" in keywords:
            return "grid"
        if "INTEHEAD" in keywords:
            return "restart" if "STARTSOL" in keywords or re.search(r"\.[XF]\d{4}$", path.name, re.I) else "init"
        return "bgrdecl"  # bare keyword records: binary GRDECL properties
    if b"\x00" in head:
        raise DecalmapsError(f"{path}: not a grid file this reader knows (EGRID, GRID, GRDECL, ROFF, INIT, UNRST)")
    return "grdecl"


def _eclipse_keywords(path: Path, limit: int = 200000) -> set:
    resfo = _need("resfo")

    def read():
        names = set()
        for n, item in enumerate(resfo.lazy_read(str(path))):
            names.add(item.read_keyword().strip())
            if n > limit:
                break
        return names

    return _parse(path, "Eclipse file", read)


def _parse(p: Path, what: str, read):
    """``read()``, with whatever the parsing library raises on a bad or truncated file as one
    :class:`DecalmapsError` naming it. A failing parser may leave its file open; the handle is
    closed with the dropped traceback, inside this filter, so no ResourceWarning escapes."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ResourceWarning)
        try:
            return read()
        except DecalmapsError:
            raise
        except (Exception, SystemExit) as exc:  # noqa: BLE001 - the libraries raise many types (even exits)
            message = f"{p}: not a readable {what} ({_say(exc)})"
        gc.collect()
    raise DecalmapsError(message)


def _say(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


# ---------------------------------------------------------------------- the public reader
def read_grid(path, *, properties=(), restart: bool = True, steps=()) -> ReservoirGrid:
    """Read a corner-point grid with its properties.

    Parameters
    ----------
    path : str or Path
        EGRID, GRID, GRDECL (ASCII or binary) or ROFF (binary or ASCII) grid; the format is read
        from the content. A GRDECL or ROFF grid file's properties come with it; an Eclipse grid's
        INIT and restart (UNRST, or X0000, X0001, ...) are found beside it by name.
    properties : sequence of paths
        More property files: INIT, UNRST / Xnnnn restarts, GRDECL, ROFF.
    restart : bool
        Read the restart found beside an Eclipse grid (every report step).
    steps : sequence of paths
        Property files (ROFF, GRDECL, INIT), one per report step: the per-step properties of a
        model saved one file per date (``model--pressure--20180101.roff``, ...). Each step's label
        is the date in its file name (``YYYYMMDD`` or ``YYYY-MM-DD``; the steps are then put in
        date order), else the file name. Not with a restart of its own.

    Returns
    -------
    ReservoirGrid
        Static properties, the restart's per-step ones (``step_labels``: the report dates), the
        length unit of the coordinates and, for Eclipse files, the units of common keywords.

    Examples
    --------
    Not run in the tests: it needs the Brugge files (``decalmaps data fetch``) and the
    reservoir extra.

    >>> grid = read_grid("BRUGGE_0000.EGRID")  # doctest: +SKIP
    >>> grid.skin(z_scale=5, step=10).surface["SWAT"]  # doctest: +SKIP
    """
    p = Path(os.fspath(path))
    dated = list(steps)  # the name ``steps`` is the per-step arrays below
    kind = _kind(p)
    if kind not in ("egrid", "grid", "grdecl", "bgrdecl", "roff"):
        raise DecalmapsError(f"{p}: a {kind.upper()} file holds properties, not a grid; give the grid file")
    geometry = _read_geometry(p, kind)
    props, steps, labels, discrete, units, names = {}, {}, None, set(), {}, {}
    files = [(p, kind)] if kind in ("grdecl", "bgrdecl", "roff") else []
    if kind in ("egrid", "grid"):
        files += _beside(p, restart)
    for extra in properties:
        e = Path(os.fspath(extra))
        files.append((e, _kind(e)))
    for f, k in files:
        if k in ("unrst", "restart") and steps:
            continue  # X files beside a grid are read as one sequence below
        if k in ("init", "grdecl", "bgrdecl", "roff"):
            got, codes, u, code_names = _static(f, k, geometry)
            props.update(got)
            discrete |= codes
            units.update(u)
            names.update(code_names)
        elif k in ("unrst", "restart"):
            seq = [f] if k == "unrst" else [x for x, kx in files if kx == "restart"]
            steps, labels, codes, u = _restart(seq, geometry)
            discrete |= codes
            units.update(u)
        else:
            raise DecalmapsError(f"{f}: a grid file, not a property file")
    if dated:
        if labels is not None:
            raise DecalmapsError(f"{p}: has report steps of its own (a restart); steps= files would replace them")
        steps, labels, codes, u, named = _dated_steps(dated, geometry)
        discrete |= codes
        units.update(u)
        names.update(named)  # a discrete property's code names (Facies: Sand, Shale, ...)
    grid = ReservoirGrid(
        geometry["corners"],
        geometry["active"],
        properties=props,
        steps=steps,
        step_labels=labels,
        discrete=discrete,
        code_names=names,
        units=geometry["units"],
        property_units=units,
        source=str(p),
    )
    if kind in ("egrid", "grid"):
        grid.missing = _missing_companions(p, {k for _, k in files}, restart)
    return grid


def _missing_companions(p: Path, kinds: set, restart: bool) -> dict:
    """What an Eclipse grid's reader looked for beside it and did not find, with the fix, for
    the errors that follow (an attribute or a step asked for that such a file would hold)."""
    out = {}
    if "init" not in kinds:
        out["init"] = (
            f"no INIT file was found for {p.name} (looked for {p.with_suffix('.INIT')}): give it with "
            f"--property FILE, or put {p.stem}.INIT beside the grid"
        )
    if restart and not kinds & {"unrst", "restart"}:
        out["restart"] = (
            f"no restart was found for {p.name} (looked for {p.with_suffix('.UNRST')} and "
            f"{p.stem}.X0000, .X0001, ...): give it with --property FILE, or put it beside the grid"
        )
    return out


def _beside(p: Path, restart: bool) -> list:
    """An Eclipse grid's INIT and restart files, by the case name (either case of suffix)."""
    stem, folder = p.stem, p.parent
    by_upper = {}
    for f in folder.iterdir() if folder.is_dir() else []:
        if f.stem == stem and f.is_file():
            by_upper.setdefault(f.suffix.upper(), f)
    found = []
    if ".INIT" in by_upper:
        found.append((by_upper[".INIT"], "init"))
    if restart:
        if ".UNRST" in by_upper:
            found.append((by_upper[".UNRST"], "unrst"))
        else:
            xs = sorted((s, f) for s, f in by_upper.items() if re.fullmatch(r"\.X\d{4}", s))
            found += [(f, "restart") for _, f in xs]
    return found


# ---------------------------------------------------------------------- geometry
def _read_geometry(p: Path, kind: str) -> dict:
    if kind == "grid":
        return _read_old_grid(p)
    xtgeo = _need("xtgeo")
    fformat = {"egrid": "egrid", "grdecl": "grdecl", "bgrdecl": "bgrdecl", "roff": "roff"}[kind]

    def read():
        with _readable(p, kind) as src:
            g = xtgeo.grid_from_file(str(src), fformat=fformat)
        corners = np.stack([np.ma.getdata(c.values) for c in g.get_xyz_corners()], axis=-1)
        return g, corners, np.ma.getdata(g.get_actnum().values) > 0

    g, corners, active = _parse(p, f"{kind.upper()} grid", read)
    nx, ny, nz = g.dimensions
    units = getattr(g.units, "name", "") if g.units is not None else ""
    if kind == "egrid":  # xtgeo's units are the map's (MAPUNITS); the grid's are in GRIDUNIT
        units = _grid_unit(p) or units
    return {
        "corners": corners.reshape(nx, ny, nz, 8, 3),
        "active": active.reshape(nx, ny, nz),
        "units": units.lower(),
        "dims": (nx, ny, nz),
    }


@contextlib.contextmanager
def _readable(p: Path, kind: str):
    """The file, or for an ASCII ROFF file with bool arrays spelt True / False (as roffio 1.1
    writes them, for xtgeo's ``roff_ascii`` grids, yet cannot read back) a copy with 1 / 0."""
    if kind == "roff":
        with open(p, "rb") as fh:
            ascii_roff = fh.read(8) == b"roff-asc"
        if ascii_roff:
            text = p.read_text(encoding="ascii", errors="replace")
            if re.search(r"^(True|False)\s*$", text, flags=re.M):
                fixed = re.sub(r"^True\s*$", "1", text, flags=re.M)
                fixed = re.sub(r"^False\s*$", "0", fixed, flags=re.M)
                with tempfile.TemporaryDirectory(prefix="decalmaps-roff-") as folder:
                    copy = Path(folder) / p.name
                    copy.write_text(fixed, encoding="ascii")
                    yield copy
                return
    yield p


def _grid_unit(p: Path) -> str:
    """GRIDUNIT of an Eclipse grid (it comes before the geometry)."""
    resfo = _need("resfo")

    def read():
        for item in resfo.lazy_read(str(p)):
            kw = item.read_keyword().strip()
            if kw == "GRIDUNIT":
                return _LENGTH_UNITS.get(_text(item.read_array()[0]), "")
            if kw in ("COORD", "ZCORN", "CORNERS"):
                break
        return ""

    return _parse(p, "Eclipse grid", read)


def _read_old_grid(p: Path) -> dict:
    """The old Eclipse GRID: DIMENS, then COORDS (i, j, k, index, active) and CORNERS (the 8
    corners' x, y, z in corner order) per cell."""
    resfo = _need("resfo")

    def read():
        dims, units, corners, active, coords = None, "", None, None, None
        for item in resfo.lazy_read(str(p)):
            kw = item.read_keyword().strip()
            if kw == "DIMENS":
                dims = tuple(int(v) for v in item.read_array()[:3])
                corners = np.full((*dims, 8, 3), np.nan)
                active = np.zeros(dims, bool)
            elif kw == "GRIDUNIT":
                units = _LENGTH_UNITS.get(_text(item.read_array()[0]), "")
            elif kw == "COORDS":
                coords = item.read_array()
            elif kw == "CORNERS":
                if dims is None or coords is None:
                    raise DecalmapsError(f"{p}: CORNERS before DIMENS or COORDS")
                i, j, k = (int(v) - 1 for v in coords[:3])
                if not (0 <= i < dims[0] and 0 <= j < dims[1] and 0 <= k < dims[2]):
                    raise DecalmapsError(f"{p}: COORDS names cell ({i + 1}, {j + 1}, {k + 1}) outside {dims}")
                corners[i, j, k] = np.asarray(item.read_array(), np.float64).reshape(8, 3)
                active[i, j, k] = len(coords) > 4 and int(coords[4]) > 0
        return dims, units, corners, active

    dims, units, corners, active = _parse(p, "Eclipse GRID file", read)
    if dims is None:
        raise DecalmapsError(f"{p}: no DIMENS keyword: not an Eclipse GRID file")
    return {"corners": corners, "active": active, "units": units, "dims": dims}


def _text(value) -> str:
    return (value.decode("ascii", "replace") if isinstance(value, bytes) else str(value)).strip()


# ---------------------------------------------------------------------- properties
def _eclipse_units(intehead, names) -> dict:
    system = int(intehead[2]) if len(intehead) > 2 else 1
    col = {1: 0, 2: 1, 3: 2}.get(system)
    out = {n: _UNITS[n][col] for n in names if n in _UNITS and col is not None}
    out["unit system"] = _UNIT_SYSTEMS.get(system, str(system))
    return out


def _check_dims(f: Path, intehead, geometry):
    nx, ny, nz = geometry["dims"]
    want = (nx, ny, nz, int(geometry["active"].sum()))
    got = tuple(int(v) for v in intehead[8:12])
    if got != want:
        raise DecalmapsError(
            f"{f}: written for a {got[0]} x {got[1]} x {got[2]} grid with {got[3]} active cells; "
            f"the grid is {nx} x {ny} x {nz} with {want[3]} active"
        )


def _cell_items(f: Path, geometry, *, split: bool = False) -> list:
    """The INTEHEAD and the cell-sized numeric arrays of an Eclipse file, read lazily (a
    restart's wells and headers are skipped unread); with ``split``, one list per report step
    (a unified restart starts each at SEQNUM)."""
    resfo = _need("resfo")
    n_cells, n_active = int(geometry["active"].size), int(geometry["active"].sum())

    def read():
        blocks = []
        for item in resfo.lazy_read(str(f)):
            kw = item.read_keyword().strip()
            if not blocks or (split and kw == "SEQNUM"):
                blocks.append([])
            if kw == "INTEHEAD":
                blocks[-1].append((kw, np.asarray(item.read_array())))
            elif (
                kw not in _NOT_PROPERTIES
                and item.read_type() in (b"INTE", b"REAL", b"DOUB")
                and item.read_length() in (n_cells, n_active)
            ):
                blocks[-1].append((kw, np.asarray(item.read_array())))
        return blocks

    blocks = _parse(f, "Eclipse file", read)
    for block in blocks:
        head = next((a for k, a in block if k == "INTEHEAD"), None)
        if head is None:
            raise DecalmapsError(f"{f}: no INTEHEAD: not an Eclipse INIT or restart file")
        _check_dims(f, head, geometry)
    if not blocks:
        raise DecalmapsError(f"{f}: the file holds no keywords")
    return blocks


def _props(block) -> tuple:
    """(name -> array, discrete names, INTEHEAD) of one block."""
    props, codes, head = {}, set(), None
    for kw, arr in block:
        if kw == "INTEHEAD":
            head = arr
        elif kw not in props:
            props[kw] = arr
            if arr.dtype.kind in "iu":
                codes.add(kw)
    return props, codes, head


def _static(f: Path, kind: str, geometry) -> tuple:
    """(name -> values, discrete names, units, name -> {code: code name}) of a property file."""
    if kind == "init":
        props, codes, head = _props(_cell_items(f, geometry)[0])
        return props, codes, _eclipse_units(head, props), {}
    props, codes, names = _xtgeo_properties(f, kind, geometry)
    return props, codes, {}, names


def _grdecl_keywords(f: Path) -> list:
    """The property keywords of a GRDECL deck: a keyword heads a record that a '/' ends (a few,
    such as ECHO, stand alone); the grid's own keywords are left out."""
    names, in_record = [], False
    try:
        with open(f, encoding="ascii", errors="replace") as fh:
            for line in fh:
                text = line.split("--", 1)[0].strip()
                if not text:
                    continue
                if not in_record:
                    word = text.split()[0]
                    if re.fullmatch(r"[A-Za-z][A-Za-z0-9_+-]{0,7}", word):
                        names.append(word.upper())
                        in_record = word.upper() not in _NO_RECORD
                        text = text[len(word) :]
                if in_record and "/" in text:
                    in_record = False
    except OSError as exc:
        raise DecalmapsError(f"{f}: cannot read ({exc})") from None
    return [n for n in dict.fromkeys(names) if n not in _GRDECL_GRID]


def _xtgeo_properties(f: Path, kind: str, geometry) -> dict:
    xtgeo = _need("xtgeo")
    nx, ny, nz = geometry["dims"]
    box = xtgeo.create_box_grid((nx, ny, nz))  # carries the dimensions; the geometry is ours
    out, codes, code_names = {}, set(), {}
    names = None if kind == "roff" else (_grdecl_keywords(f) if kind == "grdecl" else _bgrdecl_keywords(f))

    def read():
        if kind == "roff":
            with _readable(f, kind) as src:
                return list(xtgeo.gridproperties_from_file(str(src), fformat="roff", names="all", grid=box))
        return [xtgeo.gridproperty_from_file(str(f), fformat=kind, name=name, grid=box) for name in names]

    props = _parse(f, f"{kind.upper()} property file", read)
    for prop in props:
        values = np.ma.asarray(prop.values)
        if values.shape != (nx, ny, nz):
            raise DecalmapsError(f"{f}: property {prop.name} is {values.shape}, the grid {(nx, ny, nz)}")
        data = np.ma.filled(values.astype(np.float64), np.nan)
        if kind == "roff":
            data[data == -999] = np.nan  # ROFF's undefined value, whether or not the reader masked it
        out[prop.name] = data
        # GRDECL has no types: Eclipse's region keywords (SATNUM, FIPNUM, ...) are codes
        whole = np.isfinite(data).any() and np.all(np.mod(data[np.isfinite(data)], 1) == 0)
        if prop.isdiscrete or (kind != "roff" and prop.name.upper().endswith("NUM") and whole):
            codes.add(prop.name)
            named = {int(c): str(n).strip() for c, n in (getattr(prop, "codes", None) or {}).items()}
            named = {c: n for c, n in named.items() if n and c >= 0}  # unnamed codes print as numbers
            if named:
                code_names[prop.name] = named
    return out, codes, code_names


def _bgrdecl_keywords(f: Path) -> list:
    return [k for k in _eclipse_keywords(f) if k not in _GRDECL_GRID]


_DATE = re.compile(r"(?<!\d)(\d{4})-?(\d{2})-?(\d{2})(?!\d)")


def _dated_steps(files, geometry) -> tuple:
    """Per-step properties from one property file per report step: (name -> per-step arrays,
    labels, discrete names, units, code names), in date order where every file name holds a
    date."""
    paths = [Path(os.fspath(f)) for f in files]
    dates = [_DATE.search(f.stem) for f in paths]
    if all(dates):
        labels = [f"{m[1]}-{m[2]}-{m[3]}" for m in dates]
        order = sorted(range(len(paths)), key=lambda k: labels[k])
        if len({labels[k] for k in order}) < len(order):
            raise DecalmapsError(f"steps: two files have the same date ({', '.join(f.name for f in paths)})")
    else:
        labels, order = [f.stem for f in paths], list(range(len(paths)))
    per_step, codes, units, code_names = [], set(), {}, {}
    for k in order:
        kind = _kind(paths[k])
        if kind not in ("roff", "grdecl", "bgrdecl", "init"):
            raise DecalmapsError(f"{paths[k]}: a step must be a property file (ROFF, GRDECL, INIT), not {kind.upper()}")
        props, c, u, named = _static(paths[k], kind, geometry)
        per_step.append(props)
        codes |= c
        units.update(u)
        code_names.update(named)
    names = list(dict.fromkeys(n for props in per_step for n in props))
    missing = np.full(int(geometry["active"].size), np.nan)  # a property some dates lack
    out = {n: [props.get(n, missing) for props in per_step] for n in names}
    return out, [labels[k] for k in order], codes, units, code_names


def _restart(files, geometry) -> tuple:
    """Every report step of a unified restart (one file) or of X files (one step each):
    (name -> per-step arrays, date labels, discrete names, units)."""
    per_step, labels, codes, head = [], [], set(), None
    for f in files:
        for block in _cell_items(f, geometry, split=True):
            props, c, head = _props(block)
            codes |= c
            if "SWAT" in props and "SOIL" not in props:  # oil fills what water and gas leave
                props["SOIL"] = 1.0 - props["SWAT"] - props.get("SGAS", 0.0)
            per_step.append(props)
            day, month, year = (int(v) for v in head[64:67])
            labels.append(f"{year:04d}-{month:02d}-{day:02d}")
    names = list(dict.fromkeys(n for props in per_step for n in props))
    missing = np.full(int(geometry["active"].size), np.nan)  # a keyword some steps lack (SGAS)
    steps = {n: [props.get(n, missing) for props in per_step] for n in names}
    return steps, labels, codes, _eclipse_units(head, names)
