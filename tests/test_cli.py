import subprocess
import sys

import numpy as np
import pytest

from gpu_helpers import image_array as _image_array


def run(*args):
    return subprocess.run(
        [sys.executable, "-m", "decalmaps.app.cli", *args], capture_output=True, text=True, timeout=300
    )


def test_help_explains_each_option():
    out = run("render", "--help").stdout
    for opt in ("--scalars", "--cmap", "--clim", "--opacity", "--decals", "--radius", "--estimator", "--orient"):
        assert opt in out
    assert "demo" in run("--help").stdout


def test_demo_writes_image(ctx, tmp_path):
    p = tmp_path / "demo.png"
    res = run("demo", "-o", str(p), "--width", "320", "--height", "256")
    assert res.returncode == 0, res.stderr
    img = _image_array(p)
    assert img.shape == (256, 320, 4)
    white = np.all(img[..., :3] == 255, axis=-1)
    assert 0.2 < white.mean() < 0.7  # the surface fills the middle, background around it
    red = (img[..., 0] > 150) & (img[..., 1] < 110) & (img[..., 2] < 110)
    assert red.sum() > 200  # arrows are there


def test_render_mesh_file(ctx, need, tmp_path):
    p = tmp_path / "bumpy.png"
    res = run(
        "render",
        str(need("meshes/bumpy.off")),
        "--scalars",
        "z",
        "--cmap",
        "magma",
        "--decals",
        "rings",
        "--n-decals",
        "50",
        "-o",
        str(p),
        "--width",
        "200",
        "--height",
        "160",
    )
    assert res.returncode == 0, res.stderr
    assert _image_array(p).shape == (160, 200, 4)


def test_errors_are_one_line(tmp_path):
    res = run("render", str(tmp_path / "nothing.obj"), "-o", str(tmp_path / "x.png"))
    assert res.returncode == 1
    assert "decalmaps: error:" in res.stderr and "Traceback" not in res.stderr
    res = run("render", str(tmp_path / "nothing.obj"), "--estimator", "geodesic")
    assert res.returncode == 2 and "invalid choice" in res.stderr


def test_bench_table1_quick(ctx, need, tmp_path):
    need("meshes/stanford-bunny.obj")
    import json

    res = run("bench", "table1", "--quick", "--frames", "1", "--out", str(tmp_path))
    assert res.returncode == 0, res.stderr[-2000:]
    result = json.loads((tmp_path / "table1.json").read_text())
    from decalmaps.render import RenderContext

    assert result["resolution"] == [320, 256]
    assert result["device"] == RenderContext().device_name  # the adapter this machine gives wgpu
    (row,) = result["rows"]
    for key in (
        "decals",
        "sublayers_overlap",
        "sublayers_paper",
        "split_s",
        "ms_sublayers",
        "ms_direct",
        "speedup",
        "mem_sublayers_mb",
        "mem_direct_mb",
    ):
        assert key in row
    assert row["decals"] == 50_000 and 60 < row["sublayers_overlap"] < 100 and 20 < row["sublayers_paper"] < 35
    assert row["mem_sublayers_mb"] > row["mem_direct_mb"] > 0
    assert "| 50,000 |" in (tmp_path / "table1.md").read_text()


def test_bench_gpu_quick_writes_its_table_with_the_floor(ctx, need, tmp_path):
    """`make bench-gpu`'s command in its quick form: every method and the floor, timed in one
    run, plus the extra case at another size (the million decals' stand-in)."""
    need("meshes/stanford-bunny.obj")
    import json

    res = run("bench", "gpu", "--quick", "--out", str(tmp_path))
    assert res.returncode == 0, res.stderr[-2000:]
    result = json.loads((tmp_path / "table1-gpu.json").read_text())
    assert [(r["decals"], r["resolution"]) for r in result["rows"]] == [(50_000, [320, 256]), (20_000, [384, 216])]
    for r in result["rows"]:
        assert 0 < r["floor_ms"] and 0 < r["ms_direct"] and 0 < r["ms_raster"] and 0 < r["ms_sublayers"]
        assert r["direct_over_floor"] == round(r["ms_direct"] / r["floor_ms"], 2)
    assert "| 20,000 | 0.003 | 384x216 |" in (tmp_path / "table1-gpu.md").read_text()


def test_legend_keeps_the_size_asked_for(ctx, tmp_path):
    inside, beside = tmp_path / "demo.png", tmp_path / "beside.png"
    res = run("demo", "-o", str(inside), "--width", "320", "--height", "256", "--legend")
    assert res.returncode == 0, res.stderr
    res = run("demo", "-o", str(beside), "--width", "320", "--height", "256", "--legend-loc", "outside right")
    assert res.returncode == 0, res.stderr
    a, b = _image_array(inside), _image_array(beside)
    assert a.shape[:2] == b.shape[:2] == (256, 320)
    from decalmaps.app.demo import demo_scene
    from decalmaps.app.legend import legend_items, render_size

    wr = render_size(legend_items(demo_scene()), 320, 256, "outside right")[0]
    assert 160 < wr < 320 - 40
    panel = np.abs(b[:, wr:, :3].astype(int) - 255).sum(-1) > 60
    assert 0.01 < panel.mean() < 0.5  # the legend's text and keys on the background
    assert np.abs(a[:, wr:].astype(int) - b[:, wr:].astype(int)).max() > 60  # not the full-width render
    res = run("demo", "-o", str(tmp_path / "x.png"), "--legend-loc", "middle")
    assert res.returncode != 0 and "--legend-loc" in res.stderr and "outside right" in res.stderr


def test_render_a_spec_file(ctx, tmp_path):
    from pathlib import Path

    spec = Path(__file__).parent.parent / "examples" / "specs" / "bumpy.toml"
    out = tmp_path / "spec.png"
    res = run("render", str(spec), "-o", str(out))
    assert res.returncode == 0, res.stderr[-2000:]
    img = _image_array(out)
    assert img.shape[:2] == (640, 800)  # the spec's size, its legend inside


def test_spec_errors_name_the_field(tmp_path):
    import decalmaps as dm
    from decalmaps.scene.spec import load_spec

    p = tmp_path / "bad.toml"
    p.write_text(
        '[surface]\nshape = "icosphere"\n[[layers]]\ntype = "decals"\ndecals = ["disc"]\nradius = -1\ncolour = "red"\n'
    )
    with pytest.raises(dm.DecalmapsError) as err:
        load_spec(p)
    msg = str(err.value)
    assert "layers.0.radius" in msg and "layers.0.colour" in msg
    p.write_text('[surface]\nshape = "torus"\n')
    with pytest.raises(dm.DecalmapsError, match="surface.shape"):
        load_spec(p)
    p.write_text("[surface]\n")
    with pytest.raises(dm.DecalmapsError, match="exactly one of file or shape"):
        load_spec(p)
