"""LAS 1.2 / 2.0 well logs (the Canadian Well Logging Society's ASCII format), read here.

A LAS file is a few ``~`` sections of ``MNEM.UNIT  VALUE : DESCRIPTION`` lines (``~V`` version,
``~W`` well: its name, the null value; ``~C`` the curves in column order, the first one the index,
usually measured depth) and the ``~A`` block of numbers. The block is read as one stream of
numbers and cut into rows of as many values as there are curves, which reads wrapped
(``WRAP. YES``) and unwrapped files alike. LAS 3.0 (sections of its own, text columns) is
refused with a message that says so. The format is simple enough that a reader of our own, with
numpy, is shorter than the dependency it would take (lasio), and its errors name the file and the
line.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import DecalmapsError

__all__ = ["LasLogs", "read_las", "is_las"]


@dataclass(frozen=True)
class LasLogs:
    """The curves of a LAS file, on its index (measured depth, increasing).

    Attributes
    ----------
    well : str
        The ``~W`` section's WELL name ("" where it has none).
    index_name : str
        The first curve's mnemonic (DEPT, DEPTH, MD, ...).
    index : (n,) float64
        Its samples, sorted increasing (a file logged upwards is reversed).
    curves : dict of str to (n,) float64
        Every other curve, NaN at the file's null value.
    units : dict of str to str
        Each curve's unit as the file gives it (also the index's).
    source : str
    """

    well: str
    index_name: str
    index: np.ndarray
    curves: dict = field(default_factory=dict)
    units: dict = field(default_factory=dict)
    source: str = "las"


def is_las(path) -> bool:
    """Whether ``path`` starts like a LAS file (its first non-blank character is ``~``)."""
    try:
        with open(path, "rb") as fh:
            head = fh.read(512)
    except OSError:
        return False
    return head.removeprefix(_BOM).lstrip().startswith(b"~")


#: a UTF-8 byte-order mark, which editors on Windows put before the first ``~``
_BOM = b"\xef\xbb\xbf"


def _header_line(line: str):
    """(mnemonic, unit, value) of a ``MNEM.UNIT VALUE : DESCRIPTION`` line, or None."""
    if "." not in line:
        return None
    mnem, rest = line.split(".", 1)
    unit, _, value = rest.partition(" ") if not rest.startswith(" ") else ("", "", rest)
    value = value.rsplit(":", 1)[0] if ":" in value else value
    return mnem.strip(), unit.strip(), value.strip()


def read_las(path) -> LasLogs:
    """Read a LAS 1.2 or 2.0 file's curves.

    Parameters
    ----------
    path : str or Path

    Examples
    --------
    >>> import tempfile
    >>> text = "~V\\nVERS. 2.0 :\\nWRAP. NO :\\n~W\\nNULL. -999.25 :\\nWELL. A-1 :\\n"
    >>> text += "~C\\nDEPT.M :\\nGR.API :\\n~A\\n1000 50\\n1000.5 -999.25\\n"
    >>> p = Path(tempfile.mkdtemp()) / "a.las"
    >>> _ = p.write_text(text)
    >>> logs = read_las(p)
    >>> logs.well, logs.index.tolist(), logs.curves["GR"].tolist(), logs.units["GR"]
    ('A-1', [1000.0, 1000.5], [50.0, nan], 'API')
    """
    p = Path(path)
    if not p.is_file():
        raise DecalmapsError(f"LAS file not found: {p}")
    try:
        text = p.read_bytes().removeprefix(_BOM).decode("latin-1")
    except OSError as exc:
        raise DecalmapsError(f"{p}: cannot read ({exc.strerror or exc})") from None
    section, null, well, version = None, -999.25, "", None
    names, units, data_lines = [], {}, []
    for lineno, raw in enumerate(text.splitlines(), 1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        if line.startswith("~"):
            section = line[1:2].upper()
            continue
        if section == "A":
            data_lines.append((lineno, line))
            continue
        if section not in ("V", "W", "C", "P"):
            continue  # ~Other is free text, and sections of other tools are not ours to read
        entry = _header_line(line)
        if entry is None:
            raise DecalmapsError(f"{p}, line {lineno}: not a 'MNEM.UNIT VALUE : DESCRIPTION' line: {line[:60]!r}")
        mnem, unit, value = entry
        key = mnem.upper()
        if section == "V" and key == "VERS":
            version = value.split()[0] if value else ""
            if version.startswith("3"):
                raise DecalmapsError(f"{p}: LAS {version} is not read (LAS 1.2 and 2.0 are); save it as LAS 2.0")
        elif section == "W" and key == "NULL":
            try:
                null = float(value.split()[0])
            except (ValueError, IndexError):
                raise DecalmapsError(f"{p}, line {lineno}: NULL value {value!r} is not a number") from None
        elif section == "W" and key == "WELL":
            # LAS 1.2 puts a ~W entry's information after the colon ("WELL.  WELL: A-1 ...")
            well = line.split(":", 1)[1].strip() if version and version.startswith("1") and ":" in line else value
        elif section == "C":
            if mnem in units:
                raise DecalmapsError(f"{p}, line {lineno}: curve {mnem!r} is listed twice")
            names.append(mnem)
            units[mnem] = unit
    if not names:
        raise DecalmapsError(f"{p}: no ~C (curve) section: not a LAS file")
    if not data_lines:
        raise DecalmapsError(f"{p}: no ~A (data) section: the file holds no samples")
    try:
        values = np.array(" ".join(line for _, line in data_lines).replace(",", " ").split(), dtype=np.float64)
    except ValueError:
        bad = next(n for n, line in data_lines if not _numbers(line))
        raise DecalmapsError(f"{p}, line {bad}: the ~A block holds something that is not a number") from None
    n = len(names)
    if len(values) % n:
        raise DecalmapsError(
            f"{p}: the ~A block holds {len(values)} numbers, not a whole number of rows of {n} curves "
            f"({', '.join(names)}): a truncated file?"
        )
    table = values.reshape(-1, n)
    table[np.isclose(table, null, rtol=0, atol=1e-9 * max(1.0, abs(null)))] = np.nan
    index = table[:, 0]
    if not np.all(np.isfinite(index)):
        raise DecalmapsError(f"{p}: the index curve {names[0]!r} has undefined samples")
    order = np.argsort(index, kind="stable")
    index, table = index[order], table[order]
    if np.any(np.diff(index) <= 0):
        raise DecalmapsError(f"{p}: the index curve {names[0]!r} repeats a depth")
    return LasLogs(
        well=well,
        index_name=names[0],
        index=index,
        curves={name: table[:, k].copy() for k, name in enumerate(names) if k > 0},
        units=units,
        source=str(p),
    )


def _numbers(line: str) -> bool:
    try:
        np.array(line.replace(",", " ").split(), dtype=np.float64)
    except ValueError:
        return False
    return True
