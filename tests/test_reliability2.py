"""Nothing lost, nothing hung, round two (issue 23): one test per finding of the attack, most
severe first, each checking that the case ends in one line naming what is wrong (or a correct
result), before any work, with every existing output intact."""

import errno
import gc
import json
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import decalmaps as dm
from decalmaps.app.cli import main
from decalmaps.core import limits, output, shapes
from decalmaps.scene.spec import parse_spec
from gpu_helpers import peak_python_mb


def one_error(capsys, *args, match):
    code = main([str(a) for a in args])
    err = capsys.readouterr().err
    assert code == 1, err
    # progress lines may come first; a spec's error lists its fields on indented lines
    lines = [ln for ln in err.splitlines() if not ln.startswith("animate: ")]
    assert "Traceback" not in err and lines[0].startswith("decalmaps: error:"), err
    assert all(ln.startswith("  ") for ln in lines[1:]), err
    assert re.search(match, err), err


def _small_scene(layers=()):
    s = shapes.icosphere(subdivisions=2)
    s = s.with_data(point_data={"h": s.vertices[:, 2].copy()})
    return dm.Scene(s, layers=list(layers) or [dm.ColormapLayer("h")])


# ---------------------------------------------------------------------- 1. workers
def test_more_workers_than_the_machine_runs_is_refused_before_any_starts(capsys, tmp_path, monkeypatch):
    import dask.distributed

    started = []
    monkeypatch.setattr(dask.distributed, "LocalCluster", lambda *a, **k: started.append(1))
    most = int(limits.cpu_count() * limits.WORKERS_PER_CORE)
    one_error(
        capsys, "animate", "demo", "-o", tmp_path / "a.gif", "--workers", most + 1, match=r"CPU core.*--scheduler"
    )
    assert not started and not (tmp_path / "a.gif").exists()
    with pytest.raises(dm.DecalmapsError, match="100000"):
        limits.check_workers(100000)
    monkeypatch.setattr(limits, "available_memory", lambda: 2**30)  # half a GiB to spare: one worker
    limits.check_workers(1)
    with pytest.raises(dm.DecalmapsError, match="--workers 2 needs"):
        limits.check_workers(2)


@pytest.mark.parametrize("address", ["notaurl", "tcp://", "http://host:1", "tcp://host", ""])
def test_a_scheduler_that_is_no_address_is_one_line(capsys, tmp_path, address):
    one_error(
        capsys, "animate", "demo", "-o", tmp_path / "a.gif", "--scheduler", address, match="Dask scheduler address"
    )


# ---------------------------------------------------------------------- 2. the renderer's caches
def test_a_loop_of_new_layers_runs_in_constant_memory(ctx):
    """Every frame builds new layers (colour map, decals, points): the renderer must let each
    frame's layers go. 220 frames here (the old cache grew 40 MB over the last 120); docs/limits.md
    reports a run of 1,000."""
    psutil = pytest.importorskip("psutil")
    from decalmaps.render import Renderer

    s = shapes.icosphere(subdivisions=2)
    s = s.with_data(point_data={"h": s.vertices[:, 2].copy()})
    r = Renderer(width=64, height=64, context=ctx)
    proc = psutil.Process()
    rss = {}
    for k in range(220):
        layers = [
            dm.ColormapLayer("h"),
            dm.DecalLayer("arrow", n_decals=8, seed=k),
            dm.PointLayer(s.vertices[:2], size=3),
        ]
        img = r.render(dm.Scene(s, layers=layers))
        if k + 1 in (100, 220):
            gc.collect()
            rss[k + 1] = proc.memory_info().rss
    assert img[..., 3].any()
    assert len(r._layers) <= 3, len(r._layers)  # the last frame's layers only
    assert rss[220] - rss[100] < 10 * 2**20, (rss[100] / 2**20, rss[220] / 2**20)
    r.release()


def test_a_reused_id_never_finds_another_layers_resources(ctx):
    from decalmaps.render import Renderer

    scene = _small_scene()
    r = Renderer(width=32, height=32, context=ctx)
    first = scene.layers[0]
    r.render(scene)
    entry = r._layers[(id(first), "main")]
    assert entry.ref() is first
    scene.layers[0] = dm.ColormapLayer("h", cmap="magma")
    del first, entry
    gc.collect()
    r.render(scene)
    assert all(e.ref() is not None for e in r._layers.values())
    assert {k[0] for k in r._layers} == {id(scene.layers[0])}
    r.release()


