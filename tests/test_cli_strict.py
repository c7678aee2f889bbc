"""The command line never ignores an option: with a spec every option overrides it (or fails
naming why), options that need another fail in one line, names are never abbreviated, and a
missing companion file (INIT, restart) is named with the fix. Cases come from the parser itself,
so an option added later cannot escape."""

import argparse
import shutil
from pathlib import Path

import numpy as np
import pytest

from decalmaps.app import cli
from decalmaps.core.errors import DecalmapsError

#: a value for each option whose type alone does not say what to give (a string); numbers,
#: flags and choices are generated. An option missing here fails the test: give it a value.
SAMPLES = {
    "steps": ["0:2"],
    "point_data": ["extra=x"],
    "cell_data": ["cells=CELLS.npy"],
    "up": ["0,1,0"],
    "property": ["PERMX.GRDECL"],
    "step_file": ["PRESSURE--20180101.roff"],
    "scalars": ["across"],
    "cmap": ["magma"],
    "decals": ["arrow,disc"],
    "image_by": ["across"],
    "centers": ["poisson"],
    "spacing": ["0.05"],
    "importance": ["height"],
    "scale": ["height"],
    "decal_opacity": ["height"],
    "tint": ["height"],
    "tint_cmap": ["plasma"],
    "orient": ["1,0,0"],
    "image": ["OTHER.png"],
    "image_uv": ["UV.npy"],
    "lens": ["10,20,30:colormap"],
    "position": ["1,2,9"],
    "target": ["0.5,0,0"],
    "background": ["black"],
    "surface_color": ["red"],
    "scheduler": ["tcp://nowhere:8786"],
    "title": ["T"],
    "screenshot": ["shot.png"],
    "output": ["out.png"],
    "fov": ["45"],
    "out": ["elsewhere"],
    "only": ["1"],
    "methods": ["floor,tiled"],
    "norm": ["log"],
    "scale_norm": ["symlog:0.5"],
    "opacity_norm": ["power:0.5"],
    "tint_norm": ["log"],
    "image_norm": ["log"],
    "nan_color": ["magenta"],
    "legend_loc": ["lower left"],
    "furniture": ["off"],
    "exact": ["auto"],
    "members": ["cells"],
    "where": ["PORO > 0.1"],
    "zones": ["Valysar,Therys"],
    "regions": ["WestLowland"],
    "well": ["WELL.rmswell:PHIT"],
    "horizon": ["TOP.gri"],
    "fault": ["F5.ts"],
    "outline": ["OUTLINE.pol"],
    "margin": ["0.1"],
}

#: options that need another one, given in the same case (the rest of the option's meaning)
COMPANIONS = {
    "b": ["--estimator", "isophotic"],
    "importance": ["--centers", "importance"],
    "spacing": ["--centers", "poisson"],
    "opacity_range": ["--decal-opacity", "height"],
    "opacity_factor": ["--decal-opacity", "height"],
    "tint_cmap": ["--tint", "height"],
    "cut": ["--k-range", "1", "2"],
    "grid": ["--image-by", "across,height"],
    "image_clim": ["--image-by", "across"],
    "multiscale": ["--decals", "disc"],
    **{d: ["--decals", "disc", "--multiscale"] for d in cli._MULTISCALE_OWN_CLI},
}

SPEC = """
[surface]
{surface}
point_data = {{ height = "z", across = "x" }}

[[layers]]
type = "image"
image = "IMAGE.png"
opacity = 0.8

[[layers]]
type = "colormap"
scalars = "height"
cmap = "YlGnBu"
clim = [-1.4, 1.4]

[[layers]]
type = "decals"
decals = ["rings"]
centers = "uniform"
n_decals = 150
radius = 0.1
scale = "across"
orient = "across"
tint = "orange"
estimator = "cosine"
seed = 4

[camera]
azimuth = 10
elevation = 15

[render]
width = 200
height = 160
"""


@pytest.fixture
def specs(tmp_path):
    mesh = tmp_path / "mesh.toml"
    mesh.write_text(SPEC.format(surface='shape = "bumpy_sphere"'))
    grid = tmp_path / "grid.toml"
    grid.write_text(SPEC.format(surface='file = "MODEL.GRDECL"\ngrid = { z_scale = 2 }').replace("point_data", "# "))
    return {"mesh": mesh, "grid": grid}


def _subparsers():
    parser = cli._build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return sub.choices


