"""Interaction rules, picking through the offscreen API, and the window under Xvfb."""

import os
import shutil
import struct
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import decalmaps as dm
from decalmaps.core import shapes
from decalmaps.scene.interaction import OrbitController, ZoomLaw
from gpu_helpers import image_array as _image_array


def test_orbit_never_flips_at_the_poles():
    surf = shapes.icosphere(subdivisions=2)
    cam = dm.Camera.fit(surf, azimuth=0, elevation=80)
    ctl = OrbitController(cam, surface=surf)
    for _ in range(20):
        ctl.orbit(0, 200, 1000)  # keep dragging up past the pole
    az, el = cam.angles()
    assert 88.9 <= el <= 89.0001
    view = cam.view_matrix()
    assert view[1, 2] > 0  # camera up still has a +z component: no flip
    d = cam.distance
    ctl.zoom(-100)  # one notch up (away from the user): 10% closer
    assert cam.distance == pytest.approx(d / 1.1)
    ctl.zoom(100)
    ctl.zoom(-100)
    t = cam.target.copy()
    ctl.pan(50, 0, 1000)
    assert np.linalg.norm(cam.target - t) > 0 and cam.distance == pytest.approx(d / 1.1)
    ctl.reset()
    assert cam.angles()[1] == pytest.approx(80, abs=1e-6)


def test_zoom_law():
    law = ZoomLaw(exponent=1.0, min_scale=0.25, max_scale=2.0)
    assert law.scale(5, 10) == pytest.approx(0.5)
    assert law.scale(1, 10) == 0.25 and law.scale(100, 10) == 2.0
    assert ZoomLaw(exponent=0.5).scale(2.5, 10) == pytest.approx(0.5)
    with pytest.raises(dm.DecalmapsError, match="exponent"):
        ZoomLaw(exponent=-1)


def test_zoom_law_keeps_decals_the_same_size_on_screen(ctx):
    surf = shapes.icosphere(subdivisions=5)
    layer = dm.DecalLayer(
        "disc", centers=np.array([[0.0, 0.0, 1.0]]), radius=0.1, zoom=ZoomLaw(exponent=1.0), tint="red"
    )
    r = dm.Renderer(width=256, height=256, context=ctx)
    # looking at the decal itself, so its distance is the camera's distance to the target
    cam = dm.Camera(position=(0.0, 0.0, 5.0), target=(0.0, 0.0, 1.0), up=(0.0, 1.0, 0.0))
    areas = []
    for zoom in (1.0, 2.0):
        c = cam.copy().zoom(zoom)
        img = r.render(dm.Scene(surf, layers=[layer], camera=c, lighting=False, surface_color="white"), camera=c)
        fit = dm.Camera.fit_distance(surf.radius, c.fov, 1.0)
        assert not hasattr(layer, "radius_scale")  # the renderer keeps it, not the user's layer
        assert r.radius_scale(layer) == pytest.approx(c.distance / fit, rel=1e-9)
        areas.append(np.sum((img[..., 0] > 200) & (img[..., 1] < 60)))
    # the same size on screen, where a fixed radius would have grown 4x in area
    assert 0.9 < areas[1] / areas[0] < 1.1, areas


