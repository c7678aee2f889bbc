"""True units: a pick reports the data's own coordinates (a grid's East, North, depth from the
file, whatever the exaggeration; a mesh's x, y, z), I, J, K as integers, attribute values as a
person reads them; the exported page words a pick exactly as the viewer does."""

import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import decalmaps as dm
from decalmaps.core.coords import DataCoords
from decalmaps.core.errors import DecalmapsError
from decalmaps.scene.builder import build_scene
from decalmaps.scene.interaction import format_number, format_pick, format_value
from decalmaps.scene.spec import parse_spec
from grid_helpers import random_columns, write_grdecl

SIZE = 128


def test_data_coords_compose_and_invert(seed):
    rng = np.random.default_rng(seed)
    z_scale = float(rng.uniform(0.5, 20))
    c = DataCoords.grid(z_scale=z_scale, units="feet")
    file_pts = rng.uniform([4e5, 6e6, 1000], [5e5, 7e6, 3000], (50, 3))
    world = file_pts * [1, 1, -z_scale]  # the skin's convention: z = -depth * z_scale
    np.testing.assert_allclose(c.to_data(world), file_pts, rtol=1e-12)
    np.testing.assert_allclose(c.to_world(file_pts), world, rtol=1e-12)
    # a later exaggeration and shift of the world, recorded: points still map back
    t = np.eye(4)
    t[:3, :3] = np.diag(rng.uniform(0.5, 3, 3))
    t[:3, 3] = rng.normal(0, 100, 3)
    moved = world @ t[:3, :3].T + t[:3, 3]
    np.testing.assert_allclose(c.after(t).to_data(moved), file_pts, rtol=1e-10)
    assert c.axes == ("East", "North", "depth") and c.units == "feet"
    with pytest.raises(DecalmapsError, match="singular"):
        DataCoords(np.diag([1.0, 0.0, 1.0, 1.0]))


@pytest.fixture(scope="module")
def grdecl(tmp_path_factory):
    rng = np.random.default_rng(7)
    corners = random_columns(rng, nx=5, ny=4, nz=3)
    corners[..., 0] += 463_000.0  # UTM-like: numbers that print badly in %g
    corners[..., 1] += 6_512_000.0
    active = np.ones(corners.shape[:3], bool)
    poro = rng.uniform(0.1, 0.3, corners.shape[:3])
    path = tmp_path_factory.mktemp("units") / "MODEL.GRDECL"
    write_grdecl(path, corners, active, [("PORO", poro)])
    return path


@pytest.mark.parametrize("z_scale", [1.0, 5.0])
def test_picks_on_a_grid_report_the_files_east_north_depth(ctx, seed, grdecl, z_scale):
    pytest.importorskip("xtgeo")
    from decalmaps.core.grid_io import read_grid

    spec = {
        "surface": {"file": str(grdecl), "grid": {"z_scale": z_scale}},
        "layers": [{"type": "colormap", "scalars": "PORO"}],
        "camera": {"azimuth": 35, "elevation": 30},
    }
    scene = build_scene(parse_spec(spec), ".")
    grid = read_grid(grdecl)  # the file's own numbers, read again
    skin = grid.skin(z_scale=z_scale)
    r = dm.Renderer(width=SIZE, height=SIZE, context=ctx)
    r.render(scene, read=False)
    rng = np.random.default_rng(seed)
    hits = 0
    for _ in range(300):
        x, y = rng.uniform(0, SIZE, 2)
        info = r.pick(scene, x, y)
        if info is None:
            continue
        hits += 1
        cell = int(skin.cells[info["triangle"]])
        i, j, k = (int(v) for v in grid.cell_ijk(cell))
        # I, J, K: integers of the picked cell, 1-based
        assert [info["values"][n] for n in "IJK"] == [i + 1, j + 1, k + 1]
        east, north, depth = info["coords"]["values"]
        assert info["coords"]["axes"] == ("East", "North", "depth")
        # inside the cell, in the file's coordinates (depth positive down, not exaggerated)
        c = grid.corners[i, j, k]
        lo, hi = c.min(axis=0), c.max(axis=0)
        tol = 1e-4 * (hi - lo).max() + 1e-3
        assert np.all(info["coords"]["values"] >= lo - tol) and np.all(info["coords"]["values"] <= hi + tol), (
            info["coords"]["values"],
            lo,
            hi,
        )
        centre = grid.centres()[i, j, k]  # and near its centre: within the cell's reach of it
        assert np.all(np.abs([east, north, depth] - centre) <= np.maximum(hi - centre, centre - lo) + tol)
        # and on the picked triangle, as the file's coordinates of its corners weight it
        tri_file = skin.triangles[info["triangle"]] * [1.0, 1.0, -1.0 / z_scale]
        np.testing.assert_allclose([east, north, depth], info["bary"] @ tri_file, atol=2e-3)
        text = format_pick(info, scene.surface)
        assert f"cell I {i + 1}  J {j + 1}  K {k + 1} (1-based)" in text
        assert f"East {format_number(east)}" in text and f"depth {format_number(depth)}" in text
        assert "e+05" not in text and "e+06" not in text and "I = " not in text
    assert hits >= 40