def _options(command):
    return [a for a in _subparsers()[command]._actions if a.option_strings and not isinstance(a, argparse._HelpAction)]


def _value(action) -> list:
    """Arguments of one use of ``action`` that differ from its default and from the test spec."""
    flag = max(action.option_strings, key=len)
    if action.nargs == 0:
        return [flag]
    if action.dest in SAMPLES:
        return [flag, *SAMPLES[action.dest]]
    if action.choices:
        return [flag, [c for c in action.choices if c != action.default][-1]]
    n = action.nargs if isinstance(action.nargs, int) else 1
    if action.type is int:
        return [flag, *[str(k + 2) for k in range(n)]]
    if action.type is float:
        return [flag, *[f"{0.37 + 0.11 * k:g}" for k in range(n)]]
    pytest.fail(f"{flag}: give tests/test_cli_strict.py SAMPLES a value for it")


def _resolve(argv):
    return cli.resolve_spec(cli.parse_args(argv))[0].model_dump()


def _leaves(d, path=()):
    if isinstance(d, dict):
        for k, v in d.items():
            yield from _leaves(v, (*path, k))
    elif isinstance(d, list) and d and all(isinstance(x, dict) for x in d):
        for i, v in enumerate(d):
            yield from _leaves(v, (*path, i))
    else:
        yield path, d


SCENE_COMMANDS = ("render", "view", "export")


@pytest.mark.parametrize("command", SCENE_COMMANDS)
def test_every_option_given_with_a_spec_overrides_it_or_names_the_conflict(specs, command):
    checked, refused = 0, []
    bases = {name: _resolve([command, str(path)]) for name, path in specs.items()}
    for action in _options(command):
        if action.dest in cli.COMMAND_OPTIONS | cli.BUILT_SCENE_OPTIONS:
            continue  # checked below: they act on the command or the built scene, with or without a spec
        which = "grid" if cli.SPEC_FIELDS.get(action.dest, "").startswith("grid.") else "mesh"
        spec, base = specs[which], bases[which]
        argv = [command, str(spec), *COMPANIONS.get(action.dest, []), *_value(action)]
        flag = max(action.option_strings, key=len)
        try:
            got = _resolve(argv)
        except DecalmapsError as exc:
            # a refusal names the option, in one line; the options the CLI knows all apply here
            assert flag in str(exc) and "\n" not in str(exc), (flag, str(exc))
            assert action.dest not in cli.SPEC_FIELDS, f"{flag} refused: {exc}"
            refused.append(flag)
            continue
        changed = {p for p, v in _leaves(got) if dict(_leaves(base)).get(p, "<absent>") != v}
        changed |= {p for p, _ in _leaves(base) if p not in dict(_leaves(got))}
        assert changed, f"{flag} given with a spec changed nothing in the scene spec"
        if action.dest not in cli.SPEC_FIELDS:
            checked += 1
            continue  # an option the table does not know yet: found by what it changes
        section, _, name = cli.SPEC_FIELDS[action.dest].partition(".")
        if section in ("colormap", "decals", "image"):
            layer = next(i for i, L in enumerate(got["layers"]) if L["type"] == section)
            assert any(p[:3] == ("layers", layer, name) for p in changed), (flag, changed)
        elif section == "grid":
            assert any(p[:3] == ("surface", "grid", name) for p in changed), (flag, changed)
        elif section != "lenses":
            assert any(p[:2] == (section, name) for p in changed), (flag, changed)
        checked += 1
    assert checked >= 40, refused


def test_the_image_layer_options_need_an_image_layer(specs, tmp_path):
    spec = tmp_path / "no_image.toml"
    text = specs["mesh"].read_text()
    spec.write_text(text.replace('type = "image"\nimage = "IMAGE.png"\nopacity = 0.8\n\n[[layers]]\n', ""))
    with pytest.raises(DecalmapsError, match=r"^--image-opacity: .*no image layer.*give --image too$"):
        _resolve(["render", str(spec), "--image-opacity", "0.3"])
    got = _resolve(["render", str(spec), "--image", "pic.png", "--image-opacity", "0.3"])
    assert got["layers"][0]["type"] == "image" and got["layers"][0]["opacity"] == 0.3
    assert got["layers"][0]["image"] == str(Path("pic.png").resolve())  # the working folder's file


