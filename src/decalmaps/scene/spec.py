"""The scene spec: one pydantic model of a whole scene, the common form of every front door.

A TOML file, the command line and a Python dict all become a :class:`SceneSpec`; one builder
(:mod:`decalmaps.scene.builder`) turns it into a :class:`~decalmaps.Scene`. Every layer keyword of
the Python API has a field here, with the same name::

    [surface]
    file = "bunny.obj"                 # or: shape = "bumpy_sphere" | "icosphere" | "plane"
    point_data = { height = "z", speed = "speed.npy", t = "table.csv:temperature" }
    # a reservoir grid (file = "CASE.EGRID", .grdecl, .roff) takes [surface.grid]:
    # properties = ["poro.roff"], step = 3, z_scale = 5, k_range = [1, 4], cut = true

    [[layers]]
    type = "colormap"
    scalars = "height"
    cmap = "YlGnBu"

    [[layers]]
    type = "decals"
    decals = ["arrow"]
    n_decals = 400
    orient = "random"
    halo = true

    [camera]
    view = "iso"                       # front | back | left | right | top | bottom | iso
    elevation = 10                     # with a view: degrees above it (azimuth: to its right)
    margin = 0.05                      # of each side, around the projected surface

    [render]
    width = 1280
    height = 1024

Array sources (``point_data``, ``cell_data``, ``centers``, ``points``, ``lat`` / ``lon``): ``"x"``,
``"y"``, ``"z"`` (a vertex coordinate), ``"FILE.npy"``, ``"FILE.csv"`` (its only column, or
``"FILE.csv:COLUMN"``), or inline numbers. Arrays the mesh file holds are attributes already.
Every path is relative to the spec file. Unknown keys are errors, and every error names the field
at fault (``layers.1.radius``) in the words of the file, before anything is loaded or drawn.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated, Any, ClassVar, Literal, Optional, Union

from pydantic import (
    AfterValidator,
    BaseModel,
    ConfigDict,
    Field,
    StrictBool,
    StrictInt,
    ValidationError,
    create_model,
    field_validator,
)

from ..core import options
from ..core.errors import DecalmapsError
from ..core.scales import Norm
from ..decals.multiscale import AGGREGATES
from ..decals.placement import STRATEGIES
from .camera import VIEWS
from .layers.registry import KINDS

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

__all__ = ["SceneSpec", "load_spec", "parse_spec"]

Vec3 = tuple[float, float, float]
Pair = tuple[float, float]
#: an array: a source string (coordinate, .npy, .csv[:column]) or inline values
ArraySource = Union[str, list[float], list[Vec3]]


def _norm_text(value: str) -> str:
    try:
        return Norm.parse(value).spec()
    except DecalmapsError as exc:
        raise ValueError(str(exc)) from None


#: a scale: "linear", "log", "symlog", "symlog:T", "power:G" (docs/layers.md, "Scales")
NormText = Annotated[str, AfterValidator(_norm_text)]

#: the spec fields that may hold a declared option (the discriminator ``type`` never does)
_DECLARED_FIELDS = sorted({n for table in options.OPTIONS.values() for n in table} | {"position", "target"})


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")
    #: the owner of this table's numeric options in core/options.py (their ranges are checked
    #: there, on the values as the file gives them: True is no number, NaN and 1e30 no radius)
    _OPTIONS: ClassVar[str] = ""
    _VECTORS: ClassVar[dict] = {}  # field -> the option each of its numbers is checked by

    @field_validator(*_DECLARED_FIELDS, mode="before", check_fields=False)
    @classmethod
    def _declared_range(cls, value, info):
        declared = options.OPTIONS.get(cls._OPTIONS, {})
        name = info.field_name
        opt = declared.get(cls._VECTORS.get(name, name))
        if opt is None or value is None:
            return value
        label = name
        try:
            if name in cls._VECTORS:
                if isinstance(value, (list, tuple)):
                    for k, x in enumerate(value):
                        label = f"{name}.{k}"
                        opt.check(x, label)
            elif not isinstance(value, dict):  # a table (zoom, halo) has its own model
                opt.check(value, label)
        except DecalmapsError as exc:
            raise _OutOfRange(label, str(exc).removeprefix(f"{label} ")) from None
        return value


class _OutOfRange(ValueError):
    """A declared option out of its range: ``where`` is the field (``center.1`` for a vector's
    number), the message what is wrong with it."""

    def __init__(self, where: str, message: str):
        super().__init__(message)
        self.where = where


class GridSpec(_Strict):
    """A reservoir grid's options (docs/reservoir.md): the surface is its closed skin."""

    _OPTIONS: ClassVar[str] = "surface"

    properties: list[str] = Field(default_factory=list)
    step_files: list[str] = Field(default_factory=list)  # one property file per report step (ROFF per date)
    step: Optional[int] = Field(None, ge=0)
    z_scale: Optional[float] = Field(None, gt=0)  # None: surface.z_scale, else automatic
    i_range: Optional[tuple[int, int]] = None
    j_range: Optional[tuple[int, int]] = None
    k_range: Optional[tuple[int, int]] = None
    box: Optional[tuple[Vec3, Vec3]] = None
    cut: bool = False
    restart: bool = True
    # filters and what is drawn with the grid (docs/reservoir.md, "Wells, horizons, filters")
    where: Optional[str] = None  # "PORO > 0.2 and ..."
    zones: Optional[list[Union[str, int]]] = None
    regions: Optional[list[Union[str, int]]] = None
    wells: list[Union[str, "WellSpec"]] = Field(default_factory=list)  # "FILE[+LAS...][:LOG[:NORM]]"
    horizons: list[str] = Field(default_factory=list)
    faults: list[str] = Field(default_factory=list)
    outlines: list[str] = Field(default_factory=list)


