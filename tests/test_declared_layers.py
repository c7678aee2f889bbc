"""Layer constructors made from their declarations (scene/layers/base.py ``declared``) and the
multiscale layer's spec form: the keywords, their order, defaults and docs are the declaration's;
a new declaration is a new keyword; ``[[layers]] type = "multiscale"`` builds the layer the API
builds. No GPU."""

import inspect
import pydoc

import numpy as np
import pytest

import decalmaps as dm
from decalmaps.core import options
from decalmaps.core.options import LAYER_OPTIONS, Option
from decalmaps.scene import spec
from decalmaps.scene.builder import build_scene
from decalmaps.scene.layers.base import declared
from decalmaps.scene.layers.registry import KINDS

CLASSES = {k.cls.__name__: k.cls for k in KINDS}


@pytest.mark.parametrize("owner", sorted(LAYER_OPTIONS))
def test_the_signature_is_the_declaration_in_order(owner):
    api = [o for o in LAYER_OPTIONS[owner].values() if "api" in o.faces]
    params = list(inspect.signature(CLASSES[owner]).parameters.values())
    assert [p.name for p in params] == [o.name for o in api]
    P = inspect.Parameter
    assert params[0].kind is P.POSITIONAL_OR_KEYWORD and api[0].required
    assert all(p.kind is P.KEYWORD_ONLY for p in params[1:])
    for p, o in zip(params, api):
        assert (p.default is P.empty) == o.required, o.name
        if not o.required:
            assert p.default == o.default, o.name


@pytest.mark.parametrize("owner", sorted(LAYER_OPTIONS))
def test_help_lists_every_keyword_with_its_doc(owner):
    text = pydoc.render_doc(CLASSES[owner], renderer=pydoc.plaintext)
    for o in LAYER_OPTIONS[owner].values():
        if "api" in o.faces:
            assert f"{o.name} : " in text and o.help in text, o.name
    # the class's own prose stays (numpydoc parameters, examples)
    assert "Examples" in text


def test_unknown_and_positional_keywords_are_refused():
    with pytest.raises(TypeError, match="DecalLayer\\(\\): got an unexpected keyword argument 'raduis'"):
        dm.DecalLayer("disc", raduis=0.1)
    with pytest.raises(TypeError, match="PointLayer\\(\\)"):
        dm.PointLayer(np.zeros((1, 3)), 4.0)  # size is keyword-only
    with pytest.raises(TypeError, match="missing a required argument: 'at'"):
        dm.LabelLayer(["a"])
    # the declared checks run on the constructor's values, one message per field
    with pytest.raises(dm.DecalmapsError, match="glyph_size must be in \\[8, 512\\] texels, got 4"):
        dm.LabelLayer(["a"], at=np.zeros((1, 3)), glyph_size=4)
    with pytest.raises(dm.DecalmapsError, match="opacity must be in \\[0, 1\\]"):
        dm.ImageLayer(np.zeros((2, 2, 3), np.uint8), opacity=2)


def test_a_new_declaration_is_a_new_keyword(monkeypatch):
    """The declaration is the source: a layer class declared from a changed table takes the
    new option, checked, with its default, and documents it."""
    table = dict(LAYER_OPTIONS["PointLayer"])
    table["halo_px"] = Option("halo_px", float, 2.0, 0, 16, group="appearance", help="ring around each dot")
    monkeypatch.setitem(LAYER_OPTIONS, "PointTest", table)

    @declared
    class PointTest(dm.PointLayer):
        _OPTIONS = "PointTest"

    layer = PointTest(np.zeros((1, 3)))
    assert layer.halo_px == 2.0 and layer.size == 4.0
    assert PointTest(np.zeros((1, 3)), halo_px=3).halo_px == 3.0
    with pytest.raises(dm.DecalmapsError, match="halo_px must be in \\[0, 16\\], got 17"):
        PointTest(np.zeros((1, 3)), halo_px=17)
    assert "halo_px : float, in [0, 16] (default 2.0)\n    ring around each dot" in PointTest.__init__.__doc__


def test_the_multiscale_layer_refuses_the_decal_options_its_levels_set():
    for name in options.MULTISCALE_FIXED:
        assert name not in inspect.signature(dm.MultiscaleDecalLayer).parameters
        with pytest.raises(dm.DecalmapsError, match=f"{name} is set by the levels"):
            dm.MultiscaleDecalLayer("disc", **{name: None})
    layer = dm.MultiscaleDecalLayer("disc")
    # they hold the decal layer's defaults (the passes read them)
    assert (layer.method, layer.centers, layer.times, layer.quad_offset) == ("direct", "auto", None, 0.01)