def test_given_values_land_exactly(specs):
    got = _resolve(["render", str(specs["mesh"]), "--scalars", "across", "--cmap", "magma", "--azimuth", "10"])
    cmap = got["layers"][1]
    assert (cmap["scalars"], cmap["cmap"]) == ("across", "magma")
    assert cmap["clim"] is None  # the spec's range was the old attribute's
    assert got["camera"]["azimuth"] == 10 and got["camera"]["elevation"] == 15
    # an option given at its default value still overrides (the spec says 15, the default is 20)
    assert _resolve(["render", str(specs["mesh"]), "--elevation", "20"])["camera"]["elevation"] == 20
    assert _resolve(["render", str(specs["mesh"]), "--estimator", "euclidean"])["layers"][2]["estimator"] == "euclidean"
    got = _resolve(["render", str(specs["mesh"]), "--width", "1280", "--no-edge-aa", "--ssaa", "2"])
    assert (got["render"]["width"], got["render"]["height"]) == (1280, 160)
    assert got["render"]["edge_aa"] is False and got["render"]["ssaa"] == 2
    got = _resolve(["render", str(specs["mesh"]), "--point-data", "extra=y", "--lens", "1,2,3:decals"])
    assert got["surface"]["point_data"] == {"height": "z", "across": "x", "extra": "y"}
    assert got["lenses"][0]["layers"] == [2]


def test_a_spec_without_colormap_gets_the_command_lines_under_its_decals(specs, tmp_path):
    spec = tmp_path / "decals_only.toml"
    text = specs["mesh"].read_text().replace('type = "colormap"\nscalars = "height"\ncmap = "YlGnBu"\n', "")
    spec.write_text(text.replace("clim = [-1.4, 1.4]\n\n[[layers]]\n", ""))
    got = _resolve(["render", str(spec), "--scalars", "height", "--cmap", "magma"])
    assert [L["type"] for L in got["layers"]] == ["image", "colormap", "decals"]
    assert got["layers"][1]["cmap"] == "magma"


def test_command_options_are_the_documented_few():
    """Every option of a scene command is a scene option (in the table of spec fields, or found
    by the field it changes) or one of the few that act on the command itself (output, ...)."""
    for command in SCENE_COMMANDS:
        for action in _options(command):
            if action.dest in cli.SPEC_FIELDS or action.dest in cli.COMMAND_OPTIONS | cli.BUILT_SCENE_OPTIONS:
                continue
            args = cli.parse_args([command, "mesh.obj", *COMPANIONS.get(action.dest, []), *_value(action)])
            assert cli._fields_of(action.dest, args, cli._full_spec(args)), action.dest
    assert cli.COMMAND_OPTIONS <= {a.dest for c in SCENE_COMMANDS for a in _options(c)}


def test_log_applies_to_a_spec_scene(specs):
    """--log acts on the built scene: with a spec, its continuous mappings take a log scale and
    its categorical ones keep theirs; the spec's own clim makes the sphere's negative heights
    drawable (they clip to its low end) rather than an error."""
    from PIL import Image

    Image.new("RGB", (4, 4), "gray").save(specs["mesh"].parent / "IMAGE.png")
    args = cli.parse_args(["render", str(specs["mesh"]), "--log", "-o", "x.png"])
    scene = cli._scene_from_args(args)[0]
    kinds = {type(L).__name__: L for L in scene.layers}
    assert kinds["DecalLayer"].scale_norm.kind == "log"  # across
    assert kinds["ColormapLayer"].norm.kind == "log"
    assert kinds["ImageLayer"] is not None  # an image drape maps no data: untouched
    plain = cli._scene_from_args(cli.parse_args(["render", str(specs["mesh"]), "-o", "x.png"]))[0]
    assert all(getattr(L, "norm", None) is None or L.norm.is_linear for L in plain.layers)


def test_animate_keeps_a_specs_legend(specs, tmp_path):
    spec = specs["mesh"].read_text().replace("[render]", '[render]\nlegend = "upper left"')
    (tmp_path / "legend.toml").write_text(spec)
    assert cli._spec_legend(tmp_path / "legend.toml") == "upper left"
    args = cli.parse_args(["animate", str(tmp_path / "legend.toml"), "-o", str(tmp_path / "m.gif")])
    assert cli._legend_of(args, cli._spec_legend(args.mesh)) == "upper left"
    assert cli._spec_legend(specs["mesh"]) is False and cli._spec_legend("demo") is False


