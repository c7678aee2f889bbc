"""Exact decals: the discrete exponential map against closed forms, and the exact pass on the
GPU against its numpy twin at every pixel."""

import numpy as np
import pytest

from decalmaps.core import shapes
from decalmaps.core.errors import DecalmapsError
from decalmaps.core.surface import Surface
from decalmaps.decals import exact, param
from decalmaps.decals.decalset import DecalSet


def _decals(surface, rng, n, radius, faces=None):
    """n decals at random points of random faces (of ``faces``; centre interpolated, unit
    normal there)."""
    f = rng.integers(0, surface.n_faces, n) if faces is None else rng.choice(faces, n)
    b = rng.dirichlet((1.0, 1.0, 1.0), n)
    c = np.einsum("nk,nkd->nd", b, surface.vertices[surface.faces[f]])
    nrm = np.einsum("nk,nkd->nd", b, surface.normals[surface.faces[f]].astype(np.float64))
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    u = param.tangent_frame(nrm, angle=rng.uniform(0, 360, n))
    return DecalSet(
        center=c,
        normal=nrm,
        tangent_u=u,
        radius=np.broadcast_to(np.asarray(radius, np.float64), (n,)).copy(),
        decal_index=np.zeros(n, int),
        tint=np.ones((n, 4)),
        opacity=np.ones(n),
        order=np.arange(n, dtype=np.float64),
        face=f,
    )


def _bumpy(rng, subdivisions=4):
    """A sphere with smooth random bumps (vertex normals from the mesh)."""
    s = shapes.icosphere(subdivisions=subdivisions)
    v = s.vertices
    k = rng.normal(size=(3, 3))
    h = 1.0 + 0.08 * np.sin(v @ k[0] * 2.5) * np.cos(v @ k[1] * 2.0)
    return Surface(v * h[:, None], s.faces)


@pytest.mark.parametrize("solver", ["dem", "mmp"])
def test_plane_gives_the_planar_polar_coordinates(solver, seed):
    if solver == "mmp":
        pytest.importorskip("pygeodesic")
    rng = np.random.default_rng(seed)
    plane = shapes.plane(size=2.0, n=41)
    ds = _decals(plane, rng, 3, 0.4)
    ds.center[:, :2] = rng.uniform(-0.3, 0.3, (3, 2))  # inside, so the patch is whole
    ds.face = np.array([_face_under(plane, c) for c in ds.center])
    for i, p in enumerate(exact.exact_patches(plane, ds, solver=solver)):
        assert p.solver == solver
        d = plane.vertices[p.vertices] - ds.center[i]
        v_c = np.cross(ds.normal[i], ds.tangent_u[i])
        want = np.column_stack([d @ ds.tangent_u[i], d @ v_c]) / 0.4
        np.testing.assert_allclose(p.xy, want, atol=1e-9)
        # the patch: every vertex within 1.5 R and the ring of faces around them, nothing farther
        dist = np.linalg.norm(plane.vertices - ds.center[i], axis=1)
        diagonal = 2.0 / 40 * np.sqrt(2)
        assert set(np.flatnonzero(dist <= 1.5 * 0.4)) <= set(p.vertices)
        assert dist[p.vertices].max() <= 1.5 * 0.4 + diagonal


def _face_under(plane, c):
    """The triangle of the z = 0 plane that holds c."""
    t = plane.vertices[plane.faces][..., :2]
    a, b, d = t[:, 0], t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]
    q = c[:2] - a
    det = b[:, 0] * d[:, 1] - b[:, 1] * d[:, 0]
    y = (q[:, 0] * d[:, 1] - q[:, 1] * d[:, 0]) / det
    z = (b[:, 0] * q[:, 1] - b[:, 1] * q[:, 0]) / det
    return int(np.flatnonzero((y >= -1e-12) & (z >= -1e-12) & (y + z <= 1 + 1e-12))[0])


