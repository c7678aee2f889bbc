import numpy as np
import pytest

import decalmaps as dm
from decalmaps import placement, shapes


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