# ---------------------------------------------------------------------- 3. JSON in pages
HOSTILE = ["<!--<script", "</script><script>alert(1)</script>", "a & b > c", "line\u2028sep\u2029para", "<!-- -->"]


def test_script_json_escapes_everything_html_reads_and_round_trips():
    from decalmaps.app.page import script_json

    rng = np.random.default_rng(0)
    alphabet = list("<>&/!-\"'\\ sS\u2028\u2029é") + ["<!--", "<script", "</script", "-->"]
    for _ in range(300):
        obj = {
            "".join(rng.choice(alphabet, 3)): ["".join(rng.choice(alphabet, int(rng.integers(0, 12)))), 1.5, None],
            "title": "".join(rng.choice(alphabet, 8)),
        }
        text = script_json(obj)
        assert not set(text) & set("<>&\u2028\u2029"), text
        assert json.loads(text) == obj


def test_hostile_strings_in_a_page_stay_data(tmp_path):
    from decalmaps.app.export import export_html

    s = shapes.icosphere(subdivisions=1)
    name = HOSTILE[0]
    s = s.with_data(point_data={name: s.vertices[:, 2].copy()})
    scene = dm.Scene(s, layers=[dm.ColormapLayer(name)])
    path = export_html(scene, tmp_path / "p.html", width=64, height=48, title=" ".join(HOSTILE), image=False)
    page = Path(path).read_text(encoding="utf-8")
    body = re.search(r'<script type="application/json" id="decalmaps-manifest">(.*?)</script>', page, re.S).group(1)
    assert "<" not in body
    manifest = json.loads(body)
    assert manifest["title"] == " ".join(HOSTILE)
    assert name in json.dumps(manifest, ensure_ascii=False)
    # the page's scripts: the manifest, the data and the module, each closed where it should be
    assert page.count("<script") == 3 and page.count("</script>") == 3


def test_a_page_with_hostile_strings_draws_in_the_browser(browser, serve, tmp_path):
    """Headless Chromium (skipped where it is absent): the player runs and draws its first
    frame, and the title comes back as the text it was."""
    from decalmaps.app.export import export_html

    s = shapes.icosphere(subdivisions=2)
    s = s.with_data(point_data={HOSTILE[0]: s.vertices[:, 2].copy()})
    scene = dm.Scene(s, layers=[dm.ColormapLayer(HOSTILE[0])])
    title = "<!--<script x"  # no "-->" after it: the old page never left the script's escape state
    path = export_html(scene, tmp_path / "p.html", width=64, height=48, title=title, image=False)
    page = browser.new_page()
    errors = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(f"{serve(Path(path).parent)}/{Path(path).name}?present=offscreen")
    page.wait_for_function("window.decalmaps", timeout=30_000)
    assert page.evaluate("window.decalmaps.ready.then(() => window.decalmaps.frames, (e) => String(e))") == 1
    assert not errors and page.title() == title
    page.close()


# ---------------------------------------------------------------------- 4. a full disk
def _enospc(*args, **kwargs):
    raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))


@pytest.mark.parametrize("kind", ["render.png", "export.html", "animate.gif", "animate_frames"])
def test_a_full_disk_is_one_line_and_the_old_output_stays(capsys, tmp_path, monkeypatch, kind):
    command, target = kind.split("_")[0].split(".")[0], tmp_path / kind.replace("_", "/")
    if kind == "animate_frames":
        target.mkdir(parents=True)
        (target / "frame_00000.png").write_bytes(b"old")
        old = target / "frame_00000.png"
    else:
        target.write_bytes(b"old")
        old = target
    monkeypatch.setattr(os, "fsync", _enospc)  # every writer flushes through it before the rename
    extra = ["--frames", "2"] if command == "animate" else []
    args = [command, "demo", "-o", target, "--width", "48", "--height", "32", *extra]
    one_error(
        capsys,
        *args,
        match=rf"cannot write {re.escape(str(target if kind != 'animate_frames' else target))}.*No space left",
    )
    assert old.read_bytes() == b"old"
    assert not [p for p in tmp_path.rglob("*.part")]


