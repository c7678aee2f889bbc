"""Image layers: the GPU drape against the image sampled at each pixel's coordinates."""

import numpy as np
import pytest

import decalmaps as dm
from decalmaps.core import shapes
from gpu_helpers import POISON_SURFACE, poisoned_scene


@pytest.fixture(scope="module")
def renderer(ctx):
    # exact per-pixel checks: no edge anti-aliasing (a post pass that blends silhouette pixels)
    return dm.Renderer(width=128, height=128, context=ctx, edge_aa=False)


def bilinear(texels, st, *, wrap_s=False):
    """Premultiplied texels (h, w, 4) sampled at image coordinates st (n, 2) as a GPU samples
    level 0: texel centres at (i + 0.5) / size, clamped (or wrapped in s) at the edges."""
    h, w = texels.shape[:2]
    x, y = st[:, 0] * w - 0.5, st[:, 1] * h - 0.5
    x0, y0 = np.floor(x).astype(int), np.floor(y).astype(int)
    fx, fy = (x - x0)[:, None], (y - y0)[:, None]

    def at(i, j):
        i = np.mod(i, w) if wrap_s else np.clip(i, 0, w - 1)
        return texels[np.clip(j, 0, h - 1), i].astype(np.float64) / 255.0

    top = at(x0, y0) * (1 - fx) + at(x0 + 1, y0) * fx
    bottom = at(x0, y0 + 1) * (1 - fx) + at(x0 + 1, y0 + 1) * fx
    return top * (1 - fy) + bottom * fy


def over_surface(pre, opacity):
    """Premultiplied colour times opacity over the poison surface colour, unlit."""
    surf = np.array(POISON_SURFACE[:3])
    return pre[:, :3] * opacity + surf * (1 - pre[:, 3:4] * opacity)


def test_image_on_a_plane_equals_the_image_at_the_texture_coordinates(renderer, seed):
    rng = np.random.default_rng(seed)
    plane = shapes.plane(size=2.0, n=9)
    uv = (plane.vertices[:, :2] + 1.0) / 2.0  # (u, v) = (x, y) mapped to [0, 1]
    image = rng.integers(0, 256, (24, 32, 4), dtype=np.uint8)  # not square, random alpha
    opacity = float(rng.uniform(0.5, 1.0))
    layer = dm.ImageLayer(image, uv=uv, opacity=opacity)
    cam = dm.Camera(position=(0.0, 0.0, 4.2), target=(0, 0, 0), up=(0, 1, 0))  # plane fills ~ the frame
    img = renderer.render(poisoned_scene(plane, [layer], cam))
    g = renderer.read_gbuffer()
    on = g["face"] >= 0
    assert on.sum() > 0.6 * on.size
    desc = layer.describe(plane)
    st = desc.coords_at(g["position"][on], plane.faces, g["face"][on], g["bary"][on])
    expected = over_surface(bilinear(desc.mip_levels()[0], st), opacity)
    err = np.abs(img[on][:, :3] / 255.0 - expected)
    # within 2/255 but for a few texels where the GPU's fixed-point filter weights (8 bits of
    # sub-texel position on lavapipe) round a random, high-contrast image a little further
    assert np.mean(err.max(-1) <= 2 / 255) >= 0.999 and err.max() <= 3 / 255, f"max error {err.max() * 255:.2f}/255"
    # the image's orientation: the top-left texel lands at (u, v) = (0, 1), i.e. x = -1, y = +1
    assert np.abs(st[np.argmin(np.abs(g["position"][on][:, 0] + 1) + np.abs(g["position"][on][:, 1] - 1))]).max() < 0.05


