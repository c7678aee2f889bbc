"""Nothing lost, nothing hung, no traceback: every case of the robustness review, each with the
behaviour it has now (a one-line error naming the value, or a correct picture)."""

import re
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

import decalmaps as dm
from decalmaps.app.cli import main
from decalmaps.core import shapes
from gpu_helpers import image_array, peak_python_mb


def cli(capsys, *args):
    code = main([str(a) for a in args])
    err = capsys.readouterr().err
    return code, err


def one_error(capsys, *args, match):
    code, err = cli(capsys, *args)
    assert code == 1, err
    assert "Traceback" not in err and err.startswith("decalmaps: error:"), err
    assert match in err, err


# ---------------------------------------------------------------------- output files
def test_jpeg_output_over_an_existing_file(capsys, mesh, tmp_path):
    out = tmp_path / "existing.jpg"
    out.write_bytes(b"old")
    code, err = cli(capsys, "render", mesh, "--width", 64, "--height", 48, "-o", out)
    assert code == 0, err
    img = image_array(out)
    assert img.shape == (48, 64, 3)  # RGBA composited on white for JPEG


@pytest.mark.parametrize(
    "target, match",
    [
        ("/proc/x.png", "cannot write in /proc"),
        ("DIR", "is a folder"),
        ("FILE/x.png", "is a file, not a folder"),
        ("noext", "no extension"),
        ("out.eps", "unknown extension '.eps'"),
        ("LINK.png", "is a symbolic link"),
    ],
)
def test_bad_output_paths_fail_before_rendering(capsys, monkeypatch, mesh, tmp_path, target, match):
    (tmp_path / "DIR").mkdir()
    (tmp_path / "FILE").write_text("x")
    (tmp_path / "real.png").write_bytes(b"keep")
    (tmp_path / "LINK.png").symlink_to(tmp_path / "real.png")
    path = target if target.startswith("/") else tmp_path / target

    def no_render(*a, **k):
        raise AssertionError("rendered before the output path was checked")

    monkeypatch.setattr(dm.Renderer, "render", no_render)
    one_error(capsys, "render", mesh, "-o", path, match=match)
    assert (tmp_path / "real.png").read_bytes() == b"keep"


def test_study_out_must_be_a_folder(capsys, tmp_path):
    f = tmp_path / "f.txt"
    f.write_text("x")
    one_error(capsys, "study", "paraboloid", "--quick", "--no-gpu", "--out", f, match="is not a folder")
    assert f.read_text() == "x"


def test_failed_write_leaves_the_old_file(tmp_path, monkeypatch):
    from decalmaps.app.image import save_image

    out = tmp_path / "a.png"
    save_image(np.zeros((4, 4, 4), np.uint8), out)
    before = out.read_bytes()
    import PIL.Image

    def boom(*a, **k):
        raise OSError("disk full")

    monkeypatch.setattr(PIL.Image.Image, "save", boom)
    with pytest.raises(dm.DecalmapsError, match=f"cannot write {re.escape(str(out))} \\(disk full\\)"):
        save_image(np.full((4, 4, 4), 255, np.uint8), out)
    assert out.read_bytes() == before and [p.name for p in tmp_path.iterdir()] == ["a.png"]


@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_interrupted_render_leaves_the_target_as_it_was(mesh, tmp_path, sig, code):
    out = tmp_path / "a.png"
    exe = Path(sys.executable).parent / "decalmaps"  # the installed command: its launcher handles start-up too
    args = [str(exe), "render", str(mesh), "--decals", "disc", "--width", "400", "--height", "300", "-o", str(out)]
    subprocess.run(args, check=True, capture_output=True, timeout=120)
    good = out.read_bytes()
    rng = np.random.default_rng(0)
    codes = []
    for delay in [0.1, *rng.uniform(0.3, 2.5, 4)]:  # during start-up, placement, rendering, writing
        proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        time.sleep(delay)
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=60)
        codes.append(proc.returncode)
        # a signal before the interpreter has imported site (a loaded machine at 0.1 s) ends
        # CPython itself (SIGTERM by its default action, silently), before any code of ours
        # runs: nothing written, which is checked below
        early = "Fatal Python error: init_import_site" in err or (proc.returncode == -sig and not err.strip())
        assert proc.returncode in (0, code) or early, err
        if proc.returncode == code:
            assert "Traceback" not in err and err.strip().splitlines()[-1].endswith("no output was changed"), err
        assert out.read_bytes() == good  # the same picture, whole, either way
        assert sorted(p.name for p in tmp_path.iterdir()) == ["a.png", "s.obj"]  # no temporary left
    assert code in codes  # at least one run was interrupted mid-way


