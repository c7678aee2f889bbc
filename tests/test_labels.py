"""Labels: glyph decals from the atlas on the surface, the declutter by priority, the layout."""

import numpy as np
import pytest

import decalmaps as dm
from decalmaps.core import shapes
from decalmaps.decals import text
from gpu_helpers import POISON_SURFACE, poisoned_scene


@pytest.fixture(scope="module")
def renderer(ctx):
    # exact per-pixel checks: no edge anti-aliasing (a post pass that blends silhouette pixels)
    return dm.Renderer(width=256, height=128, context=ctx, edge_aa=False)


def sample(texels, uv):
    """Bilinear level-0 sample of premultiplied (s, s, 4) texels (row 0 = v 0), clamped."""
    s = texels.shape[0]
    x, y = uv[:, 0] * s - 0.5, uv[:, 1] * s - 0.5
    x0, y0 = np.floor(x).astype(int), np.floor(y).astype(int)
    fx, fy = (x - x0)[:, None], (y - y0)[:, None]
    at = lambda i, j: texels[np.clip(j, 0, s - 1), np.clip(i, 0, s - 1)]  # noqa: E731
    return (at(x0, y0) * (1 - fx) + at(x0 + 1, y0) * fx) * (1 - fy) + (
        at(x0, y0 + 1) * (1 - fx) + at(x0 + 1, y0 + 1) * fx
    ) * fy


def test_label_on_a_plane_is_the_atlas_glyphs(renderer, seed):
    rng = np.random.default_rng(seed)
    plane = shapes.plane(size=2.0, n=9)
    word = "".join(rng.choice(list("AbgHkMqWxyz0?&"), 4))
    # a colour well away from the poison magenta (green at least 0.6), so the ink shows
    color = (float(rng.uniform(0.1, 0.9)), float(rng.uniform(0.6, 0.95)), float(rng.uniform(0.1, 0.9)))
    opacity = float(rng.uniform(0.6, 1.0))
    at = np.array([[rng.uniform(-0.2, 0.2), rng.uniform(-0.1, 0.1), 0.0]])
    layer = dm.LabelLayer([word], at=at, size=0.5, color=color, opacity=opacity, halo=None, zoom=None, glyph_size=32)
    cam = dm.Camera(position=(0.0, 0.0, 2.5), target=(0, 0, 0), up=(0, 1, 0))
    img = renderer.render(poisoned_scene(plane, [layer], cam))
    g = renderer.read_gbuffer()
    on = g["face"] >= 0
    p = g["position"][on]
    desc = layer.describe(plane)
    state = desc.frame(cam, renderer.width, renderer.height)
    assert state["shown"].all()
    levels = desc.decal.decal_map.mip_levels()
    texels = np.round(levels[0] * 255) / 255  # as the rgba8 texture stores them
    out = np.tile(np.array(POISON_SURFACE[:3]), (len(p), 1))
    R = desc.cell / 2
    for k in range(len(desc.glyph_label)):  # "over" in draw order, as the GPU blends
        c, t = state["center"][k], state["tangent"][k]
        d = p - c
        uv = 0.5 + 0.5 * np.column_stack([d @ t, d @ np.cross([0, 0, 1.0], t)]) / R
        inside = (np.linalg.norm(d, axis=1) <= R) & np.all((uv >= 0) & (uv <= 1), axis=1)
        texel = sample(texels[desc.decal.decals.decal_index[k]], uv[inside])
        k_alpha = opacity
        rgb, a = texel[:, :3] * np.array(color) * k_alpha, texel[:, 3:] * k_alpha
        out[inside] = rgb + out[inside] * (1 - a)
    err = np.abs(img[on][:, :3] / 255.0 - out)
    assert err.max() <= 2 / 255, f"max error {err.max() * 255:.2f}/255 ({word!r})"
    ink = np.abs(out - POISON_SURFACE[:3]).max(axis=1) > 0.3
    assert ink.sum() > 400  # the word is drawn, big enough to test
    # glyphs follow the text left to right: the atlas index of each glyph spells the word
    atlas = text.glyph_atlas(word, 32)
    assert "".join(atlas.chars[i] for i in desc.decal.decals.decal_index) == word.replace(" ", "")