def test_animate_options_apply_to_a_spec(specs, tmp_path):
    parser = cli._build_parser()
    for argv, size in (([], (200, 160)), (["--width", "64"], (64, 160)), (["--height", "48"], (200, 48))):
        args = parser.parse_args(["animate", str(specs["mesh"]), "-o", str(tmp_path / "m.gif"), *argv])
        assert cli._movie_size(args) == size
    args = parser.parse_args(["animate", "demo", "-o", str(tmp_path / "m.gif")])
    assert cli._movie_size(args) == (640, 512)
    # every animate option reaches the command: none is left at a silent default
    for action in _options("animate"):
        args = cli.parse_args(["animate", "demo", "-o", "m.gif", *_value(action)])
        assert action.dest in args.given


@pytest.mark.parametrize("command", [*SCENE_COMMANDS, "animate", "demo", "bench", "study", "figures", "data"])
def test_option_names_are_never_abbreviated(command, capsys):
    positional = {"animate": ["demo", "-o", "m.gif"], "bench": ["table1"], "study": ["geodesic"], "data": ["list"]}
    head = [command, *positional.get(command, ["demo"] if command in SCENE_COMMANDS else [])]
    options = {s for a in _subparsers()[command]._actions for s in a.option_strings}
    tried, long = 0, 0
    for name in sorted(options):
        if not name.startswith("--") or len(name) < 5:
            continue
        long += 1
        prefix = name[:-1]
        if prefix in options:
            continue
        action = next(a for a in _subparsers()[command]._actions if name in a.option_strings)
        value = _value(action)[1:]
        with pytest.raises(SystemExit) as exc:
            cli._build_parser().parse_args([*head, prefix, *value])
        assert exc.value.code == 2, name
        tried += 1
    assert tried >= min(long, 2)
    assert "unrecognized arguments" in capsys.readouterr().err


def test_surface_is_not_surface_color(capsys):
    with pytest.raises(SystemExit):
        cli.parse_args(["render", "m.obj", "--surface", "other.obj"])
    assert "--surface other.obj" in capsys.readouterr().err


def _dependency_cases():
    """(option arguments, the option at fault, the option named as needed) for each layer option
    without its layer, each field-level dependency and each grid option on a mesh: from the
    tables the CLI checks, so a new entry is tested too."""
    actions = {a.dest: a for a in _options("render")}
    cases = []
    for dest, where in cli.SPEC_FIELDS.items():
        section = where.partition(".")[0]
        if dest not in actions:
            continue
        flag = _value(actions[dest])[0]
        if section in cli._LAYER_OPTION and cli._LAYER_OPTION[section] != flag:
            cases.append((_value(actions[dest]), flag, cli._LAYER_OPTION[section]))
        if section == "grid":
            cases.append((_value(actions[dest]), flag, "a reservoir grid file"))
    for dest, _, needed in cli._NEEDS:
        if dest == "n_decals":
            continue  # a bare decal layer places uniformly, where a count is meaningful (below)
        placed = ["--centers", "uniform"] if dest == "spacing" else []  # auto (the default) takes a spacing
        cases.append(
            (["--decals", "arrow", *placed, *_value(actions[dest])], _value(actions[dest])[0], needed.split(" (")[0])
        )
    cases.append(
        (["--decals", "arrow", "--n-decals", "9", "--centers", "pts.npy"], "--n-decals", "--centers auto|uniform")
    )
    return cases


def test_options_that_need_another_fail_in_one_line_naming_both():
    cases = _dependency_cases()
    assert len(cases) > 40
    for argv, flag, needed in cases:
        with pytest.raises(DecalmapsError) as exc:
            _resolve(["render", "mesh.obj", *argv])
        msg = str(exc.value)
        assert "\n" not in msg and flag in msg and needed in msg, (argv, msg)
    with pytest.raises(DecalmapsError, match=r"^--cut needs --i-range, --j-range, --k-range or --box$"):
        _resolve(["render", "model.grdecl", "--cut"])
    with pytest.raises(DecalmapsError, match=r"^--cmap: the demo's layers"):
        cli._scene_from_args(cli.parse_args(["render", "demo", "--cmap", "magma"]))


