"""`decalmaps animate GRID --steps ...`: one frame per restart step, one colour range over all
the steps shown, the step's date in each frame, Dask frames equal to serial ones."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import decalmaps as dm
from decalmaps.app import cli
from decalmaps.app.steps import parse_steps
from decalmaps.core.colors import colormap_lut
from gpu_helpers import image_array

W, H = 160, 128
STEPS = [0, 5, 10]
EGRID = "reservoir/brugge/BRUGGE_0000.EGRID"
LABEL_ROWS = 20  # the date's box lies in the top rows (app/steps.py label_frame)


def _frames(folder):
    return [image_array(p)[..., :3] for p in sorted(Path(folder).iterdir())]


@pytest.fixture(scope="module")
def brugge(need, tmp_path_factory):
    egrid = need(EGRID)
    need(*(f"reservoir/brugge/BRUGGE_0000.X{k:04d}" for k in STEPS))
    out = tmp_path_factory.mktemp("steps") / "serial"
    argv = ["animate", str(egrid), "--scalars", "PRESSURE", "--no-lighting", "--steps", ",".join(map(str, STEPS))]
    argv += ["--width", str(W), "--height", str(H), "-o", f"{out}/"]
    assert cli.main(argv) == 0
    return egrid, argv, _frames(out)


def test_one_frame_per_step_coloured_with_one_range_and_dated(ctx, brugge):
    egrid, _, frames = brugge
    assert len(frames) == len(STEPS)
    # the same scene in Python, its range computed here from the skin's values at the steps shown
    scene = cli._scene_from_args(cli.parse_args(["render", str(egrid), "--scalars", "PRESSURE", "--no-lighting"]))[0]
    per_step = [scene.timeline.surface_at(k)["PRESSURE"].values for k in STEPS]
    lo, hi = min(np.nanmin(v) for v in per_step), max(np.nanmax(v) for v in per_step)
    own = [(np.nanmin(v), np.nanmax(v)) for v in per_step]
    assert max(abs(a - lo) + abs(b - hi) for a, b in own) > 50  # a range per step would differ
    layer = scene.layers[0]
    layer.clim = (lo, hi)
    lut = colormap_lut("viridis")[:, :3] * 255

    def colour(v, a, b):
        t = np.clip((v - a) / (b - a), 0, 1) * (len(lut) - 1)
        return np.array([np.interp(t, np.arange(len(lut)), lut[:, c]) for c in range(3)])

    r = dm.Renderer(width=W, height=H)
    for frame, k, (a, b) in zip(frames, STEPS, own):
        at = scene.at_step(k)
        ref = r.render(at)[..., :3]
        # outside the date's box the movie's frame is the Python render with the fixed range
        np.testing.assert_array_equal(frame[LABEL_ROWS:], ref[LABEL_ROWS:])
        assert (ref[:LABEL_ROWS] == 255).all()  # the box covers no surface
        assert (frame[:LABEL_ROWS] < 100).any()  # dark text in it
        # pixels off the silhouette: the colour map's colour of the value of the cell under the
        # pixel's centre at this step (edge anti-aliasing blends a few at creases between cells)
        got, fixed, per_step = [], [], []
        for y in range(LABEL_ROWS + 10, H - 10, 7):
            for x in range(10, W - 10, 7):
                hit = r.pick(at, x + 0.5, y + 0.5)
                if hit is None or (ref[y - 2 : y + 3, x - 2 : x + 3] == 255).all(axis=-1).any():
                    continue
                v = float(hit["values"]["PRESSURE"])
                got.append(frame[y, x])
                fixed.append(colour(v, lo, hi))
                per_step.append(colour(v, a, b))
        assert len(got) > 40
        err = [np.abs(np.array(got) - np.array(want)).max(axis=1) for want in (fixed, per_step)]
        assert np.mean(err[0] <= 2.5) > 0.9, k
        assert np.mean(err[1] <= 2.5) < 0.3, k  # a range of its own would colour them otherwise
    r.release()
    # the label: the date of each step, so two steps' label boxes differ
    assert not np.array_equal(frames[0][:LABEL_ROWS], frames[1][:LABEL_ROWS])
    assert scene.timeline.labels[STEPS[0]] == "1997-01-01"


def test_dask_frames_equal_serial_frames(ctx, brugge, tmp_path):
    _, argv, serial = brugge
    out = tmp_path / "dask"
    argv = [*argv[1:-2], "--workers", "2", "-o", f"{out}/"]
    exe = Path(sys.executable).parent / "decalmaps"
    run = subprocess.run([str(exe), "animate", *argv], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    dask = _frames(out)
    assert len(dask) == len(serial)
    for a, b in zip(serial, dask):
        np.testing.assert_array_equal(a, b)


def test_a_gif_over_steps_plays_two_frames_a_second(ctx, need, tmp_path):
    from PIL import Image

    egrid = need(EGRID)
    out = tmp_path / "p.gif"
    assert (
        cli.main(["animate", str(egrid), "--scalars", "SWAT", "--steps", "9:10", "--width", "96", "-o", str(out)]) == 0
    )
    with Image.open(out) as im:
        assert im.n_frames == 2 and im.info["duration"] == 500


def test_steps_on_a_mesh_fail_in_one_line(mesh, tmp_path, capsys):
    assert cli.main(["animate", str(mesh), "--steps", "all", "-o", str(tmp_path / "m.gif")]) == 1
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "--steps" in err and "no time steps" in err and mesh.name in err


def test_steps_are_parsed_and_checked():
    assert parse_steps("all", 4) == [0, 1, 2, 3]
    assert parse_steps("1:3", 11) == [1, 2, 3]
    assert parse_steps(":1", 11) == [0, 1] and parse_steps("9:", 11) == [9, 10]
    assert parse_steps("10,0,5", 11) == [10, 0, 5]
    for text, words in (("0:11", "step 11 outside 0..10"), ("3:1", "before"), ("a", "expected all")):
        with pytest.raises(dm.DecalmapsError, match=words):
            parse_steps(text, 11)
    with pytest.raises(dm.DecalmapsError, match="no time steps"):
        parse_steps("all", 1)


def test_a_spec_with_a_restart_animates_the_same(ctx, brugge, tmp_path):
    egrid, argv, serial = brugge
    spec = tmp_path / "steps.toml"
    spec.write_text(
        f'[surface]\nfile = "{egrid}"\n[surface.grid]\nrestart = true\n'
        '[[layers]]\ntype = "colormap"\nscalars = "PRESSURE"\n[render]\nlighting = false\n'
    )
    out = tmp_path / "spec"
    assert (
        cli.main(["animate", str(spec), "--steps", "0,5,10", "--width", str(W), "--height", str(H), "-o", f"{out}/"])
        == 0
    )
    for a, b in zip(serial, _frames(out), strict=True):
        np.testing.assert_array_equal(a, b)
