"""Scales against their formulas on fresh random data, and readable ticks."""

import numpy as np
import pytest

from decalmaps.core.errors import DecalmapsError
from decalmaps.core.scales import Norm, format_value


@pytest.mark.parametrize("spec", ["linear", "log", "symlog", "symlog:0.05", "power:0.5", "power:2"])
def test_normalize_matches_formula_and_inverts(spec):
    rng = np.random.default_rng()
    n = Norm.parse(spec)
    lo, hi = (10 ** rng.uniform(-3, 0), 10 ** rng.uniform(1, 5)) if n.kind == "log" else sorted(rng.uniform(-50, 50, 2))
    x = rng.uniform(lo, hi, 500)
    if n.kind == "log":
        want = (np.log10(x) - np.log10(lo)) / (np.log10(hi) - np.log10(lo))
    elif n.kind == "symlog":
        f = lambda v: np.sign(v) * np.log10(1 + np.abs(v) / n.linthresh)  # noqa: E731
        want = (f(x) - f(lo)) / (f(hi) - f(lo))
    else:
        want = ((x - lo) / (hi - lo)) ** n.gamma
    t = n.normalize(x, lo, hi)
    np.testing.assert_allclose(t, want, atol=1e-12)
    np.testing.assert_allclose(n.inverse(t, lo, hi), x, rtol=1e-9, atol=1e-9 * (hi - lo))
    assert np.all(np.diff(n.normalize(np.sort(x), lo, hi)) >= 0)  # monotone
    assert np.isnan(n.normalize([np.nan], lo, hi)).all()
    assert n.normalize([lo - 1, hi + 1], lo, hi).tolist() == [0.0, 1.0]  # clipped
    assert Norm.parse(n.spec()) == n


def test_log_refuses_non_positive_naming_attribute_and_count():
    with pytest.raises(DecalmapsError, match=r"'PERMX' has 2 of 5 values <= 0"):
        Norm.parse("log").data_range([1.0, -2.0, 0.0, 5.0, np.nan, 3.0], None, "PERMX")
    assert Norm.parse("log").data_range([1.0, -2.0], (0.1, 10.0), "PERMX") == (0.1, 10.0)
    with pytest.raises(DecalmapsError, match="positive range"):
        Norm.parse("log").data_range([1.0], (0.0, 10.0), "PERMX")


@pytest.mark.parametrize("bad", ["logg", "log:2", "power:x", "power:-1", "symlog:0", 3, True])
def test_parse_refuses_nonsense(bad):
    with pytest.raises(DecalmapsError, match="norm"):
        Norm.parse(bad)


def test_ticks_read_as_people_write_them():
    assert Norm.parse("log").ticks(0.15, 10000)[1] == ["1", "10", "100", "1k", "10k"]
    assert Norm.parse("log").ticks(2, 30)[1] == ["2", "5", "10", "20"]
    assert Norm().ticks(0, 3333)[1] == ["0", "1k", "2k", "3k"]
    assert Norm().ticks(0.15, 0.31)[1] == ["0.15", "0.2", "0.25", "0.3"]
    assert "0" in Norm.parse("symlog").ticks(-500, 2000)[1]
    assert Norm().ticks(0.033, 0.187)[1] == ["0.05", "0.1", "0.15"]  # each label says its value
    vals, labels = Norm().ticks(1234567, 1234569)
    assert len(set(labels)) == len(labels) == len(vals)  # neighbours told apart
    assert format_value(1.5e-5) == "1.5e-5" and format_value(-3) == "-3" and format_value(2.5e6) == "2.5M"


def test_ticks_inside_range_on_random_ranges():
    rng = np.random.default_rng()
    for _ in range(200):
        kind = rng.choice(["linear", "log", "symlog", "power:0.5"])
        n = Norm.parse(str(kind))
        lo = 10 ** rng.uniform(-4, 2) if n.kind == "log" else rng.uniform(-1e3, 1e3)
        hi = lo * 10 ** rng.uniform(0.01, 6) if n.kind == "log" else lo + 10 ** rng.uniform(-3, 4)
        vals, labels = n.ticks(lo, hi)
        assert 2 <= len(vals) <= 12 and len(labels) == len(vals)
        assert np.all((vals >= lo - 1e-9 * abs(lo)) & (vals <= hi + 1e-9 * abs(hi)))


