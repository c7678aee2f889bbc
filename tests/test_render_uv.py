"""GPU against numpy: a decal whose image encodes its own uv, read back pixel by pixel."""

import numpy as np
import pytest

import decalmaps as dm
from decalmaps.core import shapes
from decalmaps.decals import param
from gpu_helpers import POISON_BACKGROUND, POISON_SURFACE, aim, as_u8, one_point, poisoned_scene

SURFACES = {
    "plane": lambda: shapes.plane(size=2.0, n=65),
    "sphere": lambda: shapes.icosphere(subdivisions=5),
    # small enough that its rising rim never hides the decal from the tilted cameras below
    "paraboloid": lambda: shapes.paraboloid(-1.2, 2.0, size=1.6, n=129),
}


@pytest.fixture(scope="module")
def renderer(ctx):
    # exact per-pixel checks: no edge anti-aliasing (a post pass that blends silhouette pixels)
    return dm.Renderer(width=256, height=256, context=ctx, edge_aa=False)


@pytest.mark.parametrize("estimator", param.ESTIMATORS)
@pytest.mark.parametrize("shape", list(SURFACES))
def test_decal_uv_matches_numpy_reference(renderer, seed, shape, estimator):
    rng = np.random.default_rng(seed)
    surf = SURFACES[shape]()
    # large enough on the sphere that cosine and Euclidean differ by more than the tolerance
    R = float(rng.uniform(0.45, 0.65) if shape == "sphere" else rng.uniform(0.25, 0.42))
    layer = dm.DecalLayer(
        dm.DecalMap([dm.glyphs.uv_image(size=256)], size=256),
        centers=one_point(surf, rng),
        radius=R,
        orient="random",
        seed=int(rng.integers(1000)),
        estimator=estimator,
    )
    ds = layer.describe(surf).decals
    c, n_c, u_c = ds.center[0], ds.normal[0], ds.tangent_u[0]
    max_tilt = 20.0 if shape == "paraboloid" else 35.0
    cam = aim(c, n_c, distance=6.0 * R, tilt_deg=float(rng.uniform(0, max_tilt)), turn=float(rng.uniform(0, 360)))
    img = renderer.render(poisoned_scene(surf, [layer], cam))
    g = renderer.read_gbuffer()

    on = g["face"] >= 0
    p, n_p = g["position"][on], g["normal"][on]
    uv, inside = param.decal_uv(p, n_p, c, n_c, u_c, R, estimator=estimator)
    L = np.linalg.norm(p - c, axis=1)
    got = img[on].astype(int)

    interior = inside & (L < 0.98 * R) & np.all((uv > 0.02) & (uv < 0.98), axis=1)
    assert interior.sum() >= 1000, f"only {interior.sum()} interior pixels (seed {seed})"
    err = np.abs(got[interior, :2] / 255.0 - uv[interior])
    # 8-bit texels and 8-bit output (1/255 together) plus linear/mip filtering of a linear ramp
    assert err.max() <= 2.0 / 255, f"max uv error {err.max() * 255:.2f}/255 (seed {seed})"
    assert np.all(got[interior, 2] == 0) and np.all(got[interior, 3] == 255)
    # the float16 composite, before 8-bit output: texel quantisation and filtering only
    albedo = renderer.read_albedo()[on]
    err16 = np.abs(albedo[interior, :2] - uv[interior])
    assert err16.max() <= 1.0 / 255, f"max uv error in the composite {err16.max() * 255:.2f}/255 (seed {seed})"

    # outside the sphere, or inside it where the estimate leaves the image square: untouched
    untouched = (L > 1.01 * R) | (np.any((uv < -0.01) | (uv > 1.01), axis=1) & (L < R))
    assert untouched.sum() > 100
    assert np.all(got[untouched, :3] == as_u8(POISON_SURFACE)), f"decal drawn outside its mask (seed {seed})"
    assert np.all(img[~on][:, :3] == as_u8(POISON_BACKGROUND)), "background pixel written"


def test_gbuffer_lies_on_the_sphere(renderer):
    surf = shapes.icosphere(subdivisions=5)
    img = renderer.render(poisoned_scene(surf, [], dm.Camera.fit(surf, aspect=1.0)))
    g = renderer.read_gbuffer()
    on = g["face"] >= 0
    assert on.sum() > 20000
    r = np.linalg.norm(g["position"][on], axis=1)
    assert np.all(np.abs(r - 1) < 2e-3)  # flat triangles of a level-5 icosphere sag < 1.2e-3
    np.testing.assert_allclose(np.linalg.norm(g["normal"][on], axis=1), 1.0, atol=1e-5)
    assert np.all(np.sum(g["normal"][on] * g["position"][on], axis=1) > 0.99)
    assert np.all(img[on][:, :3] == as_u8(POISON_SURFACE))
    b = g["bary"][on]
    # rasteriser snapping lets pixel centres on an edge extrapolate by a few 1e-3
    assert np.all(b >= -5e-3) and np.all(b <= 1 + 5e-3)
    np.testing.assert_allclose(b.sum(axis=1), 1.0, atol=1e-6)
