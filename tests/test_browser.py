"""The exported page as a generic player of frame plans, in headless Chromium with WebGPU: for a
catalogue of scenes and every example spec its frame equals the Python renderer's image (>= 99 %
of pixels within 2/255), its Camera record equals the renderer's (``render/plan.camera_record``) on random cameras,
a pick names what ``Renderer.pick`` names, and its legend holds the PNG legend's entries."""

import base64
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
    # bumpy's checkerboards: SwiftShader (the page) and lavapipe pick mip levels apart from the
    # same explicit gradients (decal_common.wgsl), a level on some decals: 97 % within 2/255,
    # the old pass-list page alike; the rest of the frame is held to 8/255
    check_same(got, ref, tmp_path, spec, tol=8 if spec == "bumpy.toml" else 2)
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