# ---------------------------------------------------------------------- the scales in every mapping
def _plane_with(rng, n=17):
    import decalmaps as dm

    s = dm.shapes.plane(n=n)
    return s.with_data(
        point_data={"P": 10 ** rng.uniform(-1, 4, s.n_vertices), "S": rng.normal(scale=50, size=s.n_vertices)},
        cell_data={"C": 10 ** rng.uniform(0, 3, s.n_faces)},
    )


def _log_t(x, lo, hi):
    return np.clip((np.log10(x) - np.log10(lo)) / (np.log10(hi) - np.log10(lo)), 0, 1)


def test_decal_sizes_opacities_tints_and_images_follow_their_scales(seed):
    import decalmaps as dm
    from decalmaps.core.colors import apply_lut, colormap_lut

    rng = np.random.default_rng(seed)
    s = _plane_with(rng)
    layer = dm.DecalLayer(
        dm.DecalMap(["disc", "rings", "arrow", "brush"]),
        n_decals=300,
        seed=int(rng.integers(1000)),
        radius=0.05,
        scale="P",
        scale_norm="log",
        factor=(0.2, 1.0),
        opacity="S",
        opacity_norm="symlog:5",
        opacity_factor=(0.1, 0.9),
        tint="P",
        tint_norm="power:0.5",
        image_by="P",
        image_norm="log",
    )
    desc = layer.describe(s)
    ds = desc.decals
    p = ds.data["P"]
    lo, hi = float(s["P"].values.min()), float(s["P"].values.max())
    t = _log_t(p, lo, hi)
    np.testing.assert_allclose(ds.radius, 0.05 * (0.2 + 0.8 * t), rtol=1e-9)
    f = lambda v: np.sign(v) * np.log10(1 + np.abs(v) / 5)  # noqa: E731
    slo, shi = float(s["S"].values.min()), float(s["S"].values.max())
    np.testing.assert_allclose(ds.opacity, 0.1 + 0.8 * (f(ds.data["S"]) - f(slo)) / (f(shi) - f(slo)), rtol=1e-9)
    np.testing.assert_allclose(ds.tint, apply_lut(((p - lo) / (hi - lo)) ** 0.5, colormap_lut("viridis")), atol=1e-12)
    np.testing.assert_array_equal(ds.decal_index, np.clip(np.floor(t * 4), 0, 3).astype(int))
    # log bins: each decade gets its share of images; linear bins would put nearly all in bin 0
    assert len(np.unique(ds.decal_index)) == 4
    assert desc.ranges == {"scale": (lo, hi), "tint": (lo, hi), "opacity": (slo, shi), "image": [(lo, hi)]}
    assert layer.scale_norm == Norm.parse("log") and layer.image_norm.kind == "log"


def test_2d_image_pick_one_scale_per_axis(seed):
    import decalmaps as dm

    rng = np.random.default_rng(seed)
    s = _plane_with(rng)
    m = dm.DecalMap(["disc"] * 6, shape=(2, 3))
    layer = dm.DecalLayer(m, n_decals=200, radius=0.05, image_by=("S", "P"), image_norm=("linear", "log"))
    ds = layer.describe(s).decals
    S, P = s["S"].values, s["P"].values
    i = np.clip(np.floor((ds.data["S"] - S.min()) / (S.max() - S.min()) * 2), 0, 1)
    j = np.clip(np.floor(_log_t(ds.data["P"], P.min(), P.max()) * 3), 0, 2)
    np.testing.assert_array_equal(ds.decal_index, (i * 3 + j).astype(int))
    with pytest.raises(DecalmapsError, match="two scales need two"):
        dm.DecalLayer("disc", image_by="S", image_norm=("log", "log")).describe(s)


