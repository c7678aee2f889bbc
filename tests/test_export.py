"""The exported page in a real browser (headless Chromium, WebGPU on swiftshader): its frame
equals the Python renderer's (lavapipe) image, picking names the decals Renderer.pick names,
the camera follows the same maths, and layers, time and the folder form work."""

import base64
import json
import re
import time
from pathlib import Path

import numpy as np
import pytest

import decalmaps as dm
from decalmaps.app.demo import demo_scene
from decalmaps.app.export import export_html, show_web
from decalmaps.decals.decalset import Samples, interpolate
from decalmaps.render import Renderer
from decalmaps.scene.interaction import OrbitController

W, H = 320, 256


def open_page(browser, serve, path, query="present=offscreen", timeout=60_000):
    page = browser.new_page()
    errors = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(f"{serve(Path(path).parent)}/{Path(path).name}?{query}")
    page.wait_for_function("window.decalmaps", timeout=timeout)
    # the test hook: a promise that resolves after the first frame
    ready = page.evaluate("window.decalmaps.ready.then(() => window.decalmaps.frames, (e) => String(e))")
    err = page.evaluate("window.decalmaps.error || null")
    assert ready == 1, ready
    assert err is None and not errors, (err, errors)
    return page


def pixels(page, w=W, h=H):
    raw = base64.b64decode(page.evaluate("window.decalmaps.pixelsBase64()"))
    return np.frombuffer(raw, np.uint8).reshape(h, w, 4)


def assert_same_image(got, ref, tmp_path, name, *, tol=2, share=0.99):
    diff = np.abs(got.astype(int) - ref.astype(int)).max(axis=-1)
    ok = float((diff <= tol).mean())
    print(f"{name}: {ok:.4f} of pixels within {tol}/255")
    if ok < share:
        from PIL import Image

        Image.fromarray(np.concatenate([ref, got], axis=1)).save(tmp_path / f"{name}-ref-page.png")
        Image.fromarray(np.minimum(diff * 16, 255).astype(np.uint8)).save(tmp_path / f"{name}-diff.png")
    assert ok >= share, f"{name}: {ok:.4f} of pixels within {tol}/255 (need {share}); images in {tmp_path}"
    # the frame must show the scene, not a blank that happens to match a blank
    assert (ref[..., :3].std(axis=(0, 1)) > 10).all()


def map_scene(seed):
    """A decal map (2D, picked by two attributes) deformed by a per-face field, with a halo, a
    zoom law, tints by data, banded colours and a point layer, on a saddle."""
    rng = np.random.default_rng(seed)
    base = dm.shapes.paraboloid(0.8, -0.6, size=1.6, n=49)
    v = base.vertices
    centre = base.vertices[base.faces].mean(axis=1)
    wind = np.stack([np.cos(2 * centre[:, 1] + rng.uniform(0, 1)), np.sin(3 * centre[:, 0]), 0 * centre[:, 0]], 1)
    surf = base.with_data(
        point_data={"h": v[:, 2], "a": np.sin(3 * v[:, 0]), "b": np.cos(2 * v[:, 1])}, cell_data={"wind": wind}
    )
    grid = dm.DecalMap(
        [
            dm.glyphs.arrow(color="#1b9e77"),
            dm.glyphs.arrow(color="#d95f02"),
            dm.glyphs.brush(color="#7570b3", seed=3),
            dm.glyphs.lightning(color="#e7298a"),
        ],
        shape=(2, 2),
    )
    layers = [
        dm.ColormapLayer("h", cmap="RdBu", n_colors=7),
        dm.DecalLayer(
            grid,
            n_decals=120,
            radius=0.14,
            image_by=("a", "b"),
            orient="wind",
            deform=True,
            estimator="parabolic",
            halo=True,
            zoom=dm.ZoomLaw(exponent=0.5),
            tint="h",
            tint_cmap="Greys",
            seed=seed % 1000,
        ),
        dm.PointLayer(v[rng.choice(len(v), 25, replace=False)], size=7, color="gold"),
    ]
    cam = dm.Camera.fit(surf, azimuth=20 + rng.uniform(0, 40), elevation=35, aspect=W / H)
    return dm.Scene(surf, layers=layers, camera=cam, background="#202830")


