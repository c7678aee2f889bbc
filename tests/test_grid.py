"""ReservoirGrid and its skin on the CPU: closed across faults (divergence theorem), fault-wall
area against the throw, cell order, undefined values, cut-aways and vertical exaggeration."""

import numpy as np
import pytest

from decalmaps.core.errors import DecalmapsError
from decalmaps.core.grid import ReservoirGrid
from grid_helpers import (
    area_vector,
    cells_volume,
    eclipse_arrays,
    faulted_corners,
    inside_cells,
    random_columns,
    ray_crossings,
    signed_volume,
    total_area,
    wall_area_analytic,
)


def closure(tris):
    """|sum of area vectors| / total area: 0 for a closed surface."""
    return float(np.linalg.norm(area_vector(tris)) / total_area(tris))


@pytest.mark.parametrize("case", ["small throw", "throw past the whole thickness", "scissor"])
def test_fault_wall_area_equals_the_throws(case, seed):
    rng = np.random.default_rng(seed)
    nz, dz, ny, dy = 3, 10.0, 4, 80.0
    T = nz * dz
    throw = {
        "small throw": (rng.uniform(1, 0.8 * T),) * 2,
        "throw past the whole thickness": (rng.uniform(1.1 * T, 3 * T),) * 2,
        "scissor": (-rng.uniform(1, 2 * T), rng.uniform(1, 2 * T)),
    }[case]
    z_scale = rng.uniform(1, 5)
    corners = faulted_corners(ny=ny, nz=nz, dz=dz, dy=dy, throw=throw)
    grid = ReservoirGrid(corners, np.ones(corners.shape[:3], bool))
    skin = grid.skin(z_scale=z_scale)
    want = wall_area_analytic(ny * dy, throw, T, z_scale)
    assert skin.wall_area() == pytest.approx(want, rel=1e-9), (throw, seed)
    # the same from the geometry alone: every triangle in the fault plane x = 300 is wall
    t = skin.triangles
    on_plane = np.all(np.abs(t[..., 0] - 300.0) < 1e-9, axis=1)
    assert total_area(t[on_plane]) == pytest.approx(want, rel=1e-9)
    assert closure(t) < 1e-12
    shown = grid.active
    assert signed_volume(t) == pytest.approx(cells_volume(corners, shown, z_scale), rel=1e-12)


def test_skin_closed_when_every_pillar_face_is_faulted(seed):
    """Random layer depths per column and pillar, random inactive cells, random cut-aways: the
    skin always encloses exactly the shown cells (and would not without its fault walls)."""
    rng = np.random.default_rng(seed)
    for _ in range(4):
        corners = random_columns(rng)
        active = rng.random(corners.shape[:3]) > 0.25
        grid = ReservoirGrid(corners, active)
        sel = {}
        if rng.random() < 0.5:
            sel = {"k_range": (1, int(rng.integers(1, 5))), "cut": bool(rng.random() < 0.5), "i_range": (2, 4)}
        try:
            shown = grid.select(**sel)
        except DecalmapsError:
            continue
        skin = grid.skin(z_scale=2.0, **sel)
        vol = cells_volume(corners, shown, 2.0)
        assert closure(skin.triangles) < 1e-10, seed
        assert signed_volume(skin.triangles) == pytest.approx(vol, rel=1e-9), seed
        assert skin.fault.any()
        walls_off = skin.triangles[~skin.fault]
        assert closure(walls_off) > 1e-4  # the check can fail: without the walls the skin leaks


@pytest.mark.parametrize("kind", ["faulted, inactive cells", "every pillar face faulted"])
def test_skin_encloses_exactly_the_shown_cells(kind, seed):
    """A point is inside the skin (odd ray crossings) exactly when it is inside a shown cell:
    no gap, no overlap, in any plane (the divergence checks above are blind to gaps within a
    face's plane)."""
    rng = np.random.default_rng(seed)
    if kind.startswith("faulted"):
        dx, dy = 100.0, 80.0
        # throws of at least a third of the thickness: walls large enough that some of the
        # random rays meet them (the check below that the test can fail needs one)
        throw = rng.choice([-1.0, 1.0], 2) * rng.uniform(10, 40, 2)
        corners = faulted_corners(6, 4, 3, dx=dx, dy=dy, throw=tuple(throw))
    else:
        dx, dy = 50.0, 40.0
        corners = random_columns(rng, dx=dx, dy=dy)
    grid = ReservoirGrid(corners, rng.random(corners.shape[:3]) > 0.3)
    sel = {"k_range": (1, 2), "cut": True} if rng.random() < 0.3 else {}
    shown = grid.select(**sel)
    skin = grid.skin(**sel)
    lo, hi = skin.triangles.reshape(-1, 3).min(axis=0), skin.triangles.reshape(-1, 3).max(axis=0)
    points = rng.uniform(lo - 5, hi + 5, (400, 3))
    direction = rng.normal(size=3)
    want = inside_cells(points, corners, shown, dx, dy)
    assert 20 < want.sum() < 380  # enough points on both sides to judge
    got = ray_crossings(points, direction, skin.triangles) % 2 == 1
    assert np.array_equal(got, want), f"{int((got != want).sum())} points misjudged (seed {seed})"
    # the test can fail: without the walls some point is misjudged (more points and rays here,
    # as a wall may be small or hidden behind inactive cells)
    more = rng.uniform(lo - 5, hi + 5, (3000, 3))
    inside = inside_cells(more, corners, shown, dx, dy)
    walls_off = skin.triangles[~skin.fault]
    assert any(
        not np.array_equal(ray_crossings(more, rng.normal(size=3), walls_off) % 2 == 1, inside) for _ in range(3)
    )


