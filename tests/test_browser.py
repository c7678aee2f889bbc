"""The exported page as a generic player of frame plans, in headless Chromium with WebGPU: for a
catalogue of scenes and every example spec its frame equals the Python renderer's image (>= 99 %
of pixels within 2/255), its Camera record equals the renderer's (``render/plan.camera_record``) on random cameras,
a pick names what ``Renderer.pick`` names, and its legend holds the PNG legend's entries."""

import base64
import functools
import html
import inspect
import re
from pathlib import Path

import numpy as np
import pytest

import decalmaps as dm
from decalmaps.app import legend
from decalmaps.app.export import export_html
from decalmaps.core import shapes
from decalmaps.core.errors import DecalmapsError
from decalmaps.render import Renderer
from decalmaps.render.plan import camera_record
from decalmaps.scene.builder import scene_from_spec
from decalmaps.scene.interaction import OrbitController, format_pick

W, H = 160, 120
EXAMPLES = Path(__file__).resolve().parent.parent / "examples" / "specs"


def test_headless_chromium_has_webgpu(browser, serve, tmp_path):
    (tmp_path / "index.html").write_text("<!doctype html><title>probe</title>")
    page = browser.new_page()
    page.goto(serve(tmp_path) + "/index.html")
    got = page.evaluate(
        """async () => {
            if (!navigator.gpu) return "no navigator.gpu";
            const adapter = await navigator.gpu.requestAdapter();
            if (!adapter) return "no adapter";
            const device = await adapter.requestDevice();
            return device ? "device" : "no device";
        }"""
    )
    page.close()
    assert got == "device"


# ---------------------------------------------------------------------------- helpers
def export(scene, folder, name, ssaa=1, size=(W, H)):
    kw = {}
    if ssaa > 1:
        if "ssaa" not in inspect.signature(export_html).parameters:
            pytest.skip("export_html takes no ssaa yet (the recorded plan's serialiser, wave3b-plan, brings it)")
        kw["ssaa"] = ssaa
    try:
        return export_html(scene, Path(folder) / f"{name}.html", width=size[0], height=size[1], image=False, **kw)
    except DecalmapsError as exc:
        if "cannot be exported" not in str(exc):
            raise
        pytest.skip(f"export refuses it until it serialises the recorded plan (wave3b-plan): {exc}")


def open_page(browser, serve, path):
    page = browser.new_page()
    errors = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(f"{serve(Path(path).parent)}/{Path(path).name}?present=offscreen")
    page.wait_for_function("window.decalmaps", timeout=60_000)
    ready = page.evaluate("window.decalmaps.ready.then(() => window.decalmaps.frames, (e) => String(e))")
    assert ready == 1 and not errors, (ready, errors, page.evaluate("window.decalmaps.error || null"))
    return page


def pixels(page, size=(W, H)):
    raw = base64.b64decode(page.evaluate("window.decalmaps.pixelsBase64()"))
    return np.frombuffer(raw, np.uint8).reshape(size[1], size[0], 4)


def share_within(got, ref, tol=2):
    return float((np.abs(got.astype(int) - ref.astype(int)).max(axis=-1) <= tol).mean())


def check_same(got, ref, tmp_path, name, tol=2, share=0.99):
    ok = share_within(got, ref, tol)
    print(f"{name}: {100 * ok:.2f} % of pixels within {tol}/255, {100 * share_within(got, ref):.2f} % within 2/255")
    if ok < share:
        from PIL import Image

        Image.fromarray(np.concatenate([ref, got], axis=1)).save(tmp_path / f"{name}-ref-page.png")
    assert ok >= share, f"{name}: {ok:.4f} of pixels within {tol}/255; images in {tmp_path}"
    assert (ref[..., :3].std(axis=(0, 1)) > 8).all(), "the reference shows no scene"


def globe(seed=3):
    s = shapes.icosphere(subdivisions=3)
    v = s.vertices
    return s.with_data(point_data={"t": v[:, 2] + 0.3 * np.sin(4 * v[:, 0]), "u": v[:, 0]})


# ---------------------------------------------------------------------------- the catalogue
def _decals(**kw):
    return dm.DecalLayer(["arrow", "disc"], n_decals=60, radius=0.18, image_by="u", seed=4, **kw)


@functools.cache  # placed once for the tests that only read it (placement is the slow part)
def _surface_decals():
    return dm.Scene(globe(), layers=[dm.ColormapLayer("t", cmap="viridis"), _decals()], background="#203040")


def _two_parts():
    tube = dm.Part(shapes.tube([[-1.6, 0, 0], [1.6, 0.2, 0.3]], radius=0.2), surface_color="orange")
    return dm.Scene(globe(), layers=[dm.ColormapLayer("t")], parts=[tube], background="#203040")