@pytest.fixture(scope="module")
def demo_page(browser, tmp_path_factory):
    folder = tmp_path_factory.mktemp("demo")
    scene = demo_scene()
    path = export_html(scene, folder / "demo.html", width=W, height=H, image=False)
    return scene, path


def test_demo_page_equals_the_renderer(browser, serve, demo_page, ctx, tmp_path):
    scene, path = demo_page
    page = open_page(browser, serve, path)
    ref = Renderer(width=W, height=H, context=ctx).render(scene)
    assert_same_image(pixels(page), ref, tmp_path, "demo")
    # the camera uniform is the renderer's, to float32 rounding
    r = Renderer(width=W, height=H, context=ctx)
    r.render(scene, read=False)
    want = np.frombuffer(r._camera_record(scene, scene.camera, r._surface).tobytes(), np.float32)
    got = np.array(page.evaluate("window.decalmaps.cameraRecord()"), np.float32)
    np.testing.assert_allclose(got, want, rtol=1e-6, atol=1e-6)
    page.close()


def test_decal_map_scene_equals_the_renderer_from_several_cameras(browser, serve, ctx, seed, tmp_path):
    scene = map_scene(seed)
    path = export_html(scene, tmp_path / "map.html", width=W, height=H, image=False)
    page = open_page(browser, serve, path)
    r = Renderer(width=W, height=H, context=ctx)
    assert_same_image(pixels(page), r.render(scene), tmp_path, "map")
    rng = np.random.default_rng(seed)
    for k in range(2):  # an orbit and a zoom (the zoom law changes the radii)
        cam = scene.camera.copy().orbit(rng.uniform(-60, 60), rng.uniform(-20, 20)).zoom(rng.uniform(0.8, 1.8))
        page.evaluate(
            "c => window.decalmaps.setCamera(c)",
            {"position": cam.position.tolist(), "target": cam.target.tolist(), "up": cam.up.tolist(), "fov": cam.fov},
        )
        assert_same_image(pixels(page), r.render(scene, camera=cam), tmp_path, f"map-camera{k}")
    page.close()


def _stable_picks(r, scene, rng, n):
    """Pixels whose pick is the same at the pixel and its 8 neighbours (away from edges, where
    float32 on two drivers may round either way), with at least one decal."""
    out = []
    for _ in range(4000):
        x, y = int(rng.integers(2, W - 2)), int(rng.integers(2, H - 2))
        info = r.pick(scene, x + 0.5, y + 0.5)
        if info is None or not info["decals"]:
            continue
        key = [(d["layer"], d["decal"]) for d in info["decals"]]
        around = [r.pick(scene, x + dx + 0.5, y + dy + 0.5) for dx in (-1, 0, 1) for dy in (-1, 0, 1)]
        if all(a is not None and [(d["layer"], d["decal"]) for d in a["decals"]] == key for a in around):
            out.append((x, y, info))
            if len(out) == n:
                break
    return out


def test_picking_names_the_renderers_decals(browser, serve, demo_page, ctx, seed):
    scene, path = demo_page
    page = open_page(browser, serve, path)
    r = Renderer(width=W, height=H, context=ctx)
    r.render(scene, read=False)
    picks = _stable_picks(r, scene, np.random.default_rng(seed), 25)
    assert len(picks) >= 20
    for x, y, want in picks:
        got = page.evaluate("([x, y]) => window.decalmaps.pick(x, y)", [x + 0.5, y + 0.5])
        np.testing.assert_allclose(got["point"], want["point"], atol=1e-3)  # a tenth of a pixel
        if min(want["bary"]) > 0.02:  # on a shared edge the two rasterizers may name either triangle
            assert got["triangle"] == want["triangle"] and got["face"] == want["face"]
        assert [(d["layer"], d["decal"], d["image"]) for d in got["decals"]] == [
            (d["layer"], d["decal"], d["image"]) for d in want["decals"]
        ], (x, y)
        for d_got, d_want in zip(got["decals"], want["decals"]):
            np.testing.assert_allclose(d_got["uv"], d_want["uv"], atol=1e-2)  # the point differs by ~0.03 px
            for name, v in d_want["data"].items():
                np.testing.assert_allclose(d_got["data"][name], v, rtol=1e-6, atol=1e-9)
        # the page interpolates the attributes as decalset.interpolate does, at its own barycentrics
        at = Samples(np.array([got["point"]]), np.array([got["triangle"]]), np.array([got["bary"]]))
        for name in want["values"]:
            np.testing.assert_allclose(
                got["values"][name], interpolate(scene.surface, name, at)[0], rtol=1e-5, atol=1e-5
            )
    assert page.evaluate("window.decalmaps.pick(1, 1)") is None  # the background
    # a click shows the tooltip with the same text as the viewer's report
    x, y, want = picks[0]
    box = page.locator(".dm-canvas").bounding_box()
    page.mouse.click(box["x"] + (x + 0.5) * box["width"] / W, box["y"] + (y + 0.5) * box["height"] / H)
    page.wait_for_function("!document.querySelector('.dm-tooltip').hidden")
    text = page.locator(".dm-tooltip").text_content()
    assert f"decal {want['decals'][0]['decal']} (image {want['decals'][0]['image']})" in text
    page.close()