def test_sphere_distance_and_angle(seed):
    """On a fine sphere the geodesic polar coordinates are closed-form: r = angle from the
    centre, theta = the direction of the great circle at the centre."""
    pytest.importorskip("pygeodesic")
    rng = np.random.default_rng(seed)
    s = shapes.icosphere(subdivisions=5)
    ds = _decals(s, rng, 2, 0.6)
    ds.center /= np.linalg.norm(ds.center, axis=1, keepdims=True)  # on the sphere itself
    ds.normal = ds.center.copy()
    ds.tangent_u = param.tangent_frame(ds.normal, angle=rng.uniform(0, 360, 2))
    for solver, tol_r in (("dem", 3e-3), ("mmp", 5e-4)):
        for i, p in enumerate(exact.exact_patches(s, ds, solver=solver)):
            q = s.vertices[p.vertices]
            g = np.arccos(np.clip(q @ ds.normal[i], -1, 1))
            sel = (g < 0.6) & (g > 0.1)
            r = np.linalg.norm(p.xy, axis=1) * 0.6
            assert np.abs(r - g)[sel].mean() < tol_r * 0.6, solver
            v_c = np.cross(ds.normal[i], ds.tangent_u[i])
            d = q - ds.center[i]
            want = np.arctan2(d @ v_c, d @ ds.tangent_u[i])
            got = np.arctan2(p.xy[:, 1], p.xy[:, 0])
            assert np.abs(np.angle(np.exp(1j * (got - want))))[sel].max() < 0.02, solver


def test_auto_picks_the_curved_decals():
    s = shapes.icosphere(subdivisions=4, radius=2.0)  # |H| = 0.5
    n = s.normals[:2].astype(np.float64)
    ds = DecalSet(
        center=s.vertices[:2].astype(np.float64),
        normal=n,
        tangent_u=param.default_tangent(n),
        radius=np.array([0.1, 0.5]),  # |H| R = 0.05 and 0.25
        decal_index=np.zeros(2, int),
        tint=np.ones((2, 4)),
        opacity=np.ones(2),
        order=np.zeros(2),
        face=np.array([int(np.flatnonzero((s.faces == k).any(axis=1))[0]) for k in (0, 1)]),
    )
    h = exact.mean_curvature(s, ds.center, ds.normal, 0.5)
    assert np.abs(h) == pytest.approx([0.5, 0.5], rel=0.02)  # outward normals: H < 0
    assert exact.auto_mask(s, ds).tolist() == [False, True]
    assert exact.auto_mask(s, ds, threshold=0.01).tolist() == [True, True]


def test_layer_option_is_checked():
    from decalmaps.scene.layers import DecalLayer

    assert DecalLayer("disc", exact="auto").exact == "auto"
    with pytest.raises(DecalmapsError, match="exact must be False, True or 'auto'"):
        DecalLayer("disc", exact="yes")
    with pytest.raises(DecalmapsError, match="exact_curvature"):
        DecalLayer("disc", exact_curvature=-1.0)
    with pytest.raises(DecalmapsError, match="exact solver"):
        exact.exact_patches(shapes.plane(n=3), None, solver="heat")


def _ramp(size=64):
    """An image whose colour is its texture coordinate: R = u, G = 1 - v (linear, so every mip
    level and bilinear filtering give back the coordinate)."""
    t = (np.arange(size) + 0.5) / size
    img = np.ones((size, size, 4))
    img[..., 0] = t[None, :]
    img[..., 1] = t[:, None]
    img[..., 2] = 0.25
    return img


