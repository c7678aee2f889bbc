"""Export serialises the frame plan the Renderer recorded (docs/frame-plan.md). The proof without
a browser: the page's JSON and blob, read back from the written HTML, played by a fresh player
(render/plan.load: a new device, no scene objects) give the Renderer's image, for a catalogue of
scenes that covers every pass; the camera field replayed with another camera gives the
Renderer's image of that camera; steps of a timeline are writes into the first step's buffers."""

import base64
import json
import re
from pathlib import Path

import numpy as np
import pytest

import decalmaps as dm
from decalmaps.app.demo import demo_scene
from decalmaps.app.export import export_html, record_plan, show_web
from decalmaps.render import RenderContext, Renderer
from decalmaps.render.plan import load

W, H = 96, 80
#: the page's script is a generic player of plans (web/decalmaps.js); before it is, the
#: browser tests here have nothing to play the plan with
PLAYER = "export class Player" in (Path(dm.__file__).parent / "web" / "decalmaps.js").read_text()


def _globe(rng, n=3):
    s = dm.shapes.icosphere(subdivisions=n)
    t = np.sin(3 * s.vertices[:, 0]) + rng.normal(scale=0.1, size=s.n_vertices)
    return s.with_data(point_data={"t": t, "z": s.vertices[:, 2]})


def _scene(surf, layers, **kw):
    return dm.Scene(surf, layers=layers, camera=dm.Camera.fit(surf, aspect=W / H), **kw)


def one_surface(rng):
    s = _globe(rng)
    decals = dm.DecalLayer(dm.DecalMap(["disc", "rings"]), image_by="z", n_decals=60, radius=0.2, seed=1, halo=True)
    return _scene(s, [dm.ColormapLayer("t", cmap="viridis"), decals])


def two_parts(rng):
    s = _globe(rng)
    tube = dm.shapes.tube([[-1.6, 0, 0], [1.6, 0.3, 0.2]], radius=0.25)
    return _scene(s, [dm.ColormapLayer("t")], parts=[dm.Part(tube, surface_color="orange")])


def a_lens(rng):
    s = _globe(rng)
    lens = dm.Lens((W / 2, H / 2), 25, layers=[dm.ColormapLayer("z", cmap="gray")], outline="red")
    return _scene(s, [dm.ColormapLayer("t")], lenses=[lens])


def labels(rng):
    s = _globe(rng)
    layer = dm.LabelLayer(["north", "equator"], at={"lat": [50.0, 5.0], "lon": [10.0, -20.0]}, size=0.25)
    return _scene(s, [dm.ColormapLayer("t"), layer])


def image_drape(rng):
    s = _globe(rng)
    img = (rng.uniform(0, 255, (16, 32, 3))).astype(np.uint8)
    return _scene(s, [dm.ImageLayer(img, opacity=0.8)])


def debug_view(rng):
    s = _globe(rng)
    return _scene(s, [dm.DecalLayer("disc", n_decals=50, radius=0.25, seed=2, debug="angle")])


def sublayers(rng):
    s = _globe(rng)
    return _scene(s, [dm.DecalLayer("rings", n_decals=80, radius=0.25, seed=3, method="sublayers")])


def points_with_events(rng):
    s = _globe(rng)
    at = s.vertices[rng.choice(s.n_vertices, 30, replace=False)]
    layer = dm.PointLayer(at, size=6, color="gold", times=np.linspace(0, 10, 30), window=3.0)
    layer.time = 6.0
    return _scene(s, [dm.ColormapLayer("t"), layer])


CATALOGUE = [one_surface, two_parts, a_lens, labels, image_drape, debug_view, sublayers, points_with_events]


@pytest.fixture(scope="module")
def fresh():
    """The player's own device: nothing of the exporting renderer is reachable from it."""
    return RenderContext()


