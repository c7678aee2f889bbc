"""Wells of an Eclipse restart: names, heads and connection cells, and their paths on a skin.

A restart step lists its wells in four arrays, sized by INTEHEAD (0-based items: 16 NWELLS,
17 NCWMAX, 24 NIWELZ, 27 NZWELZ, 32 NICONZ):

* IWEL, NIWELZ integers per well: 0, 1 the head's I, J; 2, 3 the first and last K; 4 the number
  of connections; 6 the type (1 producer, 2 oil, 3 water, 4 gas injector);
* ZWEL, NZWELZ 8-character words per well, the first its name;
* ICON, NICONZ integers per connection, NCWMAX slots per well: 1, 2, 3 the cell's I, J, K.

Indices in the files are 1-based; :class:`Well` holds them zero-based, like the grid's arrays.
Brugge lists 113 wells: its 30 (I01-I10, P01-P20) and, per zone of each, a well of the same
head over that zone's connections (I01-01 ...): ``zones=False`` drops such wells, whose
connections all belong to a well listed before them.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..core.errors import DecalmapsError
from ..core.grid_io import _need, _parse, _text
from ..core.surface_io import to_world

__all__ = ["Well", "read_wells", "well_path"]

KINDS = {1: "producer", 2: "oil injector", 3: "water injector", 4: "gas injector"}
_WELL_KEYWORDS = ("INTEHEAD", "IWEL", "ZWEL", "ICON")


@dataclass(frozen=True)
class Well:
    name: str
    head: tuple  # (i, j), zero-based
    cells: np.ndarray  # (n, 3) int: each connection's (i, j, k), zero-based, in the file's order
    kind: str  # "producer", "water injector", ... ("type N" for codes not listed)


def _blocks(path: Path) -> list:
    """Per report step (a unified restart starts each at SEQNUM), the well arrays."""
    resfo = _need("resfo")

    def read():
        blocks = [{}]
        for item in resfo.lazy_read(str(path)):
            kw = item.read_keyword().strip()
            if kw == "SEQNUM" and blocks[-1]:
                blocks.append({})
            elif kw in _WELL_KEYWORDS and kw not in blocks[-1]:
                blocks[-1][kw] = np.asarray(item.read_array())
        return [b for b in blocks if b]

    return _parse(path, "Eclipse restart", read)


def read_wells(path, *, step: int = -1, zones: bool = False) -> list[Well]:
    """The wells of an Eclipse restart file (one Xnnnn step, or report ``step`` of a UNRST;
    default the last). ``zones``: keep the per-zone wells that repeat another's connections."""
    path = Path(path)
    if not path.is_file():
        raise DecalmapsError(f"restart file not found: {path}")
    blocks = _blocks(path)
    if not blocks:
        raise DecalmapsError(f"{path}: no INTEHEAD: not an Eclipse restart file")
    try:
        block = blocks[step]
    except (IndexError, TypeError):
        raise DecalmapsError(f"{path}: step {step!r} outside 0..{len(blocks) - 1}") from None
    if "INTEHEAD" not in block:
        raise DecalmapsError(f"{path}: no INTEHEAD: not an Eclipse restart file")
    head = block["INTEHEAD"]
    n_wells, n_slots, n_iwel, n_zwel, n_icon = (int(head[k]) for k in (16, 17, 24, 27, 32))
    if n_wells == 0:
        return []
    sizes = {"IWEL": n_wells * n_iwel, "ZWEL": n_wells * n_zwel, "ICON": n_wells * n_slots * n_icon}
    for name, want in sizes.items():
        got = block[name].size if name in block else 0
        if got < want:
            raise DecalmapsError(f"{path}: {name} holds {got} values, INTEHEAD asks for {want} ({n_wells} wells)")
    iwel = block["IWEL"][: sizes["IWEL"]].reshape(n_wells, n_iwel)
    zwel = block["ZWEL"][: sizes["ZWEL"]].reshape(n_wells, n_zwel)
    icon = block["ICON"][: sizes["ICON"]].reshape(n_wells, n_slots, n_icon)
    wells, seen = [], set()
    for w in range(n_wells):
        n = int(iwel[w, 4])
        if not 0 <= n <= n_slots:
            raise DecalmapsError(f"{path}: well {_text(zwel[w, 0])} has {n} connections, at most {n_slots}")
        cells = icon[w, :n, 1:4].astype(np.int64) - 1
        keys = {tuple(c) for c in cells}
        if not zones and n and keys <= seen:
            continue
        seen |= keys
        code = int(iwel[w, 6])
        wells.append(
            Well(_text(zwel[w, 0]), (int(iwel[w, 0]) - 1, int(iwel[w, 1]) - 1), cells, KINDS.get(code, f"type {code}"))
        )
    return wells


def well_path(grid, well: Well, *, z_scale: float, above: float) -> np.ndarray:
    """(n, 3) points in a skin's coordinates (z up, depth times ``z_scale``, as
    :meth:`~decalmaps.core.grid.ReservoirGrid.skin`; the one transform,
    :func:`~decalmaps.core.surface_io.to_world`): from ``above`` over the top of the well's
    first active connection cell straight down to that cell's centre, then through the centres
    of its other active connection cells, in order."""
    cells = [tuple(c) for c in well.cells if np.all(c >= 0) and np.all(c < grid.dims) and grid.active[tuple(c)]]
    if not cells:
        raise DecalmapsError(f"well {well.name}: no connection in an active cell of {grid.source}")
    corners = to_world(grid.corners[tuple(np.array(cells).T)], z_scale=z_scale).reshape(-1, 8, 3)
    centres = corners.mean(axis=1)
    top = corners[0, :4].mean(axis=0)  # corners 0-3: the cell's top face
    start = [top[0], top[1], top[2] + float(above)]
    return np.vstack([start, centres])