def test_every_face_points_out_of_its_cell(seed):
    rng = np.random.default_rng(seed)
    corners = faulted_corners(throw=tuple(rng.uniform(-40, 40, 2)))  # convex cells: the centre is inside
    grid = ReservoirGrid(corners, np.ones(corners.shape[:3], bool))
    skin = grid.skin(z_scale=3.0)
    i, j, k = grid.cell_ijk(skin.cells)
    centre = grid.centres()[i, j, k] * [1, 1, -3.0]
    t = skin.triangles
    n = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
    assert np.all(np.sum(n * (t.mean(axis=1) - centre), axis=1) > 0)
    # and the surface's normals are the triangles' (flat per face)
    fn = skin.surface.normals[skin.surface.faces[:, 0]]
    assert np.allclose(fn, n / np.linalg.norm(n, axis=1, keepdims=True), atol=1e-9)


def test_cell_order_is_eclipse_i_fastest(seed):
    rng = np.random.default_rng(seed)
    nx, ny, nz = 4, 3, 2
    corners = faulted_corners(nx, ny, nz, fault_at=2, throw=(3.0, 3.0))
    coord, zcorn = eclipse_arrays(corners)
    actnum = (rng.random(nx * ny * nz) > 0.2).astype(int)
    actnum[0] = 1
    flat = np.arange(nx * ny * nz, dtype=float)  # each cell's value is its Eclipse index
    grid = ReservoirGrid.from_eclipse(
        coord, zcorn, actnum, (nx, ny, nz), properties={"ALL": flat, "ACT": flat[actnum > 0]}
    )
    assert np.allclose(grid.corners, corners)
    i, j, k = np.meshgrid(range(nx), range(ny), range(nz), indexing="ij")
    index = i + nx * (j + ny * k)
    act = grid.active
    assert np.array_equal(act, actnum.reshape(nz, ny, nx).transpose(2, 1, 0) > 0)
    assert np.array_equal(grid.values("ALL")[act], index[act])
    assert np.isnan(grid.values("ALL")[~act]).all()  # an inactive cell has no value
    assert np.array_equal(grid.cell_index(i, j, k), index)
    assert all(np.array_equal(a, b) for a, b in zip(grid.cell_ijk(index), (i, j, k)))
    assert np.array_equal(grid.values("ACT")[act], index[act]) and np.isnan(grid.values("ACT")[~act]).all()
    skin = grid.skin()
    s = skin.surface
    assert np.array_equal(s["ALL"].values, skin.cells)  # each face carries its own cell's value
    ii, jj, kk = grid.cell_ijk(skin.cells)
    assert np.array_equal(s["I"].values, ii + 1) and np.array_equal(s["K"].values, kk + 1)


def test_undefined_values_never_reach_the_data():
    corners = faulted_corners(3, 2, 2)
    active = np.ones((3, 2, 2), bool)
    poro = np.ma.masked_array(np.full((3, 2, 2), 0.2), mask=np.zeros((3, 2, 2), bool))
    poro.mask[0, 0, 0] = True
    fill = np.full((3, 2, 2), 0.3)
    fill[1, 1, 1] = 1e33  # xtgeo's UNDEF
    codes = np.ones((3, 2, 2))
    holes = codes.copy()
    holes[2, 0, 0] = np.nan
    grid = ReservoirGrid(
        corners,
        active,
        properties={"PORO": poro, "NTG": fill, "ROCK": codes, "ZONE": holes},
        discrete={"ROCK", "ZONE"},
    )
    assert np.isnan(grid.values("PORO")[0, 0, 0]) and np.isnan(grid.values("NTG")[1, 1, 1])
    assert np.nanmax(grid.values("NTG")) == 0.3
    s = grid.skin().surface
    assert s["ROCK"].kind == "categorical"  # codes everywhere: categories
    # a code missing: the category's undefined entry (code -1), not -999 and not a float
    zone = s["ZONE"]
    assert zone.kind == "categorical" and zone.undefined.any() and set(zone.codes) == {1}
    assert np.array_equal(zone.undefined, grid.skin().cell_values(np.isnan(holes)))