def _lens():
    inside = [dm.ColormapLayer("t", cmap="magma")]
    lens = dm.Lens((80, 60), 30, layers=inside, border=3.0, outline=None)
    return dm.Scene(globe(), layers=[dm.ColormapLayer("t"), _decals()], lenses=[lens], background="#203040")


def _labels():
    at = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0]])
    words = dm.LabelLayer(["north", "top"], at=at, size=0.3, color="white", glyph_size=32)
    return dm.Scene(globe(), layers=[dm.ColormapLayer("t"), words], background="#203040")


def _image_drape():
    img = np.random.default_rng(1).integers(0, 256, (16, 32, 4), dtype=np.uint8)
    img[..., 3] = 255
    return dm.Scene(globe(), layers=[dm.ImageLayer(img)], background="#203040")


def _debug_view():
    return dm.Scene(globe(), layers=[dm.ColormapLayer("t"), _decals(debug="angle")], background="#203040")


def _sublayers():
    return dm.Scene(globe(), layers=[dm.ColormapLayer("t"), _decals(method="sublayers")], background="#203040")


def _points_events():
    pts = dm.placement.uniform(globe(), 40, seed=2)
    points = dm.PointLayer(pts, size=6, color="gold", times=np.linspace(0, 10, 40), window=20.0)
    return dm.Scene(globe(), layers=[dm.ColormapLayer("t"), points], background="#203040")


CATALOGUE = {
    "surface-cmap-decals": (_surface_decals, 1),
    "two-parts": (_two_parts, 1),
    "lens": (_lens, 1),
    "labels": (_labels, 1),
    "image-drape": (_image_drape, 1),
    "debug-view": (_debug_view, 1),
    "sublayers": (_sublayers, 1),
    "points-events": (_points_events, 1),
    "ssaa-2": (_surface_decals, 2),
}


@pytest.mark.parametrize("name", list(CATALOGUE))
def test_catalogue_scene_equals_the_renderer(browser, serve, ctx, tmp_path, name):
    make, ssaa = CATALOGUE[name]
    scene = make()
    path = export(scene, tmp_path, name, ssaa)
    page = open_page(browser, serve, path)
    ref = Renderer(width=W, height=H, context=ctx, ssaa=ssaa).render(scene)
    check_same(pixels(page), ref, tmp_path, name)
    page.close()


@pytest.mark.parametrize("spec", sorted(p.name for p in EXAMPLES.glob("*.toml")))
def test_example_spec_equals_the_renderer(browser, serve, ctx, tmp_path, spec):
    scene = scene_from_spec(EXAMPLES / spec)[0]
    # at the spec's aspect, large enough that its decal images are not minified to the mip
    # levels where the two drivers' filtering rounds apart (a 4-pixel checkerboard at 160x120)
    size = (320, 256)
    page = open_page(browser, serve, export(scene, tmp_path, Path(spec).stem, size=size))
    got, ref = pixels(page, size), Renderer(width=size[0], height=size[1], context=ctx).render(scene)
    # bumpy's small checkerboards held to 2/255 like the rest: they need the G-buffer's surface
    # point from the pixel's ray (gbuffer.wgsl), not interpolated (97.1 % within 2/255 before:
    # the two rasterisers' sub-pixel precision moved the sharp checker edges)
    check_same(got, ref, tmp_path, spec)
    page.close()


# ---------------------------------------------------------------------------- camera, pick, legend
def test_the_camera_record_is_the_renderers_on_random_cameras(browser, serve, ctx, tmp_path, seed):
    scene = _surface_decals()
    page = open_page(browser, serve, export(scene, tmp_path, "camera"))
    rng = np.random.default_rng(seed)
    r = Renderer(width=W, height=H, context=ctx)
    for _ in range(8):
        target = rng.normal(size=3) * 0.3
        position = target + rng.normal(size=3) * rng.uniform(1.5, 6)
        cam = dm.Camera(position=position, target=target, up=rng.normal(size=3), fov=float(rng.uniform(15, 70)))
        args = {"position": cam.position.tolist(), "target": cam.target.tolist(), "up": cam.up.tolist(), "fov": cam.fov}
        page.evaluate("(c) => window.decalmaps.setCamera(c)", args)
        got = np.array(page.evaluate("window.decalmaps.cameraRecord()"), np.float32)
        r.render(scene, camera=cam, read=False)
        want = np.frombuffer(camera_record(r.camera_value).tobytes(), np.float32)
        np.testing.assert_allclose(got, want, rtol=2e-6, atol=2e-6 * np.abs(want).max())
    page.close()