# ---------------------------------------------------------------------- limits before allocating
def test_sizes_refused_up_front(capsys, mesh, tmp_path):
    out = tmp_path / "a.png"
    # refused before anything is allocated for them (a billion decals would be tens of GB)
    peak = peak_python_mb(
        lambda: one_error(
            capsys,
            "render",
            mesh,
            "--decals",
            "disc",
            "--n-decals",
            10**9,
            "-o",
            out,
            match="n_decals = 1,000,000,000 needs",
        )
    )
    assert peak < 200, peak
    one_error(capsys, "render", mesh, "--decals", "disc", "--n-decals", 10**8, "-o", out, match="GiB")
    one_error(capsys, "render", mesh, "--width", 16384, "--height", 16384, "-o", out, match="16384x16384 frame")


def test_decal_count_past_the_gpu_buffer_is_refused_before_placement(ctx, monkeypatch):
    surf = shapes.icosphere(subdivisions=2)
    r = dm.Renderer(width=32, height=32, context=ctx)
    limit = ctx.limits["max-storage-buffer-binding-size"] // 64
    placed = []
    real = dm.placement.place
    monkeypatch.setattr(dm.placement, "place", lambda *a, **k: placed.append(1) or real(*a, **k))
    with pytest.raises(dm.DecalmapsError, match="exceed this GPU's limit"):
        r.render(dm.Scene(surf, layers=[dm.DecalLayer("disc", n_decals=limit + 1)]))
    assert not placed, "the count was placed before it was refused"


def test_huge_decal_image_refused_from_its_header(tmp_path):
    from PIL import Image

    p = tmp_path / "big.png"
    Image.new("L", (10000, 10000)).save(p)
    with pytest.raises(dm.DecalmapsError, match="10000x10000 pixels"):
        dm.DecalMap([str(p)])


# ---------------------------------------------------------------------- silent wrong output
def test_reversed_clim_is_an_error(capsys, mesh, tmp_path):
    one_error(capsys, "render", mesh, "--scalars", "z", "--clim", 1, -1, "-o", tmp_path / "a.png", match="lo < hi")
    with pytest.raises(dm.DecalmapsError, match="viridis_r"):
        dm.ColormapLayer("z", clim=(1, -1))


@pytest.mark.parametrize("scale, offset", [(1e-20, 0.0), (1e20, 3e21), (1e25, 0.0)])
def test_any_finite_coordinates_render_like_their_normalised_copy(ctx, scale, offset):
    base, _ = shapes.bumpy_sphere(subdivisions=3)
    r = dm.Renderer(width=96, height=96, context=ctx)

    def image(surf):
        layers = [dm.ColormapLayer("h"), dm.DecalLayer("arrow", n_decals=80, orient="random", seed=3)]
        surf = surf.with_data(point_data={"h": base.vertices[:, 2]})
        return r.render(dm.Scene(surf, layers=layers, camera=dm.Camera.fit(surf, aspect=1.0))).astype(int)

    ref = image(base)
    got = image(dm.Surface(base.vertices * scale + offset, base.faces))
    assert np.abs(got - ref).max() <= 2
    assert (got[..., 0] > 200).sum() > 100  # decals are there


