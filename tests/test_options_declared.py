"""Options declared once and layer kinds registered once: the API, the spec and the command line
reach exactly the options the declaration says (core/options.py LAYER_OPTIONS), with its
defaults; the docs tables are the generated ones; every kind of the registry has its spec
model, builder and render pass. No GPU, no rendering: each check is a table against a table."""

import argparse
import inspect
import re
from pathlib import Path

import numpy as np
import pytest

import decalmaps as dm
from decalmaps.app import cli, layer_options
from decalmaps.core import options
from decalmaps.core.options import LAYER_OPTIONS, Option
from decalmaps.scene import builder, spec
from decalmaps.scene.layers import registry

ROOT = Path(__file__).resolve().parents[1]
FACES = {"api", "spec", "cli"}
#: the layer classes of each declared owner
CLASSES = {
    "DecalLayer": dm.DecalLayer,
    "ColormapLayer": dm.ColormapLayer,
    "PointLayer": dm.PointLayer,
    "LabelLayer": dm.LabelLayer,
    "ImageLayer": dm.ImageLayer,
    "MultiscaleDecalLayer": dm.MultiscaleDecalLayer,
}
#: the parser group of each owner's options, the options that make its layer on the command
#: line, and the group's options that are not the layer's; None: the command line has no such layer
GROUPS = {
    "DecalLayer": ("decal layer", ["--decals", "arrow"], cli.BUILT_SCENE_OPTIONS),
    "ColormapLayer": ("colour-map layer", ["--scalars", "h"], cli.BUILT_SCENE_OPTIONS),
    "ImageLayer": ("image layer and lenses", ["--image", "e.png"], {"lens"}),
    "PointLayer": None,
    "LabelLayer": None,
    # its own options in a group of their own, its mappings in the decal layer's group
    "MultiscaleDecalLayer": (
        ("multiscale decal layer", "decal layer"),
        ["--decals", "arrow", "--multiscale"],
        {"multiscale"} | cli.BUILT_SCENE_OPTIONS | cli._MULTISCALE_REFUSED,
    ),
}
GROUP_NAMES = {
    "placement", "size", "appearance", "image pick", "orientation", "parametrization", "method", "events",
    "text", "data", "multiscale",
}  # fmt: skip


def test_every_layer_kind_is_declared():
    assert set(CLASSES) == set(LAYER_OPTIONS) == {k.cls.__name__ for k in registry.KINDS}


def _declared(owner, face):
    return {n for n, o in LAYER_OPTIONS[owner].items() if face in o.faces}


def _cli_dests(command, owner="DecalLayer"):
    """The destinations of a command's parser in ``owner``'s group (what is not the layer's apart):
    none for a kind the command line does not draw."""
    if GROUPS[owner] is None:
        return set()
    parser = cli._build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction)).choices[command]
    titles = GROUPS[owner][0]
    titles = (titles,) if isinstance(titles, str) else titles
    dests = {a.dest for g in sub._action_groups if g.title in titles for a in g._group_actions}
    return dests - GROUPS[owner][2]


def _all_cli_dests(command):
    parser = cli._build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction)).choices[command]
    return {a.dest for a in sub._actions}


@pytest.mark.parametrize("owner", sorted(LAYER_OPTIONS))
def test_every_declared_option_reaches_its_faces_and_no_other(owner):
    declared = LAYER_OPTIONS[owner]
    for name, o in declared.items():
        assert set(o.faces) <= FACES and o.faces, (name, o.faces)
        assert set(o.faces) == FACES or o.why, f"{name} is face-specific ({o.faces}) without saying why"
        assert o.form in options.FORMS, (name, o.form)
        assert o.group in GROUP_NAMES, (name, o.group)
        assert o.help, name
    params = inspect.signature(CLASSES[owner].__init__).parameters
    assert set(params) - {"self"} == _declared(owner, "api")
    fields = set(spec.LAYER_SPECS[registry.kind_of(CLASSES[owner]).name].model_fields) - {"type"}
    assert fields == _declared(owner, "spec")
    for command in ("render", "view", "export"):
        assert _cli_dests(command, owner) == {declared[n].dest for n in _declared(owner, "cli")}, command
    if GROUPS[owner] is None:  # a kind without a command-line form says why on every option
        assert not _declared(owner, "cli") and all(o.why for o in declared.values())


