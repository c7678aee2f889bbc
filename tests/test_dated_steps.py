"""Report steps from one property file per date (a ROFF per date, as RMS and FMU write them)."""

import numpy as np
import pytest

from decalmaps.core.errors import DecalmapsError

DIMS = (46, 73, 32)  # Drogon's simulation grid


def _write_dated(tmp_path, rng, dates, name="PRESSURE"):
    xtgeo = pytest.importorskip("xtgeo")
    box = xtgeo.create_box_grid(DIMS)
    files, values = [], {}
    for d in dates:
        v = rng.uniform(200.0, 300.0, DIMS)
        prop = xtgeo.GridProperty(box, name=name, values=v)
        f = tmp_path / f"drogon--{name.lower()}--{d}.roff"
        prop.to_file(str(f), fformat="roff")
        files.append(f)
        values[d] = v
    return files, values


def test_one_roff_per_date_gives_the_steps_in_date_order(need, tmp_path, seed):
    from decalmaps.core.grid_io import read_grid

    roff = need("reservoir/drogon/simgrid_with_region_zone_attr.roff")
    rng = np.random.default_rng(seed)
    dates = ["20180101", "20190701", "20200101"]
    files, values = _write_dated(tmp_path, rng, dates)
    shuffled = [files[k] for k in rng.permutation(3)]
    grid = read_grid(roff, steps=shuffled)
    assert list(grid.step_labels) == ["2018-01-01", "2019-07-01", "2020-01-01"]
    for k, d in enumerate(dates):
        skin = grid.skin(step=k)
        got = skin.surface["PRESSURE"].values
        want = skin.cell_values(values[d])
        assert np.allclose(got, want, rtol=1e-6), (k, seed)
    assert "Zone" in grid.properties  # the grid file's own properties stay


def test_dated_steps_errors(need, tmp_path, seed):
    from decalmaps.core.grid_io import read_grid

    roff = need("reservoir/drogon/simgrid_with_region_zone_attr.roff")
    files, _ = _write_dated(tmp_path, np.random.default_rng(seed), ["20180101"])
    twin = tmp_path / "other--pressure--2018-01-01.roff"
    twin.write_bytes(files[0].read_bytes())
    with pytest.raises(DecalmapsError, match="two files have the same date"):
        read_grid(roff, steps=[files[0], twin])
    fault = need("reservoir/drogon/F5.ts")
    with pytest.raises(DecalmapsError, match="F5.ts") as err:
        read_grid(roff, steps=[fault])
    assert "\n" not in str(err.value)


def test_a_spec_animates_dated_steps(need, tmp_path, seed):
    """`--step-file` given twice: the scene's timeline has the two dates, each frame its step."""
    from decalmaps.app import cli

    roff = need("reservoir/drogon/simgrid_with_region_zone_attr.roff")
    files, values = _write_dated(tmp_path, np.random.default_rng(seed), ["20180101", "20190101"])
    args = cli.parse_args(
        ["render", str(roff), "--scalars", "PRESSURE", *sum((["--step-file", str(f)] for f in files), [])]
    )
    spec = cli.resolve_spec(args)[0]
    assert [str(p) for p in spec.surface.grid.step_files] == [str(f) for f in files]
    scene, *_ = cli._scene_from_args(args)
    assert scene.timeline is not None and list(scene.timeline.labels) == ["2018-01-01", "2019-01-01"]


def test_code_names_of_a_discrete_property_given_by_date(need, tmp_path):
    """A discrete property read only through dated files keeps its code names."""
    xtgeo = pytest.importorskip("xtgeo")
    from decalmaps.core.grid_io import read_grid

    roff = need("reservoir/drogon/simgrid_with_region_zone_attr.roff")
    box = xtgeo.create_box_grid(DIMS)
    files = []
    for d in ("20180101", "20190101"):
        prop = xtgeo.GridProperty(box, name="Facies", discrete=True, values=np.ones(DIMS, np.int32))
        prop.codes = {1: "Sand", 2: "Shale"}
        f = tmp_path / f"fac--{d}.roff"
        prop.to_file(str(f), fformat="roff")
        files.append(f)
    grid = read_grid(roff, steps=files)
    assert grid.code_names["Facies"] == {1: "Sand", 2: "Shale"}
