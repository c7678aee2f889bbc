"""Command line: ``decalmaps demo | render | view | export | bench | study | data | info``.

Option names are the Python API's (``--scalars --cmap --clim --opacity``), so what works on the
command line reads the same in a script. ``render`` and ``view`` turn their options into the same
:class:`~decalmaps.scene.spec.SceneSpec` that TOML files hold and call the one scene builder, so a
command line, its spec file and the same scene built in Python give the same image.
"""

from __future__ import annotations

import argparse
import functools
import signal
import sys
import time

from ..core.errors import DecalmapsError, NoGPUError, Terminated
from ..decals.placement import STRATEGIES
from ..scene.camera import VIEWS
from .layer_options import add_layer_options, cli_options, layer_from_args

__all__ = ["main", "spec_from_args", "parse_args", "merge_args", "check_dependencies", "resolve_spec"]


def _size_args(p):
    p.add_argument("--width", type=int, default=None, help="image width in pixels (default 1280, or the spec's)")
    p.add_argument("--height", type=int, default=None, help="image height in pixels (default 1024, or the spec's)")


def _ssaa_arg(p, default=None):
    p.add_argument(
        "--ssaa",
        type=int,
        default=default,
        metavar="S",
        help="supersample: draw at S times the size and average down (1 to 4; default 1, or the spec's)",
    )
    p.add_argument(
        "--no-edge-aa",
        dest="edge_aa",
        action="store_false",
        default=None,
        help="no edge anti-aliasing (exact colours at silhouettes and creases)",
    )


def _scene_args(p, demo=False):
    p.add_argument(
        "mesh",
        help="mesh file (OBJ, PLY, STL, OFF, VTK, VTU, VTP, ...), reservoir grid (EGRID, GRID, GRDECL, ROFF) or a scene spec (.toml, "
        "see docs/spec.md; options given then override the spec's fields)"
        + (" or 'demo' for the embedded demo (then the layer options are ignored)" if demo else ""),
    )
    g = p.add_argument_group("surface")
    g.add_argument(
        "--point-data",
        action="append",
        default=[],
        metavar="NAME=SOURCE",
        help="add a per-vertex attribute: x|y|z (a coordinate), FILE.npy, FILE.csv[:COLUMN]",
    )
    g.add_argument(
        "--cell-data",
        action="append",
        default=[],
        metavar="NAME=SOURCE",
        help="add a per-face attribute from FILE.npy or FILE.csv[:COLUMN]",
    )
    g.add_argument("--up", default=None, help="the surface's up axis x,y,z (default: +y for OBJ/PLY/OFF, else +z)")
    g = p.add_argument_group("reservoir grid (EGRID, GRID, GRDECL, ROFF; docs/reservoir.md)")
    g.add_argument(
        "--property",
        action="append",
        default=[],
        metavar="FILE",
        help="a property file of the grid (INIT, UNRST, GRDECL, ROFF); an EGRID's INIT and restart are found by name",
    )
    g.add_argument(
        "--step-file",
        action="append",
        default=[],
        metavar="FILE",
        help="a property file (ROFF, GRDECL) of one report step, its date in its name (repeatable, in date order)",
    )
    g.add_argument("--step", type=int, default=None, help="report step of the per-step properties (0-based)")
    g.add_argument(
        "--z-scale",
        type=float,
        default=None,
        help="vertical exaggeration (default: automatic for flat data, stated in the legend; 1 turns it off)",
    )
    for axis in "ijk":
        g.add_argument(
            f"--{axis}-range",
            nargs=2,
            type=int,
            metavar=("FIRST", "LAST"),
            help=f"only cells {axis.upper()} FIRST..LAST (1-based)",
        )
    g.add_argument("--box", nargs=6, type=float, metavar="V", help="only cells centred in X0 Y0 DEPTH0 X1 Y1 DEPTH1")
    g.add_argument("--cut", action="store_true", help="cut the range / box away instead of keeping it")
    g.add_argument("--where", default=None, metavar="EXPR", help="only cells where EXPR holds: 'PORO > 0.2 and ...'")
    g.add_argument("--zones", default=None, metavar="NAME,...", help="only cells of these zones (names or codes)")
    g.add_argument("--regions", default=None, metavar="NAME,...", help="only cells of these regions (names or codes)")
    for flag, what in (
        (
            "--well",
            "a well (RMS ASCII, or LAS with X, Y, TVD) drawn as a tube, coloured by LOG (NORM: linear or log); +LAS adds a LAS file's logs",
        ),
        ("--horizon", "a horizon (Irap, ZMAP) drawn with the grid, coloured by depth"),
        ("--fault", "a fault surface (GOCAD TSurf) drawn with the grid"),
        ("--outline", "polygons (RMS / Irap ASCII) drawn as lines, draped on the first --horizon"),
    ):
        meta = "FILE[+LAS][:LOG[:NORM]]" if flag == "--well" else "FILE"
        g.add_argument(flag, action="append", default=[], metavar=meta, help=what + " (repeatable)")
    # generated from the colour-map layer's declaration (core/options.py LAYER_OPTIONS, docs/layers.md)
    g = p.add_argument_group("colour-map layer")
    add_layer_options(g, "ColormapLayer")
    g.add_argument(
        "--log",
        action="store_true",
        help="log scale on every continuous mapping named here (colour, size, opacity, tint, image pick) "
        "whose own --*-norm is not given; categorical attributes keep their codes",
    )
    # generated from the decal layer's declaration (core/options.py LAYER_OPTIONS, docs/layers.md)
    add_layer_options(p.add_argument_group("decal layer"), "DecalLayer")
    # the multiscale layer: the decal layer's options, plus its own (docs/multiscale.md)
    g = p.add_argument_group("multiscale decal layer")
    g.add_argument(
        "--multiscale",
        action="store_true",
        help="draw the decal layer as levels of decals, each the aggregate of the surface's data points "
        "(vertices or cells) it stands for, the level chosen by the zoom (docs/multiscale.md)",
    )
    add_layer_options(g, "MultiscaleDecalLayer", skip=set(cli_options("DecalLayer")))
    # generated from the image layer's declaration (core/options.py LAYER_OPTIONS, docs/layers.md)
    g = p.add_argument_group("image layer and lenses")
    add_layer_options(g, "ImageLayer")
    g.add_argument(
        "--lens",
        action="append",
        default=[],
        metavar="X,Y,R[:LAYERS]",
        help="a lens at pixel (X, Y) of radius R showing only LAYERS (comma-separated: image, colormap, "
        "decals; default none: the bare surface); repeatable",
    )
    g = p.add_argument_group("camera and look")
    g.add_argument(
        "--view",
        choices=list(VIEWS),
        default=None,
        help="named view (default iso: front, 30 degrees to the right, 20 above; y-up models face +z, "
        "z-up data are seen from the south)",
    )
    g.add_argument(
        "--azimuth",
        type=float,
        default=None,
        help="degrees to the right of --view; without --view, absolute about the up axis from +x (front: -90)",
    )
    g.add_argument(
        "--elevation", type=float, default=None, help="degrees above --view; without --view, above the horizon"
    )
    g.add_argument(
        "--margin", type=float, default=None, help="fraction of each side left around the surface (default 0.05)"
    )
    g.add_argument("--fov", type=float, default=30.0, help="vertical field of view in degrees")
    g.add_argument("--zoom", type=float, default=1.0, help="zoom factor from the fitted view (> 1 is closer)")
    g.add_argument("--position", default=None, help="camera position x,y,z (default: fitted)")
    g.add_argument("--target", default=None, help="camera target x,y,z (default: the surface's centre)")
    g.add_argument("--no-lighting", action="store_true", help="show colours unshaded")
    g.add_argument("--background", default="white", help="background colour")
    g.add_argument("--surface-color", default="lightgray", help="colour under the first layer")