def test_pick_returns_face_and_decal_at_known_pixels(ctx):
    surf = shapes.plane(size=2.0, n=21)
    surf = surf.with_data(
        point_data={"x": surf.vertices[:, 0]}, cell_data={"cell": np.arange(surf.n_faces, dtype=float)}
    )
    pts = np.array([[-0.5, 0.0, 0.0], [0.5, 0.2, 0.0], [0.55, 0.25, 0.0]])
    decals = dm.DecalLayer("disc", centers=pts, radius=0.2)
    scene = dm.Scene(
        surf,
        layers=[dm.ColormapLayer("x"), decals],
        camera=dm.Camera(position=(0, 0, 4), target=(0, 0, 0), up=(0, 1, 0)),
    )
    r = dm.Renderer(width=200, height=200, context=ctx)
    r.render(scene)
    g = r.read_gbuffer()
    cam = scene.camera

    def pixel_of(p):
        clip = cam.projection_matrix(1.0, *cam.near_far(surf.center, surf.radius)) @ cam.view_matrix() @ np.append(p, 1)
        ndc = clip[:3] / clip[3]
        return (ndc[0] + 1) / 2 * 200, (1 - ndc[1]) / 2 * 200

    x, y = pixel_of(pts[0])
    info = r.pick(scene, x, y)
    assert info["triangle"] == g["face"][int(y), int(x)]
    assert np.linalg.norm(info["point"] - pts[0]) < 0.02
    assert info["values"]["x"] == pytest.approx(info["point"][0], abs=1e-6)
    assert info["values"]["cell"] == float(info["face"])
    assert [d["decal"] for d in info["decals"]] == [0] and info["decals"][0]["layer"] == 1
    # where decals 1 and 2 overlap, the later (2) is on top and is reported
    x, y = pixel_of(np.array([0.53, 0.23, 0.0]))
    assert r.pick(scene, x, y)["decals"][0]["decal"] == 2
    # between decals: the surface, no decal; outside the plane: the background
    x, y = pixel_of(np.array([0.0, -0.7, 0.0]))
    assert r.pick(scene, x, y)["decals"] == []
    assert r.pick(scene, 1, 1) is None
    with pytest.raises(dm.DecalmapsError, match="outside"):
        r.pick(scene, 500, 5)


# ---------------------------------------------------------------------- a real window