def test_a_mesh_reports_its_own_x_y_z(ctx):
    surf = dm.shapes.icosphere(subdivisions=3).with_data(point_data={"h": np.linspace(0, 1, 642)})
    scene = dm.Scene(surf, layers=[dm.ColormapLayer("h")])
    r = dm.Renderer(width=64, height=64, context=ctx)
    r.render(scene, read=False)
    info = r.pick(scene, 32, 32)
    np.testing.assert_array_equal(info["coords"]["values"], info["point"])
    assert info["coords"]["axes"] == ("x", "y", "z") and info["coords"]["units"] == ""
    assert format_pick(info, surf).startswith("pick: point x ")


@pytest.mark.parametrize(
    "value, text",
    [
        (463512.3125, "463,512.3"),
        (6512301.0, "6,512,301"),
        (32.0, "32"),
        (-8130.0, "-8,130"),
        (0.2345678123, "0.2345678"),
        (0.25, "0.25"),
        (463512.25, "463,512.3"),  # half away from zero, as the page rounds
        (2.5e-7, "2.5e-07"),
        (0.0, "0"),
        (float("nan"), "NaN"),
    ],
)
def test_numbers_read_as_a_person_writes_them(value, text):
    assert format_number(value) == text


def test_integer_and_categorical_values_print_as_integers_with_names():
    n = 4
    surf = dm.Surface(
        np.random.default_rng(0).normal(size=(3 * n, 3)),  # four separate triangles
        np.arange(3 * n).reshape(n, 3),
        cell_data={
            "FACIES": np.array(["SHALE", "FINESAND", "SHALE", "COARSESAND"]),
            "SATNUM": np.array([1, 2, 3, 1]),
            "K": np.arange(n, dtype=np.float64) + 1,
            "PORO": np.array([0.2, 0.25, 0.3, 0.125]),
        },
    )
    facies = surf["FACIES"]
    code = facies.categories.index("SHALE")
    assert format_value(np.float32(code), facies) == f"SHALE ({code})"
    assert format_value(2, surf["SATNUM"]) == "2"
    assert format_value(np.float32(4.0), surf["K"]) == "4"
    assert format_value(np.float32(0.125), surf["PORO"]) == "0.125"
    assert format_value(np.array([1.0, 2.5, 463512.3125]), None) == "(1, 2.5, 463,512.3)"


def _node_format(values):
    node = shutil.which("node")
    if node is None:
        pytest.skip("node not installed: the page's formatter is checked in the browser tests only")
    src = Path(dm.__file__).parent / "web" / "decalmaps.js"
    script = (
        "globalThis.document = { getElementById: () => null };"
        f"const m = await import({json.dumps(src.as_uri())});"
        "const v = JSON.parse(process.argv[1]);"
        "console.log(JSON.stringify(v.map((x) => m.formatNumber(x))));"
    )
    res = subprocess.run(
        [node, "--input-type=module", "-e", script, json.dumps(values)], capture_output=True, text=True, timeout=60
    )
    assert res.returncode == 0, res.stderr
    return json.loads(res.stdout)


def test_the_page_formats_numbers_as_the_viewer_does(seed):
    rng = np.random.default_rng(seed)
    values = np.concatenate(
        [
            rng.normal(0, 1, 300) * 10.0 ** rng.integers(-8, 17, 300),
            np.float32(rng.uniform(4e5, 7e6, 200)).astype(np.float64),  # float32 UTM: ties at .25
            np.round(rng.uniform(-1e4, 1e4, 100) * 8) / 8,
            [0.0, 463512.25, -2.5, 0.5, 1234567.5, 1234566.5],
        ]
    ).tolist()
    assert _node_format(values) == [format_number(v) for v in values]