def test_one_far_vertex_is_not_called_all_degenerate():
    s = shapes.icosphere(subdivisions=2)
    v = s.vertices.copy()
    v[0] = 1e30
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        t = dm.Surface(v, s.faces)
    assert t.n_faces >= s.n_faces - 5


def test_inconsistent_winding_is_fixed_with_a_count():
    s = shapes.icosphere(subdivisions=3)
    f = s.faces.copy()
    f[::7] = f[::7, ::-1]
    with pytest.warns(UserWarning, match=f"flipped {len(f[::7])} of {len(f)}"):
        t = dm.Surface(s.vertices, f)
    ref = dm.Surface(s.vertices, s.faces)
    np.testing.assert_allclose(t.normals, ref.normals, atol=1e-12)


def test_warnings_for_pictures_that_are_almost_certainly_wrong():
    s = shapes.icosphere(subdivisions=3)
    with pytest.warns(UserWarning, match="larger than the surface's bounding radius"):
        dm.DecalLayer("disc", n_decals=20, radius=100.0).describe(s)
    field = np.zeros_like(s.vertices)
    field[:10] = np.cross(s.vertices[:10], [0, 0, 1.0])
    t = s.with_data(point_data={"v": field})
    with pytest.warns(UserWarning, match="zero or nearly zero"):
        dm.DecalLayer("arrow", n_decals=50, orient="v").describe(t)
    with pytest.warns(UserWarning, match="zero or nearly zero") as record:
        dm.DecalLayer("arrow", n_decals=50, orient="v", deform=True).describe(t)
    assert any("deform: the vector field 'v' is zero" in str(w.message) for w in record)


def test_vtp_offsets_past_the_connectivity_are_an_error(tmp_path):
    p = tmp_path / "bad.vtp"
    p.write_text("""<?xml version="1.0"?><VTKFile type="PolyData" version="0.1"><PolyData>
<Piece NumberOfPoints="3" NumberOfPolys="1"><Points><DataArray type="Float32" NumberOfComponents="3"
format="ascii">0 0 0 1 0 0 0 1 0</DataArray></Points><Polys>
<DataArray type="Int32" Name="connectivity" format="ascii">0 1 2</DataArray>
<DataArray type="Int32" Name="offsets" format="ascii">6</DataArray></Polys></Piece></PolyData></VTKFile>""")
    with pytest.raises(dm.DecalmapsError, match="offsets do not describe"):
        dm.read_mesh(p)


# ---------------------------------------------------------------------- leftover tracebacks
def test_cli_errors_are_one_line(capsys, mesh, tmp_path):
    out = tmp_path / "a.png"
    one_error(capsys, "render", tmp_path, "-o", out, match="is a folder, not a mesh file")
    one_error(capsys, "render", mesh, "--decals", "disc", "--seed", -1, "-o", out, match="--seed")
    one_error(capsys, "render", mesh, "--decals", "disc", "--radius", 0, "-o", out, match="--radius")
    spec = tmp_path / "s.toml"
    spec.write_bytes(b"[surface]\nshape = '\xff\xfe'\n")
    one_error(capsys, "render", spec, "-o", out, match="not UTF-8")
    spec.write_text("[surface]\nshape='plane'\nx=" + "[" * 3000 + "]" * 3000 + "\n")
    one_error(capsys, "render", spec, "-o", out, match="nested too deeply")
    d = tmp_path / "d.toml"
    d.mkdir()
    one_error(capsys, "render", d, "-o", out, match="is not a file")


@pytest.mark.parametrize(
    "make, match",
    [
        (lambda: dm.Surface(np.eye(3), [[0, 1, 2], [0, 1]]), "same number of corners"),
        (lambda: dm.Surface([["a", "b", "c"]] * 3, [[0, 1, 2]]), "array of numbers"),
        (lambda: dm.ColormapLayer("t", cmap=42).describe(shapes.plane()), "cmap must be"),
        (lambda: dm.DecalLayer(5), "decals must be"),
        (lambda: dm.DecalLayer("disc", n_decals="many"), "n_decals must be"),
    ],
)
def test_api_errors_are_decalmaps_errors(make, match):
    with pytest.raises(dm.DecalmapsError, match=match):
        make()


