"""Grids through the front doors: `decalmaps render` opens EGRID, GRDECL and ROFF with a
property; a spec naming a grid, its property files and a step gives the same pixels as the
command line; per-step properties become the scene's timeline; errors in the CLI's words."""

import numpy as np
import pytest

import decalmaps as dm
from decalmaps.app.cli import _build_parser, main, spec_from_args
from decalmaps.scene.builder import build_scene
from decalmaps.scene.spec import load_spec, parse_spec
from gpu_helpers import image_array
from grid_helpers import ecl_write, faulted_corners, restart_block, write_grdecl, write_init

xtgeo = pytest.importorskip("xtgeo")

DIMS = (6, 4, 3)


@pytest.fixture(scope="module")
def case(tmp_path_factory):
    """The same faulted model as GRDECL, EGRID (+ INIT, 3 restart steps) and ROFF (+ a ROFF
    property file)."""
    d = tmp_path_factory.mktemp("grids")
    rng = np.random.default_rng(5)
    corners = faulted_corners(*DIMS, fault_at=3, throw=(8.0, 20.0))
    active = rng.random(DIMS) > 0.1
    poro = rng.uniform(0.05, 0.35, DIMS)
    write_grdecl(d / "model.grdecl", corners, active, {"PORO": poro})
    xg = xtgeo.grid_from_file(str(d / "model.grdecl"), fformat="grdecl")
    xg.to_file(str(d / "RUN.EGRID"), fformat="egrid")
    write_init(d / "RUN.INIT", DIMS, active, {"PORO": poro.astype(np.float32)})
    swats = [rng.uniform(0, 1, DIMS) for _ in range(3)]
    blocks = [kw for t in range(3) for kw in restart_block(DIMS, active, swats[t], (1, 1 + 3 * t, 2001), t)]
    ecl_write(d / "RUN.UNRST", blocks)
    xg.to_file(str(d / "model.roff"), fformat="roff")
    prop = xtgeo.GridProperty(xg, values=np.ma.masked_array(poro, mask=~active), name="PORO")
    prop.to_file(str(d / "poro.roff"), fformat="roff", name="PORO")
    return {"dir": d, "poro": poro, "swats": swats, "active": active}


@pytest.mark.parametrize(
    "grid,extra", [("RUN.EGRID", []), ("model.grdecl", []), ("model.roff", ["--property", "poro.roff"])]
)
def test_render_opens_each_format_with_a_property(ctx, case, grid, extra, monkeypatch, tmp_path):
    monkeypatch.chdir(case["dir"])
    out = tmp_path / "grid.png"
    args = ["render", grid, *extra, "--scalars", "PORO", "--cmap", "viridis", "--clim", "0", "0.4"]
    args += ["--z-scale", "10", "--no-lighting", "--no-edge-aa", "--width", "160", "--height", "120", "-o", str(out)]
    args += ["--furniture", "off"]  # the colours drawn are the data's only
    assert main(args) == 0
    img = image_array(out)[..., :3].astype(int)
    surface = np.abs(img - 255).sum(-1) > 30
    assert surface.mean() > 0.1
    # every drawn colour is a viridis colour: no fill value drawn as data, no surface colour
    lut = np.round(dm.colors.colormap_lut("viridis") * 255)[:, :3]
    far = np.abs(img[surface][:, None] - lut[None]).sum(-1).min(axis=1)
    assert np.mean(far <= 6) > 0.97  # (antialiased silhouette pixels mix with the background)


def test_cli_and_spec_give_the_same_scene(ctx, case, tmp_path):
    d = case["dir"]
    spec_file = tmp_path / "grid.toml"
    spec_file.write_text(
        f'[surface]\nfile = "{d / "model.roff"}"\n[surface.grid]\nproperties = ["{d / "poro.roff"}"]\n'
        "z_scale = 10\nk_range = [1, 2]\ni_range = [4, 6]\ncut = true\n"
        '[[layers]]\ntype = "colormap"\nscalars = "PORO"\nclim = [0, 0.4]\n'
        "[render]\nwidth = 160\nheight = 120\n"
    )
    spec, root = load_spec(spec_file)
    from_spec = build_scene(spec, root)
    args = ["render", str(d / "model.roff"), "--property", str(d / "poro.roff"), "--z-scale", "10"]
    args += ["--k-range", "1", "2", "--i-range", "4", "6", "--cut", "--scalars", "PORO", "--clim", "0", "0.4"]
    ns = _build_parser().parse_args(args + ["--width", "160", "--height", "120"])
    from_cli = build_scene(parse_spec(spec_from_args(ns), source="command line"), ".")
    r = dm.Renderer(width=160, height=120, context=ctx)
    a, b = r.render(from_spec), r.render(from_cli)
    assert np.array_equal(a, b)
    i, _, k = (from_spec.surface[n].values for n in "IJK")
    assert not np.any((i >= 4) & (k <= 2))  # the cut-away is gone


def test_steps_become_the_timeline(case, tmp_path):
    d = case["dir"]
    spec = parse_spec({"surface": {"file": str(d / "RUN.EGRID"), "grid": {"step": 2}}})
    scene = build_scene(spec, tmp_path)
    assert scene.timeline is not None and scene.n_steps == 3 and scene.step == 2
    assert scene.timeline.labels == ["2001-01-01", "2001-04-01", "2001-07-01"]
    from decalmaps.core.grid_io import read_grid

    skin = read_grid(d / "RUN.EGRID").skin()
    for t in (0, 2):
        got = scene.at_step(t).surface["SWAT"].values
        assert np.allclose(got, skin.cell_values(case["swats"][t]), atol=1e-6)


def test_grid_errors_speak_the_cli(case, capsys, tmp_path):
    d = case["dir"]
    out = str(tmp_path / "x.png")
    assert main(["render", str(d / "RUN.EGRID"), "--step", "7", "-o", out]) == 1
    assert "step 7 outside 0..2" in capsys.readouterr().err
    assert main(["render", str(d / "RUN.EGRID"), "--i-range", "0", "3", "-o", out]) == 1
    assert "i_range" in capsys.readouterr().err
    assert main(["render", str(d / "RUN.EGRID"), "--z-scale", "-1", "-o", out]) == 1
    assert "--z-scale" in capsys.readouterr().err
    (tmp_path / "broken.EGRID").write_bytes((d / "RUN.EGRID").read_bytes()[:300])
    assert main(["render", str(tmp_path / "broken.EGRID"), "-o", out]) == 1
    err = capsys.readouterr().err
    assert "broken.EGRID" in err and err.count("\n") == 1