def read_page(path):
    """(plan document, blob) as the page holds them (inline) or beside it (scene.bin)."""
    text = Path(path).read_text()
    page = json.loads(re.search(r'id="decalmaps-manifest">(.*?)</script>', text, re.S).group(1))
    m = re.search(r'id="decalmaps-data"[^>]*>([^<]*)<', text)
    data = base64.b64decode(m.group(1)) if m and m.group(1) else (Path(path).parent / "scene.bin").read_bytes()
    return page, data


def assert_close(got, want, name, tol=1):
    diff = np.abs(got.astype(int) - want.astype(int))
    assert diff.max() <= tol, f"{name}: {(diff.max(-1) > tol).sum()} pixels off by up to {diff.max()}/255"
    assert (want[..., :3].std(axis=(0, 1)) > 5).any(), f"{name}: a blank frame proves nothing"


@pytest.mark.parametrize("make", CATALOGUE, ids=[f.__name__ for f in CATALOGUE])
def test_the_exported_plan_replays_to_the_renderers_image(ctx, fresh, seed, make, tmp_path):
    scene = make(np.random.default_rng(seed))
    path = export_html(scene, tmp_path / "p.html", width=W, height=H, image=False)
    page, data = read_page(path)
    got = load(fresh.device, page["plan"], data).render()
    assert_close(got, Renderer(width=W, height=H, context=ctx).render(scene), make.__name__)


def test_supersampling_is_a_pass_of_the_plan(ctx, fresh, seed):
    scene = one_surface(np.random.default_rng(seed))
    doc, data, img = record_plan(scene, width=W, height=H, ssaa=2)
    doc = doc["plan"]
    assert doc["ssaa"] == 2 and "downsample" in doc["pipelines"]
    got = load(fresh.device, json.loads(json.dumps(doc)), data).render()
    want = Renderer(width=W, height=H, ssaa=2, context=ctx).render(scene)
    assert_close(got, want, "ssaa")
    # the pass averages in premultiplied alpha as the numpy reference does, to a rounding
    r = Renderer(width=W, height=H, ssaa=2, context=ctx)
    r.render(scene)
    big = r._read(r.targets.textures["output"], 4, np.uint8, 4)
    assert_close(want, dm.render.renderer.downsample(big, 2), "downsample", tol=1)


def test_every_example_spec_exports_and_replays(ctx, fresh, need):
    from decalmaps.scene.builder import scene_from_spec

    for spec in sorted((Path(__file__).parent.parent / "examples" / "specs").glob("*.toml")):
        scene = scene_from_spec(spec)[0]
        doc, data, img = record_plan(scene, width=W, height=H)
        doc = doc["plan"]
        got = load(fresh.device, json.loads(json.dumps(doc)), data).render()
        assert_close(got, Renderer(width=W, height=H, context=ctx).render(scene), spec.stem)


def test_a_replayed_camera_field_is_the_renderers_image_of_that_camera(ctx, fresh, seed):
    rng = np.random.default_rng(seed)
    scene = one_surface(rng)
    page, data, _ = record_plan(scene, width=W, height=H)
    doc = page["plan"]
    field = next(f for f in doc["fields"] if f["name"] == "camera")
    assert field["formula"] == "camera" and field["buffer"] in {b["id"] for b in doc["buffers"]}
    player = load(fresh.device, json.loads(json.dumps(doc)), data)
    cam = dm.Camera.fit(scene.surface, azimuth=rng.uniform(0, 360), elevation=rng.uniform(-60, 60), aspect=W / H)
    r = Renderer(width=W, height=H, context=ctx)
    want = r.render(scene, camera=cam)
    got = player.render(camera=r.camera_value)
    assert_close(got, want, "moved camera")
    assert np.abs(got.astype(int) - player.render(camera=field["value"])).max() > 0  # it did move