def test_layer_assignments_are_checked():
    layer = dm.DecalLayer("disc")
    for bad in (7, float("nan"), -0.1):
        with pytest.raises(dm.DecalmapsError, match="opacity"):
            layer.opacity = bad
    cmap = dm.ColormapLayer("t")
    with pytest.raises(dm.DecalmapsError, match="opacity"):
        cmap.opacity = float("nan")


def test_radius_may_be_one_per_decal():
    s = shapes.icosphere(subdivisions=2)
    pts = s.vertices[:3] * 1.0
    d = dm.DecalLayer("disc", centers=pts, radius=np.array([0.1, 0.2, 0.3])).describe(s)
    np.testing.assert_allclose(np.sort(d.decals.radius), [0.1, 0.2, 0.3])
    with pytest.raises(dm.DecalmapsError, match="3 values for 2 decals"):
        dm.DecalLayer("disc", centers=pts[:2], radius=np.array([0.1, 0.2, 0.3])).describe(s)


# ---------------------------------------------------------------------- messages
def test_messages_name_the_line_or_field(tmp_path):
    p = tmp_path / "a.obj"
    p.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n")
    with pytest.raises(dm.DecalmapsError, match=r"a.obj:4: vertex index 0 .* OBJ indices start at 1"):
        dm.read_mesh(p)
    p.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 2 3\n")
    with pytest.raises(dm.DecalmapsError, match=r"a.obj:5: a face needs at least 3 corners"):
        dm.read_mesh(p)
    p = tmp_path / "a.stl"
    p.write_text("solid x\nfacet\nendsolid\n")
    with pytest.raises(dm.DecalmapsError, match="could not read mesh file") as info:
        dm.read_mesh(p)
    assert not str(info.value).rstrip().endswith(": 1")
    with pytest.raises(dm.DecalmapsError, match=r"layers\.0\.decals: Input should be a valid list"):
        dm.scene.spec.parse_spec({"surface": {"shape": "plane"}, "layers": [{"type": "decals", "decals": 5}]})


def test_decal_images_in_a_spec_are_relative_to_it(tmp_path, monkeypatch):
    from PIL import Image

    sub = tmp_path / "case"
    sub.mkdir()
    Image.new("RGBA", (16, 16), (255, 0, 0, 255)).save(sub / "red.png")
    (sub / "s.toml").write_text(
        '[surface]\nshape = "plane"\n[[layers]]\ntype = "decals"\ndecals = ["red.png"]\nn_decals = 5\n'
    )
    monkeypatch.chdir(tmp_path)
    scene, _ = dm.scene.builder.scene_from_spec(sub / "s.toml")
    assert scene.layers[0].decal_map.images[0, 8, 8, 0] == 1.0


def test_tiny_meshes_get_a_camera(ctx):
    v = np.random.default_rng(0).random((30, 3)) * 1e-9
    s = dm.Surface(v, [[0, 1, 2], [3, 4, 5]])
    cam = dm.Camera.fit(s)
    assert cam.distance > 0
    with pytest.raises(dm.DecalmapsError, match="--position, --target"):
        dm.Camera(position=(1, 1, 1), target=(1, 1, 1))


# ---------------------------------------------------------------------- a reviewer's findings
def test_bad_array_files_in_a_spec_are_one_error(tmp_path):
    from decalmaps.scene.builder import read_array

    (tmp_path / "bad.csv").write_bytes(b"\xff\xfe\x00garbage")
    (tmp_path / "empty.npy").write_bytes(b"")
    with pytest.raises(dm.DecalmapsError, match="surface.point_data.t: cannot read .* as UTF-8 CSV"):
        read_array("bad.csv", tmp_path, field="surface.point_data.t")
    with pytest.raises(dm.DecalmapsError, match="is not a numeric .npy file"):
        read_array("empty.npy", tmp_path, field="x")


