"""The paper's sub-layer split (Algorithm 1) and pipeline, against the literal algorithm and
against the direct method."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

import decalmaps as dm
from decalmaps.core import shapes
from decalmaps.decals import param, sublayers
from decalmaps.render.sublayer_pass import coarse_sphere


@pytest.mark.parametrize("criterion", list(sublayers.CRITERIA))
def test_split_identical_to_literal_algorithm_1(seed, criterion):
    rng = np.random.default_rng(seed)
    for n, spread in ((1, 1.0), (50, 0.3), (400, 1.0), (400, 3.0)):
        pts = rng.random((n, 3)) * spread
        radius = rng.uniform(0.05, 0.15, n) if n > 100 else 0.1
        fast = sublayers.split(pts, radius, criterion=criterion)
        slow = sublayers.split_reference(pts, radius, criterion=criterion)
        np.testing.assert_array_equal(fast, slow, err_msg=f"n={n} seed={seed}")


def test_no_two_spheres_of_a_sublayer_intersect(seed):
    rng = np.random.default_rng(seed)
    surf = shapes.icosphere(subdivisions=4)
    pts = dm.placement.uniform(surf, 5000, seed=seed).points
    r = rng.uniform(0.02, 0.06, 5000)
    lab = sublayers.split(pts, r)
    for k in range(lab.max() + 1):
        idx = np.flatnonzero(lab == k)
        pairs = cKDTree(pts[idx]).query_pairs(2 * r.max(), output_type="ndarray")
        if len(pairs):
            d = np.linalg.norm(pts[idx[pairs[:, 0]]] - pts[idx[pairs[:, 1]]], axis=1)
            assert np.all(d >= r[idx[pairs[:, 0]]] + r[idx[pairs[:, 1]]])
    # first fit: every sphere in sub-layer k > 0 meets an earlier sphere in each of 0..k-1
    i = int(np.argmax(lab))
    earlier = np.flatnonzero(np.linalg.norm(pts[:i] - pts[i], axis=1) < r[:i] + r[i])
    assert set(lab[earlier]) >= set(range(lab[i]))


def test_split_rejects_bad_input():
    with pytest.raises(dm.DecalmapsError, match="criterion"):
        sublayers.split(np.zeros((2, 3)), 1.0, criterion="touching")
    with pytest.raises(dm.DecalmapsError, match="radius"):
        sublayers.split(np.zeros((2, 3)), 0.0)
    with pytest.raises(dm.DecalmapsError, match="NaN"):
        sublayers.split(np.full((2, 3), np.nan), 1.0)


def test_coarse_sphere_circumscribes():
    v = coarse_sphere(1)[:, :3].reshape(-1, 3, 3)
    n = np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    plane = np.einsum("ij,ij->i", n, v[:, 0])
    assert np.all(plane >= 1 - 1e-6)  # outward winding, every face outside the unit sphere


def _mask_edge(points, eye, centers, labels, R, shell=1.08):
    """Per point: inside a decal A whose sub-layer holds a decal B with overlapping coarse
    mesh that the ray behind the point passes through; or on a sphere boundary."""
    tree = cKDTree(centers)
    out = []
    for p in points:
        d = (p - eye) / np.linalg.norm(p - eye)
        dist = np.linalg.norm(centers - p, axis=1)
        if np.any(np.abs(dist / R - 1) < 2e-3):
            out.append(True)
            continue
        hit = False
        for a in np.flatnonzero(dist <= R):
            for b in tree.query_ball_point(centers[a], 2 * shell * R):
                if b == a or labels[b] != labels[a] or dist[b] <= R:
                    continue
                t = max(float(np.dot(centers[b] - p, d)), 0.0)
                if np.linalg.norm(centers[b] - (p + t * d)) < shell * R:
                    hit = True
        out.append(hit)
    return np.array(out)


def _surfaces(data_dir_or_none):
    bumpy, u = shapes.bumpy_sphere(subdivisions=5)
    out = {"bumpy": bumpy.with_data(point_data={"k": u[:, 0]})}
    if data_dir_or_none is not None:
        b = dm.read_mesh(data_dir_or_none)
        out["bunny"] = b.with_data(point_data={"k": b.vertices[:, 1]})
    return out


@pytest.fixture(scope="module")
def equivalence_surfaces(request):
    from decalmaps.research.datasets import available

    return _surfaces(available("meshes/bunny-3k.obj"))


@pytest.mark.parametrize("mesh", ["bumpy", "bunny"])
def test_sublayers_reproduce_direct(ctx, equivalence_surfaces, seed, mesh):
    if mesh not in equivalence_surfaces:
        pytest.skip("meshes/bunny-3k.obj: not in $DECALMAPS_DATA and not downloadable")
    surf = equivalence_surfaces[mesh]
    rng = np.random.default_rng(seed)
    n = 2500
    R = float(np.sqrt(3.0 * surf.area / (n * np.pi)))  # each point under ~3 decals
    images = dm.DecalMap(["checkerboard", "disc", "arrow"], size=64)
    # the methods compared, not the edge anti-aliasing (whose edge decisions amplify small differences)
    renderer = dm.Renderer(width=192, height=192, context=ctx, edge_aa=False)
    base = dm.ColormapLayer("k", cmap="Greys")
    worst = 1.0
    for estimator in param.ESTIMATORS:
        kw = dict(
            centers="uniform", n_decals=n, radius=R, orient="random", image_by="k", estimator=estimator, seed=seed
        )
        sub = dm.DecalLayer(images, method="sublayers", **kw)
        direct = dm.DecalLayer(images, method="direct", order="sublayers", **kw)
        assert sub.describe(surf).n_sublayers > 5
        for az in rng.uniform(0, 360, 3):
            cam = dm.Camera.fit(
                surf,
                azimuth=float(az),
                elevation=float(rng.uniform(-40, 60)),
                aspect=1.0,
                up=(0, 1, 0) if mesh == "bunny" else (0, 0, 1),
            )
            a = renderer.render(dm.Scene(surf, layers=[base, sub], camera=cam, lighting=False))
            b = renderer.render(dm.Scene(surf, layers=[base, direct], camera=cam, lighting=False))
            g = renderer.read_gbuffer()
            on = g["face"] >= 0
            diff = np.abs(a.astype(int) - b.astype(int)).max(axis=-1)[on]
            agree = float(np.mean(diff <= 2))
            worst = min(worst, agree)
            assert agree >= 0.995, f"{estimator} az={az:.0f}: {agree:.4f} agree (seed {seed})"
            # the pixels that differ lie on mask edges of the coarse sphere meshes (see
            # docs/methods.md): the pixel's point is inside decal A, and behind it the ray
            # crosses the mesh of a decal B of A's sub-layer whose mesh (7% larger than its
            # sphere) overlaps A's, so B's front face hides A's back face in the SM-buffer;
            # or the point lies on a sphere boundary itself
            bad = np.flatnonzero(diff > 2)
            if len(bad):
                desc = sub.describe(surf)
                explained = _mask_edge(g["position"][on][bad], cam.position, desc.decals.center, desc.sublayer, R)
                # or a small difference (<= 4/255) where several decals stack: front-to-back "under"
                # against back-to-front "over" compositing rounds differently in float16, and the
                # sub-layer walk stops at opacity 0.99
                stacked = np.array(
                    [np.sum(np.linalg.norm(desc.decals.center - q, axis=1) <= R) >= 2 for q in g["position"][on][bad]]
                )
                explained |= (diff[bad] <= 4) & stacked
                assert np.sum(~explained) <= max(2, 0.05 * len(bad)), (
                    f"{int(np.sum(~explained))} of {len(bad)} differing pixels unexplained (seed {seed})"
                )
    print(f"{mesh}: worst agreement {worst:.4f}")
