"""Categories: codes with names, undefined values as their own entry, from the user and from
ROFF files (written here by xtgeo), drawn by code in the palette and undefined in nan_color."""

import numpy as np
import pytest

import decalmaps as dm
from decalmaps.core.errors import DecalmapsError
from decalmaps.core.surface import UNDEFINED
from gpu_helpers import as_u8, poisoned_scene


def test_categorical_codes_names_and_undefined(seed):
    rng = np.random.default_rng(seed)
    s = dm.shapes.plane(n=9)
    raw = rng.choice([3, 10, 42, -999], s.n_faces)
    raw[0] = -999
    user = raw.copy()
    cat = dm.Categorical(user, {3: "SHALE", 42: "SAND"}, undefined=-999)
    s = s.with_data(cell_data={"F": cat})
    assert np.array_equal(user, raw)  # the user's array is never modified
    a = s["F"]
    assert a.kind == "categorical" and a.values.dtype == np.int32
    assert np.array_equal(a.values, np.where(raw == -999, UNDEFINED, raw))
    assert np.array_equal(a.undefined, raw == -999)
    assert len(a.categories) == 43 and a.categories[3] == "SHALE" and a.categories[42] == "SAND"
    assert a.categories[10] == "" and a.label(10) == "10" and a.label(-1) == "undefined"
    assert set(a.codes) <= {3, 10, 42} and {3, 42} <= set(a.codes)  # named codes count even if absent
    # other attributes added later keep the names and the undefined entries
    s2 = s.with_data(point_data={"t": np.zeros(s.n_vertices)})
    assert s2["F"].categories == a.categories and np.array_equal(s2["F"].values, a.values)
    # NaN and masked entries are undefined too; names as a sequence by code
    masked = np.ma.masked_array(np.arange(s.n_faces) % 3, mask=np.arange(s.n_faces) == 5)
    b = s.with_data(cell_data={"G": dm.Categorical(masked, ["A", "B", None])})["G"]
    assert b.undefined.tolist() == (np.arange(s.n_faces) == 5).tolist() and b.categories == ("A", "B", "")
    c = dm.Categorical(np.array([0.0, np.nan, 2.0]))
    assert c.codes.tolist() == [0, -1, 2] and c.names == ()
    with pytest.raises(DecalmapsError, match="whole numbers"):
        dm.Categorical([0.5, 1])
    with pytest.raises(DecalmapsError, match="undefined="):
        dm.Categorical([-999, 1])
    with pytest.raises(DecalmapsError, match="code 'x'"):
        dm.Categorical([0, 1], {"x": "A"})