def _vec(text, name):
    try:
        v = [float(x) for x in text.split(",")]
    except ValueError:
        raise DecalmapsError(f"{name}: expected x,y,z, got {text!r}") from None
    if len(v) != 3:
        raise DecalmapsError(f"{name}: expected three comma-separated numbers, got {text!r}")
    return v


def _sources(items, flag):
    out = {}
    for item in items:
        name, eq, source = item.partition("=")
        if not eq or not name or not source:
            raise DecalmapsError(f"{flag}: expected NAME=SOURCE, got {item!r}")
        out[name] = source
    return out


#: the options that name an attribute (x, y and z name the vertices' coordinates there)
_ATTRIBUTE_OPTIONS = ("scalars", "scale", "decal_opacity", "tint", "image_by", "importance")


def _coordinate_names(args, given=None) -> list:
    """The coordinates (x, y, z) the attribute options name, as point data to add; with
    ``given``, only those of the options given on the command line (over a spec)."""
    names = []
    for dest in _ATTRIBUTE_OPTIONS:
        value = getattr(args, dest, None)
        if isinstance(value, str) and (given is None or dest in given):
            names += [n for n in value.split(",") if n in ("x", "y", "z")]
    return list(dict.fromkeys(names))


def spec_from_args(args) -> dict:
    """The scene spec (as the dict a TOML file would hold) that ``render`` / ``view`` options
    describe; :func:`decalmaps.scene.spec.parse_spec` validates it."""
    point_data = _sources(args.point_data, "--point-data")
    for name in _coordinate_names(args):
        point_data.setdefault(name, name)
    surface = {"file": args.mesh, "point_data": point_data, "cell_data": _sources(args.cell_data, "--cell-data")}
    if args.up:
        surface["up"] = _vec(args.up, "--up")
    if args.z_scale is not None:
        surface["z_scale"] = args.z_scale
    grid = {
        "properties": args.property or None,
        "step_files": args.step_file or None,
        "step": args.step,
        "i_range": args.i_range,
        "j_range": args.j_range,
        "k_range": args.k_range,
        "box": [args.box[:3], args.box[3:]] if args.box else None,
        "cut": args.cut or None,
        "where": args.where,
        "zones": [z.strip() for z in args.zones.split(",") if z.strip()] if args.zones else None,
        "regions": [r.strip() for r in args.regions.split(",") if r.strip()] if args.regions else None,
        "wells": args.well or None,
        "horizons": args.horizon or None,
        "faults": args.fault or None,
        "outlines": args.outline or None,
    }
    if any(v is not None for v in grid.values()):
        surface["grid"] = {k: v for k, v in grid.items() if v is not None}
    layers = []
    if getattr(args, "image", None):
        layers.append(layer_from_args(args, "ImageLayer", "image"))
    if args.scalars:
        layers.append(layer_from_args(args, "ColormapLayer", "colormap"))
    if args.decals:
        if getattr(args, "multiscale", False):
            layers.append(layer_from_args(args, "MultiscaleDecalLayer", "multiscale"))
        else:
            layers.append(layer_from_args(args, "DecalLayer", "decals"))
    lenses = [_lens(text, layers) for text in getattr(args, "lens", [])]
    camera = {"azimuth": args.azimuth, "elevation": args.elevation, "fov": args.fov, "zoom": args.zoom}
    for key in ("view", "margin"):
        if getattr(args, key) is not None:
            camera[key] = getattr(args, key)
    if args.position:
        camera["position"] = _vec(args.position, "--position")
    if args.target:
        camera["target"] = _vec(args.target, "--target")
    render = {
        "width": args.width or 1280,
        "height": args.height or 1024,
        "background": args.background,
        "surface_color": args.surface_color,
        "lighting": not args.no_lighting,
        "legend": getattr(args, "legend_loc", None) or bool(getattr(args, "legend", False)),
        "furniture": getattr(args, "furniture", None) or "auto",
    }
    strip = lambda m: {k: v for k, v in m.items() if v is not None}  # noqa: E731 - None means "the default"
    out = {"surface": surface, "layers": [strip(L) for L in layers], "camera": camera, "render": render}
    if lenses:
        out["lenses"] = lenses
    return out


# ------------------------------------------------------------------ options given with a spec
# Precedence: an option given on the command line > the spec file > the defaults. Which options
# were given is found by parsing the command line a second time with every default replaced by a
# marker (argparse itself cannot tell `--azimuth 30` from no --azimuth). Each scene option writes
# one field of the spec: a layer's field goes to the spec's first layer of that type.


class _Unset(list):
    """The default of every option in the probe parse: an option still holding an empty one was
    not given (a list, so that repeatable options can append to their copy)."""


def parse_args(argv=None, parser=None) -> argparse.Namespace:
    """The parsed command line, with ``given``: the destinations of the options actually typed."""
    argv = sys.argv[1:] if argv is None else list(argv)
    args = (parser or _build_parser()).parse_args(argv)
    probe, optional = _build_parser(), set()
    for sub in _parsers(probe):
        for action in sub._actions:
            if not isinstance(action, (argparse._SubParsersAction, argparse._HelpAction)) and action.option_strings:
                action.default = _Unset()
                optional.add(action.dest)
    ns = probe.parse_args(argv)
    args.given = {k for k, v in vars(ns).items() if k in optional and not (isinstance(v, _Unset) and not v)}
    args.argv = argv  # animate's Dask workers parse the same command line again
    return args


def _parsers(parser):
    out = [parser]
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                out += _parsers(sub)
    return out


#: the multiscale layer's own command-line options (its mappings are the decal layer's); with
#: ``--multiscale`` they are refused over a spec file, so no spec field lists them
_MULTISCALE_OWN_CLI = {
    d: o for d, o in cli_options("MultiscaleDecalLayer").items() if d not in cli_options("DecalLayer")
}
#: the decal layer's command-line options that a multiscale layer does not take
_MULTISCALE_REFUSED = {d for d in cli_options("DecalLayer") if d not in cli_options("MultiscaleDecalLayer")}

#: the spec field each scene option sets: "section.field", a layer's as "TYPE.field"
SPEC_FIELDS = {
    "point_data": "surface.point_data",
    "cell_data": "surface.cell_data",
    "up": "surface.up",
    "property": "grid.properties",
    "step_file": "grid.step_files",
    "step": "grid.step",
    "z_scale": "surface.z_scale",
    "i_range": "grid.i_range",
    "j_range": "grid.j_range",
    "k_range": "grid.k_range",
    "box": "grid.box",
    "cut": "grid.cut",
    **{dest: f"colormap.{o.name}" for dest, o in cli_options("ColormapLayer").items()},
    **{dest: f"decals.{o.name}" for dest, o in cli_options("DecalLayer").items()},
    **{dest: f"image.{o.name}" for dest, o in cli_options("ImageLayer").items()},
    **{k: f"camera.{k}" for k in ("azimuth", "elevation", "fov", "zoom", "position", "target")},
    **{
        k: f"render.{k}"
        for k in ("width", "height", "background", "surface_color", "legend", "ssaa", "edge_aa", "furniture")
    },
    "legend_loc": "render.legend",
    "no_lighting": "render.lighting",
    "lens": "lenses",
}

