import numpy as np
import pytest

import decalmaps as dm
from decalmaps.core import shapes
from decalmaps.decals import placement, poisson


def test_uniform_is_area_weighted_and_seeded():
    s = shapes.plane(size=2, n=3)  # 8 triangles of equal area
    v = s.vertices.copy()
    v[v[:, 0] > 0.5, 0] = 3.0  # stretch the right column of triangles: 4x the area
    s = dm.Surface(v, s.faces)
    a = placement.uniform(s, 40000, seed=7)
    counts = np.bincount(a.faces, minlength=s.n_faces)
    expected = s.face_areas / s.area * 40000
    chi2 = np.sum((counts - expected) ** 2 / expected)
    assert chi2 < 30  # 7 degrees of freedom: p ~ 1e-4
    b = placement.uniform(s, 100, seed=7)
    c = placement.uniform(s, 100, seed=7)
    np.testing.assert_array_equal(b.points, c.points)
    tri = s.vertices[s.faces[a.faces]]
    np.testing.assert_allclose(np.einsum("nk,nkd->nd", a.bary, tri), a.points)
    assert np.all(a.bary >= 0)


def test_snap_to_nearest_surface_point(seed):
    rng = np.random.default_rng(seed)
    s = shapes.icosphere(subdivisions=4)
    pts = rng.normal(size=(300, 3))
    pts /= np.linalg.norm(pts, axis=1, keepdims=True)
    off = pts * rng.uniform(0.9, 1.1, (300, 1))
    samples, kept = placement.snap(s, off)
    assert len(kept) == 300
    # on the mesh: within the sag of the flat triangles
    assert np.all(np.abs(np.linalg.norm(samples.points, axis=1) - 1) < 5e-3)
    d = np.linalg.norm(samples.points - off, axis=1)
    assert np.all(d <= np.abs(np.linalg.norm(off, axis=1) - 1) + 5e-3)
    with pytest.raises(dm.DecalmapsError, match="farther than max_distance"):
        placement.snap(s, off * 3, max_distance=0.5)
    with pytest.warns(UserWarning, match="dropped 1 points"):
        _, kept = placement.snap(s, np.array([[0, 0, 1.0], [0, 0, 5.0]]), max_distance=0.5, on_far="drop")
    assert kept.tolist() == [0]
    with pytest.raises(dm.DecalmapsError, match="NaN"):
        placement.snap(s, [[np.nan, 0, 0]])


def test_decal_set_samples_attributes():
    s = shapes.plane(size=2, n=5)
    x = s.vertices[:, 0]
    s = s.with_data(point_data={"x": x, "cat": (x > 0).astype(int)}, cell_data={"f": np.arange(s.n_faces, dtype=float)})
    smp = placement.uniform(s, 500, seed=1)
    ds = placement.decal_set(s, smp, radius=0.1)
    np.testing.assert_allclose(ds.data["x"], smp.points[:, 0], atol=1e-12)
    np.testing.assert_array_equal(ds.data["f"], smp.faces.astype(float))
    assert set(np.unique(ds.data["cat"])) <= {0, 1}
    np.testing.assert_allclose(ds.normal, np.tile([0, 0, 1.0], (500, 1)))
    assert len(ds) == 500 and ds.sorted().order.tolist() == sorted(ds.order.tolist())


def _min_dist(points):
    from scipy.spatial import cKDTree

    d, _ = cKDTree(points).query(points, k=2)
    return d[:, 1].min()


def _largest_gap(surface, points, seed=0):
    """Largest distance from a surface point to its nearest sample (the biggest empty disc)."""
    from scipy.spatial import cKDTree

    probe = placement.uniform(surface, 20000, seed=seed + 99).points
    return cKDTree(points).query(probe)[0].max()


def test_poisson_by_count_is_blue_noise(seed):
    s = shapes.icosphere(subdivisions=5)
    p = placement.poisson(s, count=3000, seed=seed)
    u = placement.uniform(s, 3000, seed=seed)
    assert len(p) == 3000
    r = poisson.r_max_2d(s.area, 3000)
    # minimum distance against the densest packing (2 r_max): sample elimination reaches > 0.55
    assert _min_dist(p.points) / (2 * r) > 0.55
    assert _min_dist(u.points) / (2 * r) < 0.1
    # no big holes: the largest empty disc is ~2 r_max (measured 2.0-2.1), against ~3.2 r_max uniform
    gap_p, gap_u = _largest_gap(s, p.points), _largest_gap(s, u.points)
    assert gap_p < 2.4 * r and gap_p < 0.8 * gap_u  # uniform's gap ranges 2.9-3.4 r_max over seeds
    q = placement.poisson(s, count=3000, seed=seed)
    np.testing.assert_array_equal(p.points, q.points)  # deterministic by seed


def test_poisson_by_radius_keeps_every_pair_apart(seed):
    s = shapes.icosphere(subdivisions=4)
    p = placement.poisson(s, radius=0.08, seed=seed)
    assert _min_dist(p.points) >= 0.08
    # close to maximal: no point of the surface is farther than ~2 radii from a sample
    assert _largest_gap(s, p.points) < 0.16
    with pytest.raises(dm.DecalmapsError, match="radius must be > 0"):
        placement.poisson(s, radius=0.0)
    with pytest.raises(dm.DecalmapsError, match="exactly one"):
        placement.poisson(s)


