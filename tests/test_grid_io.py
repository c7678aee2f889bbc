"""Grid readers: GRDECL, ROFF (binary and ASCII), EGRID with INIT and restarts (unified and
X files), the old GRID, written by xtgeo / resfo and read back; bad files; Brugge."""

import numpy as np
import pytest

from decalmaps.core.errors import DecalmapsError
from decalmaps.core.grid_io import read_grid
from decalmaps.core.io import read_mesh
from grid_helpers import ecl_write, faulted_corners, restart_block, write_grdecl, write_init

xtgeo = pytest.importorskip("xtgeo")
resfo = pytest.importorskip("resfo")

DIMS = (5, 4, 3)


@pytest.fixture
def model(tmp_path, seed):
    """A faulted grid with inactive cells, a porosity and a rock code, as a GRDECL deck."""
    rng = np.random.default_rng(seed)
    corners = faulted_corners(*DIMS, fault_at=2, throw=tuple(rng.uniform(2, 25, 2)))
    active = rng.random(DIMS) > 0.2
    active[0, 0, 0] = True
    poro = rng.uniform(0.05, 0.35, DIMS)
    rock = rng.integers(1, 5, DIMS)
    path = write_grdecl(tmp_path / "model.grdecl", corners, active, {"PORO": poro, "SATNUM": rock})
    return {"corners": corners, "active": active, "PORO": poro, "SATNUM": rock, "path": path, "rng": rng}


def check_same(grid, model, names=("PORO",), atol=1e-4):
    act = model["active"]
    assert grid.dims == DIMS
    assert np.array_equal(grid.active, act)
    assert np.allclose(grid.corners[act], model["corners"][act], atol=atol)  # float32 in the files
    for name in names:
        got = grid.values(name)
        assert np.allclose(got[act], model[name][act], atol=1e-5), name
        assert np.isnan(got[~act]).all(), f"{name}: an inactive cell has a value"


def test_grdecl_written_by_hand_keeps_eclipse_order(model):
    grid = read_grid(model["path"])
    check_same(grid, model, ("PORO", "SATNUM"))
    assert "SATNUM" in grid.discrete  # an Eclipse ...NUM keyword of whole numbers: codes
    assert grid.skin().surface["SATNUM"].kind == "categorical"


@pytest.mark.parametrize(
    "fformat,suffix", [("roff", ".roff"), ("roff_ascii", ".roff"), ("grdecl", ".GRDECL"), ("bgrdecl", ".bgrdecl")]
)
def test_round_trip_through_xtgeo(model, tmp_path, fformat, suffix):
    xg = xtgeo.grid_from_file(str(model["path"]), fformat="grdecl")
    grid_file = tmp_path / f"written{suffix}"
    xg.to_file(str(grid_file), fformat=fformat)
    act = model["active"]
    poro = model["PORO"].copy()
    undefined = act & (model["rng"].random(DIMS) < 0.2)  # active cells without a value
    mask = ~act | undefined if fformat.startswith("roff") else ~act
    prop = xtgeo.GridProperty(xg, values=np.ma.masked_array(poro, mask=mask), name="PORO")
    rock = xtgeo.GridProperty(
        xg,
        values=np.ma.masked_array(model["SATNUM"], mask=~act),
        name="FACIES",
        discrete=True,
        codes={1: "a", 2: "b", 3: "c", 4: "d"},
    )
    files = []
    for p in (prop, rock):
        f = tmp_path / f"{p.name.lower()}{suffix}"
        p.to_file(str(f), fformat=fformat, name=p.name)
        files.append(f)
    grid = read_grid(grid_file, properties=files)
    model = dict(model, FACIES=model["SATNUM"])
    check_same(grid, model, ("FACIES",))
    got = grid.values("PORO")
    assert np.allclose(got[act & ~mask], poro[act & ~mask], atol=1e-5)
    assert np.isnan(got[mask]).all()  # ROFF's undefined (-999) and inactive cells: NaN, never -999
    assert not np.any(got == -999)
    if fformat.startswith("roff"):
        assert "FACIES" in grid.discrete
        skin = grid.skin()
        assert np.isnan(skin.surface["PORO"].values).any() or not undefined[grid.active].any()