def test_the_page_words_a_pick_as_the_viewer_does(seed):
    """The page's formatPick on a pick (the page's own record of it) against format_pick."""
    from decalmaps.scene.interaction import whole_valued

    rng = np.random.default_rng(seed)
    n = 6
    surf = dm.Surface(
        rng.normal(size=(3 * n, 3)),
        np.arange(3 * n).reshape(n, 3),
        cell_data={
            "FACIES": np.array(["SHALE", "FINESAND", "SHALE", "COARSESAND", "SHALE", "SHALE"]),
            "I": rng.integers(1, 140, n).astype(np.float64),
            "J": rng.integers(1, 48, n).astype(np.float64),
            "K": rng.integers(1, 9, n).astype(np.float64),
            "PORO": rng.uniform(0, 0.3, n),
            "flow": rng.normal(size=(n, 3)),
        },
    )
    f = int(rng.integers(n))
    info = {
        "point": rng.normal(size=3).tolist(),
        "coords": {
            "values": [float(np.float32(rng.uniform(4e5, 5e5))), float(rng.uniform(6e6, 7e6)), 1626.25],
            "axes": ["East", "North", "depth"],
            "units": "metres",
        },
        "face": f,
        "triangle": f,
        "values": {k: (a.values[f].tolist()) for k, a in surf.attributes.items()},
        "decals": [{"layer": 1, "decal": 17, "image": 2, "data": {"PORO": float(surf["PORO"].values[f]), "I": 3.0}}],
    }
    attributes = [
        {"name": k, "kind": a.kind, "whole": whole_valued(a), "categories": list(a.categories)}
        for k, a in surf.attributes.items()
    ]
    want = format_pick(info, surf)
    assert "East " in want and " m, North" in want and "depth 1,626.25 m" in want
    assert "FACIES = " in want and "(1-based)" in want and "\n  I = " not in want and "I = 3" in want
    node = shutil.which("node")
    if node is None:
        pytest.skip("node not installed")
    src = Path(dm.__file__).parent / "web" / "decalmaps.js"
    script = (
        "globalThis.document = { getElementById: () => null };"
        f"const m = await import({json.dumps(src.as_uri())});"
        "const [info, atts] = JSON.parse(process.argv[1]);"
        "console.log(JSON.stringify(m.formatPick(info, atts)));"
    )
    res = subprocess.run(
        [node, "--input-type=module", "-e", script, json.dumps([info, attributes])],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert res.returncode == 0, res.stderr
    assert json.loads(res.stdout) == want


def test_brugge_picks_read_in_feet_in_their_cell(ctx, need, seed):
    """The real grid (feet, GRIDUNIT) at z-scale 5: each pick lies in its cell's corners from the
    file, near the INIT's own DEPTH of that cell, and the words carry the unit."""
    from decalmaps.core.grid_io import read_grid

    egrid = need("reservoir/brugge/BRUGGE_0000.EGRID")
    grid = read_grid(egrid, restart=False)
    skin = grid.skin(z_scale=5)
    scene = dm.Scene(skin.surface, layers=[dm.ColormapLayer("PORO")])
    scene.camera.zoom(3)
    r = dm.Renderer(width=SIZE, height=SIZE, context=ctx)
    img = r.render(scene)
    ys, xs = np.nonzero(np.any(img[..., :3] != img[0, 0, :3], axis=2))  # not the background
    rng = np.random.default_rng(seed)
    hits = 0
    for n in rng.choice(len(xs), 25):
        info = r.pick(scene, xs[n] + 0.5, ys[n] + 0.5)
        if info is None:
            continue
        hits += 1
        i, j, k = (int(v) for v in grid.cell_ijk(int(skin.cells[info["triangle"]])))
        assert [info["values"][a] for a in "IJK"] == [i + 1, j + 1, k + 1]
        p = np.asarray(info["coords"]["values"])
        c = grid.corners[i, j, k]
        assert np.all(p >= c.min(axis=0) - 0.05) and np.all(p <= c.max(axis=0) + 0.05), (p, c.min(0), c.max(0))
        assert abs(p[2] - grid.values("DEPTH")[i, j, k]) <= np.ptp(c[:, 2]) + 0.05
        text = format_pick(info, scene.surface)
        assert text.startswith("pick: point East ") and " ft, North " in text and f"K {k + 1} (1-based)" in text
    assert hits >= 15


def test_eclipse_units_reach_the_skin_and_its_legend(need):
    """The restart's and INIT's units (FIELD here) are the skin's attributes' units."""
    pytest.importorskip("xtgeo")
    from decalmaps.app.legend import ColorBar, legend_items
    from decalmaps.core.grid_io import read_grid

    grid = read_grid(need("reservoir/brugge/BRUGGE_0000.EGRID"))
    surf = grid.skin(z_scale=5.0, step=2).surface
    assert (surf["PRESSURE"].unit, surf["PERMX"].unit, surf["I"].unit) == ("psia", "mD", "")
    scene = dm.Scene(surf, layers=[dm.ColormapLayer("PRESSURE")])
    assert [i.title for i in legend_items(scene) if isinstance(i, ColorBar)] == ["PRESSURE (psia)"]


def test_units_survive_the_timeline_of_report_steps(need):
    """A scene of a grid's steps (the CLI's --step) draws a step's surface: its per-step values
    keep the restart's unit, in the legend too."""
    pytest.importorskip("xtgeo")
    from decalmaps.app import cli
    from decalmaps.app.legend import ColorBar, legend_items

    egrid = need("reservoir/brugge/BRUGGE_0000.EGRID")
    scene, *_ = cli._scene_from_args(cli.parse_args(["render", str(egrid), "--scalars", "PRESSURE", "--step", "10"]))
    assert scene.timeline is not None and scene.surface["PRESSURE"].unit == "psia"
    assert [i.title for i in legend_items(scene) if isinstance(i, ColorBar)] == ["PRESSURE (psia)"]