def test_a_drag_orbits_like_the_controller_and_toggles_hide_layers(browser, serve, demo_page, ctx, tmp_path):
    scene, path = demo_page
    page = open_page(browser, serve, path)
    before = pixels(page)
    box = page.locator(".dm-canvas").bounding_box()
    cx, cy = round(box["x"] + box["width"] / 2), round(box["y"] + box["height"] / 2)
    page.mouse.move(cx, cy)
    page.mouse.down()
    page.mouse.move(cx + 40, cy + 16, steps=4)
    page.mouse.up()
    page.evaluate("window.decalmaps.draw()")
    after = pixels(page)
    assert (np.abs(after.astype(int) - before.astype(int)).max(-1) > 16).mean() > 0.05
    # the same drag through the Python controller gives the page's camera and frame
    cam = scene.camera.copy()
    ctl = OrbitController(cam, surface=scene.surface, aspect=W / H)
    for _ in range(4):
        ctl.orbit(10, 4, box["height"])
    got = page.evaluate("window.decalmaps.camera()")
    np.testing.assert_allclose(got["position"], cam.position, rtol=1e-9, atol=1e-9)
    r = Renderer(width=W, height=H, context=ctx)
    assert_same_image(after, r.render(scene, camera=cam), tmp_path, "drag")
    # a wheel notch zooms 10 %, as the viewer does
    d0 = np.linalg.norm(np.subtract(got["position"], got["target"]))
    page.mouse.wheel(0, -100)
    got = page.evaluate("window.decalmaps.camera()")
    assert np.linalg.norm(np.subtract(got["position"], got["target"])) == pytest.approx(d0 / 1.1, rel=1e-9)
    # the layer toggles: the page without the arrows is the renderer's without them
    home = {"position": scene.camera.position.tolist(), "target": scene.camera.target.tolist()}
    page.evaluate("c => window.decalmaps.setCamera(c)", home)
    page.locator('.dm-layer[data-index="2"]').uncheck()
    page.evaluate("window.decalmaps.draw()")
    arrows = scene.layers[2]
    arrows.visible = False
    try:
        assert_same_image(pixels(page), r.render(scene), tmp_path, "toggle")
    finally:
        arrows.visible = True
    page.close()


def test_time_steps_and_events(browser, serve, ctx, tmp_path):
    s = dm.shapes.icosphere(subdivisions=3)
    steps = np.stack([np.sin(3 * s.vertices[:, 0] + k) for k in range(3)])
    tl = dm.Timeline(s, point_data={"t": steps}, labels=["a", "b", "c"])
    times = np.linspace(0, 10, 60)
    layers = [
        dm.ColormapLayer("t", cmap="magma", clim=(-1, 1)),
        dm.DecalLayer("disc", n_decals=60, radius=0.15, image_by="t", times=times, window=4.0, seed=2),
    ]
    scene = dm.Scene(s, timeline=tl, layers=layers, camera=dm.Camera.fit(s, aspect=W / H))
    path = export_html(scene, tmp_path / "time.html", width=W, height=H, image=False)
    page = open_page(browser, serve, path)
    r = Renderer(width=W, height=H, context=ctx)
    for k in (2, 1):
        page.evaluate(f"window.decalmaps.setStep({k})")
        assert_same_image(pixels(page), r.render(scene.at_step(k)), tmp_path, f"step{k}")
    assert "step 2/3: b" in page.locator(".dm-time-label").text_content()
    page.evaluate("window.decalmaps.setTime(6.5)")
    layers[1].time = 6.5
    assert_same_image(pixels(page), r.render(scene.at_step(1)), tmp_path, "events")
    page.close()


