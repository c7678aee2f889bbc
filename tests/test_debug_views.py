"""Debug views (mask, angle, radius, sub-layer) equal their numpy twin at every covered pixel."""

import numpy as np
import pytest

import decalmaps as dm
from decalmaps.core import shapes
from decalmaps.decals import param


@pytest.fixture(scope="module")
def renderer(ctx):
    # exact per-pixel checks: no edge anti-aliasing (a post pass that blends silhouette pixels)
    return dm.Renderer(width=160, height=160, context=ctx, edge_aa=False)


@pytest.mark.parametrize("mode", ["mask", "angle", "radius", "sublayer"])
@pytest.mark.parametrize("estimator", ["euclidean", "cosine", "circular"])
def test_debug_view_matches_numpy(renderer, seed, mode, estimator):
    rng = np.random.default_rng(seed)
    surf, _ = shapes.bumpy_sphere(subdivisions=5)
    surf = surf.with_data(point_data={"flow": np.cross(rng.normal(size=3), surf.vertices)})
    layer = dm.DecalLayer(
        "disc",
        n_decals=int(rng.integers(30, 120)),
        radius=float(rng.uniform(0.15, 0.35)),
        orient="flow",
        deform=mode == "angle",
        estimator=estimator,
        debug=mode,
        seed=int(rng.integers(0, 1000)),
    )
    cam = dm.Camera.fit(surf, azimuth=float(rng.uniform(0, 360)), elevation=float(rng.uniform(-60, 60)), aspect=1.0)
    img = renderer.render(dm.Scene(surf, layers=[layer], camera=cam, lighting=False, surface_color=(1, 0, 1, 1)))
    g = renderer.read_gbuffer()
    on = g["face"] >= 0
    desc = layer.describe(surf)
    view = layer.debug_view(surf)
    p, n_p = g["position"][on], g["normal"][on]
    V = desc.deform_values.astype(np.float64) if desc.deform_values is not None else None
    V_p = None if V is None else np.einsum("nk,nkd->nd", g["bary"][on], V[surf.faces[g["face"][on]]])
    ref = view.colors_at(desc, p, n_p, estimator=estimator, b=layer.b, V_p=V_p)
    # pixels a float32 mask test may give to another decal: within 1e-4 R of any sphere's rim
    ds = desc.decals
    dist = np.linalg.norm(p[:, None, :] - ds.center[None], axis=2) / ds.radius[None]
    robust = ~np.any(np.abs(dist - 1.0) < 1e-4, axis=1)
    covered = (ref[:, 3] > 0) & robust
    assert covered.sum() > 2000, covered.sum()
    got = img[..., :3][on][covered].astype(int)
    want = np.round(ref[covered, :3] * 255).astype(int)
    diff = np.abs(got - want).max(axis=1)
    tol = 2 if mode != "angle" else 3  # the cyclic map's two ends, at theta = pi, differ by one LUT bin
    bad = diff > tol
    assert bad.mean() < 0.002, f"{bad.sum()} of {covered.sum()} pixels differ by more than {tol}/255 (seed {seed})"
    # every pixel outside all masks keeps the poisoned surface colour
    outside = ref[:, 3] == 0
    # (decals may cover every pixel for some seeds: then there is nothing to check here)
    assert (img[..., :3][on][outside & robust] == [255, 0, 255]).all()


def test_debug_views_from_spec_and_cli_options():
    from decalmaps.scene.spec import parse_spec

    spec = parse_spec(
        {"surface": {"shape": "plane"}, "layers": [{"type": "decals", "decals": ["disc"], "debug": "radius"}]}
    )
    assert spec.layers[0].debug == "radius"
    with pytest.raises(dm.DecalmapsError, match="debug"):
        parse_spec({"surface": {"shape": "plane"}, "layers": [{"type": "decals", "decals": ["disc"], "debug": "x"}]})
    with pytest.raises(dm.DecalmapsError, match="debug must be None or one of"):
        dm.DecalLayer("disc", debug="nope")
    layer = dm.DecalLayer("disc", n_decals=10)
    surf = shapes.icosphere(subdivisions=2)
    desc = layer.describe(surf)
    layer.debug = "sublayer"  # per frame: no new placement
    assert layer.describe(surf) is desc
    assert layer.debug_view(surf).labels.max() >= 0
    assert param.ESTIMATORS  # the estimators the views take