def test_a_really_full_disk(capsys, tmp_path):
    """A 256 KiB tmpfs filled up (needs root and mount; skipped elsewhere)."""
    disk = tmp_path / "disk"
    disk.mkdir()
    if os.geteuid() != 0:
        pytest.skip("mounting a tmpfs needs root")
    if subprocess.run(["mount", "-t", "tmpfs", "-o", "size=256k", "tmpfs", str(disk)], capture_output=True).returncode:
        pytest.skip("mount -t tmpfs is not allowed here")
    try:
        (disk / "old.png").write_bytes(b"old")
        with open(disk / "fill", "wb") as fh:
            try:
                fh.write(b"\0" * (1 << 20))
            except OSError:
                pass
        one_error(capsys, "render", "demo", "-o", disk / "old.png", "--width", "64", "--height", "64", match="No space")
        assert (disk / "old.png").read_bytes() == b"old"
    finally:
        subprocess.run(["umount", str(disk)], capture_output=True)


# ---------------------------------------------------------------------- 5. resources bounded up front
def test_tube_sides_and_memory_are_bounded_before_any_work():
    data = {
        "surface": {"shape": "icosphere"},
        "parts": [{"tube": {"path": [[0, 0, 0], [0, 0, 1]], "radius": 0.1, "sides": 100000000}}],
    }
    path = np.random.default_rng(0).random((10**6, 3))  # 24 MB; the tube it asks for, 48 GB

    def refuse_all():
        with pytest.raises(dm.DecalmapsError, match="parts.0.tube.sides"):
            parse_spec(data)
        with pytest.raises(dm.DecalmapsError, match="tube: sides"):
            shapes.tube([[0, 0, 0], [0, 0, 1]], radius=0.1, sides=10**8)
        with pytest.raises(dm.DecalmapsError, match="GiB"):
            shapes.tube(path, radius=0.1, sides=1024)

    peak = peak_python_mb(refuse_all)
    assert peak < 100, f"{peak:.0f} MB allocated before the refusal"


def test_a_gif_too_big_for_memory_is_refused_naming_the_bytes(capsys, tmp_path):
    peak = peak_python_mb(lambda: one_error(
        capsys, "animate", "demo", "-o", tmp_path / "a.gif", "--frames", 100000, "--width", 4096, "--height", 4096,
        match=r"GIF of 100,000 frames of 4096x4096 needs \d+\.\d GiB",
    ))  # fmt: skip
    assert peak < 200 and not (tmp_path / "a.gif").exists(), peak  # refused before a frame is drawn


def test_texture_sizes_are_checked_against_memory(monkeypatch):
    monkeypatch.setattr(limits, "available_memory", lambda: 64 * 2**20)
    with pytest.raises(dm.DecalmapsError, match="decal map of 4 images of 4096x4096"):
        dm.DecalMap(["disc"] * 4, size=4096)
    from decalmaps.decals import text

    with pytest.raises(dm.DecalmapsError, match="glyph atlas"):
        text.glyph_atlas("".join(chr(0x4E00 + i) for i in range(300)), 512)


# ---------------------------------------------------------------------- 6. a far camera
def test_a_far_camera_is_one_line(capsys, mesh, tmp_path):
    one_error(capsys, "render", mesh, "-o", tmp_path / "a.png", "--position", "1e20,0,0", match="position")
    one_error(capsys, "render", mesh, "-o", tmp_path / "a.png", "--position", "1e12,0,0", match="scene's radius")
    scene = _small_scene()
    scene.camera = dm.Camera(position=(1e9, 0, 0), target=(0, 0, 0), up=(0, 0, 1))
    with pytest.raises(dm.DecalmapsError, match="move the camera closer"):
        scene.camera.near_far(np.zeros(3), 1.0)
    near, far = dm.Camera(position=(5e5, 0, 0)).near_far(np.zeros(3), 1.0)
    assert 0 < near < far


