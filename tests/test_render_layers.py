"""Layers on the GPU: colour maps against numpy, draw order, blending, and bad input."""

import numpy as np
import pytest

import decalmaps as dm
from decalmaps.core import shapes
from gpu_helpers import aim, as_u8, poisoned_scene


@pytest.fixture(scope="module")
def renderer(ctx):
    # exact per-pixel checks: no edge anti-aliasing (a post pass that blends silhouette pixels)
    return dm.Renderer(width=256, height=256, context=ctx, edge_aa=False)


def solid(color):
    return dm.DecalMap([np.tile(np.array(dm.colors.to_rgba(color), np.float32), (8, 8, 1))], size=8)


def sphere_with_fields(rng):
    s = shapes.icosphere(subdivisions=4)
    v = s.vertices
    t = np.sin(3 * v[:, 0]) + v[:, 2] + rng.normal(scale=0.05, size=len(v))
    cats = rng.integers(0, 5, s.n_faces)
    return s.with_data(point_data={"t": t, "V": np.cross([0, 0, 1.0], v)}, cell_data={"rock": cats})


def test_continuous_colormap_matches_numpy(renderer, seed):
    rng = np.random.default_rng(seed)
    surf = sphere_with_fields(rng)
    layer = dm.ColormapLayer("t", cmap="viridis", clim=(-1.5, 1.5))
    img = renderer.render(poisoned_scene(surf, [layer], dm.Camera.fit(surf, aspect=1.0)))
    g = renderer.read_gbuffer()
    on = g["face"] >= 0
    ref = layer.describe(surf).colors_at(surf.faces, g["face"][on], g["bary"][on])
    err = np.abs(img[on][:, :3].astype(int) - as_u8(ref))
    assert on.sum() > 20000
    assert err.max() <= 2, f"max error {err.max()}/255 (seed {seed})"


