"""Cell filters: a property range (``"PORO > 0.2 and K <= 10"``) and named zones or regions.

The expression is parsed here, never evaluated: a clause is ``NAME OP NUMBER`` (OP one of
``< <= > >= == !=``), clauses are joined by ``and`` (case-insensitive); the names are the grid's
properties, matched exactly. A cell passes when every clause holds; an undefined value (NaN)
never passes. Zones and regions are chosen by the names of their codes (``Valysar``) or by the
codes themselves (``"2"``), looked up in the code names of the grid's discrete property whose
name is ``Zone`` / ``Region`` in any case (``ZONE``, ``zones``...): ``grid.code_names``, or
those :func:`decalmaps.core.surface_io.read_code_names` reads from a ROFF file.

The mask these give is one more selection for :meth:`ReservoirGrid.select`, so the skin of the
filtered cells is rebuilt closed by the same algorithm as any cut-away.
"""

from __future__ import annotations

import operator
import re

import numpy as np

from .errors import DecalmapsError

__all__ = ["parse_where", "where_mask", "code_mask"]

_OPS = {"<": operator.lt, "<=": operator.le, ">": operator.gt, ">=": operator.ge, "==": operator.eq, "!=": operator.ne}
_CLAUSE = re.compile(
    r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*(<=|>=|==|!=|<|>)\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*$"
)


def parse_where(text: str) -> list[tuple[str, str, float]]:
    """``"PORO > 0.2 and NTG >= 0.5"`` -> ``[("PORO", ">", 0.2), ("NTG", ">=", 0.5)]``.

    >>> parse_where("PORO > 0.2 AND K<=1e3")
    [('PORO', '>', 0.2), ('K', '<=', 1000.0)]
    """
    if not isinstance(text, str) or not text.strip():
        raise DecalmapsError(f"where: expected 'NAME OP NUMBER [and ...]', got {text!r}")
    clauses = []
    for part in re.split(r"\s+and\s+", text.strip(), flags=re.IGNORECASE):
        m = _CLAUSE.match(part)
        if not m:
            raise DecalmapsError(
                f"where: cannot read {part.strip()!r}: write NAME OP NUMBER (OP one of {' '.join(_OPS)}), "
                "clauses joined by 'and'"
            )
        clauses.append((m.group(1), m.group(2), float(m.group(3))))
    return clauses


def where_mask(grid, where) -> np.ndarray:
    """(nx, ny, nz) bool: the cells where every clause of ``where`` (a string or parsed
    clauses) holds; NaN fails every clause."""
    clauses = parse_where(where) if isinstance(where, str) else list(where)
    mask = np.ones(grid.dims, bool)
    for name, op, value in clauses:
        if name not in grid.names:
            raise DecalmapsError(f"where: no property {name!r} (properties: {', '.join(grid.names) or 'none'})")
        v = grid.values(name)
        with np.errstate(invalid="ignore"):
            mask &= np.isfinite(v) & _OPS[op](v, value)
    return mask


def _coded_property(grid, kind: str) -> str:
    hits = [n for n in grid.names if n.lower().rstrip("s") == kind]
    if not hits:
        raise DecalmapsError(
            f"{kind}s: the grid has no {kind.capitalize()} property (properties: {', '.join(grid.names) or 'none'})"
        )
    return hits[0]


def code_mask(grid, names, *, kind: str = "zone", code_names=None) -> np.ndarray:
    """(nx, ny, nz) bool: the cells whose ``Zone`` (``kind="region"``: ``Region``) code is one of
    ``names`` (code names, or codes as strings / integers). ``code_names``: {property: {code:
    name}}; by default the grid's own (``grid.code_names``) where it has them."""
    prop = _coded_property(grid, kind)
    table = dict((code_names if code_names is not None else getattr(grid, "code_names", None) or {}).get(prop, {}))
    by_name = {str(v).lower(): int(k) for k, v in table.items() if str(v)}
    values = grid.values(prop)
    present = sorted({int(c) for c in np.unique(values[np.isfinite(values)])})
    if isinstance(names, str):
        names = [n for n in names.split(",") if n.strip()]
    if not names:
        raise DecalmapsError(f"{kind}s: give at least one name")
    codes = []
    for n in names:
        key = str(n).strip()
        if key.lower() in by_name:
            codes.append(by_name[key.lower()])
        elif re.fullmatch(r"[-+]?\d+", key) and int(key) in present:
            codes.append(int(key))
        else:
            known = [f"{table[c]} ({c})" if str(table.get(c, "")) else str(c) for c in present]
            raise DecalmapsError(f"{kind}s: no {prop} named {key!r} (the grid's: {', '.join(known)})")
    return np.isin(values, codes)