def test_declutter_drops_overlapping_lower_priority_labels(renderer):
    plane = shapes.plane(size=2.0, n=9)
    cam = dm.Camera(position=(0.0, 0.0, 2.5), target=(0, 0, 0), up=(0, 1, 0))
    at = np.array([[-0.05, 0.0, 0.0], [0.05, 0.02, 0.0]])
    kw = {"size": 0.2, "halo": None, "zoom": dm.ZoomLaw(exponent=1.0, min_scale=0.05)}
    both = dm.LabelLayer(["lowly", "HIGH"], at=at, priority=[1, 5], **kw)
    high = dm.LabelLayer(["HIGH"], at=at[1:], **kw)
    low = dm.LabelLayer(["lowly"], at=at[:1], **kw)
    img_both = renderer.render(poisoned_scene(plane, [both], cam))
    img_high = renderer.render(poisoned_scene(plane, [high], cam))
    img_low = renderer.render(poisoned_scene(plane, [low], cam))
    assert np.array_equal(img_both, img_high)  # the lower priority one is gone
    assert not np.array_equal(img_high, img_low)
    # closer in, the zoom law keeps the text's size on screen while the places move apart
    near = cam.copy().zoom(4.0)
    img_near = renderer.render(poisoned_scene(plane, [both], near))
    assert not np.array_equal(img_near, renderer.render(poisoned_scene(plane, [high], near)))
    # without declutter both are drawn at any zoom
    both.declutter = False
    assert both.describe(plane).frame(cam, 256, 128)["shown"].all()


def test_declutter_against_brute_force(seed):
    rng = np.random.default_rng(seed)
    n = 400
    xy = rng.uniform(0, 500, (n, 2))
    wh = rng.uniform(2, 60, (n, 2))
    boxes = np.column_stack([xy, xy + wh])
    priority = rng.integers(0, 20, n).astype(float)
    cand = rng.random(n) < 0.9
    keep = text.declutter(boxes, priority, cand)
    kept = []
    for i in sorted(np.flatnonzero(cand), key=lambda i: (-priority[i], i)):
        b = boxes[i]
        if all(not (k[0] < b[2] and b[0] < k[2] and k[1] < b[3] and b[1] < k[3]) for k in boxes[kept]):
            kept.append(i)
    expected = np.zeros(n, bool)
    expected[kept] = True
    assert np.array_equal(keep, expected)
    assert 0 < keep.sum() < cand.sum()


def test_labels_face_the_camera_and_hide_behind_the_globe():
    globe = shapes.icosphere(subdivisions=3)
    layer = dm.LabelLayer(["front", "back"], at={"lat": [0.0, 0.0], "lon": [0.0, 180.0]})
    cam = dm.Camera(position=(5.0, 0, 0), target=(0, 0, 0), up=(0, 0, 1))
    state = layer.describe(globe).frame(cam, 200, 100)
    assert state["shown"].tolist() == [True, False]
    # the front label reads left to right on screen: its tangent is the camera's right
    right = cam.view_matrix()[0, :3]
    assert np.allclose(state["tangent"][0], right / np.linalg.norm(right), atol=1e-6)
    # glyphs stay on the sphere (the curvature lowers them)
    assert np.abs(np.linalg.norm(state["center"], axis=1) - 1).max() < 2e-3


def test_label_input_checks():
    with pytest.raises(dm.DecalmapsError, match="texts"):
        dm.LabelLayer("Paris", at=[[0, 0, 0]])
    with pytest.raises(dm.DecalmapsError, match="2 texts for 1 places"):
        dm.LabelLayer(["a", "b"], at=[[0, 0, 0]])
    with pytest.raises(dm.DecalmapsError, match="priority"):
        dm.LabelLayer(["a"], at=[[0, 0, 0]], priority=[1, 2])
    with pytest.raises(dm.DecalmapsError, match="size"):
        dm.LabelLayer(["a"], at=[[0, 0, 0]], size=-1)
    with pytest.raises(dm.DecalmapsError, match="only spaces"):
        dm.LabelLayer(["  "], at=[[0, 0, 0]]).describe(shapes.plane(n=3))
