"""Movies: camera paths, the animate command's outputs, atomic writes, and Dask frames equal to
serial ones."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import decalmaps as dm
from decalmaps.scene.camera_path import keyframes, orbit
from gpu_helpers import image_array


def test_orbit_turns_evenly_and_keeps_distance_and_elevation():
    cam = dm.Camera(position=(2.0, 1.0, 1.5), target=(0.5, 0.0, 0.2))
    cams = orbit(cam, 8, degrees=360)
    az = np.array([c.angles()[0] for c in cams])
    steps = np.diff(np.unwrap(np.radians(az))) * 180 / np.pi
    np.testing.assert_allclose(steps, 45.0, atol=1e-9)
    np.testing.assert_allclose([c.distance for c in cams], cam.distance, rtol=1e-12)
    np.testing.assert_allclose([c.angles()[1] for c in cams], cam.angles()[1], atol=1e-9)


def test_keyframes_pass_through_every_key_smoothly():
    keys = [
        dm.Camera(position=(3, 0, 0)),
        dm.Camera(position=(0, 6, 1), target=(0, 0, 1)),
        dm.Camera(position=(-2, -2, 2), target=(1, 0, 0)),
    ]
    cams = keyframes(keys, 9)  # keys at frames 0, 4 and 8
    for k, key in zip((0, 4, 8), keys):
        np.testing.assert_allclose(cams[k].position, key.position, atol=1e-9)
        np.testing.assert_allclose(cams[k].target, key.target, atol=1e-9)
    # distance changes geometrically and the path has no jumps
    step = [np.linalg.norm(b.position - a.position) for a, b in zip(cams, cams[1:])]
    assert max(step) < 3 * np.median(step)
    with pytest.raises(dm.DecalmapsError, match="two cameras"):
        keyframes(keys[:1], 5)


def _animate(*args, cwd=None):
    exe = Path(sys.executable).parent / "decalmaps"
    return subprocess.run([str(exe), "animate", *map(str, args)], capture_output=True, text=True, timeout=300, cwd=cwd)


def test_animate_demo_serial_and_dask_write_identical_frames(ctx, tmp_path):
    serial = _animate("demo", "--frames", 4, "--width", 160, "--height", 128, "-o", f"{tmp_path / 'serial'}/")
    assert serial.returncode == 0, serial.stderr
    names = sorted(p.name for p in (tmp_path / "serial").iterdir())
    assert names == [f"frame_{k:05d}.png" for k in range(4)]
    dask = _animate(
        "demo", "--frames", 4, "--width", 160, "--height", 128, "--workers", 2, "-o", f"{tmp_path / 'dask'}/"
    )
    assert dask.returncode == 0, dask.stderr
    for n in names:
        assert (tmp_path / "serial" / n).read_bytes() == (tmp_path / "dask" / n).read_bytes()
    frames = [image_array(tmp_path / "serial" / n) for n in names]
    assert all(not np.array_equal(a, b) for a, b in zip(frames, frames[1:]))  # the camera moved


def test_movie_formats_and_refusals(ctx, tmp_path):
    gif = _animate("demo", "--frames", 3, "--width", 96, "--height", 64, "-o", tmp_path / "m.gif")
    assert gif.returncode == 0, gif.stderr
    from PIL import Image

    with Image.open(tmp_path / "m.gif") as im:
        assert im.size == (96, 64) and im.n_frames == 3
    mp4 = _animate("demo", "--frames", 3, "--width", 96, "--height", 64, "-o", tmp_path / "m.mp4")
    assert mp4.returncode == 0, mp4.stderr
    import imageio_ffmpeg

    # (imageio_ffmpeg.read_frames leaves its pipes open; the frame count is asked of ffmpeg itself)
    assert imageio_ffmpeg.count_frames_and_secs(str(tmp_path / "m.mp4"))[0] == 3
    assert (tmp_path / "m.mp4").read_bytes()[4:8] == b"ftyp"
    for args, match in (
        (("-o", tmp_path / "m.avi"), "a movie is .mp4, .gif or a folder"),
        (("--width", 95, "-o", tmp_path / "odd.mp4"), "even --width"),
    ):
        res = _animate("demo", "--frames", 1, *args)
        assert res.returncode == 1 and match in res.stderr and "Traceback" not in res.stderr


def test_a_failed_movie_leaves_the_old_one(ctx, tmp_path, monkeypatch):
    from decalmaps.app.movie import write_movie

    old = tmp_path / "m.gif"
    old.write_bytes(b"old movie")

    def frames():
        yield np.zeros((8, 8, 4), np.uint8)
        raise RuntimeError("renderer lost")

    with pytest.raises(RuntimeError):
        write_movie(frames(), old)
    assert old.read_bytes() == b"old movie" and sorted(p.name for p in tmp_path.iterdir()) == ["m.gif"]
    folder = tmp_path / "frames"
    folder.mkdir()
    (folder / "frame_00000.png").write_bytes(b"keep")
    with pytest.raises(RuntimeError):
        write_movie(frames(), folder)
    assert (folder / "frame_00000.png").read_bytes() == b"keep"


def test_bench_animate_quick_writes_its_results(ctx, tmp_path):
    import json

    from decalmaps.app.cli import main

    assert main(["bench", "animate", "--quick", "--out", str(tmp_path)]) == 0
    result = json.loads((tmp_path / "animate.json").read_text())
    assert set(result["runs"]) == {"serial", "dask, 1 worker", "dask, 2 workers"}
    assert all(r["fps"] > 0 for r in result["runs"].values())
    assert "| dask, 2 workers |" in (tmp_path / "animate.md").read_text()


def _boxes(data: bytes) -> list:
    """The top-level box types of an MP4 file, in file order."""
    out, i = [], 0
    while i + 8 <= len(data):
        size = int.from_bytes(data[i : i + 4], "big")
        out.append(data[i + 4 : i + 8].decode("latin-1"))
        if size == 1:  # a 64-bit size follows the type
            size = int.from_bytes(data[i + 8 : i + 16], "big")
        if size < 8:
            break
        i += size
    return out


def _frames(n, rng):
    return [rng.integers(0, 256, (32, 48, 3), dtype=np.uint8) for _ in range(n)]


def test_mp4_has_its_index_before_the_frames(tmp_path):
    pytest.importorskip("imageio_ffmpeg")
    from decalmaps.app.movie import write_movie

    path = write_movie(_frames(5, np.random.default_rng()), tmp_path / "m.mp4", fps=12)
    boxes = _boxes(Path(path).read_bytes())
    assert boxes[0] == "ftyp" and "moov" in boxes and "mdat" in boxes, boxes
    assert boxes.index("moov") < boxes.index("mdat"), boxes


@pytest.mark.parametrize("fps", [10.0, 25.0, 30.0, 24.0, 7.0, 60.0])
def test_gif_delays_keep_the_asked_rate(tmp_path, fps):
    from PIL import Image

    from decalmaps.app.movie import write_movie

    n = int(np.random.default_rng().integers(6, 14))
    notes = []
    write_movie(_frames(n, np.random.default_rng()), tmp_path / "m.gif", fps=fps, note=notes.append)
    with Image.open(tmp_path / "m.gif") as im:
        assert im.n_frames == n
        ms = []
        for k in range(n):
            im.seek(k)
            ms.append(im.info["duration"])
    rate = min(fps, 50.0)
    # every frame starts within half a hundredth of where the asked rate puts it
    starts = np.concatenate([[0], np.cumsum(ms)])
    assert np.all(np.abs(starts - 1000.0 * np.arange(n + 1) / rate) <= 5.0 + 1e-9), (ms, fps)
    assert all(m % 10 == 0 and m >= 20 for m in ms)
    exact = 100.0 / rate == round(100.0 / rate)
    assert (notes == []) == (exact and rate == fps), notes
    if fps > 50:
        assert "writing 50 fps" in notes[0]
    elif not exact:
        assert f"{fps:g} fps is not a whole number of 1/100 s" in notes[0]