def test_gpu_exact_pass_matches_numpy_twin(ctx, seed):
    """Every pixel of an exact layer against the twin: the G-buffer's face and barycentrics,
    the patch coordinates interpolated there, the ramp's colour at that uv, later decals over
    earlier ones, the sphere mask; pixels on a mask or image border are left out."""
    import decalmaps as dm
    from decalmaps.scene.camera import Camera
    from decalmaps.scene.layers import DecalLayer
    from decalmaps.scene.scene import Scene

    rng = np.random.default_rng(seed)
    surf = _bumpy(rng)
    d0 = rng.normal(size=3)
    d0 /= np.linalg.norm(d0)
    cen = surf.vertices[surf.faces].mean(axis=1)
    facing = np.flatnonzero(cen @ d0 > 0.9 * np.linalg.norm(cen, axis=1))  # the half the camera sees
    ds = _decals(surf, rng, 4, rng.uniform(0.3, 0.6, 4), facing)
    dmap = dm.DecalMap([_ramp()], size=64)
    layer = DecalLayer(dmap, centers=ds, exact=True)
    r = dm.Renderer(width=160, height=160, context=ctx)
    cam = Camera(position=d0 * 3.2, target=(0, 0, 0), up=param.default_tangent(d0[None])[0], fov=45)
    img = r.render(Scene(surf, layers=[layer], camera=cam, lighting=False, background="black"))
    g = r.read_gbuffer()
    desc = layer.describe(surf)
    patches = exact.exact_patches(surf, desc.decals)
    face, bary, pos = g["face"], g["bary"], g["position"]
    want = np.full(face.shape + (3,), np.nan)
    border = np.zeros(face.shape, bool)
    covered = np.zeros(face.shape, bool)
    for i, p in enumerate(patches):
        where = np.full(surf.n_faces, -1)
        where[p.face_ids] = np.arange(len(p.face_ids))
        lf = np.where(face >= 0, where[np.maximum(face, 0)], -1)
        hit = lf >= 0
        uv = np.full(face.shape + (2,), np.nan)
        uv[hit] = exact.pixel_uv(p, lf[hit], bary[hit])
        dist = np.linalg.norm(pos - desc.decals.center[i], axis=-1) / desc.decals.radius[i]
        inside = hit & (dist <= 1.0) & np.all((uv >= 0) & (uv <= 1), axis=-1)
        near_edge = hit & ((np.abs(dist - 1.0) < 0.03) | np.any(np.abs(uv - 0.5) > 0.47, axis=-1))
        border |= near_edge & (dist < 1.05)
        # the map's first row is the image's top, v = 1 (decals read upright, like the direct pass)
        want[inside] = np.column_stack([uv[inside][:, 0], 1.0 - uv[inside][:, 1], np.full(inside.sum(), 0.25)])
        covered |= inside
    ok = covered & ~border
    assert ok.sum() > 1000, "the decals must cover a good part of the view"
    got = img[..., :3].astype(np.float64) / 255.0
    err = np.abs(got[ok] - want[ok]).max(axis=-1)
    # 8-bit output, the GPU's float32 interpolation; texel centres clamp within half a texel
    assert np.percentile(err, 99) < 3 / 255 and err.max() < 0.05, (np.percentile(err, 99), err.max(), seed)


def test_auto_draws_each_decal_once_by_its_own_method(ctx):
    """exact="auto" on a sphere of radius 2 (|H| R = R / 2): the small decal is the estimator's
    (the image of exact=False there), the large one the exact pass's (exact=True there), and
    neither is drawn twice (a half-transparent decal drawn twice would be darker)."""
    import decalmaps as dm
    from decalmaps.scene.camera import Camera
    from decalmaps.scene.layers import DecalLayer
    from decalmaps.scene.scene import Scene

    s = shapes.icosphere(subdivisions=4, radius=2.0)
    centres = np.array([[0.0, -0.6, 1.9], [0.0, 0.9, 1.78]])
    centres *= 2.0 / np.linalg.norm(centres, axis=1, keepdims=True)
    r = dm.Renderer(width=128, height=128, context=ctx)
    cam = Camera(position=(0, 0, 6.0), target=(0, 0, 0), up=(0, 1, 0), fov=40)
    imgs = {}
    for ex in (False, True, "auto"):
        layer = DecalLayer("disc", centers=centres, radius=[0.1, 0.8], opacity=0.5, estimator="cosine", exact=ex)
        imgs[ex] = r.render(Scene(s, layers=[layer], camera=cam, lighting=False)).astype(int)
    g = r.read_gbuffer()
    d = [np.linalg.norm(g["position"] - c, axis=-1) for c in centres]
    small, large = (d[0] < 0.07) & (g["face"] >= 0), (d[1] < 0.7) & (g["face"] >= 0)
    assert small.sum() > 5 and large.sum() > 300
    assert np.abs(imgs["auto"][small] - imgs[False][small]).max() <= 1
    assert np.abs(imgs["auto"][large] - imgs[True][large]).max() <= 1
    assert np.abs(imgs[True][small] - imgs[False][small]).max() <= 2  # the small decal: nearly flat
    background = (g["face"] >= 0) & (d[0] > 0.15) & (d[1] > 0.9)
    assert np.array_equal(imgs["auto"][background], imgs[False][background])
    # drawn once: the large disc is half-transparent, not darker than the estimator's
    assert abs(imgs[True][large][..., :3].mean() - imgs[False][large][..., :3].mean()) < 2