def test_categorical_per_face_never_interpolated(renderer, seed):
    rng = np.random.default_rng(seed)
    surf = sphere_with_fields(rng)
    layer = dm.ColormapLayer("rock", cmap="Pastel1")
    img = renderer.render(poisoned_scene(surf, [layer], dm.Camera.fit(surf, aspect=1.0)))
    g = renderer.read_gbuffer()
    on = g["face"] >= 0
    pal = dm.colors.palette("Pastel1")
    expected = as_u8(pal[surf.triangle_values("rock")[g["face"][on]]])
    got = img[on][:, :3].astype(int)
    assert np.abs(got - expected).max() <= 1  # exact up to the float16 albedo
    # only palette colours appear: nothing blended across faces
    assert len(np.unique(got // 2, axis=0)) <= 5


def test_nan_color_and_bands(renderer):
    surf = shapes.plane(n=33)
    z = surf.vertices[:, 0].copy()
    z[:40] = np.nan
    surf = surf.with_data(point_data={"x": z})
    layer = dm.ColormapLayer("x", cmap="viridis", n_colors=4, nan_color="red")
    cam = dm.Camera(position=(0, 0, 4), target=(0, 0, 0), up=(0, 1, 0))
    img = renderer.render(poisoned_scene(surf, [layer], cam))
    g = renderer.read_gbuffer()
    on = g["face"] >= 0
    ref = layer.describe(surf).colors_at(surf.faces, g["face"][on], g["bary"][on])
    assert np.abs(img[on][:, :3].astype(int) - as_u8(ref)).max() <= 1
    colours = np.unique(img[on][:, :3], axis=0)
    assert len(colours) == 5  # four bands and the NaN colour
    assert [255, 0, 0] in colours.tolist()


def test_later_decal_wins_and_order_is_view_independent(renderer, seed):
    rng = np.random.default_rng(seed)
    surf = shapes.icosphere(subdivisions=5)
    n = np.array([0.2, -0.3, 1.0]) / np.linalg.norm([0.2, -0.3, 1.0])
    a = n + np.cross(n, [1, 0, 0]) * 0.12
    b = n - np.cross(n, [1, 0, 0]) * 0.12
    pts = np.array([a / np.linalg.norm(a), b / np.linalg.norm(b)])
    R = 0.25
    red = dm.DecalLayer(solid("red"), centers=pts[:1], radius=R)
    blue = dm.DecalLayer(solid("blue"), centers=pts[1:], radius=R)
    # one layer, two decals, blue later in order
    both = dm.DecalLayer(
        dm.DecalMap(
            [
                np.tile(np.array([1, 0, 0, 1], np.float32), (8, 8, 1)),
                np.tile(np.array([0, 0, 1, 1], np.float32), (8, 8, 1)),
            ],
            size=8,
        ),
        centers=pts,
        radius=R,
        image_by="k",
    )
    surf_k = surf.with_data(point_data={"k": (surf.vertices @ (pts[1] - pts[0]) > 0).astype(float)})
    for turn in (0.0, 120.0, 240.0):
        cam = aim(n, n, distance=2.5, tilt_deg=float(rng.uniform(25, 45)), turn=turn + float(rng.uniform(-20, 20)))
        for scene in (poisoned_scene(surf, [red, blue], cam), poisoned_scene(surf_k, [both], cam)):
            img = renderer.render(scene)
            g = renderer.read_gbuffer()
            on = g["face"] >= 0
            p = g["position"][on]
            in_a = np.linalg.norm(p - pts[0], axis=1) < 0.99 * R
            in_b = np.linalg.norm(p - pts[1], axis=1) < 0.99 * R
            got = img[on][:, :3]
            assert (in_a & in_b).sum() > 200
            assert np.all(got[in_a & in_b] == [0, 0, 255]), f"overlap not blue at turn {turn} (seed {seed})"
            assert np.all(got[in_a & ~in_b & (np.linalg.norm(p - pts[1], axis=1) > 1.01 * R)] == [255, 0, 0])


def test_half_transparent_decal_over_colormap(renderer, seed):
    rng = np.random.default_rng(seed)
    surf = sphere_with_fields(rng)
    base = dm.ColormapLayer("t", cmap="plasma", clim=(-1.5, 1.5))
    alpha = float(rng.uniform(0.3, 0.7))
    c = np.array([0.0, -0.6, 0.8])
    decal = dm.DecalLayer(solid("lime"), centers=c[None], radius=0.4, opacity=alpha)
    cam = aim(c, c, distance=2.5, tilt_deg=10)
    img = renderer.render(poisoned_scene(surf, [base, decal], cam))
    g = renderer.read_gbuffer()
    on = g["face"] >= 0
    p = g["position"][on]
    L = np.linalg.norm(p - c, axis=1)
    cmap = base.describe(surf).colors_at(surf.faces, g["face"][on], g["bary"][on])[:, :3]
    lime = np.array(dm.colors.to_rgba("lime")[:3])
    inside, outside = L < 0.99 * 0.4, L > 1.01 * 0.4
    assert inside.sum() > 1000 and outside.sum() > 1000
    expected = alpha * lime + (1 - alpha) * cmap[inside]
    got = img[on][:, :3].astype(int)
    assert np.abs(got[inside] - as_u8(expected)).max() <= 2, f"blend off (seed {seed})"
    assert np.abs(got[outside] - as_u8(cmap[outside])).max() <= 2


def test_lighting_headlight_on_plane(renderer):
    surf = shapes.plane(n=9)
    cam = dm.Camera(position=(0, 0, 4), target=(0, 0, 0), up=(0, 1, 0))
    lt = dm.Lighting(ambient=0.2, diffuse=0.6, specular=0.0)
    img = renderer.render(dm.Scene(surf, camera=cam, lighting=lt, surface_color=(0.5, 0.5, 0.5)))
    g = renderer.read_gbuffer()
    on = g["face"] >= 0
    l = np.array([0, 0, 4.0]) - g["position"][on]
    ndl = l[:, 2] / np.linalg.norm(l, axis=1)
    expected = 0.5 * (0.2 + 0.6 * ndl)
    assert np.abs(img[on][:, 0].astype(int) - np.round(expected * 255)).max() <= 1


@pytest.mark.parametrize("radius", [0.0, -0.1, np.nan])
def test_bad_radius_rejected(radius):
    with pytest.raises(dm.DecalmapsError, match="radius"):
        dm.DecalLayer("disc", radius=radius)


def test_bad_decal_arguments():
    """Each bad argument gets an error that names it."""
    surf = shapes.plane(n=5, point_data={"h": np.zeros(25)})
    with pytest.raises(dm.DecalmapsError, match="estimator"):
        dm.DecalLayer("disc", estimator="geodesic")
    with pytest.raises(dm.DecalmapsError, match="opacity"):
        dm.DecalLayer("disc", opacity=1.5)
    with pytest.raises(dm.DecalmapsError, match="deform"):
        dm.DecalLayer("disc", deform=True)
    with pytest.raises(dm.DecalmapsError, match="unknown glyph"):
        dm.DecalLayer("starburst")
    with pytest.raises(dm.DecalmapsError, match="need a vector field"):
        dm.DecalLayer("disc", orient="h").describe(surf)
    with pytest.raises(dm.DecalmapsError, match="no attribute 'nope'"):
        dm.DecalLayer("disc", image_by="nope").describe(surf)
    with pytest.raises(dm.DecalmapsError, match="radius must be finite and > 0"):
        dm.placement.decal_set(surf, dm.placement.uniform(surf, 3), radius=[0.1, 0.0, 0.1])
    with pytest.raises(TypeError):
        dm.DecalLayer("disc", colour="red")  # unknown keywords are rejected
    with pytest.raises(dm.DecalmapsError, match="neither a colour nor an attribute"):
        dm.DecalLayer("disc", tint="blurple").describe(surf)
    with pytest.raises(dm.DecalmapsError, match="not a colour"):
        dm.DecalLayer("disc", tint=(2, "x", 0))
    with pytest.raises(dm.DecalmapsError, match="opacity has 2 values for 3 decals"):
        dm.DecalLayer("disc", n_decals=3, opacity=np.array([0.5, 0.5])).describe(surf)


def test_per_decal_tint_radius_opacity_arrays():
    surf = shapes.plane(n=5, point_data={"h": np.linspace(0, 1, 25)})
    tint = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
    d = dm.DecalLayer("disc", n_decals=3, tint=tint, opacity=np.array([0.2, 0.5, 1.0])).describe(surf).decals
    np.testing.assert_allclose(d.tint[:, :3], tint)
    np.testing.assert_allclose(d.opacity, [0.2, 0.5, 1.0])
    d = dm.DecalLayer("disc", n_decals=50, tint="h", tint_cmap="gray").describe(surf).decals
    np.testing.assert_allclose(d.tint[:, 0], (d.data["h"] - 0) / 1.0, atol=1 / 255)


def test_halo_darkens_around_decals_only(renderer):
    surf = shapes.plane(n=33)
    cam = dm.Camera(position=(0, 0, 3), target=(0, 0, 0), up=(0, 1, 0))
    c = np.array([[0.0, 0.0, 0.0]])
    plain = dm.DecalLayer("disc", centers=c, radius=0.4, tint="white")
    haloed = dm.DecalLayer("disc", centers=c, radius=0.4, tint="white", halo=dm.Halo(opacity=0.8, width=0.3))
    a = renderer.render(dm.Scene(surf, layers=[plain], camera=cam, lighting=False, surface_color="gray"))
    b = renderer.render(dm.Scene(surf, layers=[haloed], camera=cam, lighting=False, surface_color="gray"))
    g = renderer.read_gbuffer()
    rho = np.linalg.norm(g["position"][..., :2], axis=-1)
    on = g["face"] >= 0
    ring = on & (rho > 0.4 * 0.9 * 1.03) & (rho < 0.4 * 1.05)  # just outside the disc glyph (radius 0.9 R)
    inside = on & (rho < 0.3)
    far = on & (rho > 0.4 * 1.35)
    darker = a[ring][:, 0].astype(int) - b[ring][:, 0].astype(int)
    assert np.all(darker > 0) and darker.mean() > 25, "no halo just outside the decal"
    assert np.array_equal(a[inside], b[inside]), "the halo covered its decal"
    assert np.array_equal(a[far], b[far]), "the halo reached beyond its width"


def test_point_layer_fixed_pixel_size_and_hidden_behind_surface(renderer):
    surf = shapes.icosphere(subdivisions=5)
    cam = dm.Camera(position=(0, 0, 4), target=(0, 0, 0), up=(0, 1, 0))
    front = np.array([[0.0, 0.0, 1.0], [0.3, -0.2, 0.93]])
    back = np.array([[0.0, 0.0, -1.0]])
    layer = dm.PointLayer(np.concatenate([front, back]), size=10, color="red")
    img = renderer.render(dm.Scene(surf, layers=[layer], camera=cam, lighting=False, surface_color="white"))
    red = (img[..., 0] > 200) & (img[..., 1] < 80)
    near, far = cam.near_far(surf.center, surf.radius)
    P = cam.projection_matrix(1.0, near, far) @ cam.view_matrix()
    for p in front:
        c = P @ np.append(p / np.linalg.norm(p), 1)
        x, y = (c[0] / c[3] + 1) * 128, (1 - c[1] / c[3]) * 128
        assert red[int(y), int(x)], "point not drawn at its position"
        yy, xx = np.nonzero(red)
        d = np.hypot(xx + 0.5 - x, yy + 0.5 - y)
        blob = d < 12
        assert 60 < blob.sum() < 100  # a disc of 10 px diameter: ~79 pixels
    # the point on the far side is hidden: only the two front blobs are red
    assert red.sum() < 2 * 100
    with pytest.raises(dm.DecalmapsError, match="size"):
        dm.PointLayer(front, size=0)


def test_normal_map_decal_tilts_the_lighting_only(renderer, seed):
    rng = np.random.default_rng(seed)
    surf = shapes.plane(n=9)
    cam = dm.Camera(position=(0, 0, 4), target=(0, 0, 0), up=(0, 1, 0))
    tilt = float(rng.uniform(0.3, 0.9))
    n_img = np.array([np.sin(tilt), 0.0, np.cos(tilt)])  # tilted towards the image's +u
    nmap = np.tile(np.append(0.5 + 0.5 * n_img, 1.0).astype(np.float32), (8, 8, 1))
    layer = dm.DecalLayer(
        dm.DecalMap([nmap], size=8),
        centers=np.zeros((1, 3)),
        radius=0.5,
        normal_map=True,
        orient=tuple(np.append(rng.normal(size=2), 0.0)),
    )
    lt = dm.Lighting(ambient=0.0, diffuse=1.0, specular=0.0)
    img = renderer.render(dm.Scene(surf, layers=[layer], camera=cam, lighting=lt, surface_color="white"))
    g = renderer.read_gbuffer()
    on = g["face"] >= 0
    p = g["position"][on]
    u = layer.describe(surf).decals.tangent_u[0]
    n_world = n_img[0] * u + n_img[2] * np.array([0, 0, 1.0])
    l = np.array([0, 0, 4.0]) - p
    l /= np.linalg.norm(l, axis=1, keepdims=True)
    inside = np.linalg.norm(p, axis=1) < 0.45
    outside = np.linalg.norm(p, axis=1) > 0.55
    got = img[on][:, 0].astype(int)
    assert np.abs(got[inside] - np.round(255 * np.clip(l[inside] @ n_world, 0, 1))).max() <= 3
    assert np.abs(got[outside] - np.round(255 * l[outside, 2])).max() <= 1
    # unlit, the colours are untouched: a normal map carries no colour
    img = renderer.render(dm.Scene(surf, layers=[layer], camera=cam, lighting=False, surface_color="white"))
    assert np.all(img[on][:, :3] == 255)


def test_quad_baseline_equals_decals_on_a_plane_and_is_clipped_on_a_sphere(renderer):
    plane = shapes.plane(n=17)
    cam = dm.Camera(position=(0.3, -0.4, 3), target=(0, 0, 0), up=(0, 1, 0))
    kw = dict(centers=np.array([[0.0, 0.0, 0.0], [0.5, 0.3, 0.0]]), radius=0.3, orient=(1.0, 0.3, 0.0))
    m = dm.DecalMap(["checkerboard"], size=64)
    a = renderer.render(dm.Scene(plane, layers=[dm.DecalLayer(m, **kw)], camera=cam, lighting=False))
    b = renderer.render(dm.Scene(plane, layers=[dm.DecalLayer(m, method="quads", **kw)], camera=cam, lighting=False))
    g = renderer.read_gbuffer()
    d = np.min([np.linalg.norm(g["position"] - c, axis=-1) for c in kw["centers"]], axis=0)
    inside = (g["face"] >= 0) & (d < 0.95 * 0.3)
    corners = (g["face"] >= 0) & (d > 1.05 * 0.3) & (d < 1.3 * 0.3)  # inside a quad, outside its sphere
    diff = np.abs(a.astype(int) - b.astype(int)).max(-1)
    # planar mapping either way; hardware and explicit mip selection differ at the checker edges
    assert (diff[inside] <= 24).mean() > 0.97
    assert (diff[corners] > 8).mean() > 0.3  # the quads' corners reach beyond the decals' discs
    # in a bowl the walls rise into the tangent quad and cut it; the decal follows the wall
    bowl = shapes.paraboloid(6.0, 6.0, size=1.4, n=81)
    cam = dm.Camera(position=(0, 0, 3), target=(0, 0, 0), up=(0, 1, 0))
    solid = dm.DecalMap([np.ones((8, 8, 4), np.float32)], size=8)
    count = {}
    for method in ("direct", "quads"):
        layer = dm.DecalLayer(solid, method=method, tint="red", centers=np.zeros((1, 3)), radius=0.5)
        img = renderer.render(
            dm.Scene(bowl, layers=[layer], camera=cam, lighting=False, surface_color="black", background="black")
        )
        count[method] = int(np.sum((img[..., 0] > 128) & (img[..., 1] < 64)))
    assert count["quads"] < 0.8 * count["direct"], count
    with pytest.raises(dm.DecalmapsError, match="quad_offset"):
        dm.DecalLayer("disc", method="quads", quad_offset=-1)


def test_changing_a_layer_takes_effect_on_the_next_frame(renderer):
    surf = shapes.plane(n=9)
    cam = dm.Camera(position=(0, 0, 3), target=(0, 0, 0), up=(0, 1, 0))
    layer = dm.DecalLayer("disc", centers=np.zeros((1, 3)), radius=0.2, tint="red")
    scene = dm.Scene(surf, layers=[layer], camera=cam, lighting=False, surface_color="white")
    small = np.sum(renderer.render(scene)[..., 1] < 100)
    layer.radius = 0.4
    large = np.sum(renderer.render(scene)[..., 1] < 100)
    assert large > 3 * small
    layer.tint = "blue"
    img = renderer.render(scene)
    blue = np.sum((img[..., 2] > 200) & (img[..., 0] < 60))
    assert abs(blue - large) < 0.03 * large  # the same disc, now blue (anti-aliased rims aside)