def test_latlon_drape_on_a_globe(renderer, seed):
    rng = np.random.default_rng(seed)
    globe = shapes.icosphere(subdivisions=5)
    # smooth in longitude and latitude, so mip levels agree with level 0 to well within 2/255
    lon = np.linspace(0, 2 * np.pi, 64, endpoint=False)[None, :, None]
    lat = np.linspace(0, np.pi, 32)[:, None, None]
    phase = rng.uniform(0, 2 * np.pi, 3)
    rgb = 0.5 + 0.4 * np.sin(lon + phase) * np.sin(lat)
    image = np.round(np.concatenate([rgb, np.ones((32, 64, 1))], axis=2) * 255).astype(np.uint8)
    layer = dm.ImageLayer(image)  # uv="latlon"
    az = float(rng.uniform(0, 360))
    cam = dm.Camera.fit(globe, azimuth=az, elevation=float(rng.uniform(-40, 40)), aspect=1.0)
    img = renderer.render(poisoned_scene(globe, [layer], cam))
    g = renderer.read_gbuffer()
    on = g["face"] >= 0
    desc = layer.describe(globe)
    st = desc.coords_at(g["position"][on])
    expected = over_surface(bilinear(desc.mip_levels()[0], st, wrap_s=True), 1.0)
    err = np.abs(img[on][:, :3] / 255.0 - expected).max(axis=1)
    assert on.sum() > 5000
    # where the globe faces the camera level 0 is sampled; towards the limb the footprint grows
    # and the mip levels (rightly) average longitudes
    to_eye = cam.position - g["position"][on]
    facing = np.einsum("nk,nk->n", g["normal"][on], to_eye / np.linalg.norm(to_eye, axis=1, keepdims=True)) > 0.5
    # near a pole the longitudes converge, so there too the footprint spans many texels (seen:
    # 7.7/255 at latitude -87 where the view tilts 60 degrees)
    p = g["position"][on]
    facing &= np.abs(p[:, 2]) < np.cos(np.radians(10.0)) * np.linalg.norm(p, axis=1)
    # as on the plane: within 2/255 but for the GPU's fixed-point filter weights at a few texels
    e = err[facing].max(-1) if err.ndim > 1 else err[facing]
    assert np.mean(e <= 2 / 255) >= 0.999 and e.max() <= 6 / 255, f"max error {e.max() * 255:.2f}/255"
    # the date line leaves no seam: no pixel far off, also where s wraps
    assert (err > 2 / 255).mean() < 0.01


def test_image_layer_order_and_opacity(renderer):
    plane = shapes.plane(size=2.0, n=5)
    uv = (plane.vertices[:, :2] + 1.0) / 2.0
    red = np.zeros((4, 4, 3), np.uint8)
    red[..., 0] = 255
    blue = dm.ColormapLayer("b", cmap="bwr", clim=(0, 1), opacity=0.5)
    plane = plane.with_data(point_data={"b": np.zeros(plane.n_vertices)})
    cam = dm.Camera(position=(0.0, 0.0, 3.0), target=(0, 0, 0), up=(0, 1, 0))
    under = renderer.render(poisoned_scene(plane, [dm.ImageLayer(red, uv=uv), blue], cam))[64, 64, :3]
    above = renderer.render(poisoned_scene(plane, [blue, dm.ImageLayer(red, uv=uv)], cam))[64, 64, :3]
    assert np.abs(under.astype(int) - [128, 0, 128]).max() <= 1  # half blue over red
    assert np.abs(above.astype(int) - [255, 0, 0]).max() <= 1  # opaque red over everything


def test_bad_image_input_is_named():
    with pytest.raises(dm.DecalmapsError, match="uv"):
        dm.ImageLayer(np.zeros((2, 2, 3), np.uint8), uv="mercator")
    with pytest.raises(dm.DecalmapsError, match="image"):
        dm.ImageLayer(np.zeros((2, 2)), uv="latlon")
    with pytest.raises(dm.DecalmapsError, match="not found"):
        dm.ImageLayer("/nonexistent.png")
    layer = dm.ImageLayer(np.zeros((2, 2, 3), np.uint8), uv=np.zeros((3, 2)))
    with pytest.raises(dm.DecalmapsError, match="rows for"):
        layer.describe(shapes.plane(n=3))
    with pytest.raises(dm.DecalmapsError, match="opacity"):
        layer.opacity = 2
