"""The tiled form of the direct method draws what the raster form draws: every pixel within
2/255 on random scenes, compared before edge anti-aliasing (4 estimators, deformation on and off, translucent overlapping decals,
near and far cameras), its tile lists hold every decal whose mask holds in the tile, in draw
order, and where the lists overflow their capacity (at the edge: capacity = entries - 1; and
where they cannot fit one buffer) the frame draws the raster form, decided on the GPU."""

import numpy as np
import pytest

import decalmaps as dm
from decalmaps import shapes
from decalmaps.render import Renderer
from decalmaps.render import tiled_pass as tp
from decalmaps.render.tiled_pass import TILE


def _scene(seed, estimator, deform, method, *, n=300, radius=None, distance=3.2):
    rng = np.random.default_rng(seed)
    surf, _ = shapes.bumpy_sphere(subdivisions=4, seed=seed % 1000)
    v = surf.vertices
    field = np.cross(v, rng.normal(size=3)) + 0.3 * rng.normal(size=v.shape)
    surf = surf.with_data(point_data={"V": field, "h": v[:, 2]})
    layer = dm.DecalLayer(
        dm.DecalMap(["checkerboard", "arrow", "disc"]),
        n_decals=n,
        radius=radius or float(rng.uniform(0.12, 0.3)),
        image_by="h",
        opacity=float(rng.uniform(0.45, 0.9)),  # translucent: the draw order shows
        orient="V",
        deform=deform,
        estimator=estimator,
        method=method,
        seed=seed,
        order=rng.random(n),
    )
    az, el = rng.uniform(0, 360), rng.uniform(-60, 60)
    cam = dm.Camera.fit(surf, azimuth=az, elevation=el, aspect=1.25)
    cam = dm.Camera(position=cam.target + (cam.position - cam.target) * distance / 3.2, target=cam.target, up=cam.up)
    return dm.Scene(surf, layers=[dm.ColormapLayer("h"), layer], camera=cam)


@pytest.mark.parametrize("estimator", ["euclidean", "cosine", "isophotic", "parabolic"])
@pytest.mark.parametrize("deform", [False, True])
def test_tiled_equals_raster(ctx, seed, estimator, deform):
    r = Renderer(width=200, height=160, context=ctx, edge_aa=False)
    images = {m: r.render(_scene(seed, estimator, deform, m)).astype(int) for m in ("raster", "tiled")}
    diff = np.abs(images["raster"] - images["tiled"]).max(-1)
    decal_pixels = (images["raster"] != r.render(_scene(seed, estimator, deform, "raster", n=1))).any(-1)
    assert decal_pixels.mean() > 0.1  # the decals cover a good part of the frame
    assert diff.max() <= 2, f"{(diff > 2).sum()} pixels differ by more than 2/255"


def test_tiled_near_camera_and_growing_lists(ctx, seed):
    """Decals larger than the screen (spheres around the eye among them): the capacity sized from
    the decal set and the screen holds their lists, and the image equals the raster form's."""
    r = Renderer(width=160, height=128, context=ctx, edge_aa=False)
    images = {}
    for m in ("raster", "tiled"):
        scene = _scene(seed, "euclidean", False, m, n=40, radius=0.9, distance=1.25)
        images[m] = r.render(scene).astype(int)
        if m == "tiled":
            res = r.layer_resources(scene.layers[1], scene.surface)[1]
            assert res.tiles.read_total(r) <= res.tiles.capacity  # drawn by the tiled form
    assert np.abs(images["raster"] - images["tiled"]).max() <= 2