def test_log_mapping_refuses_non_positive_by_name_or_clips_to_clim():
    import decalmaps as dm

    s = dm.shapes.plane(n=5)
    v = np.linspace(-1, 10, s.n_vertices)
    s = s.with_data(point_data={"PERMX": v})
    with pytest.raises(DecalmapsError, match=r"'PERMX' has 3 of 25 values <= 0"):
        dm.DecalLayer("disc", n_decals=10, scale="PERMX", scale_norm="log").describe(s)
    with pytest.raises(DecalmapsError, match=r"'PERMX' has 3 of 25 values <= 0"):
        dm.ColormapLayer("PERMX", norm="log").describe(s)
    layer = dm.DecalLayer("disc", centers=s.vertices[:3], radius=1e-3, scale="PERMX", scale_range=(0.1, 10))
    layer.scale_norm = "log"  # assignment is checked and re-describes
    np.testing.assert_allclose(layer.describe(s).decals.radius, 1e-3 * 0.3)  # <= 0 drawn at the low end
    with pytest.raises(DecalmapsError, match="scale_norm"):
        layer.scale_norm = "logarithmic"


def test_colormap_hands_the_gpu_scaled_positions(seed):
    import decalmaps as dm
    from decalmaps.render.resources import colormap_arrays

    rng = np.random.default_rng(seed)
    s = _plane_with(rng)
    v = s["P"].values.astype(np.float64)
    v[3] = np.nan
    s = s.with_data(point_data={"P": v})
    desc = dm.ColormapLayer("P", norm="log").describe(s)
    u, values, _ = colormap_arrays(desc)
    lo, hi = np.nanmin(v), np.nanmax(v)
    assert desc.clim == pytest.approx((lo, hi)) and desc.norm.kind == "log"  # the legend's range stays data
    np.testing.assert_allclose(values[np.arange(len(v)) != 3], _log_t(np.delete(v, 3), lo, hi), atol=1e-6)
    assert values[3] > 1e38 and (u["lo"], u["hi"]) == (0.0, 1.0)
    lin_u, lin_values, _ = colormap_arrays(dm.ColormapLayer("P").describe(s))
    assert np.array_equal(lin_values[:3], v[:3].astype(np.float32)) and lin_u["hi"] == np.float32(hi)


@pytest.mark.parametrize("norm, where", [("log", "point"), ("symlog:2", "point"), ("power:0.4", "cell")])
def test_colormap_pixels_are_the_lut_at_the_scaled_position(ctx, seed, norm, where):
    """An unlit plane seen from above: every covered pixel is LUT(t), t interpolated in the
    scaled space (per vertex) or the face's t (per cell), computed here with numpy alone."""
    import decalmaps as dm
    from decalmaps.core.colors import apply_lut, colormap_lut
    from gpu_helpers import as_u8, poisoned_scene

    rng = np.random.default_rng(seed)
    s = _plane_with(rng)
    name = {"point": "P" if norm == "log" else "S", "cell": "C"}[where]
    layer = dm.ColormapLayer(name, norm=norm, cmap="viridis")
    r = dm.Renderer(width=192, height=192, context=ctx, edge_aa=False)
    img = r.render(poisoned_scene(s, [layer], dm.Camera(position=(0, 0, 4), target=(0, 0, 0), up=(0, 1, 0))))
    g = r.read_gbuffer()
    on = g["face"] >= 0
    face, bary = g["face"][on], g["bary"][on]
    n = Norm.parse(norm)
    x = s[name].values.astype(np.float64)
    lo, hi = x.min(), x.max()
    if n.kind == "log":
        t_of = lambda v: _log_t(v, lo, hi)  # noqa: E731
    elif n.kind == "symlog":
        f = lambda v: np.sign(v) * np.log10(1 + np.abs(v) / 2)  # noqa: E731
        t_of = lambda v: (f(v) - f(lo)) / (f(hi) - f(lo))  # noqa: E731
    else:
        t_of = lambda v: ((v - lo) / (hi - lo)) ** 0.4  # noqa: E731
    if where == "point":
        t = np.einsum("nk,nk->n", bary, t_of(x)[s.faces[face]])
    else:
        t = t_of(x[s.face_origin[face]])
    want = as_u8(apply_lut(t, colormap_lut("viridis")))
    got = img[on][:, :3].astype(int)
    assert on.sum() > 20000
    assert np.abs(got - want).max() <= 2, f"seed {seed}"
    linear = as_u8(
        apply_lut(np.clip((x[s.faces[face]] * bary).sum(1) - lo, 0, None) / (hi - lo), colormap_lut("viridis"))
    )
    if where == "point":  # the check can fail: a linear lookup is far off
        assert np.abs(got - linear).max() > 40