class WellSpec(_Strict):
    """A well drawn with the grid: its file (RMS ASCII, or LAS with X, Y, TVD curves), LAS files
    whose logs join it, the log its tube is coloured by."""

    file: str
    logs: list[str] = Field(default_factory=list)
    log: Optional[str] = None
    norm: Literal["linear", "log"] = "linear"
    cmap: Optional[str] = None
    clim: Optional[Pair] = None
    radius: Optional[float] = Field(None, gt=0)
    top: Optional[float] = None  # TVD where the tube starts (default: the well's first sample)


GridSpec.model_rebuild()


class SurfaceSpec(_Strict):
    _OPTIONS: ClassVar[str] = "surface"
    file: Optional[str] = None
    grid: Optional[GridSpec] = None
    shape: Optional[Literal["bumpy_sphere", "icosphere", "plane"]] = None
    point_data: dict[str, ArraySource] = Field(default_factory=dict)
    cell_data: dict[str, ArraySource] = Field(default_factory=dict)
    up: Optional[Vec3] = None
    # vertical exaggeration along up; None: automatic for flat z-up data (docs/first-figure.md)
    z_scale: Optional[float] = Field(None, gt=0)


class HaloSpec(_Strict):
    color: str = "black"
    opacity: float = Field(0.5, ge=0, le=1)
    width: float = Field(0.2, ge=0, le=2)
    blur: float = Field(0.12, ge=0, le=1)


class ZoomSpec(_Strict):
    exponent: float = Field(1.0, ge=0, le=2)
    min_scale: float = Field(0.1, gt=0, le=1)
    max_scale: float = Field(4.0, ge=1)


class LatLonSpec(_Strict):
    lat: ArraySource
    lon: ArraySource