@pytest.mark.parametrize("owner", sorted(LAYER_OPTIONS))
def test_the_constructor_and_the_spec_default_to_the_declaration(owner):
    params = inspect.signature(CLASSES[owner].__init__).parameters
    model = spec.LAYER_SPECS[registry.kind_of(CLASSES[owner]).name]
    for name, o in LAYER_OPTIONS[owner].items():
        if "api" in o.faces and params[name].default is not inspect.Parameter.empty:
            assert params[name].default == o.default, name
        if "spec" in o.faces and not model.model_fields[name].is_required():
            assert model.model_fields[name].default == spec.spec_default(o), name


#: a command-line value of each form, and the spec value it stands for
_TYPED = {
    "number": (["3"], 3),
    "choice": None,  # its last choice
    "images": (["arrow,disc"], ["arrow", "disc"]),
    "grid": (["1", "2"], [1, 2]),
    "attribute": (["h"], "h"),
    "attributes": (["h,g"], ["h", "g"]),
    "norm": (["log"], "log"),
    "norms": (["log,linear"], ["log", "linear"]),
    "range": (["0.5", "2"], [0.5, 2.0]),
    "ranges": (["0.5", "2"], [0.5, 2.0]),
    "colour": (["h"], "h"),
    "cmap": (["magma"], "magma"),
    "alpha": (["0.25"], 0.25),
    "spacing": (["0.1,0.2"], [0.1, 0.2]),
    "centers": (["poisson"], "poisson"),
    "orient": (["1,0,0"], [1.0, 0.0, 0.0]),
    "zoom": (["0.5"], 0.5),
    "image": (["f.png"], "f.png"),
    "uv": (["u.npy"], "u.npy"),
    "word": (["cells"], "cells"),
}


@pytest.mark.parametrize("owner", sorted(LAYER_OPTIONS))
def test_each_command_line_option_lands_in_its_spec_field(owner):
    tag = registry.kind_of(CLASSES[owner]).name
    for dest, o in layer_options.cli_options(owner).items():
        flag = "--" + dest.replace("_", "-")
        if o.form in ("flag", "halo"):
            argv, want = [], True
        elif o.form == "choice":
            argv, want = [o.choices[-1]], o.choices[-1]
        else:
            argv, want = _TYPED[o.form]
        args = cli.parse_args(["render", "m.obj", *GROUPS[owner][1], flag, *argv, "-o", "a.png"])
        table = next(L for L in cli.spec_from_args(args)["layers"] if L["type"] == tag)
        assert table[o.name] == want, (flag, table)
        if tag == "multiscale":  # its mappings are the decal layer's options; its own not over a spec
            shared = dest in layer_options.cli_options("DecalLayer")
            assert cli.SPEC_FIELDS.get(dest) == (f"decals.{o.name}" if shared else None), dest
        else:
            assert cli.SPEC_FIELDS[dest] == f"{tag}.{o.name}"