def test_categorical_tints_and_image_pick_keep_undefined_apart(seed):
    rng = np.random.default_rng(seed)
    s = dm.shapes.plane(n=9)
    codes = rng.integers(0, 3, s.n_faces)
    codes[rng.random(s.n_faces) < 0.3] = 9
    s = s.with_data(cell_data={"F": dm.Categorical(codes, {0: "a", 1: "b", 2: "c"}, undefined=9)})
    layer = dm.DecalLayer(dm.DecalMap(["disc", "rings", "arrow"]), n_decals=200, radius=0.03, tint="F", image_by="F")
    ds = layer.describe(s).decals
    f = ds.data["F"]
    undefined = f == UNDEFINED
    assert undefined.any() and (~undefined).any()
    pal = dm.colors.palette("tab10")
    np.testing.assert_allclose(ds.tint[~undefined], pal[f[~undefined]])
    np.testing.assert_allclose(ds.tint[undefined], np.tile(dm.colors.to_rgba("gray"), (undefined.sum(), 1)))
    assert np.all(ds.opacity[undefined] == 0) and np.all(ds.opacity[~undefined] == 1)  # no image to show
    np.testing.assert_array_equal(ds.decal_index[~undefined], np.minimum(f[~undefined] * 3 // 2, 2))
    with pytest.raises(DecalmapsError, match="categorical"):
        dm.ColormapLayer("F", norm="log").describe(s)


@pytest.fixture
def roff_case(tmp_path):
    """A 4 x 3 x 2 box grid as ROFF, with FACIES (codes 1, 4, 7 named, one masked cell on the
    top) and PERMX (log-normal) in property files, as a geomodelling tool writes them."""
    xtgeo = pytest.importorskip("xtgeo")
    grid = xtgeo.create_box_grid((4, 3, 2), increment=(100.0, 100.0, 10.0), origin=(0.0, 0.0, 1000.0))
    rng = np.random.default_rng(7)
    codes = np.ma.masked_array(rng.choice([1, 4, 7], (4, 3, 2)).astype(np.int32), mask=np.zeros((4, 3, 2), bool))
    codes[0, 0, 0], codes[1, 0, 0] = 1, 7  # every code on the top layer
    codes.mask[2, 1, 0] = True  # undefined, on the top
    names = {1: "SHALE", 4: "FINESAND", 7: "COARSESAND"}
    facies = xtgeo.GridProperty(grid, name="FACIES", discrete=True, values=codes, codes=names)
    permx = xtgeo.GridProperty(grid, name="PERMX", values=10 ** rng.uniform(-1, 4, (4, 3, 2)))
    paths = {k: tmp_path / f"{k}.roff" for k in ("GRID", "FACIES", "PERMX")}
    grid.to_file(str(paths["GRID"]), fformat="roff")
    facies.to_file(str(paths["FACIES"]), fformat="roff")
    permx.to_file(str(paths["PERMX"]), fformat="roff")
    return paths, np.ma.getdata(codes), codes.mask, np.asarray(permx.values), names


def test_roff_categories_round_trip_and_render(ctx, roff_case):
    from decalmaps.core.grid_io import read_grid

    paths, codes, mask, _, names = roff_case
    grid = read_grid(paths["GRID"], properties=[paths["FACIES"], paths["PERMX"]])
    assert "FACIES" in grid.discrete and grid.code_names["FACIES"] == names
    skin = grid.skin()
    s = skin.surface
    a = s["FACIES"]
    assert a.kind == "categorical" and a.codes == (1, 4, 7)
    assert {c: a.categories[c] for c in a.codes} == names and a.label(4) == "FINESAND"
    i, j, k = grid.cell_ijk(skin.cells)
    want = np.where(mask[i, j, k], UNDEFINED, codes[i, j, k])
    assert np.array_equal(a.values, want) and a.undefined.sum() > 0
    assert s["PERMX"].kind == "scalar"

    # seen from above, unlit: a pixel is its top cell's palette colour, the undefined one nan_color
    layer = dm.ColormapLayer("FACIES", nan_color="magenta")
    desc = layer.describe(s)
    assert desc.codes == (1, 4, 7) and desc.has_undefined
    lo, hi = s.bounds
    c = 0.5 * (lo + hi)
    cam = dm.Camera(position=(c[0], c[1], hi[2] + 800.0), target=c, up=(0, 1, 0))
    r = dm.Renderer(width=128, height=128, context=ctx, edge_aa=False)
    img = r.render(poisoned_scene(s, [layer], cam))
    g = r.read_gbuffer()
    on = g["face"] >= 0
    cell_code = want[s.face_origin[g["face"][on]]]
    pal = dm.colors.palette("tab10")
    expected = np.where(
        (cell_code == UNDEFINED)[:, None], as_u8(dm.colors.to_rgba("magenta")), as_u8(pal[np.maximum(cell_code, 0)])
    )
    got = img[on][:, :3].astype(int)
    assert on.sum() > 5000 and (cell_code == UNDEFINED).sum() > 200
    assert np.abs(got - expected).max() <= 1


def test_cli_log_sizes_decals_and_keeps_facies_categorical(roff_case):
    from decalmaps.app.cli import _build_parser, _scene_from_args

    paths, *_ = roff_case
    argv = ["render", str(paths["GRID"]), "--property", str(paths["FACIES"]), "--property", str(paths["PERMX"])]
    argv += ["--scalars", "PERMX", "--decals", "disc,rings,arrow", "--image-by", "FACIES", "--scale", "PERMX"]
    argv += ["--n-decals", "60", "--radius", "20", "--decal-opacity", "PERMX", "--tint", "FACIES"]
    argv += ["--log", "-o", "x.png"]
    scene = _scene_from_args(_build_parser().parse_args(argv))[0]
    cmap, decals = scene.layers
    assert cmap.norm.kind == "log" and decals.scale_norm.kind == "log" and decals.opacity_norm.kind == "log"
    assert decals.image_norm.is_linear and decals.tint_norm.is_linear  # FACIES is categorical: no scale
    s = scene.surface
    ds = decals.describe(s).decals
    p = s["PERMX"].values.astype(np.float64)
    t = (np.log10(ds.data["PERMX"]) - np.log10(p.min())) / (np.log10(p.max()) - np.log10(p.min()))
    np.testing.assert_allclose(ds.radius, 20 * (0.3 + 0.7 * t), rtol=1e-6)
    # explicit scales win over --log, and nonsense is refused in the option's words
    args = _build_parser().parse_args(argv + ["--scale-norm", "power:0.5"])
    assert _scene_from_args(args)[0].layers[1].scale_norm == dm.Norm("power", gamma=0.5)
    with pytest.raises(DecalmapsError, match="scale-norm"):
        _scene_from_args(_build_parser().parse_args(argv + ["--scale-norm", "logg"]))


def test_drogon_zone_categories_render_with_names(ctx, need):
    from decalmaps.core.grid_io import read_grid

    path = need("reservoir/drogon/simgrid_with_region_zone_attr.roff")
    grid = read_grid(path)
    skin = grid.skin(z_scale=5)
    s = skin.surface
    zone = s["Zone"]
    assert zone.kind == "categorical" and [zone.label(c) for c in zone.codes] == ["Valysar", "Therys", "Volon"]
    assert s["Region"].kind == "categorical" and s["Region"].categories == ()  # codes without names
    layer = dm.ColormapLayer("Zone")
    r = dm.Renderer(width=128, height=128, context=ctx, edge_aa=False)
    img = r.render(poisoned_scene(s, [layer], dm.Camera.fit(s, aspect=1.0)))
    g = r.read_gbuffer()
    on = g["face"] >= 0
    code = zone.values[s.face_origin[g["face"][on]]]
    pal = dm.colors.palette("tab10")
    want = np.where((code < 0)[:, None], as_u8(dm.colors.to_rgba("gray")), as_u8(pal[np.maximum(code, 0)]))
    assert on.sum() > 1000 and np.abs(img[on][:, :3].astype(int) - want).max() <= 1


def test_one_image_per_category_for_non_contiguous_codes(seed):
    rng = np.random.default_rng(seed)
    s = dm.shapes.plane(n=9)
    codes = rng.choice([1, 2, 7], s.n_faces)
    s = s.with_data(cell_data={"F": codes})
    layer = dm.DecalLayer(dm.DecalMap(["disc", "rings", "arrow"]), n_decals=150, radius=0.03, image_by="F")
    ds = layer.describe(s).decals
    rank = {1: 0, 2: 1, 7: 2}
    np.testing.assert_array_equal(ds.decal_index, [rank[c] for c in ds.data["F"]])
    assert layer.images_of(s, np.array([7, 1, 2])).tolist() == [2, 0, 1]  # what a legend asks
    # bins over the span would have put codes 1 and 2 in one bin; a given range still bins
    layer.clim = (1, 7)
    assert layer.images_of(s, np.array([1, 2, 7])).tolist() == [0, 0, 2]


def test_per_vertex_categories_undefined_only_where_the_nearest_corner_is(ctx, seed):
    rng = np.random.default_rng(seed)
    s = dm.shapes.plane(n=17)
    codes = rng.choice([0, 3, 4, -1], s.n_vertices, p=[0.3, 0.3, 0.2, 0.2]).astype(np.float64)
    codes[codes < 0] = np.nan
    s = s.with_data(point_data={"F": dm.Categorical(codes, {3: "x"})})
    layer = dm.ColormapLayer("F", nan_color="black", cmap="Set2")
    r = dm.Renderer(width=160, height=160, context=ctx, edge_aa=False)
    img = r.render(poisoned_scene(s, [layer], dm.Camera(position=(0, 0, 4), target=(0, 0, 0), up=(0, 1, 0))))
    g = r.read_gbuffer()
    on = g["face"] >= 0
    corner = s.faces[g["face"][on], np.argmax(g["bary"][on], axis=1)]
    code = s["F"].values[corner]
    pal = dm.colors.palette("Set2")
    want = np.where((code < 0)[:, None], 0, as_u8(pal[np.maximum(code, 0)]))
    got = img[on][:, :3].astype(int)
    assert on.sum() > 15000 and (code < 0).mean() > 0.1
    assert np.abs(got - want).max() <= 1


def test_the_legend_keys_images_picked_by_category_as_the_layer_picks_them():
    """Non-contiguous codes, one image each: the key names each image by the code that picks it."""
    from decalmaps.app.legend import legend_items

    s = dm.shapes.icosphere(subdivisions=2)
    codes = np.array([1, 2, 7] * s.n_vertices)[: s.n_vertices]
    s = s.with_data(point_data={"z": dm.Categorical(codes, {1: "A", 7: "C"})})
    layer = dm.DecalLayer(dm.DecalMap(["disc", "rings", "arrow"]), image_by="z", n_decals=30, centers="uniform")
    assert layer.images_of(s, np.array([1, 2, 7], np.int32)).tolist() == [0, 1, 2]
    (key,) = legend_items(dm.Scene(s, layers=[layer]))
    assert key.labels == ("A", "2", "C")