#: options of a command, not of the scene: they act the same with or without a spec
COMMAND_OPTIONS = {"output", "screenshot", "exit_after", "form", "title", "no_image"}

#: options applied to the built scene (they need the attributes' kinds), with a spec too
BUILT_SCENE_OPTIONS = {"log"}

#: the option whose layer another layer option belongs to
_LAYER_OPTION = {"colormap": "--scalars", "decals": "--decals", "image": "--image"}

#: (option, what it needs in its layer, the option that gives it): a field-level dependency
_NEEDS = (
    ("scale_range", lambda L: L.get("scale") is not None, "--scale"),
    ("factor", lambda L: L.get("scale") is not None, "--scale"),
    ("opacity_range", lambda L: isinstance(L.get("opacity"), str), "--decal-opacity NAME (an attribute)"),
    ("opacity_factor", lambda L: isinstance(L.get("opacity"), str), "--decal-opacity NAME (an attribute)"),
    ("tint_cmap", lambda L: L.get("tint", "white") != "white", "--tint NAME (an attribute)"),
    ("deform", lambda L: L.get("orient") is not None, "--orient NAME (a vector attribute)"),
    ("image_clim", lambda L: L.get("image_by") is not None, "--image-by"),
    ("grid", lambda L: L.get("image_by") is not None, "--image-by NAME,NAME"),
    # the default placement, auto, is Poisson (by count, or by --spacing) up to 100,000 decals
    (
        "spacing",
        lambda L: L.get("centers", "auto") in ("auto", "poisson", "importance"),
        "--centers auto|poisson|importance",
    ),
    ("importance", lambda L: L.get("centers", "auto") == "importance", "--centers importance"),
    ("b", lambda L: L.get("estimator", "euclidean") == "isophotic", "--estimator isophotic"),
    ("n_decals", lambda L: L.get("centers", "auto") in STRATEGIES, "--centers " + "|".join(STRATEGIES)),
)


def _flag(dest: str) -> str:
    """The option's name on the command line (``edge_aa`` -> ``--no-edge-aa``)."""
    return _flags().get(dest, "--" + dest.replace("_", "-"))


@functools.lru_cache(maxsize=1)
def _flags() -> dict:
    return {
        a.dest: max(a.option_strings, key=len)
        for sub in _parsers(_build_parser())
        for a in sub._actions
        if a.option_strings and not isinstance(a, argparse._HelpAction)
    }


def _abs_source(text):
    """A file source of the command line (relative to the working folder) made absolute, so that
    it means the same inside a spec (whose paths are relative to the spec's folder)."""
    import os

    if not isinstance(text, str) or text in ("x", "y", "z") or text in STRATEGIES or text == "latlon":
        return text
    name, colon, column = text.partition(":") if ".csv:" in text.lower() else (text, "", "")
    if not os.path.splitext(name)[1]:  # a glyph, colour or attribute name, not a file
        return text
    return os.path.abspath(name) + colon + column


def _full_spec(args, **changes) -> dict:
    """:func:`spec_from_args` with placeholder layers, so that every layer option has a layer to
    land in, and no lenses (they are resolved against the merged layers)."""
    ns = argparse.Namespace(**{**vars(args), **changes})
    for dest in ("scalars", "decals", "image"):
        if getattr(ns, dest, None) is None:
            setattr(ns, dest, "_")
    ns.lens = []
    return spec_from_args(ns)


def _field(path: tuple, full: dict) -> str:
    """A path of :func:`spec_from_args`'s dict as a "section.field" of :data:`SPEC_FIELDS`."""
    if path[0] == "layers":
        return f"{full['layers'][path[1]]['type']}.{path[2]}"
    if path[:2] == ("surface", "grid"):
        return f"grid.{path[2]}"
    return f"{path[0]}.{path[1]}"


def _fields_of(dest: str, args, full: dict) -> list:
    """The spec fields an option writes: from :data:`SPEC_FIELDS`, else (an option this table
    does not know yet) those that change in :func:`spec_from_args` when the option is taken away.
    """
    if dest in SPEC_FIELDS:
        return [SPEC_FIELDS[dest]]
    out = []
    for probe in (None, []):
        try:
            without = _full_spec(args, **{dest: probe})
        except (TypeError, AttributeError, ValueError, DecalmapsError):
            continue
        a, b = dict(_leaf_paths(full)), dict(_leaf_paths(without))
        missing = object()
        out = sorted({_field(p, full) for p in a.keys() | b.keys() if a.get(p, missing) != b.get(p, missing)})
        break
    if not out:
        raise DecalmapsError(f"{_flag(dest)} cannot be combined with a spec file yet; set it in the spec")
    return out


def _leaf_paths(d, path=()):
    if isinstance(d, dict):
        for k, v in d.items():
            yield from _leaf_paths(v, (*path, k))
    elif isinstance(d, list) and path == ("layers",):
        for i, v in enumerate(d):
            yield from _leaf_paths(v, (*path, i))
    elif len(path) >= 2:
        yield path[: 3 if path[0] == "layers" or path[:2] == ("surface", "grid") else 2], d


def _cli_values(args) -> list:
    """(dest, "section.field", value) of every given scene option, as the spec field holds it:
    the command line's own translation (:func:`spec_from_args`), file paths made absolute."""
    full = _full_spec(args)
    layers = {L["type"]: L for L in full["layers"]}
    out = []
    for dest in sorted(args.given):
        if dest in COMMAND_OPTIONS | BUILT_SCENE_OPTIONS or dest in ("ssaa", "edge_aa", "width", "height", "lens"):
            continue
        for where in _fields_of(dest, args, full):
            section, _, field = where.partition(".")
            if section in layers:
                value = layers[section].get(field)
            elif section == "grid":
                value = full["surface"].get("grid", {}).get(field)
            else:
                value = full[section].get(field)
            if dest in ("decals", "image", "image_uv", "centers", "property", "step_file"):
                value = [_abs_source(v) for v in value] if isinstance(value, list) else _abs_source(value)
            elif dest in ("point_data", "cell_data"):
                value = {k: _abs_source(v) for k, v in value.items()}
            out.append((dest, where, value))
    return out