def test_importance_density_follows_the_field(seed):
    s = shapes.plane(size=2.0, n=41)
    x = s.vertices[:, 0]
    r_lo, r_hi = 0.025, 0.05  # dense at x = -1, sparse at x = +1
    p = placement.importance(s, x, radius_range=(r_lo, r_hi), seed=seed)
    assert _min_dist(p.points) >= r_lo * 0.999  # min(r_i, r_j) conflict rule
    left = np.sum(p.points[:, 0] < -0.6)
    right = np.sum(p.points[:, 0] > 0.6)
    # density ~ 1 / r^2: r at the strip centres (x = -0.8, 0.8)
    r_left = r_lo + (r_hi - r_lo) * 0.1
    r_right = r_lo + (r_hi - r_lo) * 0.9
    expected = (r_right / r_left) ** 2
    assert abs(left / right / expected - 1) < 0.2, (left, right, expected)
    q = placement.importance(s.with_data(point_data={"x": x}), "x", radius_range=(r_lo, r_hi), count=800, seed=seed)
    assert abs(len(q) - 800) <= 24  # within 3%: the closest of at most five passes (1% stops them)
    with pytest.raises(dm.DecalmapsError, match="NaN"):
        placement.importance(s, np.where(x > 0, np.nan, x), radius_range=(r_lo, r_hi))
    with pytest.raises(dm.DecalmapsError, match="radius_range"):
        placement.importance(s, x, radius_range=(0.0, 0.1))


def test_face_centres_per_triangle_and_per_quad():
    v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0, 0], [2, 1, 0]], float)
    s = dm.Surface(v, [[0, 1, 2, 3], [1, 4, 5, 2]], cell_data={"rock": [4, 9]})
    tri = placement.face_centers(s)
    assert len(tri) == 4
    ds = placement.decal_set(s, tri)
    assert ds.data["rock"].tolist() == [4, 4, 9, 9]
    quad = placement.face_centers(s, per="face")
    np.testing.assert_allclose(quad.points, [[0.5, 0.5, 0], [1.5, 0.5, 0]])


def test_geographic_round_trip(seed):
    rng = np.random.default_rng(seed)
    lat, lon = rng.uniform(-89.9, 89.9, 500), rng.uniform(-179.9, 179.9, 500)
    p = placement.latlon_to_xyz(lat, lon, radius=6.0)
    la, lo = placement.xyz_to_latlon(p)
    np.testing.assert_allclose(la, lat, atol=1e-9)
    np.testing.assert_allclose(lo, lon, atol=1e-9)
    np.testing.assert_allclose(placement.latlon_to_xyz(0, 0), [1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(placement.latlon_to_xyz(0, 90), [0, 1, 0], atol=1e-15)
    np.testing.assert_allclose(placement.latlon_to_xyz(90, 0), [0, 0, 1], atol=1e-15)
    globe = shapes.icosphere(radius=6.0, subdivisions=5)
    smp, kept = placement.geographic(globe, lat, lon, max_distance=0.05)
    la2, lo2 = placement.xyz_to_latlon(smp.points)
    assert np.abs(la2 - lat[kept]).max() < 0.05 and len(kept) == 500
    with pytest.raises(dm.DecalmapsError, match="latitude out of range"):
        placement.latlon_to_xyz([91.0], [0.0])


def test_layer_placement_options():
    s = shapes.icosphere(subdivisions=3, point_data=None)
    s = s.with_data(point_data={"h": s.vertices[:, 2]})
    assert len(dm.DecalLayer("disc", centers="poisson", n_decals=200).describe(s).decals) == 200
    assert len(dm.DecalLayer("disc", centers="faces").describe(s).decals) == s.n_faces
    d = dm.DecalLayer("disc", centers="importance", importance="h", spacing=(0.1, 0.3)).describe(s).decals
    assert len(d) == len(placement.importance(s, "h", radius_range=(0.1, 0.3), seed=0))  # the same dispatch
    assert len(d) == 249  # seed 0: the count the radius field gives
    globe = shapes.icosphere(radius=2.0, subdivisions=4)
    d = dm.DecalLayer("disc", centers={"lat": [0.0, 45.0], "lon": [90.0, -30.0]}).describe(globe).decals
    np.testing.assert_allclose(dm.placement.xyz_to_latlon(d.center)[0], [0, 45], atol=0.1)
    a = dm.placement.importance(s, "h", radius_range=(0.1, 0.3), seed=4)
    b = dm.placement.importance(s, "h", radius_range=(0.1, 0.3), seed=4)
    np.testing.assert_array_equal(a.points, b.points)  # deterministic by seed
    with pytest.raises(dm.DecalmapsError, match="needs importance"):
        dm.DecalLayer("disc", centers="importance").describe(s)
    with pytest.raises(dm.DecalmapsError, match="centers must be"):
        dm.DecalLayer("disc", centers="hexagonal").describe(s)


def test_snap_skips_isolated_vertices():
    s = shapes.icosphere(subdivisions=2)
    v = np.vstack([s.vertices, [[0.0, 0.0, 1.01]]])  # an unused vertex nearest to the point, as scans have
    t = dm.Surface(v, s.faces)
    samples, _ = placement.snap(t, np.array([[0.0, 0.0, 1.02]]))
    assert samples.faces[0] >= 0 and np.linalg.norm(samples.points[0]) == pytest.approx(1.0, abs=0.02)
