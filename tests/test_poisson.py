"""The fast Poisson-disk paths against their definitions: the peeled sample elimination against
the greedy order it must reproduce, the spatial hash's runs and radix sort against numpy, the
guided face draw against searchsorted, and the sets' properties (spacing, count, no large
holes) on random meshes. Small sizes: the whole file runs in seconds once compiled."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

import decalmaps as dm
from decalmaps.core import shapes
from decalmaps.decals import placement, poisson, spatial_hash
from test_fast_paths import careful_elimination


def _random_mesh(seed, kind):
    """A bumpy closed sphere, or a jittered height field whose triangles differ in size."""
    rng = np.random.default_rng(seed)
    if kind == "sphere":
        return shapes.bumpy_sphere(subdivisions=4, n_bumps=12, height=0.15, seed=int(rng.integers(1000)))[0]
    n = 40
    u, v = np.meshgrid(np.linspace(-1, 1, n), np.linspace(-1, 1, n), indexing="ij")
    inner = (np.abs(u) < 1) & (np.abs(v) < 1)
    u = u + inner * rng.uniform(-0.4, 0.4, u.shape) * (2 / (n - 1))
    v = v + inner * rng.uniform(-0.4, 0.4, v.shape) * (2 / (n - 1))
    w = 0.3 * np.sin(rng.uniform(1, 4) * u + rng.uniform(0, 6)) * np.cos(rng.uniform(1, 4) * v)
    s = shapes.plane(size=2.0, n=n)
    return dm.Surface(np.column_stack([u.ravel(), v.ravel(), w.ravel()]), s.faces)


def _nearest(points):
    return cKDTree(points).query(points, k=2)[0][:, 1]


def _largest_gap(surface, points, seed):
    probe = placement.uniform(surface, 30000, seed=seed + 7).points
    return cKDTree(points).query(probe)[0].max()


@pytest.mark.parametrize("shape", [(1.0, 1.0, 0.03), (1.0, 0.4, 0.2)])
def test_peeled_elimination_is_the_greedy_order(seed, shape):
    # a thin plate (a surface's case) and a slab (many isolated pairs: exact ties)
    rng = np.random.default_rng(seed)
    pts = rng.random((1600, 3)) * shape
    n_keep = int(rng.integers(200, 600))
    r = poisson.r_max_2d(shape[0] * shape[1], n_keep)
    said = []
    fast = poisson.eliminate(pts, n_keep, r, progress=said.append)
    np.testing.assert_array_equal(fast, careful_elimination(pts, n_keep, r, prefer=fast))
    # the cell-order stage did the bulk of the work (else this test would not test it)
    peeled, total = (int(x) for x in said[1].split()[:3:2])
    assert total == len(pts) - n_keep and peeled > 0.5 * total, said
    # each stage alone gives the same set: the heap alone, one threshold, the default
    for levels in (0, 1):
        heap = poisson.eliminate(pts, n_keep, r, levels=levels)
        np.testing.assert_array_equal(heap, careful_elimination(pts, n_keep, r, prefer=heap))
    assert len(fast) == n_keep and np.all(np.diff(fast) > 0)


def test_radix_sort_and_column_runs_equal_the_definitions(seed):
    rng = np.random.default_rng(seed)
    for hi in (1, 5, 2**20, 2**62):
        keys = rng.integers(0, hi, int(rng.integers(0, 3000)))
        np.testing.assert_array_equal(spatial_hash._stable_argsort(keys), np.argsort(keys, kind="stable"))
    pts = rng.normal(size=(3000, 3)) * [1.0, 0.3, 2.0]
    cell = 0.25
    ix, span, order, ukeys, starts = spatial_hash.grid(pts, cell)
    runs = spatial_hash.column_ranges(span, ukeys, starts)
    cell_of = np.empty(len(pts), np.int64)
    cell_of[order] = np.repeat(np.arange(len(ukeys)), np.diff(starts))
    for c in rng.choice(len(ukeys), 40, replace=False):
        t = starts[c]
        got = np.sort(np.concatenate([order[lo:hi] for lo, hi in runs[c]]))
        # every point whose cell is one of the 27 around cell c, and no other
        near = np.all(np.abs(ix - ix[order[t]]) <= 1, axis=1)
        np.testing.assert_array_equal(got, np.flatnonzero(near))
        # hence every point closer than a cell
        close = np.linalg.norm(pts - pts[order[t]], axis=1) < cell
        assert set(np.flatnonzero(close)) <= set(got)


def test_guided_face_draw_equals_searchsorted(seed):
    rng = np.random.default_rng(seed)
    for _ in range(10):
        n = int(rng.integers(1, 4000))
        areas = rng.random(n) ** rng.uniform(0, 40)  # from even to very skewed
        areas[rng.random(n) < 0.1] = 0.0  # degenerate faces are never drawn ...
        areas[0] += 1e-3  # ... but one face has area
        cdf = np.cumsum(areas)
        u = np.concatenate([[0.0, 0.5, np.nextafter(1.0, 0.0)], rng.random(int(rng.choice([50, 30_000])))])
        want = np.minimum(np.searchsorted(cdf, u * cdf[-1], side="right"), n - 1)
        np.testing.assert_array_equal(placement._draw_faces(cdf, u), want)


@pytest.mark.parametrize("kind", ["sphere", "field"])
def test_poisson_by_count_on_random_meshes(seed, kind):
    s = _random_mesh(seed, kind)
    n = 3000
    p = placement.poisson(s, count=n, seed=seed, progress=False)
    assert len(p) == n and len(np.unique(p.points, axis=0)) == n
    # the points are on their triangles
    np.testing.assert_allclose(p.points, np.einsum("nk,nkd->nd", p.bary, s.vertices[s.faces[p.faces]]), atol=1e-12)
    r = poisson.r_max_2d(s.area, n)
    u = placement.uniform(s, n, seed=seed)
    # blue noise: spacing near the densest packing's (measured 0.62-0.63), uniform's far below
    assert _nearest(p.points).min() > 0.58 * 2 * r
    assert _nearest(u.points).min() < 0.15 * 2 * r
    # no large holes: the biggest empty disc about 2 r_max (measured 1.8-2.3), uniform's 3.0-4.1
    gap = _largest_gap(s, p.points, seed)
    assert gap < 2.5 * r and gap < 0.85 * _largest_gap(s, u.points, seed)
    np.testing.assert_array_equal(placement.poisson(s, count=n, seed=seed, progress=False).points, p.points)
    assert not np.array_equal(placement.poisson(s, count=n, seed=seed + 1, progress=False).points, p.points)


@pytest.mark.parametrize("kind", ["sphere", "field"])
def test_poisson_by_radius_on_random_meshes(seed, kind):
    s = _random_mesh(seed, kind)
    r = float(np.sqrt(s.area / 4000))
    p = placement.poisson(s, radius=r, seed=seed, progress=False)
    assert _nearest(p.points).min() >= r  # by construction
    assert _largest_gap(s, p.points, seed) < 2 * r  # close to maximal (measured 1.2-1.5 r)
    # the count is what the radius allows: below random sequential packing's saturation (0.547
    # of the hexagonal packing's count), which 4 candidates per disc nearly reach (measured 0.47-0.48)
    hexagonal = s.area / (2 * np.sqrt(3) * (r / 2) ** 2)
    assert 0.43 * hexagonal < len(p) < 0.547 * hexagonal


def test_poisson_reports_its_stages(capsys):
    s = shapes.icosphere(subdivisions=3)
    placement.poisson(s, count=500, seed=1, progress=True)
    out = capsys.readouterr().out
    lines = [line.split(" (")[0] for line in out.splitlines()]
    assert lines[:2] == ["decalmaps: poisson: 2000 candidates", "decalmaps: poisson: weights of 2000 candidates"]
    assert lines[2].endswith("of 1500 removals in cell order") and lines[3] == "decalmaps: poisson: kept 500", out
    placement.poisson(s, count=500, seed=1, progress=False)
    assert capsys.readouterr().out == ""
