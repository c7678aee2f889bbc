"""Drogon (Equinor's synthetic field): wells with logs through the grid, horizons, a fault face,
the outline, and the property and zone filters, against what xtgeo says of the same files."""

import numpy as np
import pytest

from decalmaps.core.errors import DecalmapsError
from grid_helpers import area_vector, cells_volume, ray_crossings, signed_volume, total_area

xtgeo = pytest.importorskip("xtgeo")

D = "reservoir/drogon/"
GRID = D + "simgrid_with_region_zone_attr.roff"
WELLS = [D + f"55_33-{n}.rmswell" for n in ("1", "A-1", "A-2", "A-3")]
TOPS = [D + f for f in ("01_topvolantis.gri", "02_toptherys.gri", "03_topvolon.gri", "04_basevolantis.gri")]


@pytest.fixture(scope="module")
def grid(need):
    from decalmaps.core.grid_io import read_grid

    return read_grid(need(GRID))


@pytest.fixture(scope="module")
def xgrid(need):
    return xtgeo.grid_from_file(str(need(GRID)))


def _xwell(path):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return xtgeo.well_from_file(str(path), mdlogname="MDepth")


def test_well_reader_keeps_logs_codes_and_undefined(need):
    from decalmaps.core.well_io import log_at, read_well

    path = need(WELLS[1])
    w = read_well(path)
    df = _xwell(path).get_dataframe()
    assert w.name == "55_33-A-1" and w.n_samples == len(df)
    assert np.array_equal(w.md, df["MDepth"].to_numpy())
    assert np.array_equal(w.tvd, df["Z_TVDSS"].to_numpy()) and w.tvd[0] == -49.0  # TVD down, RKB above
    assert w.codes["Zone"] == {0: "Above", 1: "Valysar", 2: "Therys", 3: "Volon", 4: "Below"}
    assert w.codes["Facies"][1] == "Channel" and "PHIT" not in w.codes
    phit = w.log("PHIT")
    assert np.isnan(phit[0]) and np.nanmax(phit) < 1  # -999 is undefined, not a porosity
    assert np.array_equal(np.isnan(phit), df["PHIT"].isna().to_numpy())
    # between samples: linear for a continuous log, the nearer sample's code for a discrete one
    i = int(np.flatnonzero(np.isfinite(phit))[10])
    mid = 0.5 * (w.md[i] + w.md[i + 1])
    assert log_at(w, "PHIT", [mid])[0] == pytest.approx(0.5 * (phit[i] + phit[i + 1]))
    z = w.log("Zone")
    j = int(np.flatnonzero(np.diff(z) != 0)[0])
    near = w.md[j] + 0.25 * (w.md[j + 1] - w.md[j])
    assert log_at(w, "Zone", [near])[0] == z[j]
    with pytest.raises(DecalmapsError, match="no log 'PORO'.*PHIT"):
        w.log("PORO")


@pytest.mark.parametrize("well", WELLS, ids=lambda p: p.split("/")[-1])
def test_well_cells_are_xtgeos(need, grid, xgrid, well):
    """The cells each well passes through, in order, equal xtgeo's ray tracer's (its
    get_cell_intersections), and the entry and exit MDs agree to 0.2 m (xtgeo takes cell faces
    as planes, we as bilinear patches; Drogon's cells are 1.5 to 2 m thick)."""
    from decalmaps.core.well_io import read_well, well_cells

    path = need(well)
    cells = well_cells(grid, read_well(path))
    ref = _xwell(path).get_cell_intersections(xgrid, active_only=True)
    assert len(ref) > 15
    got = np.column_stack([cells["I"], cells["J"], cells["K"]])
    assert np.array_equal(got, ref[["I", "J", "K"]].to_numpy())
    assert np.abs(cells["md_in"] - ref["ENTRY_MD"].to_numpy()).max() < 0.2
    assert np.abs(cells["md_out"] - ref["EXIT_MD"].to_numpy()).max() < 0.2
    assert np.array_equal(cells["cell"], grid.cell_index(got[:, 0] - 1, got[:, 1] - 1, got[:, 2] - 1))