def test_a_replayed_clock_is_the_renderers_image_at_that_time(ctx, fresh, seed):
    scene = points_with_events(np.random.default_rng(seed))
    times = np.linspace(0, 10, 40)
    scene.layers.append(dm.DecalLayer("disc", n_decals=40, radius=0.2, seed=4, times=times, window=2.0))
    scene.set_time(6.0)
    page, data, _ = record_plan(scene, width=W, height=H)
    doc = page["plan"]
    assert sum(f["name"] == "clock" for f in doc["fields"]) == 2
    player = load(fresh.device, json.loads(json.dumps(doc)), data)
    r = Renderer(width=W, height=H, context=ctx)
    for t in (2.5, None, 9.0):
        scene.set_time(t)
        assert_close(player.render(time=t), r.render(scene), f"time {t}")


def test_steps_are_writes_into_the_first_steps_buffers(ctx, fresh):
    s = dm.shapes.icosphere(subdivisions=3)
    tl = dm.Timeline(s, point_data={"t": np.stack([np.sin(3 * s.vertices[:, 0] + k) for k in range(3)])})
    events = dm.DecalLayer("disc", n_decals=40, radius=0.2, seed=4, times=np.linspace(0, 10, 40), window=2.0)
    layers = [dm.ColormapLayer("t", clim=(-1, 1)), events]
    scene = dm.Scene(s, timeline=tl, layers=layers, camera=dm.Camera.fit(s, aspect=W / H))
    page, data, _ = record_plan(scene, width=W, height=H)
    doc = page["plan"]
    assert len(doc["steps"]) == 3 and all(st["frame"] is None for st in doc["steps"])
    assert all(st["writes"] for st in doc["steps"])
    player = load(fresh.device, json.loads(json.dumps(doc)), data)
    r = Renderer(width=W, height=H, context=ctx)
    assert_close(player.render(), r.render(scene.at_step(0)), "the plan's own frame")
    for k, t in ((2, None), (0, 3.0), (1, 7.5)):
        scene.set_time(t)
        assert_close(player.render(step=k, time=t), r.render(scene.at_step(k)), f"step {k} at {t}")


def _multiscale_scene(rng):
    s = _globe(rng, n=4)
    pts = s.vertices[rng.integers(0, s.n_vertices, 4000)]
    layer = dm.MultiscaleDecalLayer("disc", points=pts, data={"v": rng.uniform(0, 1, 4000)}, tint="v", target=12.0)
    return _scene(s, [dm.ColormapLayer("t"), layer])


@pytest.mark.parametrize("kind", ["demo", "multiscale"])
def test_the_plans_pick_passes_name_the_renderers_decals(ctx, fresh, seed, kind):
    """The page's picking: each decal layer's recorded pick pass (decal_pick; a multiscale
    layer's decal_multiscale_pick, each record at its level's alpha), played in the fresh player,
    names at a pixel the decal Renderer.pick names (away from decal edges)."""
    scene = demo_scene() if kind == "demo" else _multiscale_scene(np.random.default_rng(seed))
    page, data, _ = record_plan(scene, width=W, height=H)
    player = load(fresh.device, json.loads(json.dumps(page["plan"])), data)
    player.render()
    ids = {}
    for pick in page["pick"]["decals"]:
        commands = json.loads(json.dumps(pick["commands"]).replace('"pixel"', "null"))  # the whole frame
        dm.render.plan.play(fresh.device, player.live(commands))
        tex = player.objects[pick["texture"]]
        raw = dm.render.gpu.read_texture(fresh.device, tex, W, H, 16)
        ids[pick["layer"]] = np.frombuffer(raw, np.uint32).reshape(H, W, 4)[..., 0]
    r = Renderer(width=W, height=H, context=ctx)
    r.render(scene, read=False)
    rng, checked, empty = np.random.default_rng(seed), 0, 0
    for _ in range(3000):
        x, y = int(rng.integers(2, W - 2)), int(rng.integers(2, H - 2))
        info = r.pick(scene, x + 0.5, y + 0.5)
        if info is None:
            continue
        key = [(d["layer"], d["decal"]) for d in info["decals"]]
        around = [r.pick(scene, x + dx + 0.5, y + dy + 0.5) for dx in (-1, 0, 1) for dy in (-1, 0, 1)]
        if not all(a is not None and [(d["layer"], d["decal"]) for d in a["decals"]] == key for a in around):
            continue
        got = {li: int(a[y, x]) - 1 for li, a in ids.items() if a[y, x] > 0}
        assert got == dict(key), (x, y)  # the same decals, and none where the renderer names none
        checked += 1 if key else 0
        empty += 0 if key else 1
        if checked >= 20 and empty >= 10:
            break
    assert checked >= 10 and empty >= 5, (checked, empty)