# ---------------------------------------------------------------------- 7. numbers on the command line
@pytest.mark.parametrize(
    "args, flag",
    [
        (["animate", "demo", "--fps", "nan"], "--fps"),
        (["animate", "demo", "--fps", "1e-9"], "--fps"),
        (["animate", "demo", "--orbit", "inf"], "--orbit"),
        (["render", "demo", "--azimuth", "inf"], "--azimuth"),
        (["render", "demo", "--azimuth", "nan"], "--azimuth"),
        (["render", "demo", "--zoom", "inf"], "--zoom"),
        (["render", "demo", "--zoom", "1e-300"], "--zoom"),
        (["render", "demo", "--azimuth", "1e300"], "--azimuth"),
    ],
)
def test_bad_numbers_on_the_command_line_name_the_option(capsys, tmp_path, args, flag):
    out = tmp_path / ("a.mp4" if args[0] == "animate" else "a.png")
    assert main([*args, "-o", str(out)]) == 1  # and no RuntimeWarning first: warnings are errors here
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and err.startswith("decalmaps: error:"), err
    assert flag in err and "must be" in err, err
    assert not out.exists()


# ---------------------------------------------------------------------- 8. stale leftovers
def _dead_pid():
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


def test_stale_leftovers_of_killed_runs_are_removed_and_live_ones_kept(tmp_path):
    target = tmp_path / "movie"
    host = output._HOST
    dead = tmp_path / f".movie.{_dead_pid()}@{host}.abc12345.part"
    alive = tmp_path / f".movie.{os.getppid()}@{host}.def67890.part"  # a concurrent writer
    other_host = tmp_path / ".movie.12@elsewhere.ghi.part"
    old_style = tmp_path / ".movie.x1y2z3.part"
    not_ours = tmp_path / ".movie.notes"
    other_target = tmp_path / f".film.{_dead_pid()}@{host}.abc.part"
    for d in (dead, alive, other_host, old_style, other_target):
        d.mkdir()
        (d / "frame_00000.png").write_bytes(b"x")
    not_ours.write_text("keep")
    week = time.time() - output.STALE_AFTER - 60
    os.utime(old_style, (week, week))
    removed = output.remove_stale_parts(target)
    assert set(removed) == {dead, old_style}
    assert alive.exists() and other_host.exists() and not_ours.exists() and other_target.exists()


def test_the_next_run_to_a_target_cleans_up_after_a_killed_one(tmp_path):
    target = tmp_path / "shot.png"
    leftover = tmp_path / f".shot.png.{_dead_pid()}@{output._HOST}.zzz.part"
    leftover.write_bytes(b"half a png")
    output.write_text(target, "new")
    assert target.read_text() == "new" and not leftover.exists()


def test_kill_9_during_a_movie_then_a_new_run(tmp_path):
    """A real SIGKILL while frames are being written, then a second run to the same folder: the
    killed run's hidden folder is gone and the new frames are there."""
    from decalmaps.app.movie import write_movie

    target = tmp_path / "frames"
    script = (
        "import sys, time, numpy as np\n"
        "from decalmaps.app.movie import write_movie\n"
        "def frames():\n"
        "    for k in range(10000):\n"
        "        time.sleep(0.01)\n"
        "        yield np.full((8, 8, 4), k % 255, np.uint8)\n"
        "write_movie(frames(), sys.argv[1])\n"
    )
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    p = subprocess.Popen([sys.executable, "-c", script, str(target)], env=env, stderr=subprocess.PIPE)
    deadline = time.time() + 60
    while time.time() < deadline and not list(tmp_path.glob(".frames.*.part/frame_00002.png")):
        time.sleep(0.05)
    p.kill()
    p.communicate()
    assert list(tmp_path.glob(".frames.*.part")), "the run was killed before it wrote a frame"
    write_movie([np.zeros((8, 8, 4), np.uint8)] * 2, target)
    assert not list(tmp_path.glob(".frames.*.part"))
    assert sorted(f.name for f in target.iterdir()) == ["frame_00000.png", "frame_00001.png"]


# ---------------------------------------------------------------------- 9. large finite values
def test_a_grid_property_of_1e38_is_data_and_1e33_is_a_fill_value():
    from decalmaps.core.grid import ReservoirGrid
    from grid_helpers import faulted_corners

    corners = faulted_corners(3, 2, 2)
    big = np.where(np.arange(12).reshape(3, 2, 2) % 2, 1e38, -1e38).astype(np.float32)
    fill = np.full((3, 2, 2), 0.5, np.float32)
    fill[0, 0, 0] = 1e33
    grid = ReservoirGrid(corners, np.ones((3, 2, 2), bool), properties={"BIG": big, "FILL": fill})
    v = grid.values("BIG")
    assert np.isfinite(v).all() and v.max() == np.float32(1e38) and v.min() == -np.float32(1e38)
    assert np.isnan(grid.values("FILL")[0, 0, 0]) and np.nanmax(grid.values("FILL")) == 0.5
    s = grid.skin().surface
    dm.ColormapLayer("BIG").describe(s)  # a range to colour by, not "no finite values"