def test_tube_passes_through_the_listed_cells(need, grid, xgrid):
    """Points on the tube's axis (its ring centres) at each traversal's middle MD, mapped back
    from world to file coordinates, lie in the listed cell by xtgeo's own point location."""
    from decalmaps.core.surface_io import from_world
    from decalmaps.core.well_io import read_well, well_cells
    from decalmaps.scene.subsurface import well_tube

    z_scale, sides = 5.0, 12
    w = read_well(need(WELLS[2]))
    cells = well_cells(grid, w)
    tube = well_tube(w, log="PHIT", z_scale=z_scale, radius=20.0, sides=sides)
    n_rings = (tube.n_vertices - 2) // sides  # two cap centres at the end
    ring = tube.vertices[: n_rings * sides].reshape(n_rings, sides, 3).mean(axis=1)
    md = tube["md"].values[: n_rings * sides : sides].astype(np.float64)
    inside = (cells["md_in"] >= md[0]) & (cells["md_out"] <= md[-1])
    assert inside.sum() > 15
    mid = 0.5 * (cells["md_in"] + cells["md_out"])[inside]
    axis = np.column_stack([np.interp(mid, md, ring[:, a]) for a in range(3)])
    pts = from_world(axis, z_scale=z_scale)
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ijk = xgrid.get_ijk_from_points(xtgeo.Points(pts), dataframe=False, includepoints=False)
    assert np.array_equal(np.array(ijk), np.column_stack([cells[k][inside] for k in "IJK"]))


@pytest.mark.parametrize("log", ["KLOGH", "PHIT", "Zone"])
def test_tube_colour_follows_the_log_along_md(need, log, seed):
    """At random MDs of the logged interval, the tube's colour (the colour-map layer's numpy
    twin at a point of the tube's wall) is the colour of the log's value there: linear between
    samples for PHIT, on the log scale for KLOGH (geometric between samples), the nearer
    sample's code name's palette colour for Zone."""
    from decalmaps.core.colors import apply_lut
    from decalmaps.core.well_io import log_at, read_well
    from decalmaps.scene.subsurface import well_parts

    rng = np.random.default_rng(seed)
    w = read_well(need(WELLS[1]))
    norm = "log" if log == "KLOGH" else "linear"
    parts = well_parts(w, log=log, norm=norm, z_scale=5.0, radius=20.0, sides=12, top=1500.0)
    tube = parts[-1]
    surf, layer = tube.surface, tube.layers[0]
    desc = layer.describe(surf)
    sides = 12
    n_rings = (surf.n_vertices - 2) // sides  # the two cap centres come last
    md_ring = surf["md"].values[: n_rings * sides : sides].astype(np.float64)
    # each ring is a log sample: which one, by its (float32) MD
    sample = np.abs(w.md[None, :] - md_ring[:, None]).argmin(axis=1)
    assert np.all(np.abs(w.md[sample] - md_ring) < 1e-3)
    r = rng.integers(0, n_rings - 1, 200)
    f = rng.uniform(0.02, 0.98, 200)
    # the wall triangle (a, b, b + sides) of ring r's first segment: from a (ring r) to
    # b + sides (ring r + 1) at fraction f
    face = r * sides
    bary = np.column_stack([1 - f, np.zeros(200), f])
    tri = surf.faces
    assert np.all(tri[face, 0] == r * sides) and np.all(tri[face, 2] == r * sides + sides + 1)
    got = desc.colors_at(tri, face, bary)
    s0, s1 = sample[r], sample[r + 1]
    v = w.log(log)
    md = (1 - f) * w.md[s0] + f * w.md[s1]
    if log == "Zone":  # the nearer sample's code, under the name the well file gives it
        code = np.where(f < 0.5, v[s0], v[s1]).astype(int)
        assert [surf["Zone"].label(c) for c in code] == [w.codes["Zone"][c] for c in code]
        want = desc.lut[code]
        ok = np.ones(200, bool)
    else:
        lo, hi = desc.clim
        if norm == "log":  # on the log scale: geometric between samples, over the log's range
            assert (lo, hi) == pytest.approx((np.nanmin(v[v > 0]), np.nanmax(v)))
            t = (1 - f) * np.log10(v[s0]) + f * np.log10(v[s1])
            lo, hi = np.log10(lo), np.log10(hi)
        else:
            t = log_at(w, log, md)
        ok = np.isfinite(t)
        want = apply_lut(np.nan_to_num((t - lo) / (hi - lo)), desc.lut)
    assert ok.sum() > 150
    assert np.abs(got[ok, :3] - want[ok, :3]).max() < 1e-4
    value = log_at(w, log, md)
    # it can fail: the colour a few metres off is another colour
    off = log_at(w, log, md + 3.0)
    assert np.nanmax(np.abs(off - value)) > 0