#: the spec type of each form of a layer option (core/options.py FORMS); ``None`` in a
#: declaration's default makes the type optional
_FORM_TYPES = {
    "flag": bool,
    "images": list[str],
    "grid": tuple[int, int],
    "attribute": str,
    "attributes": Union[str, tuple[str, str]],
    "norm": NormText,
    "norms": Union[NormText, tuple[NormText, NormText]],
    "range": Pair,
    "ranges": Union[Pair, tuple[Pair, Pair]],
    "colour": str,
    "cmap": str,
    "alpha": Union[float, str],
    "spacing": Union[float, Pair],
    "centers": Union[Literal[STRATEGIES], list[Vec3], LatLonSpec, str],
    "orient": Union[str, Vec3],
    "zoom": Union[float, ZoomSpec],
    "halo": Union[bool, HaloSpec],
    "source": ArraySource,
    "points": ArraySource,
    "texts": Union[list[str], str],  # inline, or "FILE.csv:COLUMN"
    "image": str,
    "uv": str,  # "latlon", or an (n_vertices, 2) array source (FILE.npy)
    "point": Vec3,
    "solid": str,
    "word": str,
    "data": dict[str, ArraySource],
    "aggregate": Union[Literal[AGGREGATES], dict[str, Literal[AGGREGATES]]],
}
#: forms whose first argument a spec may leave out: it gives ``lat`` and ``lon`` instead
_OPTIONAL_IN_SPEC = {"points"}


def spec_default(opt: options.Option):
    """A layer option's default in the spec: the declaration's, but a table has no None (no
    halo is ``halo = false``)."""
    return False if opt.form == "halo" and opt.default is None else opt.default


def _field_of(opt: options.Option):
    """(type, FieldInfo) of a layer option's spec field, from its declaration."""
    if opt.form == "number":
        kind = opt.type
    elif opt.form == "choice" and any(isinstance(c, bool) for c in opt.choices):
        # True / False strictly (a Literal would take 1.0 for True), the words as words
        words = tuple(c for c in opt.choices if isinstance(c, str))
        kind = Union[StrictBool, Literal[words]] if words else StrictBool
    elif opt.form == "choice":
        kind = Literal[opt.choices]
    else:
        kind = _FORM_TYPES[opt.form]
    default = spec_default(opt)
    # the first argument: a decal layer without images is nothing (points may be lat and lon)
    if opt.required and opt.form not in _OPTIONAL_IN_SPEC:
        return kind, Field(..., **({"min_length": 1} if opt.form == "images" else {}), description=opt.help)
    if default is None:
        kind = Optional[kind]
    return kind, Field(default, description=opt.help)


def _layer_model(name: str, owner: str, tag: str, doc: str):
    """A layer kind's spec model, its fields generated from ``LAYER_OPTIONS[owner]`` (those
    reachable from the spec), after its discriminator ``type``."""
    base = type(f"_{name}Base", (_Strict,), {"__annotations__": {"type": Literal[tag]}, "_OPTIONS": owner})
    fields = {n: _field_of(o) for n, o in options.LAYER_OPTIONS[owner].items() if "spec" in o.faces}
    model = create_model(name, __base__=base, __module__=__name__, **fields)
    model.__doc__ = doc
    return model


ColormapSpec = _layer_model(
    "ColormapSpec", "ColormapLayer", "colormap", "A colour-map layer's table (docs/layers.md, its option table)."
)
DecalSpec = _layer_model(
    "DecalSpec", "DecalLayer", "decals", "A decal layer's table (docs/layers.md, its option table)."
)


PointSpec = _layer_model(
    "PointSpec",
    "PointLayer",
    "points",
    "A point layer's table: points, or lat and lon (docs/layers.md, its option table).",
)
ImageSpec = _layer_model(
    "ImageSpec", "ImageLayer", "image", "An image layer's table (docs/layers.md, its option table)."
)
LabelSpec = _layer_model(
    "LabelSpec",
    "LabelLayer",
    "labels",
    "A label layer's table: points, or lat and lon (docs/layers.md, its option table).",
)
MultiscaleSpec = _layer_model(
    "MultiscaleSpec",
    "MultiscaleDecalLayer",
    "multiscale",
    "A multiscale decal layer's table (docs/multiscale.md; docs/layers.md, its option table).",
)