def test_tile_lists_hold_every_covering_decal_in_draw_order(ctx, seed):
    r = Renderer(width=192, height=144, context=ctx)
    scene = _scene(seed, "cosine", False, "tiled", n=200)
    r.render(scene)
    layer = scene.layers[1]
    res = r.layer_resources(layer, scene.surface)[1]
    bins = res.tiles
    offsets = np.frombuffer(r.device.queue.read_buffer(bins.offsets), np.uint32)[: bins.n_tiles + 1]
    assert offsets[-1] == bins.read_total(r) <= bins.capacity
    entries = np.frombuffer(r.device.queue.read_buffer(bins.entries), np.uint32)[: offsets[-1]]
    assert offsets[0] == 0 and np.all(np.diff(offsets.astype(np.int64)) >= 0)
    # which decal covers which pixel, on the CPU from the G-buffer and the uploaded records
    g = r.read_gbuffer()
    sres = r._last[1]
    p = sres.to_gpu(g["position"])
    centers, radii = res.records["center"], res.records["radius"]
    ys, xs = np.nonzero(g["face"] >= 0)
    d = np.linalg.norm(p[ys, xs][:, None, :] - centers[None], axis=-1)
    inside = d < radii * (1 - 1e-4)  # clear of float32 ties at the sphere's edge
    tiles = (ys // TILE) * bins.tiles_x + xs // TILE
    pts = p[ys, xs]
    for t in np.unique(tiles):
        seg = entries[offsets[t] : offsets[t + 1]]
        assert np.all(np.diff(seg.astype(np.int64)) < 0), f"tile {t} is not in descending draw order"
        needed = np.nonzero(inside[tiles == t].any(0))[0]
        missing = np.setdiff1d(needed, seg)
        assert missing.size == 0, f"tile {t} lacks decals {missing[:5]}"
        # and no more than the box test keeps: each listed sphere meets the box of the tile's points
        lo, hi = pts[tiles == t].min(0), pts[tiles == t].max(0)
        gap = np.linalg.norm(np.maximum(np.maximum(lo - centers[seg], centers[seg] - hi), 0), axis=1)
        assert np.all(gap <= radii[seg] * 1.002 + 1e-5), f"tile {t} lists decals whose sphere misses its points"
    assert len(np.unique(tiles)) > 20
    # tiles without surface points list nothing
    empty = np.setdiff1d(np.arange(bins.n_tiles), tiles)
    assert empty.size > 0 and np.all(offsets[empty] == offsets[empty + 1])


def test_lists_too_long_for_one_buffer_fall_back_to_raster(ctx, seed, monkeypatch):
    # large enough a frame that the entries (after the box test) outnumber 16 per decal
    r = Renderer(width=240, height=192, context=ctx, edge_aa=False)
    want = r.render(_scene(seed, "euclidean", True, "raster", radius=0.9)).astype(int)
    # room for the 300 decal records, not for their (decal, tile) entries
    monkeypatch.setitem(r.ctx.limits, "max-storage-buffer-binding-size", 300 * 64)
    scene = _scene(seed, "euclidean", True, "tiled", radius=0.9)
    got = r.render(scene).astype(int)
    assert np.array_equal(want, got)
    bins = r.layer_resources(scene.layers[1], scene.surface)[1].tiles
    assert bins.read_total(r) > bins.capacity == bins.max_entries


@pytest.mark.parametrize("short", [0, 1])
def test_at_the_overflow_edge_the_frame_is_exact(ctx, seed, short, monkeypatch):
    """Capacity equal to the entries (tiled) and one short of them (raster, by the indirect
    draw): both frames equal the raster form's, and which form drew shows in the lists."""
    r = Renderer(width=160, height=128, context=ctx, edge_aa=False)
    want = r.render(_scene(seed, "cosine", False, "raster")).astype(int)
    scene = _scene(seed, "cosine", False, "tiled")
    r.render(scene)
    res = r.layer_resources(scene.layers[1], scene.surface)[1]
    total = res.tiles.read_total(r)
    assert total > res.n  # decals span several tiles
    res.tiles.resize(r, res, total - short)
    # an estimate that keeps the capacity the test set for this frame
    monkeypatch.setattr(tp, "entry_estimate", lambda *a, **k: (total - short - 64) / tp.CAPACITY_MARGIN)
    got = r.render(scene).astype(int)
    assert res.tiles.capacity == total - short and res.tiles.read_total(r) == total
    diff = np.abs(want - got).max()
    if short:
        assert diff == 0  # the raster form itself drew it
    else:
        assert 0 < diff <= 2  # the tiled form: its front-to-back cut and rounding differ a little


def test_entry_estimate_bounds_the_entries(ctx, seed):
    """The capacity's estimate, on random scenes near and far: the entries within its margin,
    and the estimate within a bounded factor of them."""
    from decalmaps.render.passes import _view
    from decalmaps.render.tiled_pass import CAPACITY_MARGIN, entry_estimate

    r = Renderer(width=200, height=160, context=ctx, edge_aa=False)
    for k, (radius, distance) in enumerate(((0.12, 3.2), (0.3, 2.0), (0.9, 1.25))):
        scene = _scene(seed + k, "euclidean", False, "tiled", n=200, radius=radius, distance=distance)
        r.render(scene)
        res = r.layer_resources(scene.layers[1], scene.surface)[1]
        cam = scene.camera.for_aspect(r.width / r.height)
        est = entry_estimate(res, *_view(r, cam, scene), r.width, r.height)
        total = res.tiles.read_total(r)
        # an upper bound: it counts the screen rectangles' tiles, of which the box test keeps a
        # third to a seventh here (the far side's decals, the rectangles' corners)
        assert total <= CAPACITY_MARGIN * est and est <= 12 * total, (radius, distance, total, est)


def test_direct_picks_its_form_by_overdraw(ctx, seed):
    """method="direct" draws few, small decals by the raster form and many overlapping ones by
    the tiled form, each equal to the forced form's image."""
    r = Renderer(width=160, height=128, context=ctx, edge_aa=False)
    for n, radius, form in ((20, 0.1, "raster"), (400, 0.45, "tiled")):
        scene = _scene(seed, "isophotic", False, "direct", n=n, radius=radius)
        got = r.render(scene).astype(int)
        res = r.layer_resources(scene.layers[1], scene.surface)[1]
        assert res.form == form, (n, radius, res.overdraw)
        want = r.render(_scene(seed, "isophotic", False, form, n=n, radius=radius)).astype(int)
        assert np.array_equal(got, want)


def test_a_layer_drawn_twice_in_a_frame_fills_its_lists_twice_alike(ctx, seed):
    """The same tiled layer outside and inside a lens: both draws equal the raster form's."""
    r = Renderer(width=160, height=128, context=ctx, edge_aa=False)
    images = {}
    for m in ("raster", "tiled"):
        scene = _scene(seed, "euclidean", False, m, n=300)
        scene.lenses = [dm.Lens((80, 64), 40, layers=[scene.layers[1]])]
        images[m] = r.render(scene).astype(int)
    assert np.abs(images["raster"] - images["tiled"]).max() <= 2