@pytest.mark.parametrize("top", TOPS, ids=lambda p: p.split("/")[-1])
def test_horizon_lies_at_the_gri_depths(need, top, seed):
    """Every vertex, mapped from world to file coordinates, is a node of the .gri at its depth;
    random points on the triangles are within the grid cell's bilinear twist of xtgeo's value
    at their x, y."""
    import warnings

    from decalmaps.core.surface_io import from_world, horizon_surface

    z_scale = 5.0
    path = need(top)
    surf = horizon_surface(path, z_scale=z_scale)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        rs = xtgeo.surface_from_file(str(path))
        xs, ys = rs.get_xy_values()
    nodes = np.column_stack([np.ravel(xs), np.ravel(ys), np.ma.filled(rs.values, np.nan).ravel()])
    nodes = nodes[np.isfinite(nodes).all(axis=1)]
    data = from_world(surf.vertices, z_scale=z_scale)
    assert len(data) == len(nodes)
    order = np.lexsort(data.T[::-1]), np.lexsort(nodes.T[::-1])
    assert np.allclose(data[order[0]], nodes[order[1]], rtol=0, atol=1e-3)  # float32 vertices of 6e6 m
    assert np.allclose(surf["depth"].values, data[:, 2], atol=1e-3)
    rng = np.random.default_rng(seed)
    face = rng.integers(0, surf.n_faces, 60)
    b = rng.dirichlet((1, 1, 1), 60)
    pts = np.einsum("nk,nkj->nj", b, data[surf.faces[face]])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ref = np.array([rs.get_value_from_xy((x, y)) for x, y in pts[:, :2]], np.float64)
    # xtgeo interpolates bilinearly in the grid cell: its four nodes' depth range bounds the
    # difference (the triangle holds three of them; all four lie within 1.5 node spacings)
    from scipy.spatial import cKDTree

    near = cKDTree(data[:, :2]).query_ball_point(pts[:, :2], r=1.5 * max(rs.xinc, rs.yinc))
    twist = np.array([np.ptp(data[idx, 2]) for idx in near])
    ok = np.isfinite(ref)
    assert ok.sum() > 50
    assert np.all(np.abs(pts[ok, 2] - ref[ok]) <= twist[ok] + 1e-3)


def test_fault_and_outline(need, tmp_path):
    from decalmaps.core.surface_io import drape, read_polygons, read_tsurf
    from decalmaps.scene.subsurface import fault_part, polygon_parts

    v, t, name = read_tsurf(need(D + "F5.ts"))
    text = need(D + "F5.ts").read_text()
    assert name == "F5" and len(v) == text.count("\nVRTX ") and len(t) == text.count("\nTRGL ")
    assert 1400 < v[:, 2].min() < v[:, 2].max() < 1900  # depths, down
    part = fault_part(need(D + "F5.ts"), z_scale=5.0, color="red")
    assert np.allclose(part.surface.vertices[:, 2], -5.0 * v[:, 2], rtol=1e-6)
    # an elevation file is turned into depths
    flipped = tmp_path / "up.ts"
    flipped.write_text(text.replace("ZPOSITIVE Depth", "ZPOSITIVE Elevation"))
    assert np.allclose(read_tsurf(flipped)[0][:, 2], -v[:, 2])
    lines = read_polygons(need(D + "drogon_boundary.pol"))
    assert len(lines) == 1 and lines[0].shape == (1437, 3) and np.all(lines[0][:, 2] == 0)
    top = need(TOPS[0])
    draped = drape(lines[0][:50], top)
    assert np.nanmin(draped[:, 2]) > 1500
    parts = polygon_parts(need(D + "drogon_boundary.pol"), z_scale=5.0, radius=15.0, horizon=top)
    assert parts and all(p.surface.vertices[:, 2].max() < -5 * 1500 for p in parts)
    bad = tmp_path / "bad.ts"
    bad.write_text("GOCAD TSurf 1\nVRTX 1 0 0 0\nTRGL 1 2 3\n")
    with pytest.raises(DecalmapsError, match="bad.ts: line 3"):
        read_tsurf(bad)