class TubeSpec(_Strict):
    _OPTIONS: ClassVar[str] = "Part"
    path: ArraySource  # (n, 3) points
    radius: float = Field(gt=0)
    sides: int = Field(16, ge=3)


class CameraSpec(_Strict):
    _OPTIONS: ClassVar[str] = "camera"
    _VECTORS: ClassVar[dict] = {"position": "coordinate", "target": "coordinate"}
    # a named view (default iso); azimuth / elevation are offsets from it, or absolute without it
    view: Optional[Literal[tuple(VIEWS)]] = None  # type: ignore[valid-type]
    azimuth: Optional[float] = Field(None, ge=-720, le=720)
    elevation: Optional[float] = Field(None, ge=-180, le=180)
    margin: float = Field(0.05, ge=0, le=0.45)  # fraction of each side left around the silhouette
    fov: float = Field(30.0, ge=1, le=170)
    up: Optional[Vec3] = None
    zoom: float = Field(1.0, gt=0)
    position: Optional[Vec3] = None
    target: Optional[Vec3] = None


class LightingSpec(_Strict):
    enabled: bool = True
    ambient: float = Field(0.3, ge=0)
    diffuse: float = Field(0.7, ge=0)
    specular: float = Field(0.25, ge=0)
    shininess: float = Field(32.0, ge=0)


class RenderSpec(_Strict):
    _OPTIONS: ClassVar[str] = "render"
    width: int = Field(1280, ge=1, le=16384)
    height: int = Field(1024, ge=1, le=16384)
    background: str = "white"
    surface_color: str = "lightgray"
    lighting: Union[bool, LightingSpec] = True
    legend: Union[bool, str] = False  # True, or where: "upper left", "outside right" (checked where drawn)
    ssaa: int = Field(1, ge=1, le=4)  # supersampling factor per direction
    edge_aa: bool = True  # anti-alias silhouettes and creases
    furniture: Union[bool, Literal["auto", "on", "off"]] = "auto"  # north arrow and scale bar in saved images


#: the layer tables, one model per kind of the layer registry (its ``spec`` names the model)
LAYER_SPECS = {k.name: globals()[k.spec] for k in KINDS}
LayerSpec = Annotated[Union[tuple(LAYER_SPECS.values())], Field(discriminator="type")]


class PartSpec(_Strict):
    """One more surface: a mesh or shape (``surface``) or a tube around a path (``tube``)."""

    surface: Optional[SurfaceSpec] = None
    tube: Optional[TubeSpec] = None
    layers: list[LayerSpec] = Field(default_factory=list)
    surface_color: str = "lightgray"


class LensSpec(_Strict):
    _OPTIONS: ClassVar[str] = "Lens"
    _VECTORS: ClassVar[dict] = {"center": "center"}
    center: Pair
    radius: float = Field(gt=0)
    border: float = Field(3.0, ge=0)
    outline: Optional[str] = "white"
    outline_width: float = Field(1.5, ge=0)
    # what the lens shows: indices of the scene's layers (the same layers), or layers of its own
    layers: list[Union[StrictInt, LayerSpec]] = Field(default_factory=list)  # true is no index


class SceneSpec(_Strict):
    """A whole scene; see the module docstring for the file form (docs/spec.md).

    Parameters
    ----------
    surface : SurfaceSpec
        The mesh file or generated shape, and its data.
    layers : list of layer specs
        Colour-map, decal, point, image and label layers, drawn in order.
    parts, lenses : list, optional
        More surfaces with their layers; focus lenses.
    camera, render : optional
        The view, and the output's size and options.
    """

    surface: SurfaceSpec
    layers: list[LayerSpec] = Field(default_factory=list)
    parts: list[PartSpec] = Field(default_factory=list)
    lenses: list[LensSpec] = Field(default_factory=list)
    camera: CameraSpec = Field(default_factory=CameraSpec)
    render: RenderSpec = Field(default_factory=RenderSpec)