def test_a_new_declaration_reaches_the_spec_the_command_line_and_the_checks(monkeypatch):
    """Adding an option is one declaration (and the constructor's keyword): what the two
    engineers adding ``exact`` and a multiscale layer rely on."""
    table = dict(LAYER_OPTIONS["DecalLayer"])
    table["exact"] = Option("exact", bool, False, form="flag", group="method", help="exact geodesic distance")
    table["levels"] = Option("levels", int, 3, 1, 8, group="size", help="levels of the pyramid")
    monkeypatch.setitem(LAYER_OPTIONS, "DecalLayer", table)
    model = spec._layer_model("DecalSpec", "DecalLayer", "decals", "")
    assert model.model_fields["exact"].default is False and model.model_fields["levels"].default == 3
    parser = argparse.ArgumentParser()
    layer_options.add_layer_options(parser.add_argument_group("decal layer"), "DecalLayer")
    args = parser.parse_args(["--decals", "disc", "--exact", "--levels", "5"])
    assert layer_options.layer_from_args(args, "DecalLayer", "decals") | {"type": "decals"} == {
        "type": "decals",
        "decals": ["disc"],
        "exact": True,
        "levels": 5,
        "deform": False,
        "normal_map": False,
    }
    layer = dm.DecalLayer("disc")
    layer.levels = 4  # no _check_levels: the declaration checks it
    with pytest.raises(dm.DecalmapsError, match=r"levels must be in \[1, 8\], got 9"):
        layer.levels = 9
    with pytest.raises(dm.DecalmapsError, match="method must be one of"):
        layer.method = "fast"


def test_declared_choices_are_checked_with_the_declarations_words():
    o = LAYER_OPTIONS["DecalLayer"]["criterion"]
    assert o.check("paper") == "paper"
    for bad in ("Paper", 1, None, True):
        with pytest.raises(dm.DecalmapsError, match=r"criterion must be one of \('overlap', 'paper'\)"):
            o.check(bad)
    assert LAYER_OPTIONS["DecalLayer"]["debug"].check(None) is None  # optional


def _between(path, marker):
    text = path.read_text(encoding="utf-8")
    m = re.search(rf"<!-- {marker} -->\n(.*?)<!-- /{marker} -->", text, re.S)
    assert m, f"{path.name} has no <!-- {marker} --> block"
    return m.group(1)


@pytest.mark.parametrize("owner", sorted(LAYER_OPTIONS))
def test_the_docs_option_table_is_the_generated_one(owner):
    got = _between(ROOT / "docs" / "layers.md", f"options:{owner}")
    assert got == options.markdown_table(owner), (
        "docs/layers.md's table is stale: python -m decalmaps.app.layer_options docs/layers.md docs/architecture.md"
    )


@pytest.mark.parametrize("owner", sorted(LAYER_OPTIONS))
def test_architecture_md_lists_every_option_a_face_lacks_or_names_otherwise(owner):
    """docs/architecture.md's table, read back row by row against the declaration: an API
    keyword without a same-named command-line option is listed there, and only those."""
    block = _between(ROOT / "docs" / "architecture.md", f"faces:{owner}")
    assert block == options.face_table(owner)
    rows = [r.strip("|").split("|") for r in block.strip().splitlines()[2:]]
    listed = {}
    for name, api, spec_, cli_, _ in (map(str.strip, r) for r in rows):
        listed[name.strip("`")] = (api == "yes", spec_ == "yes", cli_.strip("`"))
    for name, o in LAYER_OPTIONS[owner].items():
        flag = "--" + o.dest.replace("_", "-") if "cli" in o.faces else "no"
        same = set(o.faces) == FACES and o.dest == o.name
        assert (name not in listed) == same, name
        if not same:
            assert listed[name] == ("api" in o.faces, "spec" in o.faces, flag), name
    # and the claim above the table: every other API keyword has a same-named option
    parser_flags = _cli_dests("render", owner)
    for name in _declared(owner, "api") - set(listed):
        assert name in parser_flags, name