def test_where_is_parsed_not_evaluated():
    from decalmaps.core.filters import parse_where

    assert parse_where("PORO>0.2 and NTG >= .5 AND K != -1e2") == [
        ("PORO", ">", 0.2),
        ("NTG", ">=", 0.5),
        ("K", "!=", -100.0),
    ]
    for bad in ("__import__('os').system('true')", "PORO > 0.2 or NTG > 1", "PORO >", "0.2 < PORO", ""):
        with pytest.raises(DecalmapsError, match="where"):
            parse_where(bad)


def test_zones_by_name_and_where(need, grid):
    from decalmaps.core.surface_io import read_code_names

    names = read_code_names(need(GRID))
    assert names == {"Zone": {1: "Valysar", 2: "Therys", 3: "Volon"}}  # Region's names are empty
    zone = grid.values("Zone")
    sel = grid.select(zones=["valysar", "Volon"], code_names=names)
    assert np.array_equal(sel, grid.active & np.isin(zone, [1, 3]))
    assert np.array_equal(grid.select(regions="2,5"), grid.active & np.isin(grid.values("Region"), [2, 5]))
    attr = grid.values("MyAttr")
    with np.errstate(invalid="ignore"):
        want = grid.active & (attr > 0.0) & (attr <= 0.02) & (zone == 2)
    got = grid.select(where="MyAttr > 0 and MyAttr <= 0.02", zones=["Therys"], code_names=names)
    assert want.sum() > 1000 and np.array_equal(got, want)
    with pytest.raises(DecalmapsError, match="no Zone named 'Garn'.*Valysar \\(1\\)"):
        grid.select(zones=["Garn"], code_names=names)
    with pytest.raises(DecalmapsError, match="where: no property 'PORO'.*MyAttr"):
        grid.select(where="PORO > 0.2")


@pytest.mark.parametrize(
    "selection",
    [
        {"zones": ["Therys"]},
        {"where": "MyAttr > 0.005"},
        {"where": "MyAttr > 0", "zones": ["Valysar"], "k_range": (1, 8)},
    ],
    ids=["zone", "where", "both and a range"],
)
def test_filtered_skin_is_closed_and_holds_the_selected_cells(need, grid, selection, seed):
    """The skin of a filtered selection: its k faces are exactly the selected cells' top and
    bottom faces with no selected cell across; every face belongs to a selected cell; its volume
    is the cells' volume (closed, divergence theorem); lines through its fault walls cross it an
    even number of times, and without the walls they leak (the test can fail)."""
    from decalmaps.core.surface_io import read_code_names

    names = read_code_names(need(GRID))
    z_scale = 5.0
    shown = grid.select(code_names=names, **selection)
    skin = grid.skin(z_scale=z_scale, code_names=names, **selection)
    assert 100 < shown.sum() < grid.n_active
    faces_cells = np.unique(skin.cells)
    assert shown.ravel(order="F")[faces_cells].all()
    # k faces: a selected cell's top (bottom) is outer exactly when the cell above (below) is
    # not selected: the same cells, and the same area as those faces split as the skin splits them
    pad = np.pad(shown, ((0, 0), (0, 0), (1, 1)))
    want_cells, want_area = [], 0.0
    c = grid.corners * np.array([1.0, 1.0, -z_scale])
    for ids, dk in (((0, 1, 3, 2), -1), ((4, 5, 7, 6), 1)):
        i, j, k = np.nonzero(shown & ~pad[:, :, 1 + dk : 1 + dk + shown.shape[2]])
        q = c[i, j, k][:, list(ids)]
        area = total_area(q[:, [0, 1, 2]]) + total_area(q[:, [0, 2, 3]])
        want_area += area
        want_cells.append(grid.cell_index(i, j, k))
    rows = skin.axis == 2
    assert np.array_equal(np.unique(skin.cells[rows]), np.unique(np.concatenate(want_cells)))
    # to 1e-5, not exactly: an edge on a faulted pillar face follows the walls' points on the
    # ruled surface between Drogon's non-parallel pillars (core/grid_skin.py), not the straight
    # line between the face's corners
    assert total_area(skin.triangles[rows]) == pytest.approx(want_area, rel=1e-5)
    # closed: the area vectors cancel, and it holds the cells' volume (cells pinched to zero
    # thickness, 41 active ones in Drogon, hold none; the helper cannot orient their faces); to
    # 1e-5: the helper's cells have straight edges where the skin's follow the ruled pillar faces
    t = skin.triangles
    assert np.linalg.norm(area_vector(t)) < 1e-5 * total_area(t)
    c = grid.corners
    flat = np.all(c[..., 4:, 2] - c[..., :4, 2] <= 0, axis=-1)
    assert signed_volume(t) == pytest.approx(cells_volume(c, shown & ~flat, z_scale), rel=1e-5)
    rng = np.random.default_rng(seed)
    walls = skin.triangles[skin.fault]
    assert len(walls) > 50
    pick = walls[rng.integers(len(walls), size=160)]
    # off the triangles' edges by 5 % (a line through an edge is counted twice or never)
    targets = np.einsum("nk,nkj->nj", 0.05 + 0.85 * rng.dirichlet((1, 1, 1), 160), pick)
    size = np.ptp(skin.triangles.reshape(-1, 3), axis=0).max()
    odd = odd_without = 0
    for chunk in np.array_split(np.arange(160), 16):
        d = rng.normal(size=3)
        d /= np.linalg.norm(d)
        start = targets[chunk] - 2 * size * d
        odd += int((ray_crossings(start, d, skin.triangles) % 2).sum())
        odd_without += int((ray_crossings(start, d, skin.triangles[~skin.fault]) % 2).sum())
    # a crack along the walls, or a sliver between a wall and a face where the pillars are not
    # parallel (about 1 % of these lines before the faces followed the walls' points), would be
    # crossed oddly
    assert odd == 0, f"{odd} of 160 lines cross the filtered skin an odd number of times (seed {seed})"
    assert odd_without > 40