def test_cut_away_and_ranges():
    corners = faulted_corners(6, 4, 3)
    grid = ReservoirGrid(corners, np.ones((6, 4, 3), bool), properties={"P": np.zeros((6, 4, 3))})
    top = grid.skin(k_range=(1, 1))
    assert set(top.surface["K"].values) == {1.0}
    cut = grid.skin(i_range=(4, 6), j_range=(1, 2), cut=True)
    i, j, _ = grid.cell_ijk(cut.cells)
    assert not np.any((i >= 3) & (j <= 1))
    assert signed_volume(cut.triangles) == pytest.approx(
        cells_volume(corners, grid.select(i_range=(4, 6), j_range=(1, 2), cut=True))
    )
    box = grid.skin(box=((0, 0, 0), (250, 400, 2000)))
    assert set(grid.cell_ijk(box.cells)[0]) == {0, 1, 2}  # centres at x = 50, 150, 250
    for bad, field in (({"i_range": (0, 2)}, "i_range"), ({"k_range": (3, 2)}, "k_range"), ({"cut": True}, "cut")):
        with pytest.raises(DecalmapsError, match=field):
            grid.skin(**bad)
    with pytest.raises(DecalmapsError, match="no active cell"):
        grid.skin(box=((1e6, 0, 0), (2e6, 1, 1)))


def test_vertical_exaggeration_scales_depth_only(seed):
    rng = np.random.default_rng(seed)
    corners = random_columns(rng)
    grid = ReservoirGrid(corners, np.ones(corners.shape[:3], bool))
    a, b = grid.skin(), grid.skin(z_scale=4.0)
    assert np.allclose(b.triangles[..., :2], a.triangles[..., :2])
    assert np.allclose(b.triangles[..., 2], 4.0 * a.triangles[..., 2])
    assert np.all(a.triangles[..., 2] < 0)  # z up: depth below zero
    with pytest.raises(DecalmapsError, match="z_scale"):
        grid.skin(z_scale=0)


def test_steps_and_bad_shapes():
    corners = faulted_corners(3, 2, 1)
    act = np.ones((3, 2, 1), bool)
    grid = ReservoirGrid(corners, act, steps={"SWAT": [np.full(6, 0.1 * t) for t in range(3)]}, step_labels="abc")
    skin = grid.skin(step=2)
    assert np.allclose(skin.surface["SWAT"].values, 0.2)
    assert skin.step_data()["SWAT"].shape == (3, skin.n_faces)
    with pytest.raises(DecalmapsError, match="step 3 outside 0..2"):
        grid.skin(step=3)
    with pytest.raises(DecalmapsError, match="property P has shape"):
        ReservoirGrid(corners, act, properties={"P": np.zeros(5)})
    with pytest.raises(DecalmapsError, match="no property 'Q'"):
        grid.values("Q")


@pytest.mark.parametrize(
    "selection", [{}, {"k_range": (1, 4), "i_range": (40, 139), "cut": True}], ids=["whole", "cut away"]
)
def test_brugge_skin_every_line_crosses_it_evenly(need, selection, seed):
    """A closed surface is crossed an even number of times by every line; lines through points
    of the fault walls (where the old skin had its cracks), in random directions."""
    pytest.importorskip("xtgeo")
    from decalmaps.core.grid_io import read_grid

    egrid = need("reservoir/brugge/BRUGGE_0000.EGRID")
    skin = read_grid(egrid, restart=False).skin(z_scale=5.0, **selection)
    rng = np.random.default_rng(seed)
    walls = skin.triangles[skin.fault]
    pick = walls[rng.integers(len(walls), size=120)]
    # barycentric weights of at least 0.05: a line through a point on an edge of two wall
    # triangles is counted by both or neither (Moller-Trumbore's closed test), a test artefact
    w = 0.05 + 0.85 * rng.dirichlet((1, 1, 1), size=120)
    targets = np.einsum("nk,nkj->nj", w, pick)
    size = np.ptp(skin.triangles.reshape(-1, 3), axis=0).max()
    odd, odd_without = 0, 0
    for chunk in np.array_split(np.arange(120), 4):
        d = rng.normal(size=3)
        d /= np.linalg.norm(d)
        start = targets[chunk] - 2 * size * d
        odd += int((ray_crossings(start, d, skin.triangles) % 2).sum())
        odd_without += int((ray_crossings(start, d, skin.triangles[~skin.fault]) % 2).sum())
    assert odd == 0, f"{odd} of 120 lines cross the skin an odd number of times (seed {seed})"
    assert odd_without > 30  # the test can fail: without the walls most of these lines leak