def test_long_file_names_are_written_or_refused_cleanly(tmp_path):
    from decalmaps.app.image import save_image

    path = tmp_path / ("a" * 250 + ".png")
    save_image(np.zeros((4, 4, 4), np.uint8), path)  # the temporary name stays short
    assert path.exists() and not list(tmp_path.glob("*.part"))


def test_unreachable_scheduler_is_one_error():
    from decalmaps.app.batch import render_frames

    t0 = time.perf_counter()
    with pytest.raises(dm.DecalmapsError, match="cannot reach the Dask scheduler tcp://127.0.0.1:9"):
        list(render_frames("demo", [dm.Camera()], scheduler="tcp://127.0.0.1:9"))
    assert time.perf_counter() - t0 < 60


def test_event_clock_must_be_finite_and_events_come_from_specs(tmp_path):
    with pytest.raises(dm.DecalmapsError, match="time must be finite"):
        dm.PointLayer(np.zeros((1, 3)), times=[0.0], time=float("nan"))
    np.save(tmp_path / "t.npy", np.array([1.0, 2.0]))
    (tmp_path / "s.toml").write_text(
        '[surface]\nshape = "icosphere"\n[[layers]]\ntype = "decals"\ndecals = ["disc"]\n'
        'centers = [[0, 0, 1], [1, 0, 0]]\ntimes = "t.npy"\nwindow = 3\ntime = 2.5\n'
    )
    scene, _ = dm.scene.builder.scene_from_spec(tmp_path / "s.toml")
    layer = scene.layers[0]
    assert layer.window == 3.0 and layer.time == 2.5 and layer.times.tolist() == [1.0, 2.0]


def test_frame_moves_are_not_split_by_an_interrupt(tmp_path, monkeypatch):
    import os as _os

    from decalmaps.app import movie

    folder = tmp_path / "fr"
    movie.write_movie((np.full((4, 4, 4), 10, np.uint8) for _ in range(3)), folder)
    calls = {"n": 0}
    real = _os.replace

    def flaky(a, b):
        calls["n"] += Path(b).parent == folder  # count only the moves into the frame folder
        if calls["n"] == 2 and Path(b).parent == folder:
            # to this thread, so it is delivered now (os.kill may reach another thread, and under
            # load its handler may run only after the block); held until all the frames have moved
            signal.raise_signal(signal.SIGINT)
        return real(a, b)

    monkeypatch.setattr(movie.os, "replace", flaky)
    with pytest.raises(KeyboardInterrupt):
        movie.write_movie((np.full((4, 4, 4), 200, np.uint8) for _ in range(3)), folder)
    values = {p.name: int(image_array(p)[0, 0, 0]) for p in sorted(folder.iterdir())}
    assert set(values.values()) == {200}, values  # all new (the interrupt came after the moves)


def test_a_signal_while_wgpu_finds_an_adapter_is_acted_on_after_it():
    """wgpu answers the adapter request through a C callback, where a handler's exception is
    swallowed and the request fails as "no GPU": the signal is held and raised after it."""

    import wgpu

    from decalmaps.core.errors import Terminated
    from decalmaps.render.context import RenderContext

    real = wgpu.gpu.request_adapter_sync
    answered = []

    def signalled(**kw):
        signal.raise_signal(signal.SIGTERM)  # as if it came during the callback (to this thread: now)
        answered.append(real(**kw))  # held: the request still completes
        return answered[-1]

    def on_term(signum, frame):
        raise Terminated()

    previous = signal.signal(signal.SIGTERM, on_term)
    wgpu.gpu.request_adapter_sync = signalled
    try:
        with pytest.raises(Terminated):
            RenderContext()
        assert answered and answered[0] is not None  # raised after the adapter came, not in it
    finally:
        wgpu.gpu.request_adapter_sync = real
        signal.signal(signal.SIGTERM, previous)