def check_dependencies(args, data: dict, *, spec: str | None = None) -> None:
    """Fail in one line when a given option needs another that is neither given nor (with a spec)
    in the spec: a layer option without its layer, a range without what it ranges over, a grid
    option on a mesh."""
    import os

    given = getattr(args, "given", set())
    types = {L.get("type") for L in data.get("layers", [])}
    where = f", neither given nor in {spec}" if spec else ""
    own = sorted(given & set(_MULTISCALE_OWN_CLI))
    if own and "multiscale" not in given:
        raise DecalmapsError(f"{_flag(own[0])} needs --multiscale (it sets the multiscale layer)")
    if "multiscale" in given:
        if "decals" not in given:
            raise DecalmapsError("--multiscale needs --decals (the images of its decals)")
        refused = sorted(given & _MULTISCALE_REFUSED)
        if refused:
            raise DecalmapsError(
                f"{_flag(refused[0])} does not apply with --multiscale: its levels place, size and order the decals"
            )
        types.add("decals")  # the decal layer's options set the multiscale layer
    sections, full = {}, None
    # the multiscale layer's own options are checked above (they are not combined with a spec)
    for dest in sorted(given - COMMAND_OPTIONS - BUILT_SCENE_OPTIONS - {"multiscale", *_MULTISCALE_OWN_CLI}):
        if dest in SPEC_FIELDS:
            sections[dest] = SPEC_FIELDS[dest].partition(".")[0]
            continue
        full = full or _full_spec(args)  # an option the table does not know yet: from what it changes
        try:
            sections[dest] = _fields_of(dest, args, full)[0].partition(".")[0]
        except DecalmapsError:
            pass
    for dest, section in sections.items():
        if section in _LAYER_OPTION and section not in types:
            raise DecalmapsError(f"{_flag(dest)} needs {_LAYER_OPTION[section]}{where} (it sets the {section} layer)")
    decal = next((L for L in data.get("layers", []) if L.get("type") in ("decals", "multiscale")), None)
    for dest, ok, needed in _NEEDS:
        if dest in given and decal is not None and not ok(decal):
            raise DecalmapsError(f"{_flag(dest)} needs {needed}{where}")
    grid_opts = [d for d, section in sections.items() if section == "grid"]
    surface_file = data["surface"].get("file")
    if grid_opts and (surface_file is None or _is_mesh_file(surface_file)):
        raise DecalmapsError(
            f"{_flag(grid_opts[0])} needs a reservoir grid file (EGRID, GRID, GRDECL, ROFF); "
            f"{os.path.basename(str(surface_file or data['surface'].get('shape')))} is not one"
        )
    grid = data["surface"].get("grid") or {}
    if "cut" in given and not any(grid.get(k) is not None for k in ("i_range", "j_range", "k_range", "box")):
        raise DecalmapsError(f"--cut needs --i-range, --j-range, --k-range or --box{where}")


def _is_mesh_file(name) -> bool:
    """Whether a file is a mesh by its name (a grid's format is read from its content, so any
    other name may hold one)."""
    import os

    from ..core.grid_io import is_grid_file

    if is_grid_file(name):
        return False
    suffix = os.path.splitext(str(name))[1].lower()
    try:
        import meshio

        known = set(meshio.extension_to_filetypes)
    except ImportError:  # pragma: no cover - meshio is a dependency
        known = set()
    return suffix in known | {".obj", ".vtp", ".ply", ".stl", ".off", ".vtk", ".vtu"}


def _insert_layer(data: dict, layer: dict) -> None:
    """A command line's layer added to a spec that has none of its type: images first, colour
    maps over them, decals on top; lenses' layer indices follow."""
    layers = data.setdefault("layers", [])
    kind = layer["type"]
    if kind == "image":
        pos = 0
    elif kind == "colormap":
        pos = max((i + 1 for i, L in enumerate(layers) if L.get("type") == "image"), default=0)
    else:
        pos = len(layers)
    layers.insert(pos, layer)
    for lens in data.get("lenses", []):
        lens["layers"] = [i + 1 if isinstance(i, int) and i >= pos else i for i in lens.get("layers", [])]


def merge_args(args, data: dict, *, spec: str) -> dict:
    """The spec ``data`` (a dict, as the TOML file holds it) with every given command-line
    option written over it: CLI > spec > defaults. A layer option sets the spec's first layer of
    its type; ``--scalars`` / ``--decals`` / ``--image`` add that layer when the spec has none;
    ``--point-data``, ``--cell-data`` and ``--property`` add to the spec's (a same-named attribute
    replaced); ``--lens`` replaces the spec's lenses. An option that cannot apply fails, naming
    it and why."""
    import copy

    given = getattr(args, "given", set())
    multiscale = sorted(given & {"multiscale", *_MULTISCALE_OWN_CLI})
    if multiscale:
        raise DecalmapsError(
            f"{_flag(multiscale[0])} cannot be combined with a spec file: give the spec a "
            '[[layers]] table with type = "multiscale" (docs/multiscale.md)'
        )
    data = copy.deepcopy(data)
    values = _cli_values(args)
    cli_layers = {L["type"]: L for L in spec_from_args(argparse.Namespace(**{**vars(args), "lens": []}))["layers"]}
    by_dest = {dest: value for dest, _, value in values}
    for dest, kind in (("image", "image"), ("scalars", "colormap"), ("decals", "decals")):
        if dest in given and not any(L.get("type") == kind for L in data.get("layers", [])):
            _insert_layer(data, {k: _abs_source(v) if k in ("image", "uv") else v for k, v in cli_layers[kind].items()})
            if kind == "decals":
                data["layers"][-1]["decals"] = by_dest["decals"]
                if "centers" in by_dest:
                    data["layers"][-1]["centers"] = by_dest["centers"]
    surface = data.setdefault("surface", {})
    given_fields = {
        kind: {w.partition(".")[2] for _, w, _ in values if w.startswith(kind + ".")} for kind in _LAYER_OPTION
    }
    for dest, where, value in values:
        section, _, field = where.partition(".")
        if section in _LAYER_OPTION:
            layer = next((L for L in data.get("layers", []) if L.get("type") == section), None)
            if layer is None:
                raise DecalmapsError(
                    f"{_flag(dest)}: {spec} has no {section} layer to apply it to; give {_LAYER_OPTION[section]} too"
                )
            if field == "halo" and isinstance(layer.get("halo"), dict):
                continue  # the spec's halo table already turns the halo on, with its settings
            if layer.get(field) != value:
                for stale in _RESETS.get((section, field), ()):
                    if stale not in given_fields[section]:
                        layer.pop(stale, None)
            layer[field] = value
        elif section == "surface" and field in ("point_data", "cell_data"):
            other = "cell_data" if field == "point_data" else "point_data"
            for name in value:
                surface.get(other, {}).pop(name, None)
            surface.setdefault(field, {}).update(value)
        elif section == "grid":
            grid = surface.setdefault("grid", {})
            grid[field] = [*grid.get(field, []), *value] if field == "properties" else value
        elif section == "surface":
            surface[field] = value
            if field == "z_scale" and isinstance(surface.get("grid"), dict):
                surface["grid"].pop("z_scale", None)  # the grid's own would override the command line's
        else:
            data.setdefault(section, {})[field] = value
    for name in _coordinate_names(args, given):
        surface.setdefault("point_data", {}).setdefault(name, name)
    render = data.setdefault("render", {})
    for dest in ("width", "height", "ssaa"):
        if dest in given:
            render[dest] = getattr(args, dest)
    if "edge_aa" in given:
        render["edge_aa"] = False
    if "no_lighting" in given and isinstance(render.get("lighting"), dict):
        render["lighting"] = {**render["lighting"], "enabled": False}
    if "lens" in given:
        data["lenses"] = [_lens(text, data.get("layers", [])) for text in args.lens]
    return data


#: fields of a spec's layer that describe the attribute an option replaces: a spec's colour range
#: is of its own attribute, so a new --scalars draws its own range unless --clim is given too
_RESETS = {
    ("colormap", "scalars"): ("clim", "categorical"),
    ("decals", "scale"): ("scale_range",),
    ("decals", "opacity"): ("opacity_range",),
    ("decals", "image_by"): ("clim",),
    ("decals", "tint"): ("tint_clim",),
}

