import numpy as np
import pytest
from PIL import Image

import decalmaps as dm
from decalmaps.decals import glyphs


@pytest.mark.parametrize("name", list(glyphs.GLYPHS))
def test_glyphs_antialiased_at_any_size(name):
    for size in (16, 64, 256):
        img = glyphs.glyph(name, size=size)
        assert img.shape == (size, size, 4) and img.dtype == np.float32
        assert np.isfinite(img).all() and img.min() >= 0 and img.max() <= 1
    a = glyphs.glyph(name, size=256)[..., 3]
    if name not in ("checkerboard", "uv"):
        # soft edges: some partial coverage, and it shrinks with size (one pixel wide)
        partial = ((a > 0.02) & (a < 0.98)).mean()
        assert 0 < partial < 0.05


def test_arrow_points_along_plus_u():
    a = glyphs.arrow(size=64)[..., 3]
    # head (wide) on the right: more coverage in the right column band than the left
    assert a[:, 44:54].sum() > a[:, 10:20].sum()
    # symmetric about the horizontal axis
    np.testing.assert_allclose(a, a[::-1], atol=1e-6)


def test_decal_map_picking_1d_and_2d():
    m = dm.DecalMap(["disc", "rings", "arrow"], size=32)
    assert m.n_images == 3
    np.testing.assert_array_equal(m.pick(np.array([0.0, 0.34, 0.99, 5.0, -1.0]), ranges=[(0, 1)]), [0, 1, 2, 2, 0])
    m2 = dm.DecalMap(["disc"] * 6, shape=(2, 3), size=16)
    np.testing.assert_array_equal(m2.pick(np.array([0.0, 1.0]), np.array([0.9, 0.0]), ranges=[(0, 1), (0, 1)]), [2, 3])
    with pytest.raises(dm.DecalmapsError, match="shape"):
        dm.DecalMap(["disc"] * 5, shape=(2, 3))
    with pytest.raises(dm.DecalmapsError, match="NaN"):
        m.pick(np.array([np.nan]), ranges=[(0, 1)])


def test_mip_chain_premultiplied_and_flipped():
    img = np.zeros((8, 8, 4), np.float32)
    img[0, :, :] = [1, 0, 0, 1]  # top row red, opaque; the rest transparent
    m = dm.DecalMap([img], size=8)
    levels = m.mip_levels()
    assert [l.shape[1] for l in levels] == [8, 4, 2, 1]
    assert np.all(levels[0][0, 7, :, 0] == 1)  # PNG top row is texture row 7 (v = 1)
    # transparent texels carry zero colour, so the averaged edge stays pure red
    edge = levels[1][0, 3, 0]
    assert edge[0] == pytest.approx(0.5) and edge[3] == pytest.approx(0.5) and edge[1] == 0


def test_png_decals(tmp_path):
    arr = (np.random.default_rng(0).random((20, 30, 4)) * 255).astype(np.uint8)
    p = tmp_path / "g.png"
    Image.fromarray(arr).save(p)
    m = dm.DecalMap([p], size=32)
    assert m.images.shape == (1, 32, 32, 4)
    with pytest.raises(dm.DecalmapsError, match="not found"):
        dm.DecalMap([tmp_path / "missing.png"])
    with pytest.raises(dm.DecalmapsError, match="must be"):
        dm.DecalMap([np.zeros((4, 4))])