def test_the_command_line_overrides_a_spec_in_the_image(ctx, tmp_path):
    """`render spec --scalars across --cmap magma` draws what a spec saying so draws."""
    import decalmaps as dm
    from decalmaps.scene.builder import build_scene

    spec = tmp_path / "s.toml"
    spec.write_text(
        '[surface]\nshape = "bumpy_sphere"\npoint_data = { height = "z", across = "x" }\n'
        '[[layers]]\ntype = "colormap"\nscalars = "height"\n[render]\nwidth = 64\nheight = 48\n'
    )
    want = tmp_path / "w.toml"
    want.write_text(spec.read_text().replace('scalars = "height"', 'scalars = "across"\ncmap = "magma"'))
    images = []
    for s, extra in ((spec, ["--scalars", "across", "--cmap", "magma"]), (want, []), (spec, [])):
        resolved, root, _ = cli.resolve_spec(cli.parse_args(["render", str(s), *extra]))
        images.append(dm.Renderer(width=64, height=48, context=ctx).render(build_scene(resolved, root)))
    assert np.array_equal(images[0], images[1]) and not np.array_equal(images[0], images[2])


# ------------------------------------------------------------------ companion files


@pytest.fixture
def brugge_egrid(tmp_path, need):
    src = need("reservoir/brugge/BRUGGE_0000.EGRID")
    dst = tmp_path / Path(src).name
    shutil.copy(src, dst)
    return dst


def test_an_egrid_without_its_init_names_the_file_and_the_fix(brugge_egrid, capsys):
    from decalmaps.core.grid_io import read_grid

    init = brugge_egrid.with_suffix(".INIT")
    # the command line's words, in one line
    assert cli.main(["render", str(brugge_egrid), "--scalars", "PORO", "-o", str(brugge_egrid.parent / "x.png")]) == 1
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "'PORO'" in err and str(init) in err and "--property FILE" in err, err
    assert f"put {init.name} beside the grid" in err
    grid = read_grid(brugge_egrid)
    with pytest.raises(DecalmapsError) as exc:
        grid.values("PORO")
    assert str(init) in str(exc.value)
    with pytest.raises(DecalmapsError) as exc:
        grid.skin(step=3)
    msg = str(exc.value)
    assert "step 3" in msg and str(brugge_egrid.with_suffix(".UNRST")) in msg and ".X0000" in msg, msg
    assert "--property FILE" in msg and "\n" not in msg
    # with the INIT beside it, PORO is there and nothing is said missing
    shutil.copy(Path(need_path(brugge_egrid, ".INIT")), init)
    grid = read_grid(brugge_egrid, restart=False)
    assert "PORO" in grid.names and grid.missing == {}


def need_path(copy: Path, suffix: str) -> Path:
    from decalmaps.research.datasets import available

    return Path(available(f"reservoir/brugge/{copy.stem}{suffix}"))


def test_an_option_the_table_does_not_know_is_found_by_what_it_changes(specs, monkeypatch):
    """An option added to the parser and to spec_from_args, but not (yet) to SPEC_FIELDS, still
    overrides a spec and still needs its layer."""
    for dest in ("cmap", "z_scale", "azimuth"):
        monkeypatch.delitem(cli.SPEC_FIELDS, dest)
    got = _resolve(["render", str(specs["mesh"]), "--cmap", "magma", "--azimuth", "30"])
    assert got["layers"][1]["cmap"] == "magma" and got["camera"]["azimuth"] == 30
    got = _resolve(["render", str(specs["grid"]), "--z-scale", "7"])["surface"]
    assert got["z_scale"] == 7 and got["grid"].get("z_scale") is None  # the spec's grid z_scale 2 gives way
    with pytest.raises(DecalmapsError, match=r"^--cmap needs --scalars"):
        _resolve(["render", "m.obj", "--cmap", "magma"])
    with pytest.raises(DecalmapsError, match=r"^--where needs a reservoir grid file"):
        _resolve(["render", "m.obj", "--where", "PORO > 0.1"])


def test_every_attribute_option_may_name_a_coordinate(specs):
    """x, y and z name the vertices' coordinates wherever an option names an attribute, not
    only for --scalars (--image-by x failed with "no attribute 'x'")."""
    args = cli.parse_args(["render", "m.obj", "--decals", "arrow", "--image-by", "x,z", "--scale", "y", "-o", "a.png"])
    assert cli.spec_from_args(args)["surface"]["point_data"] == {"x": "x", "z": "z", "y": "y"}
    got = _resolve(["render", str(specs["mesh"]), "--scale", "z"])
    assert got["surface"]["point_data"]["z"] == "z"