# ---------------------------------------------------------------------- 10. nonsense accepted
@pytest.mark.parametrize(
    "make, match",
    [
        (lambda: dm.Lens((10, 10), 1e30), "Lens radius"),
        (lambda: dm.Lens((10, 10), 10, border=1e30), "Lens border"),
        (lambda: dm.Lens((1e9, 10), 10), "Lens center x"),
        (lambda: dm.LabelLayer(["a"], at=[[0, 0, 1.0]], size=1e30), "size"),
        (lambda: dm.PointLayer([[0, 0, 1.0]], size=1e9), "size"),
        (lambda: dm.DecalLayer("disc", quad_offset=1e30), "quad_offset"),
        (lambda: dm.Lens((10, 10), 10, layers=[True]), "Lens layers"),
    ],
)
def test_nonsense_is_refused_by_name(make, match):
    with pytest.raises(dm.DecalmapsError, match=match):
        make()


def test_nonsense_in_a_spec_is_refused_by_name():
    base = {"surface": {"shape": "icosphere"}, "layers": [{"type": "colormap", "scalars": "z"}]}
    for extra, where in [
        ({"camera": {"azimuth": 1e300}}, "camera.azimuth"),
        ({"lenses": [{"center": [10, 10], "radius": 5, "layers": [True]}]}, "lenses.0.layers.0"),
        ({"lenses": [{"center": [10, 10], "radius": 1e30}]}, "lenses.0.radius"),
    ]:
        with pytest.raises(dm.DecalmapsError, match=re.escape(where)):
            parse_spec({**base, **extra})


# ---------------------------------------------------------------------- no Vulkan driver
def test_an_opengl_only_adapter_is_named_with_the_install_line(monkeypatch):
    import wgpu

    from decalmaps.render.context import RenderContext, target_error

    class FakeAdapter:
        info = {"device": "llvmpipe (LLVM 15)", "backend_type": "OpenGL", "adapter_type": "CPU"}
        limits = {"max-color-attachment-bytes-per-sample": 128}

    monkeypatch.setattr(wgpu.gpu, "request_adapter_sync", lambda **kw: FakeAdapter())
    with pytest.raises(dm.NoGPUError, match="no Vulkan.*llvmpipe.*apt-get install mesa-vulkan-drivers"):
        RenderContext()
    monkeypatch.setattr(wgpu.gpu, "request_adapter_sync", lambda **kw: None)
    with pytest.raises(dm.NoGPUError, match="mesa-vulkan-drivers"):
        RenderContext()
    vulkan = {"device": "NVIDIA", "backend_type": "Vulkan"}
    downlevel = Exception("Validation Error\n\nCaused by:\n  not allowed due to downlevel restrictions")
    assert isinstance(target_error(downlevel, 64, 64, vulkan), dm.NoGPUError)
    oom = Exception("Validation Error\n\nCaused by:\n  Not enough memory left")
    assert "render smaller" in str(target_error(oom, 8192, 8192, vulkan))
    other = target_error(Exception("Validation Error\n\nCaused by:\n  something else"), 64, 64, vulkan)
    assert "something else" in str(other) and "render smaller" not in str(other)


def test_a_gif_from_an_endless_iterable_stops_before_memory_runs_out(tmp_path, monkeypatch):
    from decalmaps.app import movie

    monkeypatch.setattr(movie, "available_memory", lambda: 2 * 2**20)  # 1 MiB to spare
    frames = (np.zeros((64, 64, 4), np.uint8) for _ in range(10**9))
    with pytest.raises(dm.DecalmapsError, match="GIF holds every frame in memory"):
        movie.write_movie(frames, tmp_path / "a.gif")
    with pytest.raises(dm.DecalmapsError, match="fps"):
        movie.write_movie([np.zeros((8, 8, 4), np.uint8)], tmp_path / "b.mp4", fps=1e-9)
    assert sorted(p.name for p in tmp_path.iterdir()) == []