def open_page(browser, serve, path, query="present=offscreen", timeout=60_000):
    if not PLAYER:
        pytest.skip("web/decalmaps.js is not yet the plan player (docs/frame-plan.md)")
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
    """The issue's bar for the browser (swiftshader) against lavapipe: 99% of pixels within 2/255."""
    diff = np.abs(got.astype(int) - ref.astype(int)).max(axis=-1)
    ok = float((diff <= tol).mean())
    if ok < share:
        from PIL import Image

        Image.fromarray(np.concatenate([ref, got], axis=1)).save(tmp_path / f"{name}-ref-page.png")
    assert ok >= share, f"{name}: {ok:.4f} of pixels within {tol}/255 (need {share}); images in {tmp_path}"
    assert (ref[..., :3].std(axis=(0, 1)) > 5).any()


def test_forms_fallback_and_the_notebook(tmp_path, capsys):
    from decalmaps.app.cli import main

    scene = demo_scene()
    path = export_html(scene, tmp_path / "big.html", width=W, height=H, inline_limit=1000)
    assert path.endswith("big/index.html") and (tmp_path / "big" / "scene.bin").stat().st_size > 1000
    page, _ = read_page(path)
    assert page["data"] == {"inline": False, "url": "scene.bin"}
    assert 'class="dm-static"' in Path(path).read_text()  # the fallback image
    out = tmp_path / "demo.html"
    assert main(["export", "demo", "-o", str(out), "--width", "64", "--height", "48", "--no-image", "--ssaa", "2"]) == 0
    page, _ = read_page(out)
    doc = page["plan"]
    assert doc["size"] == [64, 48] and doc["ssaa"] == 2 and page["stats"]["decals"] == 570
    assert "fn fs_main" in doc["pipelines"]["decal_direct"]["code"]
    assert str(out) in capsys.readouterr().out
    assert main(["export", "demo", "-o", str(tmp_path / "demo.png")]) == 1
    assert "NAME.html" in capsys.readouterr().err
    cell = scene.show(backend="web", size=(64, 48), image=False)
    assert cell._repr_html_().startswith("<iframe srcdoc=") and "decalmaps-manifest" in cell._repr_html_()
    assert "decalmaps-manifest" in show_web(scene, size=(64, 48), image=False).document


def test_a_multiscale_layer_replays_at_any_zoom(ctx, fresh, seed):
    """The exported plan of a multiscale layer draws every level's records and lets the vertex
    stage choose: replayed from a camera zoomed in 8x it is the Renderer's image of that camera
    (whose CPU culling draws only what that view shows)."""
    scene = _multiscale_scene(np.random.default_rng(seed))
    page, data, _ = record_plan(scene, width=W, height=H)
    player = load(fresh.device, page["plan"], data)
    cam = scene.camera.for_aspect(W / H).copy().zoom(8.0)
    r = Renderer(width=W, height=H, context=ctx)
    want = r.render(scene, camera=cam)
    assert_close(player.render(camera=r.camera_value), want, "multiscale zoomed in")
    home = next(f for f in page["plan"]["fields"] if f["name"] == "camera")["value"]
    assert_close(player.render(camera=home), Renderer(width=W, height=H, context=ctx).render(scene), "fitted")