def test_zoom_takes_the_specs_forms_in_the_api_too():
    pts = np.zeros((1, 3))
    assert dm.PointLayer(pts, zoom=0.5).zoom == dm.ZoomLaw(exponent=0.5)
    assert dm.LabelLayer(["a"], at=pts).zoom == dm.ZoomLaw(exponent=1.0, min_scale=0.02, max_scale=4.0)
    assert dm.DecalLayer("disc", zoom={"exponent": 0.3}).zoom == dm.ZoomLaw(exponent=0.3)
    with pytest.raises(dm.DecalmapsError, match="zoom: unknown field 'exp'"):
        dm.DecalLayer("disc", zoom={"exp": 0.3})
    with pytest.raises(dm.DecalmapsError, match="zoom must be a number"):
        dm.DecalLayer("disc", zoom="far")


def _sphere_points(m, seed):
    rng = np.random.default_rng(seed)
    p = rng.normal(size=(m, 3))
    return p / np.linalg.norm(p, axis=1, keepdims=True), rng


def test_a_multiscale_spec_builds_the_layer_the_api_builds(tmp_path, seed):
    pts, rng = _sphere_points(400, seed)
    mag = rng.uniform(1, 6, size=len(pts))
    code = rng.integers(0, 3, size=len(pts))
    np.save(tmp_path / "p.npy", pts)
    np.save(tmp_path / "code.npy", code)
    (tmp_path / "m.csv").write_text("mag\n" + "\n".join(repr(float(x)) for x in mag) + "\n")
    table = {
        "type": "multiscale",
        "decals": ["disc"],
        "points": "p.npy",
        "data": {"mag": "m.csv:mag", "code": "code.npy"},
        "aggregate": {"mag": "max"},
        "tint": "mag",
        "target": 20,
        "coarsest": 8,
        "finest": 100,
        "members": "quakes",
    }
    s = spec.parse_spec({"surface": {"shape": "icosphere"}, "layers": [table]})
    (layer,) = build_scene(s, tmp_path).layers
    assert type(layer) is dm.MultiscaleDecalLayer
    np.testing.assert_array_equal(layer.points, pts)
    np.testing.assert_array_equal(layer.data["mag"].values, mag)
    assert layer.data["code"].kind == "categorical" and layer.data["mag"].kind == "scalar"
    assert (layer.target, layer.coarsest, layer.finest, layer.members) == (20.0, 8, 100, "quakes")
    assert layer.aggregate_of("mag") == "max" and layer.aggregate_of("code") == "mode"
    api = dm.MultiscaleDecalLayer(
        "disc",
        points=pts,
        data={"mag": mag, "code": code},
        aggregate={"mag": "max"},
        tint="mag",
        target=20,
        coarsest=8,
        finest=100,
        members="quakes",
    )
    for name in ("tint", "size", "ratio", "candidates", "seed", "estimator", "opacity"):
        assert getattr(layer, name) == getattr(api, name), name


@pytest.mark.parametrize(
    "change, message",
    [
        ({"target": 1}, r"layers\.0\.target: must be in \[2, 4096\]"),
        ({"centers": "poisson"}, r"layers\.0\.centers: Extra inputs are not permitted"),
        ({"aggregate": "median"}, r"layers\.0\.aggregate"),
        ({"size": True}, r"layers\.0\.size: must be a number"),
    ],
)
def test_a_multiscale_spec_names_the_field_at_fault(change, message):
    table = {"type": "multiscale", "decals": ["disc"], **change}
    with pytest.raises(dm.DecalmapsError, match=message):
        spec.parse_spec({"surface": {"shape": "icosphere"}, "layers": [table]})


def test_the_multiscale_kind_is_a_decal_layer_to_the_viewer_and_legend():
    from decalmaps.scene.layers import registry

    ms, plain = dm.MultiscaleDecalLayer("disc", tint="h"), dm.DecalLayer("disc", tint="h")
    kind, decals = registry.kind_of(ms), registry.kind_named("decals")
    assert kind.name == "multiscale" and registry.kind_of(plain) is decals
    assert kind.scales == decals.scales and kind.picking == "top_multiscale"
    assert registry.layers_of([plain, dm.ColormapLayer("h"), ms], "decals") == [plain, ms]
    assert registry.layers_of([plain, ms], "multiscale") == [ms]
    surf = dm.shapes.icosphere(subdivisions=1)
    surf = surf.with_data(point_data={"h": surf.vertices[:, 2].copy()})
    assert registry.legend_entries(ms, surf) == registry.legend_entries(plain, surf) == [("tint", "h")]