_DEMO_OPTIONS = {"width", "height", "ssaa", "edge_aa", "legend", "legend_loc", "furniture"}


_LENS_KINDS = {"image": "image", "colormap": "colormap", "decals": "decals"}


def _lens(text: str, layers: list) -> dict:
    """``--lens X,Y,R[:KINDS]`` as a lens spec showing the layers of those kinds."""
    where, _, kinds = text.partition(":")
    try:
        x, y, r = (float(v) for v in where.split(","))
    except ValueError:
        raise DecalmapsError(f"--lens: expected X,Y,R[:LAYERS], got {text!r}") from None
    shown = []
    for kind in filter(None, kinds.split(",")):
        if kind not in _LENS_KINDS:
            raise DecalmapsError(f"--lens: unknown layer {kind!r} (one of {', '.join(_LENS_KINDS)})")
        idx = [i for i, L in enumerate(layers) if L["type"] == _LENS_KINDS[kind]]
        if not idx:
            raise DecalmapsError(
                f"--lens: no {kind} layer to show (give --{'scalars' if kind == 'colormap' else kind})"
            )
        shown += idx
    return {"center": [x, y], "radius": r, "layers": shown}


#: spec fields whose option is not --<field>
#: a decal field -> its option where the names differ (--decal-opacity), from the declaration
_DECAL_OPTIONS = {
    o.name: "--" + dest.replace("_", "-") for dest, o in cli_options("DecalLayer").items() if dest != o.name
}


def _option_words(message: str, data: dict) -> str:
    """A spec error in the words of the command line: ``layers.1.radius`` -> ``--radius``."""
    import re

    def option(m):
        where, rest = m.group(1), m.group(2)
        parts = where.split(".")
        if parts[0] == "layers" and len(parts) > 2 and parts[1].isdigit():
            kind = data["layers"][int(parts[1])].get("type")
            field = parts[2]
            if kind == "decals" and field in _DECAL_OPTIONS:
                return _DECAL_OPTIONS[field] + rest
            return "--" + field.replace("_", "-") + rest
        if parts[0] in ("camera", "render") and len(parts) > 1:
            return "--" + parts[1].replace("_", "-") + rest
        if parts[:2] == ["surface", "grid"] and len(parts) > 2:
            plural = {"properties": "--property", "wells": "--well", "horizons": "--horizon", "faults": "--fault"}
            plural.update(outlines="--outline", step_files="--step-file")
            return plural.get(parts[2], "--" + parts[2].replace("_", "-")) + rest
        if parts[0] == "surface" and len(parts) > 1:
            return "--" + parts[1].replace("_", "-") + ("" if len(parts) < 3 else f" {parts[2]}") + rest
        return m.group(0)

    return re.sub(r"^  ([\w.]+)(:.*)$", lambda m: "  " + option(m), message, flags=re.M)