def test_folder_form_and_the_page_without_webgpu(browser, serve, ctx, tmp_path):
    scene = map_scene(7)
    path = export_html(scene, tmp_path / "big.html", width=W, height=H, inline_limit=1000)
    assert path.endswith("big/index.html") and (tmp_path / "big" / "scene.bin").stat().st_size > 1000
    assert len((tmp_path / "big" / "index.html").read_text()) < 400_000  # the data stay in scene.bin
    page = open_page(browser, serve, path)
    assert_same_image(pixels(page), Renderer(width=W, height=H, context=ctx).render(scene), tmp_path, "folder")
    page.close()
    # no WebGPU: a message that says so, and the image rendered at export
    page = browser.new_page()
    page.add_init_script("Object.defineProperty(navigator, 'gpu', {value: undefined})")
    page.goto(f"{serve(Path(path).parent)}/index.html")
    page.wait_for_function("window.decalmaps && window.decalmaps.error")
    assert "WebGPU" in page.locator(".dm-message").text_content()
    assert page.locator(".dm-static").is_visible()
    assert not page.locator(".dm-canvas-box").is_visible()
    page.close()


def test_fifty_thousand_decals_load_and_draw_in_under_ten_seconds(browser, serve, tmp_path):
    s = dm.shapes.icosphere(subdivisions=5)
    s = s.with_data(point_data={"z": s.vertices[:, 2]})
    layers = [dm.ColormapLayer("z"), dm.DecalLayer("arrow", n_decals=50_000, radius=0.012, orient="random", seed=1)]
    scene = dm.Scene(s, layers=layers, camera=dm.Camera.fit(s, aspect=W / H))
    path = export_html(scene, tmp_path / "50k.html", width=640, height=512, image=False)
    t0 = time.perf_counter()
    page = open_page(browser, serve, path)
    wall = time.perf_counter() - t0
    in_page = page.evaluate("performance.now()")
    assert page.evaluate("window.decalmaps.stats.decals") == 50_000
    t = page.evaluate("window.decalmaps.timings")
    print(
        f"50,000 decals: first frame {in_page / 1e3:.2f} s after navigation ({wall:.2f} s wall): "
        f"module started {t['start'] / 1e3:.2f} s, data {(t['data'] - t['start']) / 1e3:.2f} s, "
        f"WebGPU and pipelines {(t['init'] - t['data']) / 1e3:.2f} s, first frame {(t['frame'] - t['init']) / 1e3:.2f} s"
    )
    assert wall < 10.0
    page.close()


def test_the_notebook_output_draws_in_its_iframe(browser, serve, tmp_path):
    cell = demo_scene().show(backend="web", size=(160, 128), image=False)
    (tmp_path / "notebook.html").write_text(f"<!doctype html><body>{cell._repr_html_()}</body>")
    page = browser.new_page()
    page.goto(serve(tmp_path) + "/notebook.html")
    page.wait_for_function("document.querySelector('iframe').contentWindow.decalmaps?.frames > 0")
    frame = page.frames[1]
    assert frame.evaluate("window.decalmaps.error || null") is None
    img = np.frombuffer(base64.b64decode(frame.evaluate("window.decalmaps.pixelsBase64()")), np.uint8)
    assert img.reshape(128, 160, 4)[..., :3].std() > 10
    page.close()


