"""Lenses: only the pixels inside change, inside shows the lens's layers, the border blends."""

import numpy as np
import pytest

import decalmaps as dm
from decalmaps.core import shapes
from decalmaps.scene.lens import LensDrag, lens_mask


@pytest.fixture(scope="module")
def renderer(ctx):
    # exact comparisons: no edge anti-aliasing (lens insides are composited after it)
    return dm.Renderer(width=160, height=128, context=ctx, edge_aa=False)


def globe(rng):
    s = shapes.icosphere(subdivisions=4)
    return s.with_data(point_data={"t": np.sin(3 * s.vertices[:, 0]) + rng.normal(scale=0.1, size=s.n_vertices)})


def render(renderer, surf, layers, lenses=(), **kw):
    scene = dm.Scene(surf, layers=layers, lenses=lenses, camera=dm.Camera.fit(surf, aspect=1.25), **kw)
    return renderer.render(scene).astype(int)


@pytest.mark.parametrize("with_part", [False, True])
def test_lens_changes_only_the_pixels_inside(renderer, seed, with_part):
    rng = np.random.default_rng(seed)
    surf = globe(rng)
    outside = [dm.ColormapLayer("t"), dm.DecalLayer("arrow", n_decals=150, orient="random", seed=int(rng.integers(99)))]
    inside = [dm.ColormapLayer("t", cmap="magma"), dm.PointLayer(dm.placement.uniform(surf, 300, seed=1), size=5)]
    c, radius, border = (float(rng.uniform(40, 120)), float(rng.uniform(30, 100))), float(rng.uniform(20, 40)), 3.0
    lens = dm.Lens(c, radius, layers=inside, border=border, outline=None)
    kw = {}
    if with_part:  # a tube through the globe keeps its own layers inside the lens
        kw["parts"] = [dm.Part(shapes.tube([[-2, 0, 0], [2, 0.2, 0.3]], radius=0.2), surface_color="orange")]
    base = render(renderer, surf, outside, **kw)
    focus = render(renderer, surf, inside, **kw)
    got = render(renderer, surf, outside, [lens], **kw)
    y, x = np.mgrid[0 : base.shape[0], 0 : base.shape[1]]
    w = lens_mask(x + 0.5, y + 0.5, c, radius, border)[..., None]
    assert (w == 0).sum() > 1000 and (w == 1).sum() > 500
    assert np.array_equal(got[w[..., 0] == 0], base[w[..., 0] == 0])  # outside: exactly the same
    assert np.abs(got - focus)[w[..., 0] == 1].max() <= 1  # inside: the lens's layers
    assert np.abs(got - np.round(w * focus + (1 - w) * base)).max() <= 1  # the soft border blends
    assert np.abs(focus - base)[w[..., 0] == 1].max() > 50  # the lens shows something else


def test_two_lenses_and_outline(renderer, seed):
    rng = np.random.default_rng(seed)
    surf = globe(rng)
    layers = [dm.ColormapLayer("t")]
    lenses = [
        dm.Lens((50, 64), 25, layers=[dm.ColormapLayer("t", cmap="gray")]),
        dm.Lens((110, 64), 25, layers=[], outline="red", outline_width=2),
    ]
    base = render(renderer, surf, layers)
    got = render(renderer, surf, layers, lenses)
    y, x = np.mgrid[0:128, 0:160]
    out = (np.hypot(x + 0.5 - 50, y + 0.5 - 64) > 25) & (np.hypot(x + 0.5 - 110, y + 0.5 - 64) > 25)
    assert np.array_equal(got[out], base[out])
    g = got[64, 55:70, :3]  # inside the grey lens, right half
    assert np.abs(g[:, 0] - g[:, 1]).max() <= 1 and np.abs(g[:, 1] - g[:, 2]).max() <= 1
    assert got[64, 110 + 24, 0] > 200 and got[64, 110 + 24, 1] < 80  # the red ring
    assert np.abs(got[64, 100:120] - render(renderer, surf, [])[64, 100:120]).max() <= 1  # an empty lens: bare


def test_lens_drag_moves_and_resizes():
    a = dm.Lens((100, 100), 40)
    b = dm.Lens((200, 100), 30)
    drag = LensDrag([a, b])
    assert not drag.press(10, 10)
    assert drag.press(100, 100) and drag.mode == "move"
    drag.move(110, 95)
    assert a.center == (110.0, 95.0)
    drag.release()
    assert drag.press(230, 100) and drag.mode == "resize" and drag.active is b
    drag.move(250, 100)
    assert b.radius == pytest.approx(50)
    drag.move(200, 101)  # never smaller than the minimum
    assert b.radius == pytest.approx(8)


def test_lens_input_checks():
    with pytest.raises(dm.DecalmapsError, match="radius"):
        dm.Lens((0, 0), -1)
    with pytest.raises(dm.DecalmapsError, match="center"):
        dm.Lens((0, 0, 0), 10)
    with pytest.raises(dm.DecalmapsError, match="Lens layers"):
        dm.Lens((0, 0), 10, layers=["t"])
    with pytest.raises(dm.DecalmapsError, match="lenses\\[0\\]"):
        dm.Scene(shapes.plane(n=3), lenses=[(0, 0, 10)])


def test_a_lens_keeps_its_place_when_supersampled(ctx, seed):
    """Lens centre and radius are output pixels: with ssaa=2 the lens covers the same pixels."""
    rng = np.random.default_rng(seed)
    surf = globe(rng)
    outside, inside = [dm.ColormapLayer("t")], [dm.ColormapLayer("t", cmap="magma")]
    lens = dm.Lens((80.0, 64.0), 35.0, layers=inside, border=3.0, outline=None)
    imgs = {}
    for s in (1, 2):
        r = dm.Renderer(width=160, height=128, context=ctx, ssaa=s, edge_aa=False)
        imgs[s] = render(r, surf, outside, [lens])
    y, x = np.mgrid[0:128, 0:160]
    inner = lens_mask(x + 0.5, y + 0.5, lens.center, lens.radius - 2, 0.0) == 1
    outer = lens_mask(x + 0.5, y + 0.5, lens.center, lens.radius + 5, 0.0) == 0
    for region in (inner, outer):
        assert np.median(np.abs(imgs[1] - imgs[2])[region]) <= 2