class _Parser(argparse.ArgumentParser):
    """No prefix matching of option names: ``--surface FILE`` must not quietly become
    ``--surface-color FILE``. Sub-commands' parsers are of the same class."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("allow_abbrev", False)
        super().__init__(*args, **kwargs)


_PRECEDENCE = (
    "With a spec file (.toml), every option given overrides the spec: command line > spec > defaults. "
    "A layer option sets the spec's first layer of its type (--scalars, --decals, --image add that layer "
    "when the spec has none); --point-data, --cell-data and --property add to the spec's; --lens replaces "
    "its lenses. An option that needs another (--n-decals needs --decals) fails naming both. "
    "Option names are never abbreviated."
)


def _legend_args(p, *, movie: bool = False) -> None:
    from .legend import LEGEND_LOCS

    where = "each frame" if movie else "the image"
    p.add_argument(
        "--legend", action="store_true", help=f"draw the layers' legend inside {where} (its size stays as asked)"
    )
    p.add_argument(
        "--legend-loc",
        default=None,
        metavar="WHERE",
        help="where the legend goes (implies --legend): best (the corner over the least surface, the default), "
        + ", ".join(repr(x) for x in LEGEND_LOCS[1:])
        + " (beside the render, which gets the width that remains)",
    )


def _legend_of(args, spec_legend=False):
    """The legend place the options ask for, or None for no legend."""
    from .legend import check_loc

    loc = getattr(args, "legend_loc", None)
    if loc is not None:
        try:
            return check_loc(loc)
        except DecalmapsError as exc:
            raise DecalmapsError(f"--legend-loc: {exc}") from None
    if isinstance(spec_legend, str):  # the spec's place; --legend alone does not move it
        try:
            return check_loc(spec_legend)
        except DecalmapsError as exc:
            raise DecalmapsError(f"[render] legend: {exc}") from None
    return "best" if getattr(args, "legend", False) or spec_legend else None


def _say_if_no_legend(scene, loc) -> None:
    from .legend import legend_items

    if loc is not None and not legend_items(scene):
        print("decalmaps: --legend: no layer maps data (colour, image, size, opacity), so there is no legend to draw")


def _build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="decalmaps", description="Layered decals and colour maps on 3D surfaces (multivariate visualization)."
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    p = sub.add_parser(
        "demo",
        help="render the embedded demo (no download) to a PNG",
        description="Render the embedded demo: a bumpy sphere with a colour map, flow "
        "arrows oriented and deformed by a vortex field, and ring glyphs picked "
        "by a second scalar.",
    )
    p.add_argument("-o", "--output", default="out/demo.png", help="PNG to write (default out/demo.png)")
    _legend_args(p)
    p.add_argument("--width", type=int, default=1280, help="image width in pixels (default 1280)")
    p.add_argument("--height", type=int, default=1024, help="image height in pixels (default 1024)")
    _ssaa_arg(p, default=1)

    p = sub.add_parser(
        "render",
        help="render a mesh file with a colour map and optional decals",
        description="Render MESH coloured by an attribute, with an optional decal layer.",
        epilog=_PRECEDENCE,
    )
    _scene_args(p)
    p.add_argument(
        "-o",
        "--output",
        default="out/render.png",
        help="image to write (default out/render.png); .svg or .pdf: a figure with the legend as vector text",
    )
    _legend_args(p)
    p.add_argument(
        "--furniture",
        default=None,
        choices=("auto", "on", "off"),
        help="north arrow and scale bar in the lower left (default auto: where the data has East and North axes)",
    )
    _size_args(p)
    _ssaa_arg(p)

    p = sub.add_parser(
        "view",
        help="open an interactive window on a mesh file or the demo",
        description="Open MESH (or 'demo') in an interactive window. Mouse: left drag orbit, "
        "right/middle drag pan, wheel zoom, click pick. Keys: R reset, F fit, 1-9 "
        "toggle layer, E estimator, L lighting, H help, S screenshot, Q/Esc quit.",
        epilog=_PRECEDENCE,
    )
    _scene_args(p, demo=True)  # (with 'demo', the scene options are the demo's own)
    p.add_argument("--screenshot", default=None, help="save the last frame drawn to this PNG")
    p.add_argument(
        "--exit-after",
        type=int,
        default=None,
        metavar="N",
        help="draw N frames, then exit with status 0 (scripted runs)",
    )
    _size_args(p)

    p = sub.add_parser(
        "bench",
        help="run a benchmark (writes JSON and Markdown results)",
        description="Benchmarks measured side by side in one run.",
    )
    p.add_argument(
        "name",
        choices=["table1", "placement", "animate", "gpu", "antialias", "scale"],
        help="table1: the paper's Table 1 (sub-layers vs direct); placement: sampling strategies; "
        "animate: batch rendering serially and on 1 and 2 Dask workers; gpu: Table 1 and a million "
        "decals at 1920x1080 (table1-gpu.*, for a machine with a GPU); antialias: edge AA and SSAA; "
        "scale: triangles x decals x resolution beside PyVista (scale.* or, with --quick, scale-quick.*)",
    )
    p.add_argument("--quick", action="store_true", help="the smallest case at 320x256 (for CI)")
    p.add_argument("--frames", type=int, default=5, help="frames timed per case (median reported)")
    p.add_argument("--runs", type=int, default=3, help="table1: runs of --frames frames (min-max reported)")
    p.add_argument(
        "--methods", default=None, help="table1: methods to time, comma-separated (floor and tiled always; default all)"
    )
    p.add_argument("--gpu", action="store_true", help="scale: the full grid, after checking the adapter is a GPU")
    p.add_argument("--out", default="benchmarks/results", help="output folder (default benchmarks/results)")

    p = sub.add_parser(
        "study", help="run a study (tables and figures)", description="Reproducible studies of the paper."
    )
    p.add_argument(
        "name",
        choices=["paraboloid", "geodesic"],
        help="paraboloid: radial-coordinate error on osculating paraboloids (Sec. 3.3, Figs. 3-4); "
        "geodesic: every estimator against exact geodesic distances on the bunny, bumpy sphere and aneurysm",
    )
    p.add_argument("--out", default=None, help="output folder (default out/NAME)")
    p.add_argument("--quick", action="store_true", help="a coarse grid, one radius (for CI)")
    p.add_argument("--no-gpu", action="store_true", help="analytic part only (no GPU rows, no figures)")

    p = sub.add_parser(
        "animate",
        help="render a movie: an orbit of a scene or the demo, or a grid's time steps (.mp4, .gif or a folder of PNGs)",
        description="Render an orbit of MESH (a mesh, a reservoir grid or a .toml scene, with the scene options "
        "of render) or the demo into a movie, or with --steps one frame per time step of a grid's restarts "
        "(one colour range for all, each frame labelled with its date); frames can be rendered "
        "on several local processes (--workers) or an existing Dask cluster (--scheduler), in order, "
        "byte-identical to a serial run on the same device.",
        epilog=_PRECEDENCE,
    )
    _scene_args(p, demo=True)
    p.add_argument(
        "--steps",
        default=None,
        metavar="all|FIRST:LAST|S,S,...",
        help="one frame per time step (0-based, FIRST:LAST both included), the camera still unless --orbit "
        "is given, the colour range the attribute's over these steps unless --clim is given (default --fps 2)",
    )
    p.add_argument("-o", "--output", required=True, help="OUT.mp4, OUT.gif, or a folder for numbered PNG frames")
    p.add_argument("--frames", type=int, default=48, help="number of frames (default 48)")
    p.add_argument("--fps", type=float, default=24.0, help="frames per second (default 24)")
    p.add_argument("--orbit", type=float, default=360.0, metavar="DEGREES", help="turn of the camera (default 360)")
    p.add_argument(
        "--width", type=int, default=None, help="frame width in pixels (default: the spec's [render], else 640)"
    )
    p.add_argument(
        "--height", type=int, default=None, help="frame height in pixels (default: the spec's [render], else 512)"
    )
    p.add_argument("--workers", type=int, default=1, help="local worker processes on a Dask LocalCluster")
    p.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT", help="an existing Dask scheduler")
    _legend_args(p, movie=True)

    p = sub.add_parser(
        "figures",
        help="render every figure of the paper from the real data (docs/paper-figures.md)",
        description="Reproduce the paper's figures side by side with their captions; needs the datasets "
        "(decalmaps data fetch) and writes one PNG per figure.",
    )
    p.add_argument("--out", default="docs/figures", help="output folder (default docs/figures)")
    p.add_argument("--quick", action="store_true", help="small panels and meshes (for the tests)")
    p.add_argument("--only", nargs="*", default=None, metavar="N", help="only these figure numbers (e.g. 1 7)")

    p = sub.add_parser(
        "data",
        help="list or download the datasets of the tests, examples and case studies",
        description="Datasets are found in $DECALMAPS_DATA, else downloaded once into the cache "
        "(checked against their SHA-256). Sources and licences: docs/data.md.",
    )
    p.add_argument("action", choices=["list", "fetch"], help="list: where each file is; fetch: download")
    p.add_argument(
        "names",
        nargs="*",
        metavar="NAME",
        help="files (e.g. meshes/bumpy.off) or groups (meshes, earth, reservoir); all by default",
    )

    p = sub.add_parser(
        "export",
        help="write a web page that draws a mesh file, a spec or the demo with WebGPU (docs/export.md)",
        description="Write MESH (a scene spec, or 'demo') as a page that renders it in the browser with WebGPU: "
        "orbit, pan, zoom, picking, legends, layer toggles and time steps. One HTML file, or a folder with "
        "index.html and scene.bin for large scenes.",
        epilog=_PRECEDENCE,
    )
    _scene_args(p, demo=True)
    p.add_argument("-o", "--output", default="out/scene.html", help="page to write (default out/scene.html)")
    p.add_argument(
        "--form",
        choices=["auto", "single", "folder"],
        default="auto",
        help="one HTML file, or a folder (index.html + scene.bin); auto: a folder above 24 MB of data",
    )
    p.add_argument("--title", default=None, help="the page's title (default: the output's name)")
    p.add_argument("--no-image", action="store_true", help="do not render and inline the fallback image")
    _size_args(p)
    _ssaa_arg(p)  # the page supersamples in its plan, as the renderer does

    sub.add_parser("info", help="print the version and the GPU adapter that would be used")
    return parser


def _cmd_demo(args):
    from ..render import Renderer
    from .demo import demo_scene
    from .image import check_figure_path, save_figure

    check_figure_path(args.output, what="--output")
    t0 = time.perf_counter()
    scene = demo_scene()
    r = Renderer(width=args.width, height=args.height, ssaa=args.ssaa, edge_aa=args.edge_aa is not False)
    path = save_figure(
        scene,
        args.output,
        width=args.width,
        height=args.height,
        legend=_legend_of(args) or False,
        renderer=r,
        metadata={"Device": r.ctx.device_name},
    )
    print(f"wrote {path} ({args.width}x{args.height}, {time.perf_counter() - t0:.1f} s on {r.ctx.device_name})")


def resolve_spec(args):
    """(SceneSpec, root folder of its paths, source name) of a render / view / export command
    line: a spec file with the given options written over it (:func:`merge_args`), or the
    options alone (:func:`spec_from_args`); either way every given option is checked to apply."""
    from ..scene.spec import load_spec, parse_spec

    if args.mesh.lower().endswith(".toml"):
        spec, root = load_spec(args.mesh)
        if getattr(args, "given", None):  # the options override the spec: CLI > spec > defaults
            merged = merge_args(args, spec.model_dump(exclude_unset=True), spec=args.mesh)
            check_dependencies(args, merged, spec=args.mesh)
            spec = parse_spec(merged, source=f"{args.mesh} with the command line's options")
        return spec, root, args.mesh
    data = spec_from_args(args)
    check_dependencies(args, data)
    try:
        spec = parse_spec(data, source="command line")
    except DecalmapsError as exc:
        raise DecalmapsError(_option_words(str(exc), data)) from None
    if getattr(args, "ssaa", None):
        spec.render.ssaa = args.ssaa
    if getattr(args, "edge_aa", None) is False:
        spec.render.edge_aa = False
    return spec, ".", "command line"


def _apply_log(scene, args) -> None:
    """``--log``: a log scale on every continuous attribute mapping of the scene's layers whose
    scale is still linear and was not given (``--norm``, ``--scale-norm``, ...); categorical
    attributes keep their codes. Done on the built scene, where the attributes' kinds are known."""
    if not getattr(args, "log", False):
        return
    from ..scene.layers.registry import kind_of

    for part in [scene, *scene.parts]:
        surf = part.surface
        for layer in part.layers:
            if getattr(layer, "categorical", None):  # categories asked for keep their codes
                continue
            for attribute, norm, flag in kind_of(layer).scales:  # the kind's data -> scale mappings
                if flag is not None and getattr(args, flag, None) is not None:
                    continue  # its own scale given
                value = getattr(layer, attribute)
                names = (value,) if isinstance(value, str) else value if isinstance(value, tuple) else ()
                continuous = [isinstance(n, str) and n in surf and surf[n].kind != "categorical" for n in names]
                current = getattr(layer, norm)
                if not any(continuous) or not all(
                    n.is_linear for n in (current if isinstance(current, tuple) else (current,))
                ):
                    continue
                logs = tuple("log" if c else "linear" for c in continuous)
                setattr(layer, norm, logs[0] if len(logs) == 1 else logs)