def test_cli_writes_the_page_and_jupyter_shows_it(tmp_path, capsys):
    from decalmaps.app.cli import main

    out = tmp_path / "demo.html"
    assert main(["export", "demo", "-o", str(out), "--width", "160", "--height", "128", "--no-image"]) == 0
    text = out.read_text()
    manifest = json.loads(re.search(r'id="decalmaps-manifest">(.*?)</script>', text, re.S).group(1))
    assert manifest["width"] == 160 and manifest["stats"]["decals"] == 570
    assert "fn fs_main" in manifest["pipelines"]["decal_direct"]["code"]
    assert str(out) in capsys.readouterr().out
    with pytest.raises(dm.DecalmapsError, match="backend"):
        demo_scene().show(backend="qt")
    assert main(["export", "demo", "-o", str(tmp_path / "demo.png")]) == 1
    assert "NAME.html" in capsys.readouterr().err
    cell = demo_scene().show(backend="web", size=(160, 128), image=False)
    assert cell._repr_html_().startswith("<iframe srcdoc=") and "decalmaps-manifest" in cell._repr_html_()
    assert "decalmaps-manifest" in show_web(demo_scene(), size=(160, 128), image=False).document


def test_pick_shader_agrees_with_picking_on_lavapipe(ctx, seed):
    """decal_pick.wgsl (the page's picking) against render/picking.py, without a browser."""
    import wgpu

    from decalmaps.render import gpu

    scene = demo_scene()
    r = Renderer(width=W, height=H, context=ctx)
    r.render(scene, read=False)
    tex = ctx.device.create_texture(
        size=(W, H, 1), format="rgba32uint", usage=gpu.TEX_TARGET | wgpu.TextureUsage.COPY_SRC
    )
    ids = {}
    for li, layer in enumerate(scene.layers):
        if not isinstance(layer, dm.DecalLayer):
            continue
        _, res = r.layer_resources(layer, scene.surface)
        enc = ctx.device.create_command_encoder()
        rp = enc.begin_render_pass(
            color_attachments=[gpu.attachment(tex.create_view())],
            depth_stencil_attachment={"view": r.targets.views["depth"], "depth_read_only": True},
        )
        rp.set_pipeline(r.pipeline("decal_pick"))
        rp.set_bind_group(0, r.bind_group("decal_pick", **res.bindings))
        rp.draw(6, res.n)
        rp.end()
        ctx.device.queue.submit([enc.finish()])
        ids[li] = np.frombuffer(gpu.read_texture(ctx.device, tex, W, H, 16), np.uint32).reshape(H, W, 4)[..., 0]
    picks = _stable_picks(r, scene, np.random.default_rng(seed), 40)
    assert len(picks) >= 30
    for x, y, info in picks:
        want = {d["layer"]: d["decal"] for d in info["decals"]}
        got = {li: int(a[y, x]) - 1 for li, a in ids.items() if a[y, x] > 0}
        assert got == want, (x, y)


@pytest.mark.parametrize("debug", [None, "angle", "sublayer"])
def test_normal_maps_quads_sublayers_and_debug_views(browser, serve, ctx, debug, tmp_path):
    s = dm.shapes.icosphere(subdivisions=4)
    s = s.with_data(point_data={"z": s.vertices[:, 2]})
    layers = [
        dm.ColormapLayer("z", cmap="viridis"),
        dm.DecalLayer("sphere_normal", n_decals=80, radius=0.15, normal_map=True, seed=3),
        dm.DecalLayer(
            dm.DecalMap(["disc", "rings"]),
            image_by="z",
            n_decals=150,
            radius=0.2,
            method="sublayers",
            seed=4,
            debug=debug,
        ),
        dm.DecalLayer("arrow", n_decals=60, radius=0.12, method="quads", seed=5, tint="red"),
    ]
    scene = dm.Scene(s, layers=layers, camera=dm.Camera.fit(s, aspect=W / H))
    path = export_html(scene, tmp_path / "methods.html", width=W, height=H, image=False)
    page = open_page(browser, serve, path)
    # the sub-layer mapping pass composites in float16 and stops at 0.99 opacity; the page draws
    # the same decals by the direct pass (descending sub-layers): a few levels apart at overlaps
    tol = 4 if debug is None else 2
    assert_same_image(
        pixels(page), Renderer(width=W, height=H, context=ctx).render(scene), tmp_path, "methods", tol=tol
    )
    page.close()


def test_what_the_page_cannot_draw_is_refused_by_name(tmp_path):
    scene = demo_scene()
    scene.lenses = [dm.Lens((40, 40), 20)]
    with pytest.raises(dm.DecalmapsError, match="lenses"):
        export_html(scene, tmp_path / "x.html", width=64, height=48)
    assert not (tmp_path / "x.html").exists()