_TAGS = (
    "float",
    "str",
    "list[float]",
    "list[tuple[float, float, float]]",
    "tuple[float, float]",
    "tuple[float, float, float]",
    "LatLonSpec",
    "ZoomSpec",
    "HaloSpec",
    "bool",
    "LightingSpec",
    "GridSpec",
    "tuple[int, int]",
    "tuple[tuple[float, float, float], tuple[float, float, float]]",
    "int",
    "list[str]",
    "WellSpec",
    "list[union[str,int]]",
)


def _explain(exc: ValidationError, source: str) -> str:
    lines = []
    for err in exc.errors():
        raw = list(err["loc"])
        tags = tuple(LAYER_SPECS)
        for i in range(len(raw) - 2):  # the discriminator's tag, not a field (a field may share its name: decals)
            if raw[i] == "layers" and isinstance(raw[i + 1], int) and raw[i + 2] in tags:
                del raw[i + 2]
                break
        err = dict(err, loc=tuple(raw))
        loc = [
            str(x)
            for x in err["loc"]
            if str(x) not in _TAGS and not str(x).startswith(("literal[", "tuple[", "function-"))
        ]
        exc = err.get("ctx", {}).get("error")
        if isinstance(exc, _OutOfRange):  # the field's own words, its vector index included
            lines.append(f"{'.'.join([*loc[:-1], exc.where])}: {exc}")
            continue
        lines.append(f"{'.'.join(loc)}: {err['msg']}")
    return f"{source}: invalid scene spec\n  " + "\n  ".join(dict.fromkeys(lines))


def parse_spec(data: dict, *, source: str = "spec") -> SceneSpec:
    """Validate a spec given as a dict (the parsed TOML, or one built in code)."""
    try:
        spec = SceneSpec.model_validate(data)
    except RecursionError:
        raise DecalmapsError(f"{source}: nested too deeply to be a scene spec") from None
    except ValidationError as exc:
        raise DecalmapsError(_explain(exc, source)) from None
    if (spec.surface.file is None) == (spec.surface.shape is None):
        raise DecalmapsError(f"{source}: surface: give exactly one of file or shape")
    if spec.surface.grid is not None and spec.surface.file is None:
        raise DecalmapsError(f"{source}: surface.grid: needs a grid file (surface.file)")
    for i, part in enumerate(spec.parts):
        if (part.surface is None) == (part.tube is None):
            raise DecalmapsError(f"{source}: parts.{i}: give exactly one of surface or tube")
        if part.surface is not None and (part.surface.file is None) == (part.surface.shape is None):
            raise DecalmapsError(f"{source}: parts.{i}.surface: give exactly one of file or shape")
    for i, lens in enumerate(spec.lenses):
        for j, L in enumerate(lens.layers):
            if isinstance(L, int) and not 0 <= L < len(spec.layers):
                raise DecalmapsError(
                    f"{source}: lenses.{i}.layers.{j}: layer index {L} is not one of the scene's {len(spec.layers)} layers"
                )
    return spec


def load_spec(path) -> tuple[SceneSpec, Path]:
    """Parse and validate a TOML scene spec; returns the spec and the folder its paths are
    relative to.

    Parameters
    ----------
    path : str or Path
        The ``.toml`` file.
    """
    p = Path(path)
    if not p.is_file():
        raise DecalmapsError(f"spec file not found: {p}" if not p.exists() else f"spec {p} is not a file")
    try:
        raw: Any = tomllib.loads(p.read_text(encoding="utf-8"))
    except UnicodeDecodeError as exc:
        raise DecalmapsError(f"{p}: not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    except tomllib.TOMLDecodeError as exc:
        raise DecalmapsError(f"{p}: not valid TOML ({exc})") from None
    except RecursionError:
        raise DecalmapsError(f"{p}: nested too deeply to be a scene spec") from None
    return parse_spec(raw, source=str(p)), p.parent