def _scene_from_args(args):
    """(scene, width, height, legend, anti-aliasing keywords of the Renderer) from the command line:
    a spec file, the demo, or options."""
    import os

    from ..scene.builder import build_scene

    if args.mesh == "demo" and not os.path.exists("demo"):
        from .demo import demo_scene

        scene_opts = sorted(getattr(args, "given", set()) - _DEMO_OPTIONS - COMMAND_OPTIONS)
        if scene_opts:
            raise DecalmapsError(
                f"{_flag(scene_opts[0])}: the demo's layers and camera are its own; give a mesh file or a spec to use it"
            )
        aa = dict(ssaa=getattr(args, "ssaa", None) or 1, edge_aa=getattr(args, "edge_aa", None) is not False)
        aa["furniture"] = getattr(args, "furniture", None) or "auto"
        return demo_scene(), args.width or 1280, args.height or 1024, getattr(args, "legend", False), aa
    spec, root, source = resolve_spec(args)
    scene = build_scene(spec, root, source=source)
    _apply_log(scene, args)
    legend = spec.render.legend or getattr(args, "legend", False)  # a spec's place is kept
    aa = dict(ssaa=spec.render.ssaa, edge_aa=spec.render.edge_aa, furniture=spec.render.furniture)
    return scene, spec.render.width, spec.render.height, legend, aa


def _cmd_render(args):
    from ..render import Renderer
    from .image import check_figure_path, save_figure

    check_figure_path(args.output, what="--output")
    scene, width, height, legend, aa = _scene_from_args(args)
    loc = _legend_of(args, legend)
    _say_if_no_legend(scene, loc)
    furniture = aa.pop("furniture")
    r = Renderer(width=width, height=height, **aa)
    path = save_figure(
        scene,
        args.output,
        width=width,
        height=height,
        legend=loc or False,
        renderer=r,
        metadata={"Source": args.mesh},
        furniture=furniture,
    )
    print(f"wrote {path}")


def _cmd_view(args):
    from .image import check_image_path
    from .viewer import Viewer, check_display

    if args.screenshot:
        check_image_path(args.screenshot, what="--screenshot")
    check_display()
    scene, width, height, _, _ = _scene_from_args(args)
    v = Viewer(scene, size=(width, height), screenshot=args.screenshot, exit_after=args.exit_after)
    v.run()
    if args.screenshot:
        print(f"wrote {args.screenshot} after {v.frames} frames ({v.frame_ms:.0f} ms/frame)")


def _cmd_export(args):
    from .export import export_html

    t0 = time.perf_counter()
    scene, width, height, _, aa = _scene_from_args(args)
    path = export_html(
        scene,
        args.output,
        width=width,
        height=height,
        form=args.form,
        title=args.title,
        image=not args.no_image,
        ssaa=aa["ssaa"],
        edge_aa=aa["edge_aa"],
    )
    print(f"wrote {path} ({width}x{height}, {time.perf_counter() - t0:.1f} s); open it over http (docs/export.md)")


#: animate's own options (the movie's), apart from the scene options it shares with render
ANIMATE_OPTIONS = {"output", "frames", "fps", "orbit", "width", "height", "workers", "scheduler", "legend"}
ANIMATE_OPTIONS |= {"legend_loc", "steps"}


def scene_of_command(argv, cwd=None):
    """The scene of an ``animate`` command line given as its words (what a batch worker builds)."""
    return animate_scene(parse_args(list(argv)), cwd=cwd)


def animate_scene(args, cwd=None):
    """The scene of an ``animate`` command line: the demo, or MESH with the scene options as
    ``render`` builds it; with ``--steps`` each continuous colour map's range fixed over the
    steps shown (app/steps.py). ``cwd``: the folder the command line's paths are relative to (a
    Dask worker's process enters it)."""
    import copy
    import os

    from .steps import fix_step_clims, parse_steps

    if cwd is not None and os.path.abspath(cwd) != os.getcwd():
        os.chdir(cwd)  # only in a worker process, which exists to render this command's frames
    if args.mesh == "demo" and not os.path.exists("demo"):
        scene_opts = sorted(args.given - ANIMATE_OPTIONS)
        if scene_opts:
            raise DecalmapsError(
                f"{_flag(scene_opts[0])}: the demo's layers and camera are its own; give a mesh file or a spec to use it"
            )
        from .demo import demo_scene

        scene = demo_scene()
    else:
        scene_args = copy.copy(args)
        scene_args.given = args.given - ANIMATE_OPTIONS
        scene = _scene_from_args(scene_args)[0]
    if args.steps is not None:
        if scene.n_steps < 2:
            raise DecalmapsError(
                f"--steps: {args.mesh} has no time steps (a reservoir grid with restart files has them)"
            )
        fix_step_clims(scene, parse_steps(args.steps, scene.n_steps))
    return scene