def _read_xwd(path):
    raw = Path(path).read_bytes()
    h = struct.unpack(">25I", raw[:100])
    header, w, hgt, bpp, bpl, order, ncolors = h[0], h[4], h[5], h[11], h[12], h[7], h[19]
    data = np.frombuffer(raw[header + 12 * ncolors :][: bpl * hgt], np.uint8).reshape(hgt, bpl)
    px = data[:, : w * bpp // 8].reshape(hgt, w, bpp // 8)
    return px[..., [2, 1, 0]] if order == 0 else px[..., [1, 2, 3]]


@pytest.fixture(scope="module")
def xvfb():
    if not shutil.which("Xvfb"):
        pytest.skip("Xvfb is not installed (.ci/run installs it)")
    display = f":{100 + os.getpid() % 400}"
    proc = subprocess.Popen(
        ["Xvfb", display, "-screen", "0", "1024x768x24", "-nolisten", "tcp"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    sock = Path(f"/tmp/.X11-unix/X{display[1:]}")
    for _ in range(100):
        if sock.exists():
            break
        time.sleep(0.05)
    old = os.environ.get("DISPLAY")
    os.environ["DISPLAY"] = display
    yield display
    # close glfw's connection first: Xlib exits the process if its server goes away under it
    if "glfw" in sys.modules:
        import glfw

        glfw.terminate()
    proc.terminate()
    proc.wait(timeout=10)
    if old is None:
        os.environ.pop("DISPLAY", None)
    else:
        os.environ["DISPLAY"] = old


def _pointer(kind, x, y, button=1):
    return {
        "event_type": kind,
        "x": x,
        "y": y,
        "button": button,
        "buttons": (button,) if kind != "pointer_up" else (),
        "modifiers": (),
        "ntouches": 0,
        "touches": {},
        "time_stamp": time.perf_counter(),
    }


def test_window_shows_the_surface_and_reacts_to_input(ctx, xvfb, tmp_path):
    from rendercanvas.glfw import RenderCanvas

    from decalmaps.app.demo import demo_scene
    from decalmaps.app.viewer import Viewer

    canvas = RenderCanvas(size=(320, 256), title="decalmaps test", update_mode="ondemand")
    v = Viewer(demo_scene(), canvas=canvas, context=ctx)
    canvas._process_events()  # what the loop does before each draw: the window's real size arrives
    canvas.force_draw()
    before = v.renderer.read_output()
    assert before.shape[:2] == (256, 320)

    def screen():
        p = tmp_path / "screen.xwd"
        subprocess.run(["xwd", "-root", "-silent", "-out", str(p)], check=True)
        return _read_xwd(p)

    if shutil.which("xwd"):
        h, w = before.shape[:2]  # the window's physical size (the window manager-less X puts it at 0, 0)
        shot = screen()[:h, :w]
        # the window shows the rendered frame: a surface in the middle, the white background around
        surface = ~np.all(shot > 245, axis=-1)
        assert 0.2 < surface.mean() < 0.8
        assert np.abs(shot.astype(int) - before[..., :3].astype(int)).mean() < 3
    # drag to orbit, wheel to zoom, keys: the next frame differs, and the title reports it
    for e in (
        _pointer("pointer_down", 100, 100),
        _pointer("pointer_move", 160, 110),
        _pointer("pointer_up", 160, 110),
        {"event_type": "wheel", "dx": 0, "dy": -200, "x": 160, "y": 128, "modifiers": (), "time_stamp": 0},
    ):
        canvas.submit_event(e)
    canvas._process_events()
    canvas.force_draw()
    after = v.renderer.read_output()
    assert np.abs(after.astype(int) - before.astype(int)).mean() > 5
    est = v.scene.layers[1].estimator
    v.key("d")
    assert v.scene.layers[1].debug == "mask" and "debug view: mask" in v.overlay_text
    v.key("d")
    assert v.scene.layers[1].debug == "angle"
    v.key("e")
    assert v.scene.layers[1].estimator != est
    v.key("1")
    assert not v.scene.layers[0].visible
    v.key("h")
    assert "decalmaps viewer" in v.overlay_text
    canvas.force_draw()
    assert v.frames >= 3 and v.frame_ms > 0
    info = v.pick_at(160, 128)
    assert info is not None and "pick: point" in v.overlay_text
    v.close()
    canvas._process_events()
    assert v.renderer._surface is None and not v.renderer._layers  # GPU resources freed


def test_scripted_view_exits_with_a_screenshot(ctx, xvfb, tmp_path):
    out = tmp_path / "view.png"
    res = subprocess.run(
        [
            sys.executable,
            "-m",
            "decalmaps.app.cli",
            "view",
            "demo",
            "--screenshot",
            str(out),
            "--exit-after",
            "3",
            "--width",
            "320",
            "--height",
            "256",
        ],
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ, "DISPLAY": xvfb},
    )
    assert res.returncode == 0, res.stderr[-2000:]

    img = _image_array(out)
    assert img.shape[:2] == (256, 320)
    assert "after 3 frames" in res.stdout


def test_notebook_without_widget_support_shows_a_static_png(ctx, monkeypatch):
    import base64
    import io

    from PIL import Image

    pytest.importorskip("IPython", reason="IPython not installed (the test extra has it)")
    from decalmaps.app import notebook, viewer

    monkeypatch.setitem(sys.modules, "anywidget", None)  # import fails: no widget backend
    monkeypatch.delitem(sys.modules, "rendercanvas.anywidget", raising=False)
    monkeypatch.setattr(notebook, "in_notebook", lambda: True)
    surf = shapes.icosphere(subdivisions=2)
    with pytest.raises(dm.DecalmapsError, match="size must be"):
        viewer.view(dm.Scene(surf), size=160)
    shown = viewer.view(dm.Scene(surf), size=(160, 128))
    assert isinstance(shown, notebook.StaticView) and shown.last_pick is None
    data, meta = shown._repr_mimebundle_()
    png = data["image/png"]
    img = np.asarray(Image.open(io.BytesIO(png if isinstance(png, bytes) else base64.b64decode(png))))
    assert img.shape[:2] == (128, 160) and meta["image/png"] == {"width": 160, "height": 128}
    # the surface in the middle, the background around it: the scene, not a blank
    assert 0.1 < (np.abs(img[..., :3].astype(int) - img[0, 0, :3]).max(-1) > 10).mean() < 0.9


def test_notebook_viewer_fails_early_on_a_bad_scene_and_reports_later_errors_in_its_title(ctx, monkeypatch):
    pytest.importorskip("anywidget", reason="anywidget not installed (the notebook extra has it)")
    from decalmaps.app import notebook, viewer

    monkeypatch.setattr(notebook, "in_notebook", lambda: True)
    surf, _ = shapes.bumpy_sphere(subdivisions=3)
    with pytest.raises(dm.DecalmapsError, match="no_such_attribute"):  # in the cell, before any widget
        viewer.view(dm.Scene(surf, layers=[dm.ColormapLayer("no_such_attribute")]), size=(96, 64))
    scene = dm.Scene(surf, layers=[dm.DecalLayer("disc", n_decals=20)])
    v = viewer.view(scene, size=(96, 64), context=ctx)
    assert isinstance(v, viewer.Viewer) and v.notebook
    data, meta = v._repr_mimebundle_()
    assert data["application/vnd.jupyter.widget-view+json"]["model_id"] == v.canvas.model_id
    assert meta["image/png"] == {"width": 96, "height": 64}
    v.key("q")  # a widget in a page: nothing to quit
    assert not v.canvas.get_closed()
    scene.layers.append(dm.ColormapLayer("no_such_attribute"))
    v._draw()  # what the widget's next frame does
    assert "no_such_attribute" in str(v.error) and "error: " in v.canvas._title  # the trait the page shows
    assert not v.canvas.get_closed()
    v.close()
    assert v.canvas.get_closed() and v.renderer._surface is None and not v.renderer._layers


def test_an_error_while_drawing_closes_the_window_and_is_raised(ctx, xvfb):
    from rendercanvas.glfw import RenderCanvas

    from decalmaps.app.viewer import Viewer

    surf, _ = shapes.bumpy_sphere(subdivisions=3)
    scene = dm.Scene(surf, layers=[dm.DecalLayer("disc", n_decals=50)])
    canvas = RenderCanvas(size=(160, 128), update_mode="ondemand")
    v = Viewer(scene, canvas=canvas, context=ctx, exit_after=5)
    scene.layers.append(dm.ColormapLayer("no_such_attribute"))  # fails on the next frame
    with pytest.raises(dm.DecalmapsError, match="no_such_attribute"):
        v.run()
    assert canvas.get_closed()


def test_view_command_exits_with_the_message_not_a_hang(xvfb, tmp_path):
    mesh = tmp_path / "s.obj"
    surf = shapes.icosphere(subdivisions=2)
    mesh.write_text(
        "".join(f"v {a} {b} {c}\n" for a, b, c in surf.vertices)
        + "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in surf.faces)
    )
    for args in (["--scalars", "nope"], ["--screenshot", "/proc/x.png"]):
        res = subprocess.run(  # a hang would run into the timeout
            [sys.executable, "-m", "decalmaps", "view", str(mesh), *args, "--exit-after", "2"],
            capture_output=True,
            text=True,
            timeout=60,
        )
        assert res.returncode == 1 and "Traceback" not in res.stderr, res.stderr
        assert res.stderr.strip().splitlines()[-1].startswith("decalmaps: error:")
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    res = subprocess.run(
        [sys.executable, "-m", "decalmaps", "view", str(mesh), "--exit-after", "2"],
        capture_output=True,
        text=True,
        timeout=60,
        env=env,
    )
    assert res.returncode == 1 and res.stderr.strip() == (
        "decalmaps: error: no display to open a window on (DISPLAY and WAYLAND_DISPLAY are unset); use "
        "`decalmaps render` for an image, or run the viewer under xvfb-run"
    )


def test_viewer_plays_and_steps_a_timeline(ctx, xvfb):
    from rendercanvas.glfw import RenderCanvas

    from decalmaps.app.viewer import Viewer

    s = shapes.icosphere(subdivisions=3)
    tl = dm.Timeline(s, point_data={"w": np.stack([s.vertices[:, 2] * k for k in range(1, 4)])}, labels=["a", "b", "c"])
    scene = dm.Scene(s, timeline=tl, layers=[dm.ColormapLayer("w", clim=(-3, 3))])
    canvas = RenderCanvas(size=(96, 96), update_mode="ondemand")
    v = Viewer(scene, canvas=canvas, context=ctx)
    canvas.force_draw()
    first = v.renderer.read_output()
    v.key("ArrowRight")
    assert v.step == 1 and "step 2/3: b" in v.overlay_text
    canvas.force_draw()
    assert not np.array_equal(v.renderer.read_output(), first)
    v.key("ArrowLeft")
    v.key("ArrowLeft")
    assert v.step == 2
    v.key(" ")
    assert v.playing
    canvas.force_draw()
    assert v.step == 0  # playing advances one step a frame, wrapping
    v.key(" ")
    assert not v.playing
    v.close()


def test_view_opens_a_reservoir_grid(ctx, xvfb, tmp_path):
    """`decalmaps view GRID --scalars NAME` opens the grid's skin directly (here a GRDECL deck)."""
    pytest.importorskip("xtgeo")
    from grid_helpers import faulted_corners, write_grdecl

    corners = faulted_corners(6, 4, 3, fault_at=3, throw=(8.0, 20.0))
    rng = np.random.default_rng(0)
    deck = write_grdecl(tmp_path / "field.grdecl", corners, np.ones((6, 4, 3), bool), {"PORO": rng.random((6, 4, 3))})
    out = tmp_path / "grid.png"
    args = ["view", str(deck), "--scalars", "PORO", "--z-scale", "10", "--screenshot", str(out), "--exit-after", "2"]
    res = subprocess.run(
        [sys.executable, "-m", "decalmaps.app.cli", *args, "--width", "240", "--height", "180"],
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ, "DISPLAY": xvfb},
    )
    assert res.returncode == 0, res.stderr[-2000:]
    img = _image_array(out)[..., :3].astype(int)
    assert (np.abs(img - img[0, 0]).sum(-1) > 30).mean() > 0.1  # the skin fills part of the window


def test_viewer_drags_a_lens_and_shows_the_legend(ctx, xvfb, tmp_path):
    from rendercanvas.glfw import RenderCanvas

    from decalmaps.app.viewer import Viewer

    s = dm.shapes.icosphere(subdivisions=3)
    s = s.with_data(point_data={"t": s.vertices[:, 0]})
    lens = dm.Lens((100, 100), 40, layers=[dm.ColormapLayer("t", cmap="gray")])
    scene = dm.Scene(s, layers=[dm.ColormapLayer("t")], lenses=[lens])
    canvas = RenderCanvas(size=(320, 256), title="decalmaps test", update_mode="ondemand")
    v = Viewer(scene, canvas=canvas, context=ctx)
    canvas._process_events()
    canvas.force_draw()
    before = v.renderer.read_output()
    ratio = canvas.get_pixel_ratio()
    cam = scene.camera.position.copy()
    for e in (
        _pointer("pointer_down", 100 / ratio, 100 / ratio),
        _pointer("pointer_move", 160 / ratio, 130 / ratio),
        _pointer("pointer_up", 160 / ratio, 130 / ratio),
    ):
        canvas.submit_event(e)
    canvas._process_events()
    canvas.force_draw()
    assert lens.center == pytest.approx((160, 130))  # moved, and the camera did not orbit
    assert np.array_equal(scene.camera.position, cam)
    after = v.renderer.read_output()
    assert np.abs(after.astype(int) - before.astype(int)).max() > 50
    v.key("g")
    assert v.show_legend
    canvas.force_draw()
    legend = v.legend()  # the box with its margin from the top right, as screenshots place it
    assert 40 < legend.shape[0] < 256 and 40 < legend.shape[1] <= 0.45 * 320 + 10
    shot = _image_array(v.save_screenshot(tmp_path / "shot.png"))
    assert shot.shape[:2] == (256, 320)  # the legend never changes the size
    frame = v.renderer.read_output()
    changed = np.abs(shot.astype(int) - frame.astype(int)).max(-1) > 30
    ys, xs = np.nonzero(changed)
    assert changed.any() and xs.min() >= 320 - legend.shape[1] and ys.max() < legend.shape[0]
    v.close()
    canvas._process_events()