def test_spec_and_cli_draw_wells_horizons_and_filters(need, grid, tmp_path):
    """The command line's options become the spec's keys, and the spec builds the same parts as
    the API: the well tubes (hole and logged interval), the horizon, the fault and the outline,
    over the filtered skin; errors name the field."""
    from decalmaps.app.cli import _build_parser, spec_from_args
    from decalmaps.scene.builder import build_scene
    from decalmaps.scene.spec import parse_spec
    from decalmaps.scene.subsurface import grid_extras, well_parts

    roff, well, hor, fault, pol = (need(p) for p in (GRID, WELLS[1], TOPS[0], D + "F5.ts", D + "drogon_boundary.pol"))
    argv = ["render", str(roff), "--z-scale", "5", "--zones", "Valysar", "--where", "MyAttr > 0"]
    argv += ["--well", f"{well}:KLOGH:log", "--horizon", str(hor), "--fault", str(fault), "--outline", str(pol)]
    argv += ["-o", str(tmp_path / "x.png")]
    data = spec_from_args(_build_parser().parse_args(argv))
    g = data["surface"]["grid"]
    assert g["zones"] == ["Valysar"] and g["where"] == "MyAttr > 0" and g["wells"] == [f"{well}:KLOGH:log"]
    assert g["horizons"] == [str(hor)] and g["faults"] == [str(fault)] and g["outlines"] == [str(pol)]
    scene = build_scene(parse_spec(data), ".")
    with np.errstate(invalid="ignore"):
        want = grid.active & (grid.values("Zone") == 1) & (grid.values("MyAttr") > 0)
    ijk = [scene.surface[a].values.astype(int) - 1 for a in "IJK"]  # the skin's faces' cells
    assert want[tuple(ijk)].all() and want.sum() > 100
    wells = well_parts(well, log="KLOGH", norm="log", z_scale=5.0, radius=scene.parts[0].surface.radius)
    assert len(scene.parts) >= 5
    tube = scene.parts[1].surface  # hole, then the logged interval
    assert np.allclose(tube["KLOGH"].values, wells[-1].surface["KLOGH"].values, equal_nan=True)
    assert scene.parts[1].layers[0].scalars == "KLOGH" and scene.parts[1].layers[0].norm.kind == "log"
    assert [type(x).__name__ for x in scene.layers][-1] == "LabelLayer"
    bad = dict(data, surface=dict(data["surface"], grid=dict(g, wells=[f"{well}:PORO"])))
    with pytest.raises(DecalmapsError, match="surface.grid.wells.0: .*no log 'PORO'"):
        grid_extras(parse_spec(bad).surface.grid, ".", scene.surface, z_scale=scene.z_scale)  # as build_scene
    bad = dict(data, surface=dict(data["surface"], grid=dict(g, wells=[f"{well}:KLOGH:sqrt"])))
    with pytest.raises(DecalmapsError, match="surface.grid.wells.0: norm must be one of linear, log"):
        grid_extras(parse_spec(bad).surface.grid, ".", scene.surface, z_scale=scene.z_scale)