def _cmd_animate(args):
    from ..scene.camera_path import orbit
    from .batch import Progress, command_ref, render_frames
    from .movie import check_movie_path, write_movie
    from .steps import label_frame, parse_steps

    kind = check_movie_path(args.output)
    args.width, args.height = _movie_size(args)
    by_steps = args.steps is not None
    if by_steps and "frames" in args.given:
        raise DecalmapsError("--frames: a movie over --steps has one frame per step")
    if by_steps and "step" in args.given:
        raise DecalmapsError("--step and --steps: give one (--steps names the steps of the frames)")
    if by_steps and "fps" not in args.given:
        args.fps = 2.0  # a report step is a month or more: a frame per half second reads as a slide show
    if args.frames < 1 or args.fps <= 0 or args.workers < 1:
        raise DecalmapsError("--frames and --workers must be >= 1 and --fps > 0")
    if kind == "mp4" and (args.width % 2 or args.height % 2):
        raise DecalmapsError(f"an .mp4 needs an even --width and --height, got {args.width}x{args.height}")
    from .batch import check_batch_args, check_movie_memory

    check_batch_args(args.workers, args.scheduler)
    if not by_steps:  # before the scene is built; over steps their number is known from it
        check_movie_memory(kind, args.frames, args.width, args.height)
    scene = animate_scene(args)  # validated here, before any worker starts
    steps = parse_steps(args.steps, scene.n_steps) if by_steps else None
    n = len(steps) if by_steps else args.frames
    if by_steps:
        check_movie_memory(kind, n, args.width, args.height)
    if by_steps and "orbit" not in args.given:
        cams = [scene.camera] * n
    else:
        cams = orbit(scene.camera, n, degrees=args.orbit)
    # the demo or a spec alone travel by name (as before); options, a grid, a mesh or steps as the command line
    bare = args.mesh == "demo" or (args.mesh.lower().endswith(".toml") and not (args.given - ANIMATE_OPTIONS))
    ref = args.mesh if bare and not by_steps else command_ref(scene_of_command, args.argv)
    frames = render_frames(
        ref,
        cams,
        size=(args.width, args.height),
        workers=args.workers,
        scheduler=args.scheduler,
        progress=Progress("animate"),
        legend=_legend_of(args, _spec_legend(args.mesh)),
        steps=steps,
        scene=scene if isinstance(ref, tuple) else None,
    )
    if by_steps:  # frames zipped first, so that its generator runs to its end (progress, release)
        frames = (label_frame(f, scene.timeline.labels[k]) for f, k in zip(frames, steps))
    path = write_movie(frames, args.output, fps=args.fps, note=print)
    print(f"wrote {path} ({n} frames, {kind})")


def _spec_legend(ref):
    """A spec file's ``[render] legend`` (False for anything else): a movie of it keeps it."""
    if not str(ref).lower().endswith(".toml"):
        return False
    from ..scene.spec import load_spec

    return load_spec(ref)[0].render.legend


def _movie_size(args) -> tuple:
    """A movie's frame size: the options, else the size the spec's [render] table sets, else
    640 x 512 (a movie's default is smaller than a still's)."""
    width, height = args.width, args.height
    if str(args.mesh).lower().endswith(".toml") and (width is None or height is None):
        from ..scene.spec import load_spec

        render = load_spec(args.mesh)[0].render
        width = width or (render.width if "width" in render.model_fields_set else None)
        height = height or (render.height if "height" in render.model_fields_set else None)
    return width or 640, height or 512


def _cmd_figures(args):
    from ..core.output import check_output
    from ..research.figures import make_figures

    check_output(args.out, folder=True, what="--out")
    make_figures(out_dir=args.out, quick=args.quick, only=args.only)


def _cmd_data(args):
    from ..research import datasets

    names = datasets.expand(args.names)
    if args.action == "list":
        for name in names:
            print(f"{name:52s} {datasets.where(name)}")
        return
    for name in names:
        print(f"{name}: {datasets.fetch(name)}", flush=True)


def _cmd_bench(args):
    from ..core.output import check_output
    from ..research import bench

    check_output(args.out, folder=True, what="--out")
    if args.name == "table1":
        methods = bench.METHODS if args.methods is None else args.methods.split(",")
        bench.table1(out_dir=args.out, quick=args.quick, frames=args.frames, runs=args.runs, methods=methods)
    elif args.name == "animate":
        from ..research.bench_animate import animate_bench

        animate_bench(out_dir=args.out, quick=args.quick)
    elif args.name == "scale":
        from ..research.bench_scale import scale_bench

        if args.gpu:
            from ..research.bench_scale import require_gpu

            require_gpu()
        stem = "scale-gpu" if args.gpu else None
        images = None if args.gpu else "docs/images"
        scale_bench(out_dir=args.out, quick=args.quick, frames=args.frames, images_dir=images, stem=stem)
    elif args.name in ("gpu", "antialias"):
        from ..research import bench_render

        if args.name == "gpu":
            if not args.quick:
                from ..research.bench_scale import require_gpu

                require_gpu()
            bench_render.gpu_bench(out_dir=args.out, quick=args.quick, frames=args.frames, runs=args.runs)
        else:
            bench_render.antialias_bench(out_dir=args.out, quick=args.quick, frames=args.frames, crops=args.out)
    else:
        bench.placement_bench(out_dir=args.out, quick=args.quick)


def _cmd_study(args):
    from ..core.output import check_output

    out = args.out or f"out/{args.name}"
    check_output(out, folder=True, what="--out")
    if args.name == "geodesic":
        from ..research.geodesic import geodesic_study

        geodesic_study(out_dir=out, quick=args.quick, gpu=not args.no_gpu)
    else:
        from ..research.study import paraboloid_study

        paraboloid_study(out_dir=out, quick=args.quick, gpu=not args.no_gpu)


def _cmd_info(args):
    from .. import __version__
    from ..render import RenderContext

    print(f"decalmaps {__version__}")
    print(f"GPU: {RenderContext().device_name}")


def _quiet_wayland_probe() -> None:
    """Vulkan drivers probe for a Wayland display when the adapter is created, and without
    XDG_RUNTIME_DIR libwayland prints an alarming but harmless "error" line (headless machines,
    CI). The command-line tool - an application, so its own environment is its to set - gives
    itself a private runtime folder when none is set; the library never touches the environment."""
    import os
    import tempfile

    if sys.platform.startswith("linux") and not os.environ.get("XDG_RUNTIME_DIR"):
        path = os.path.join(tempfile.gettempdir(), f"decalmaps-runtime-{os.getuid()}")
        try:
            os.makedirs(path, mode=0o700, exist_ok=True)
            os.chmod(path, 0o700)
            os.environ["XDG_RUNTIME_DIR"] = path
        except OSError:
            pass


def main(argv=None) -> int:
    parser = _build_parser()
    args = parse_args(argv, parser)
    for name in ("width", "height"):
        value = getattr(args, name, None)
        if value is not None and value < 1:
            parser.error(f"--{name} must be a positive number of pixels, got {value}")
    if args.command is None:
        parser.print_help()
        return 2
    errors = _number_errors(args)
    if errors:
        print(f"decalmaps: error: {'; '.join(errors)}", file=sys.stderr)
        return 1
    _quiet_wayland_probe()
    previous = signal.signal(signal.SIGTERM, _on_sigterm)
    try:
        commands = {
            "demo": _cmd_demo,
            "render": _cmd_render,
            "view": _cmd_view,
            "bench": _cmd_bench,
            "study": _cmd_study,
            "data": _cmd_data,
            "figures": _cmd_figures,
            "animate": _cmd_animate,
            "export": _cmd_export,
            "info": _cmd_info,
        }
        commands[args.command](args)
    except (DecalmapsError, NoGPUError) as exc:
        print(f"decalmaps: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("decalmaps: interrupted; no output was changed", file=sys.stderr)
        return 130
    except Terminated:
        print("decalmaps: terminated; no output was changed", file=sys.stderr)
        return 143
    finally:
        signal.signal(signal.SIGTERM, previous)
    return 0


def _number_errors(args) -> list:
    """Every declared numeric option finite and in its range (core/options.py), before any work."""
    from ..core.options import cli_errors

    return cli_errors(args.command, args)


def _on_sigterm(signum, frame):
    raise Terminated()


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