def test_exported_page_draws_scaled_and_categorical_maps_as_the_renderer(browser, serve, ctx, seed, tmp_path):
    """The page runs the same WGSL on the same buffers: a log colour map and a categorical
    one with undefined faces look the same in the browser as in the renderer."""
    import decalmaps as dm
    from decalmaps.app.export import export_html
    from test_export import H, W, assert_same_image, open_page, pixels

    rng = np.random.default_rng(seed)
    s = _plane_with(rng, n=17)
    codes = rng.choice([0, 2, 5, -9], s.n_faces)
    s = s.with_data(cell_data={"F": dm.Categorical(codes, {0: "a", 5: "b"}, undefined=-9)})
    cam = dm.Camera(position=(0.4, -2.2, 2.6), target=(0, 0, 0), up=(0, 0, 1))
    for name, layer in (("log", dm.ColormapLayer("P", norm="log")), ("cats", dm.ColormapLayer("F", nan_color="red"))):
        scene = dm.Scene(s, layers=[layer], camera=cam, background="#202830")
        path = export_html(scene, tmp_path / f"{name}.html", width=W, height=H, image=False)
        page = open_page(browser, serve, path)
        r = dm.Renderer(width=W, height=H, context=ctx)
        ref = r.render(scene)
        # the colours are the question, not which of two triangles the two GPUs' rasterisers give
        # a pixel on their shared edge (a per-face colour, or five decades per vertex, turn that
        # into a step): pixels whose face and its four neighbours' agree
        face = r.read_gbuffer()["face"]
        inner = np.ones_like(face, bool)
        inner[1:] &= face[1:] == face[:-1]
        inner[:-1] &= face[:-1] == face[1:]
        inner[:, 1:] &= face[:, 1:] == face[:, :-1]
        inner[:, :-1] &= face[:, :-1] == face[:, 1:]
        got = pixels(page)
        assert inner.mean() > 0.3  # enough pixels inside faces to judge by
        assert_same_image(got[inner][None], ref[inner][None], tmp_path, name)
        page.close()


def test_spec_takes_scales_by_name_and_names_a_bad_one(tmp_path):
    import decalmaps as dm
    from decalmaps.scene.builder import build_scene
    from decalmaps.scene.spec import parse_spec

    np.save(tmp_path / "p.npy", 10 ** np.linspace(-1, 3, 65 * 65))
    data = {
        "surface": {"shape": "plane", "point_data": {"P": "p.npy"}},
        "layers": [
            {"type": "colormap", "scalars": "P", "norm": "log"},
            {"type": "decals", "decals": ["disc", "rings"], "n_decals": 20, "scale": "P", "scale_norm": "symlog:0.5"},
            {
                "type": "decals",
                "decals": ["disc"] * 4,
                "grid": [2, 2],
                "image_by": ["P", "P"],
                "image_norm": ["log", "power:2"],
            },
        ],
    }
    scene = build_scene(parse_spec(data), tmp_path)
    cmap, sized, picked = scene.layers
    assert cmap.norm == dm.Norm("log") and sized.scale_norm == dm.Norm("symlog", linthresh=0.5)
    assert picked.image_norm == (dm.Norm("log"), dm.Norm("power", gamma=2))
    data["layers"][1]["scale_norm"] = "logarithmic"
    with pytest.raises(DecalmapsError, match=r"layers\.1\.scale_norm"):
        parse_spec(data)


def test_point_colours_follow_their_scale(seed):
    import decalmaps as dm
    from decalmaps.core.colors import apply_lut, colormap_lut

    rng = np.random.default_rng(seed)
    s = _plane_with(rng)
    at = s.vertices[rng.choice(s.n_vertices, 30, replace=False)]
    layer = dm.PointLayer(at, color="P", norm="log", cmap="magma")
    p = s["P"].values.astype(np.float64)
    # the points sit on vertices: their value is the vertex's
    idx = [int(np.argmin(np.linalg.norm(s.vertices - q, axis=1))) for q in at]
    want = apply_lut(_log_t(p[idx], p.min(), p.max()), colormap_lut("magma"))
    np.testing.assert_allclose(layer.describe(s).colors, want, atol=1e-5)