def test_locate_cells_is_xtgeos_point_location(need, grid, xgrid, seed):
    """Random points in random active cells (a random mix of the cell's corners) are located in
    the cell xtgeo's own point location names."""
    import warnings

    from decalmaps.core.well_io import locate_cells

    rng = np.random.default_rng(seed)
    active = np.flatnonzero(grid.active.ravel(order="F"))
    cells = rng.choice(active, 150, replace=False)
    i, j, k = grid.cell_ijk(cells)
    w = rng.dirichlet(np.full(8, 2.0), 150)
    pts = np.einsum("nc,ncj->nj", w, grid.corners[i, j, k])
    got = locate_cells(grid, pts)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ref = np.array(xgrid.get_ijk_from_points(xtgeo.Points(pts), dataframe=False, includepoints=False)) - 1
    agree = got == grid.cell_index(ref[:, 0], ref[:, 1], ref[:, 2])
    # points of pinched or strongly skewed cells may sit on a face both readers split differently
    assert agree.mean() > 0.97, f"{int((~agree).sum())} of 150 located elsewhere (seed {seed})"
    assert np.all(locate_cells(grid, [[0.0, 0.0, 1700.0], [pts[0, 0], pts[0, 1], 99999.0]]) == -1)


def test_horizon_inside_a_polygon_or_a_function(need):
    from decalmaps.core.surface_io import from_world, horizon_surface

    path = need(TOPS[1])
    whole = horizon_surface(path)
    xy = whole.vertices[:, :2]
    mid = np.median(xy, axis=0)
    east = horizon_surface(path, inside=lambda nodes: nodes[:, 0] > mid[0])
    assert 0.3 * whole.n_vertices < east.n_vertices < 0.7 * whole.n_vertices
    assert np.all(east.vertices[:, 0] > mid[0])
    square = mid + np.array([[-1000, -1000], [1000, -1000], [1000, 1000], [-1000, 1000]])
    box = horizon_surface(path, inside=square, z_scale=3.0)
    d = from_world(box.vertices, z_scale=3.0)
    assert np.all(np.abs(d[:, :2] - mid) <= 1000) and box.n_faces > 1000
    with pytest.raises(DecalmapsError, match="inside: expected"):
        horizon_surface(path, inside=[[0, 0], [1, 1]])


def test_rendered_tube_shows_the_log_at_each_pixels_depth(ctx, need):
    """On the GPU: every pixel of the rendered tube of 55_33-A-1 (coloured by KLOGH, log scale,
    unlit) has the colour of the log at the measured depth of the G-buffer's point there."""
    import decalmaps as dm
    from decalmaps.core.colors import apply_lut
    from decalmaps.core.surface_io import from_world
    from decalmaps.core.well_io import read_well
    from gpu_helpers import as_u8, poisoned_scene

    z_scale = 5.0
    w = read_well(need(WELLS[1]))
    part = dm.well_parts(w, log="KLOGH", norm="log", z_scale=z_scale, radius=40.0, sides=16)[-1]
    tube, layer = part.surface, part.layers[0]
    lo, hi = tube.bounds
    mid = 0.5 * (lo + hi)
    cam = dm.Camera(position=mid + [0.0, -2600.0, 0.0], target=mid, up=(0, 0, 1), fov=30.0)
    r = dm.Renderer(width=48, height=256, context=ctx, edge_aa=False)
    img = r.render(poisoned_scene(tube, [layer], cam))
    g = r.read_gbuffer()
    hit = g["face"] >= 0
    assert hit.sum() > 400
    tvd = from_world(g["position"][hit], z_scale=z_scale)[:, 2]
    md = np.interp(tvd, w.tvd, w.md)  # a vertical well: MD follows TVD
    v = w.log("KLOGH")
    s = np.clip(np.searchsorted(w.md, md) - 1, 0, len(w.md) - 2)
    f = (md - w.md[s]) / (w.md[s + 1] - w.md[s])
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (1 - f) * np.log10(v[s]) + f * np.log10(v[s + 1])
    desc = layer.describe(tube)
    ok = np.isfinite(t)
    lo, hi = np.log10(desc.clim)  # the log's range, drawn on its log scale
    want = as_u8(apply_lut(np.clip((t[ok] - lo) / (hi - lo), 0, 1), desc.lut))
    got = img[hit][ok, :3].astype(int)
    assert ok.sum() > 300
    assert np.abs(got - want).max() <= 3