def test_the_registry_is_the_one_list_of_kinds():
    from decalmaps.render import passes, resources

    names = [k.name for k in registry.KINDS]
    assert list(spec.LAYER_SPECS) == names == list(builder.BUILDERS)
    for k in registry.KINDS:
        assert spec.LAYER_SPECS[k.name].__name__ == k.spec
        res, _ = passes.LAYER_PASSES[k.cls]  # the GPU side's table names the same resources
        assert (res if isinstance(res, str) else res.__name__) == k.resources
        assert not isinstance(res, str) or hasattr(resources, res)
    # the GPU side may draw a subclass its own way (the multiscale decal layer: its own pass),
    # but every class it draws is a registered kind or a subclass of one
    kinds = {k.cls for k in registry.KINDS}
    assert kinds <= set(passes.LAYER_PASSES)
    assert all(registry.kind_of(cls) is not None for cls in set(passes.LAYER_PASSES) - kinds)
    from decalmaps.render import picking

    assert {k.picking for k in registry.KINDS} - {None} <= set(picking.PICKERS)


def test_a_subclass_is_its_base_kind_until_registered():
    class Multiscale(dm.DecalLayer):
        pass

    assert registry.kind_of(Multiscale).name == "decals"
    assert registry.kind_of(Multiscale("disc")) is registry.kind_named("decals")
    assert registry.kind_of(3) is None
    with pytest.raises(dm.DecalmapsError, match="layers\\[1\\] is a str, not a ColormapLayer, DecalLayer"):
        registry.check_layers([dm.DecalLayer("disc"), "disc"], "layers")
    with pytest.raises(dm.DecalmapsError, match="registered already"):
        registry.register(registry.kind_named("decals"))


def test_legend_entries_come_from_the_kind():
    surf = dm.shapes.icosphere(subdivisions=2)
    surf = surf.with_data(point_data={"h": surf.vertices[:, 2].copy(), "v": surf.vertices.copy()})
    layer = dm.DecalLayer(dm.DecalMap(["disc", "arrow"]), image_by="h", scale="h", tint="h", orient="v")
    assert registry.legend_entries(layer, surf) == [("decals", "h"), ("size", "h"), ("tint", "h")]
    layer.image_by = None  # no image key: the orientation field gets one
    assert registry.legend_entries(layer, surf) == [("size", "h"), ("tint", "h"), ("orient", "v")]
    layer.debug = "mask"
    assert registry.legend_entries(layer, surf) == [("debug", None)]
    assert registry.legend_entries(dm.ColormapLayer("h"), surf) == [("cmap", "h")]
    pts = dm.PointLayer(np.zeros((2, 3)), color="h")
    assert registry.legend_entries(pts, surf) == [("points", "h")]


def test_log_switches_the_scales_the_kind_declares():
    surf = dm.shapes.icosphere(subdivisions=2)
    z = surf.vertices[:, 2] + 2.0
    surf = surf.with_data(point_data={"h": z, "c": (z > 2).astype(float)})
    scene = dm.Scene(
        surf,
        layers=[
            dm.ColormapLayer("h"),
            dm.ColormapLayer("h", categorical=True),
            dm.DecalLayer("disc", scale="h", opacity="h", scale_norm="symlog"),
        ],
    )
    args = argparse.Namespace(log=True, norm=None, scale_norm=None, opacity_norm="linear", image_norm=None)
    cli._apply_log(scene, args)
    a, b, d = scene.layers
    assert a.norm.kind == "log" and b.norm.is_linear  # categories asked for keep their codes
    assert d.scale_norm.kind == "symlog"  # not linear: the user's scale stays
    assert d.opacity_norm.is_linear  # given on the command line


def test_declared_choices_are_the_code_s():
    """Choices the declaration repeats (core/ sits below the modules that define them)."""
    from decalmaps.decals import param, sublayers
    from decalmaps.scene.layers import debug
    from decalmaps.scene.layers.decal import METHODS

    d = LAYER_OPTIONS["DecalLayer"]
    assert d["estimator"].choices == param.ESTIMATORS
    assert d["criterion"].choices == tuple(sublayers.CRITERIA)
    assert d["debug"].choices == tuple(debug.DEBUG_VIEWS)
    assert d["method"].choices == METHODS