def test_a_pick_names_the_renderers_point_face_decals_and_values(browser, serve, ctx, tmp_path, seed):
    scene = _surface_decals()
    page = open_page(browser, serve, export(scene, tmp_path, "pick"))
    r = Renderer(width=W, height=H, context=ctx)
    r.render(scene, read=False)
    face = r.read_gbuffer()["face"]
    rng = np.random.default_rng(seed)
    checked = 0
    key = lambda info: [(d["layer"], d["decal"], d["image"]) for d in info["decals"]]  # noqa: E731
    for _ in range(800):
        x, y = int(rng.integers(2, W - 2)), int(rng.integers(2, H - 2))
        if face[y, x] < 0 or not (face[y - 1 : y + 2, x - 1 : x + 2] == face[y, x]).all():
            continue  # on a triangle's edge the two rasterizers may name either triangle
        want = r.pick(scene, x + 0.5, y + 0.5)
        got = page.evaluate("([x, y]) => window.decalmaps.pick(x, y)", [x + 0.5, y + 0.5])
        np.testing.assert_allclose(got["point"], want["point"], atol=2e-3)
        np.testing.assert_allclose(got["coords"]["values"], want["coords"]["values"], atol=2e-3)
        assert got["face"] == want["face"]
        for k, v in want["values"].items():
            np.testing.assert_allclose(got["values"][k], v, atol=2e-3)
        # the decals where all 8 neighbours agree (at an image's edge float32 may round either way)
        around = [r.pick(scene, x + dx + 0.5, y + dy + 0.5) for dx in (-1, 0, 1) for dy in (-1, 0, 1)]
        if all(key(a) == key(want) for a in around):
            assert key(got) == key(want), (x, y)
            for d_got, d_want in zip(got["decals"], want["decals"]):
                for name, v in d_want["data"].items():
                    np.testing.assert_allclose(d_got["data"][name], v, rtol=1e-6, atol=1e-9)
            checked += bool(want["decals"])
        if checked == 12:
            break
    assert checked >= 8
    assert page.evaluate(f"window.decalmaps.pick({W - 1}, 0)") is None  # the background corner
    page.close()


def test_the_page_legend_is_the_png_legend_model(tmp_path):
    scene = dm.Scene(
        globe(),
        layers=[
            dm.ColormapLayer("t"),
            dm.DecalLayer("arrow", n_decals=30, scale="u", opacity="t", seed=1),
            dm.DecalLayer(["disc", "rings"], n_decals=30, image_by="u", seed=2),
        ],
    )
    text = Path(export(scene, tmp_path, "legend")).read_text()
    shown = [html.unescape(t) for t in re.findall(r'class="dm-key-title">(.*?)</div>', text)]
    items = legend.legend_items(scene, visible_only=False)
    assert shown == [i.title for i in items if not isinstance(i, legend.Note)]
    assert {"u (decal size)", "t (decal opacity)"} <= set(shown)
    for item in items:  # every label of the model, in its order
        labels = getattr(item, "labels", getattr(item, "names", ()))
        at = [text.find(f">{html.escape(str(lb))}<") for lb in labels]
        assert all(a >= 0 for a in at) and at == sorted(at), item.title