@pytest.mark.parametrize("unified", [True, False])
def test_egrid_with_init_and_every_report_step(model, tmp_path, unified):
    xg = xtgeo.grid_from_file(str(model["path"]), fformat="grdecl")
    egrid = tmp_path / "CASE_7.EGRID"
    xg.to_file(str(egrid), fformat="egrid")
    act = model["active"]
    write_init(
        tmp_path / "CASE_7.INIT",
        DIMS,
        act,
        {"PORO": model["PORO"].astype(np.float32), "SATNUM": model["SATNUM"].astype(np.int32)},
    )
    swats = [model["rng"].uniform(0, 1, DIMS) for _ in range(3)]
    dates = [(1, 1, 2000), (1, 7, 2000), (31, 12, 2001)]
    if unified:
        blocks = [kw for t in range(3) for kw in restart_block(DIMS, act, swats[t], dates[t], t)]
        ecl_write(tmp_path / "CASE_7.UNRST", blocks)
    else:
        for t in range(3):
            ecl_write(tmp_path / f"CASE_7.X{t:04d}", restart_block(DIMS, act, swats[t], dates[t]))
    grid = read_grid(egrid)
    check_same(grid, model, ("PORO", "SATNUM"))
    assert grid.n_steps == 3 and grid.step_labels == ["2000-01-01", "2000-07-01", "2001-12-31"]
    for t in range(3):
        assert np.allclose(grid.values("SWAT", t)[act], swats[t][act], atol=1e-6)
        assert np.allclose(grid.values("SOIL", t)[act], 1 - swats[t][act], atol=1e-6)
    assert grid.property_units["PRESSURE"] == "bar" and grid.property_units["unit system"] == "METRIC"
    skin = grid.skin(step=2)
    assert np.allclose(skin.surface["SWAT"].values, skin.cell_values(swats[2]), atol=1e-6)
    # without the restart, only the INIT's
    assert read_grid(egrid, restart=False).n_steps == 0


def test_old_grid_format(model, tmp_path):
    corners, act = model["corners"], model["active"]
    items = [("DIMENS", np.array(DIMS, np.int32)), ("GRIDUNIT", np.array([b"FEET    ", b"        "]))]
    n = 0
    for k in range(DIMS[2]):
        for j in range(DIMS[1]):
            for i in range(DIMS[0]):
                n += 1
                items.append(("COORDS", np.array([i + 1, j + 1, k + 1, n, int(act[i, j, k]), 0, 0], np.int32)))
                items.append(("CORNERS", corners[i, j, k].ravel().astype(np.float32)))
    ecl_write(tmp_path / "OLD.GRID", items)
    grid = read_grid(tmp_path / "OLD.GRID")
    check_same(grid, model, ())
    assert grid.units == "feet"


def test_read_mesh_opens_a_grid(model):
    surf = read_mesh(model["path"])
    assert {"PORO", "SATNUM", "I", "J", "K"} <= set(surf.attributes)
    assert not np.isnan(surf["PORO"].values).any()  # only active cells on the skin


def test_bad_and_truncated_files_name_the_file(model, tmp_path):
    xg = xtgeo.grid_from_file(str(model["path"]), fformat="grdecl")
    egrid = tmp_path / "full.EGRID"
    xg.to_file(str(egrid), fformat="egrid")
    data = egrid.read_bytes()
    cases = {
        "cut.EGRID": data[: len(data) // 2],
        "empty.roff": b"",
        "noise.grdecl": b"SPECGRID\n 5 4 3 1 F /\nCOORD\n 1 2 3 /\n",
        "binary.grdecl": bytes(range(256)) * 4,
        "cut.roff": b"roff-bin\0#ROFF file#\0tag\0filedata\0int\0byteswaptest\0",
    }
    for name, content in cases.items():
        (tmp_path / name).write_bytes(content)
        with pytest.raises(DecalmapsError, match=name.replace(".", r"\.")) as err:
            read_grid(tmp_path / name)
        assert "Traceback" not in str(err.value)
    with pytest.raises(DecalmapsError, match="not found"):
        read_grid(tmp_path / "missing.EGRID")
    other = tmp_path / "other.INIT"
    write_init(other, (2, 2, 2), np.ones((2, 2, 2), bool), {"PORO": np.zeros((2, 2, 2), np.float32)})
    with pytest.raises(DecalmapsError, match=r"other\.INIT: written for a 2 x 2 x 2 grid"):
        read_grid(egrid, properties=[other])
    with pytest.raises(DecalmapsError, match="holds properties, not a grid"):
        read_grid(other)


def test_brugge_reader_matches_the_raw_arrays(need):
    egrid = need("reservoir/brugge/BRUGGE_0000.EGRID")
    need("reservoir/brugge/BRUGGE_0000.INIT")
    need("reservoir/brugge/BRUGGE_0000.X0010")
    grid = read_grid(egrid)
    assert grid.dims == (139, 48, 9) and grid.n_active == 43374
    assert grid.n_steps == 11 and grid.step_labels[0] == "1997-01-01" and grid.step_labels[-1] == "1997-10-28"
    assert grid.units == "feet" and grid.property_units["PRESSURE"] == "psia"
    raw = {kw.strip(): a for kw, a in resfo.read(str(egrid.parent / "BRUGGE_0000.INIT"))}
    flat = grid.active.transpose(2, 1, 0).ravel()  # Eclipse order: i fastest
    rng = np.random.default_rng(0)
    for c in rng.choice(np.flatnonzero(flat), 200):
        i, j, k = (int(v) for v in grid.cell_ijk(c))
        n = int(np.count_nonzero(flat[:c]))  # its position among the active cells
        assert grid.values("PORO")[i, j, k] == pytest.approx(float(raw["PORO"][n]))
        assert grid.values("SATNUM")[i, j, k] == raw["SATNUM"][n]
