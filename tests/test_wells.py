"""The restart's well reader against the raw records, and well tubes through their cells."""

import numpy as np
import pytest

from decalmaps.core.errors import DecalmapsError

RESTART = "reservoir/brugge/BRUGGE_0000.X0010"


def _raw(path):
    import resfo

    d = {
        kw.strip(): np.asarray(a)
        for kw, a in resfo.read(str(path))
        if kw.strip() in ("INTEHEAD", "IWEL", "ZWEL", "ICON")
    }
    h = d["INTEHEAD"]
    nw, slots, niw, nzw, nic = h[16], h[17], h[24], h[27], h[32]
    names = [z.decode().strip() for z in d["ZWEL"].reshape(nw, nzw)[:, 0]]
    return names, d["IWEL"].reshape(nw, niw), d["ICON"].reshape(nw, slots, nic)


def test_brugge_wells_match_the_raw_records(need):
    pytest.importorskip("resfo")
    from decalmaps.research.wells import read_wells

    path = need(RESTART)
    names, iwel, icon = _raw(path)
    every = read_wells(path, zones=True)
    assert [w.name for w in every] == names and len(names) == 113
    for w, row, con in zip(every, iwel, icon):
        assert w.head == (row[0] - 1, row[1] - 1)
        assert len(w.cells) == row[4] > 0
        assert np.array_equal(w.cells, con[: row[4], 1:4] - 1)
    assert {w.kind for w in every[:10]} == {"water injector"} and {w.kind for w in every[10:30]} == {"producer"}
    # the per-zone wells (I01-01 ...) repeat their well's connections and are dropped by default
    main = read_wells(path)
    assert [w.name for w in main] == names[:30] and all("-" not in n for n in names[:30])
    assert all("-" in n for n in names[30:])


def test_brugge_well_tubes_pass_through_their_connection_cells(need):
    pytest.importorskip("xtgeo")
    from decalmaps.core import shapes
    from decalmaps.core.grid_io import read_grid
    from decalmaps.research.wells import read_wells, well_path

    grid = read_grid(need("reservoir/brugge/BRUGGE_0000.EGRID"), restart=False)
    z_scale, above, radius = 5.0, 1200.0, 100.0
    skin = grid.skin(z_scale=z_scale)
    for well in read_wells(need(RESTART)):
        path = well_path(grid, well, z_scale=z_scale, above=above)
        tube = shapes.tube(path, radius=radius, sides=12)
        cells = [c for c in well.cells if grid.active[tuple(c)]]
        assert len(path) == len(cells) + 1
        for c in cells:
            centre = grid.centres()[tuple(c)] * [1, 1, -z_scale]
            # a full ring of the tube around the cell's centre, in the skin's coordinates
            d = np.linalg.norm(tube.vertices - centre, axis=1)
            assert np.sum(np.abs(d - radius) < 1e-6 * radius) >= 12, (well.name, c)
        # the tube starts ``above`` over the top face the skin draws for its first cell
        tris = skin.triangles[(skin.cells == grid.cell_index(*cells[0])) & (skin.axis == 2)]
        top = tris[tris[:, :, 2].mean(axis=1) > path[1][2]].reshape(-1, 3)
        lo, hi = top.min(axis=0) - 1e-6, top.max(axis=0) + 1e-6
        assert len(top) and np.all((lo <= path[0] - [0, 0, above]) & (path[0] - [0, 0, above] <= hi)), well.name


def test_wells_bad_input(tmp_path):
    from decalmaps.research.wells import read_wells

    with pytest.raises(DecalmapsError, match="not found"):
        read_wells(tmp_path / "CASE.X0000")
    bad = tmp_path / "CASE.X0001"
    bad.write_bytes(b"\x00\x00\x00\x10not an eclipse file")
    with pytest.raises(DecalmapsError, match="CASE.X0001"):
        read_wells(bad)