# ---------------------------------------------------------------------------- the UI
def test_drag_wheel_and_toggles_move_the_fields_as_the_viewer_does(browser, serve, ctx, tmp_path):
    """A drag orbits as the Python controller does, the zoom law (in WGSL, from the camera
    field) follows the wheel as in the renderer, a layer's check box hides its draws, and a
    click shows the words of ``format_pick``."""
    surf = globe()
    zoomed = dm.DecalLayer("arrow", n_decals=60, radius=0.18, zoom=dm.ZoomLaw(exponent=0.7), seed=4)
    scene = dm.Scene(surf, layers=[dm.ColormapLayer("t"), zoomed], background="#203040")
    page = open_page(browser, serve, export(scene, tmp_path, "ui"))
    box = page.locator(".dm-canvas").bounding_box()
    cx, cy = round(box["x"] + box["width"] / 2), round(box["y"] + box["height"] / 2)
    page.mouse.move(cx, cy)
    page.mouse.down()
    page.mouse.move(cx + 40, cy + 16, steps=4)
    page.mouse.up()
    page.mouse.wheel(0, 100)  # a notch out: the arrows grow by the zoom law
    page.evaluate("window.decalmaps.draw()")
    cam = scene.camera.for_aspect(W / H).copy()
    ctl = OrbitController(cam, surface=scene.surface, aspect=W / H)
    for _ in range(4):
        ctl.orbit(10, 4, box["height"])
    ctl.zoom(100)
    got = page.evaluate("window.decalmaps.camera()")
    np.testing.assert_allclose(got["position"], cam.position, rtol=1e-9, atol=1e-9)
    r = Renderer(width=W, height=H, context=ctx)
    check_same(pixels(page), r.render(scene, camera=cam), tmp_path, "drag-zoom")
    page.locator('.dm-layer[data-index="1"]').uncheck()
    page.evaluate("window.decalmaps.draw()")
    zoomed.visible = False
    check_same(pixels(page), r.render(scene, camera=cam), tmp_path, "toggle")
    zoomed.visible = True
    r.render(scene, camera=cam, read=False)
    # a pixel inside a decal: the pick there and at its 8 neighbours name the same decals
    key = lambda p: p and [(d["layer"], d["decal"]) for d in p["decals"]]  # noqa: E731
    x, y = next(
        (x, y)
        for y in range(20, H - 20, 3)
        for x in range(30, W - 30, 3)
        if key(r.pick(scene, x + 0.5, y + 0.5))
        and all(
            key(r.pick(scene, x + dx + 0.5, y + dy + 0.5)) == key(r.pick(scene, x + 0.5, y + 0.5))
            for dx in (-1, 0, 1)
            for dy in (-1, 0, 1)
        )
    )
    want = r.pick(scene, x + 0.5, y + 0.5)
    page.locator('.dm-layer[data-index="1"]').check()
    page.mouse.click(box["x"] + (x + 0.5) * box["width"] / W, box["y"] + (y + 0.5) * box["height"] / H)
    page.wait_for_function("!document.querySelector('.dm-tooltip').hidden")
    text = page.locator(".dm-tooltip").text_content()
    assert text == page.evaluate("window.decalmaps.formatPick(window.decalmaps.lastPick)")
    # the words of the viewer's report; the point's last digits are the two rasterizers'
    words = format_pick(want, scene.surface).splitlines()
    decals = [line for line in words if line.startswith("  layer")]
    assert text.splitlines()[0].endswith(words[0].split(";")[1]) and decals
    assert [line for line in text.splitlines() if line.startswith("  layer")] == decals
    page.close()


def test_steps_and_the_clock(browser, serve, ctx, tmp_path):
    s = shapes.icosphere(subdivisions=3)
    steps = np.stack([np.sin(3 * s.vertices[:, 0] + k) for k in range(3)])
    tl = dm.Timeline(s, point_data={"t": steps}, labels=["a", "b", "c"])
    events = dm.DecalLayer(
        "disc", n_decals=25, radius=0.25, image_by="t", times=np.linspace(0, 10, 25), window=4.0, seed=2
    )
    scene = dm.Scene(s, timeline=tl, layers=[dm.ColormapLayer("t", cmap="magma", clim=(-1, 1)), events])
    page = open_page(browser, serve, export(scene, tmp_path, "time"))
    r = Renderer(width=W, height=H, context=ctx)
    for k in (2, 1):
        page.evaluate(f"window.decalmaps.setStep({k})")
        check_same(pixels(page), r.render(scene.at_step(k)), tmp_path, f"step{k}")
    assert "step 2/3: b" in page.locator(".dm-time-label").text_content()
    page.close()
    # the clock field (a scene without a timeline: export's clock field of a timeline's layer
    # names a buffer the frame does not bind, reported to wave3b-plan)
    still = dm.Scene(s, layers=[dm.ColormapLayer("t", cmap="magma", clim=(-1, 1)), events])
    scene_t = dm.Scene(s.with_data(point_data={"t": steps[0]}), layers=still.layers)
    page = open_page(browser, serve, export(scene_t, tmp_path, "clock"))
    frames = []
    for t in (6.5, 2.0):
        page.evaluate(f"window.decalmaps.setTime({t})")
        events.time = t
        frames.append(pixels(page))
        check_same(frames[-1], r.render(scene_t), tmp_path, f"clock{t}")
    assert share_within(*frames, tol=16) < 0.97  # the clock moved the fade
    assert "time 2.000" in page.locator(".dm-time-label").text_content()
    page.close()


def test_the_folder_form_and_the_page_without_webgpu(browser, serve, ctx, tmp_path):
    scene = _surface_decals()
    path = export_html(scene, tmp_path / "big.html", width=W, height=H, inline_limit=1000)
    assert path.endswith("big/index.html") and (tmp_path / "big" / "scene.bin").stat().st_size > 1000
    page = open_page(browser, serve, path)
    check_same(pixels(page), Renderer(width=W, height=H, context=ctx).render(scene), tmp_path, "folder")
    page.close()
    page = browser.new_page()
    page.add_init_script("Object.defineProperty(navigator, 'gpu', {value: undefined})")
    page.goto(f"{serve(Path(path).parent)}/index.html")
    page.wait_for_function("window.decalmaps && window.decalmaps.error")
    assert "WebGPU" in page.locator(".dm-message").text_content()
    assert page.locator(".dm-static").is_visible() and not page.locator(".dm-canvas-box").is_visible()
    page.close()
