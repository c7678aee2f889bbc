"""Every numeric option of the API, the spec and the command line, declared once.

An :class:`Option` is a name, a type, a default, the sane range (or choices), a group and a help
line. The layers' ``_check_<name>`` methods, the spec model's validators, the command line's
post-parse check and the fuzz tests all read these tables, so the three faces refuse the same
nonsense (a NaN frame rate, a lens radius of 1e30, ``True`` for a layer index) in the same words,
before any work. A bound may name a constant of :mod:`decalmaps.core.limits` instead of a
number: it is read when the value is checked, so a program can raise it
(``decalmaps.core.limits.MAX_LENGTH = 1e20``) and a user can set ``DECALMAPS_MAX_LENGTH``
(docs/limits.md). Options that are not plain numbers (arrays of points, colours, attribute names)
keep their own checkers in the layers; a numeric array option (``per_item``) is checked here
element by element.

Examples
--------
>>> check("Lens", "radius", 40)
40.0
>>> check("Lens", "radius", 1e30)
Traceback (most recent call last):
...
decalmaps.core.errors.DecalmapsError: Lens radius must be > 0 and <= 65536 pixels (DECALMAPS_MAX_PIXELS raises it), got 1e+30
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from . import limits
from .errors import DecalmapsError

__all__ = [
    "Option",
    "OPTIONS",
    "LAYER_OPTIONS",
    "FORMS",
    "option",
    "check",
    "CLI",
    "cli_errors",
    "markdown_table",
    "face_table",
]


def _bound(b):  # a bound "NAME" is read from core/limits.py when checked, "-NAME" negated
    if isinstance(b, str):
        return -getattr(limits, b[1:]) if b.startswith("-") else getattr(limits, b)
    return b


def _show(value) -> str:
    return repr(float(value)) if isinstance(value, (np.floating, np.integer)) else f"{value!r:.40}"


@dataclass(frozen=True)
class Option:
    """One numeric option: ``type`` is ``float`` or ``int``; the range is ``lo`` .. ``hi``
    (``lo_open`` / ``hi_open``: the bound itself excluded); ``optional``: None is allowed;
    ``per_item``: a number or a 1-D array of them (one per decal, point)."""

    name: str
    type: type
    default: Any
    lo: float | str | None = None
    hi: float | str | None = None
    lo_open: bool = False
    hi_open: bool = False
    group: str = ""
    help: str = ""
    unit: str = ""
    optional: bool = False
    per_item: bool = False
    label: str = ""  # how messages name it (``Lens radius``); the name when empty
    #: a layer option's full declaration (:data:`LAYER_OPTIONS`): what a value that is not a
    #: plain number is (``form``, one of :data:`FORMS`), its choices, the faces it is reachable
    #: from (``api``, ``spec``, ``cli``; ``why`` says why a face is missing), and its command-line
    #: destination when that is not its name (``decal_opacity`` for a decal layer's ``opacity``)
    form: str = "number"
    choices: tuple | None = None
    faces: tuple = ("api", "spec", "cli")
    why: str = ""
    flag: str = ""
    required: bool = False  # the first argument (the images, the scalars): no default
    attr: str = ""  # the layer attribute it is kept in, when not its name (decals -> decal_map)

    @property
    def numeric(self) -> bool:
        """A number (or one per item) whose range this table checks."""
        return self.form == "number"

    @property
    def dest(self) -> str:
        """Its name on the command line, as argparse's destination."""
        return self.flag or self.name

    @property
    def low(self):
        return _bound(self.lo)

    @property
    def high(self):
        return _bound(self.hi)

    def range_text(self) -> str:
        lo, hi = self.low, self.high
        unit = f" {self.unit}" if self.unit else ""
        if lo is not None and isinstance(self.hi, str) and not isinstance(self.lo, str):
            # a machine limit above a natural lower bound: the bound first, then how to raise the limit
            return (
                f"{'>' if self.lo_open else '>='} {lo:g} and {'<' if self.hi_open else '<='} {hi:g}{unit} "
                f"(DECALMAPS_{self.hi} raises it)"
            )
        if lo is not None and hi is not None:
            text = f"{'(' if self.lo_open else '['}{lo:g}, {hi:g}{')' if self.hi_open else ']'}"
            return f"in {text}" + (f" {self.unit}" if self.unit else "")
        if lo is not None:
            return f"{'>' if self.lo_open else '>='} {lo:g}" + (f" {self.unit}" if self.unit else "")
        if hi is not None:
            return f"{'<' if self.hi_open else '<='} {hi:g}" + (f" {self.unit}" if self.unit else "")
        return "finite"

    def inside(self, v: np.ndarray) -> np.ndarray:
        ok = np.isfinite(v)
        lo, hi = self.low, self.high
        with np.errstate(invalid="ignore"):
            if lo is not None:
                ok &= (v > lo) if self.lo_open else (v >= lo)
            if hi is not None:
                ok &= (v < hi) if self.hi_open else (v <= hi)
        return ok

    def check(self, value, label: str | None = None):
        """``value`` as the option's type, or a DecalmapsError naming the option and its range."""
        what = label or self.label or self.name
        if self.choices is not None:
            if value is None and self.optional:
                return None
            # a word by equality, True / False by identity (1 is not True here)
            if not any(
                value is c or (isinstance(c, str) and isinstance(value, str) and value == c) for c in self.choices
            ):
                raise DecalmapsError(f"{what} must be one of {self.choices}, got {value!r:.60}")
            return value
        if value is None:
            if self.optional:
                return None
            raise DecalmapsError(f"{what} must be a number, got None")
        kind = "a whole number" if self.type is int else "a number"
        if isinstance(value, (bool, np.bool_)) or isinstance(value, (str, bytes, dict)):
            raise DecalmapsError(f"{what} must be {kind} {self.range_text()}, got {type(value).__name__} {value!r:.60}")
        if self.per_item and not np.isscalar(value) and not (isinstance(value, np.ndarray) and value.ndim == 0):
            try:
                arr = np.asarray(value, dtype=np.float64)
            except (TypeError, ValueError):
                raise DecalmapsError(f"{what} must be {kind} or one per item, got {value!r:.80}") from None
            if arr.ndim != 1 or arr.size == 0:
                raise DecalmapsError(f"{what} must be {kind} or a 1-D array, one per item; got shape {arr.shape}")
            bad = ~self.inside(arr)
            if bad.any():
                raise DecalmapsError(
                    f"{what} must be {self.range_text()}; {int(bad.sum())} of {arr.size} values are not "
                    f"(the first: {arr[bad][0]:g})"
                )
            return arr.copy()
        if self.type is int and isinstance(value, (int, np.integer)):  # exact, however large
            v = int(value)
            lo, hi = self.low, self.high
            if (lo is not None and v < lo) or (hi is not None and v > hi):
                raise DecalmapsError(f"{what} must be {self.range_text()}, got {v}")
            return v
        try:
            v = float(value)
        except (TypeError, ValueError):
            raise DecalmapsError(
                f"{what} must be {kind} {self.range_text()}, got {type(value).__name__} {value!r:.60}"
            ) from None
        if not self.inside(np.float64(v)):
            raise DecalmapsError(f"{what} must be {self.range_text()}, got {_show(value)}")
        if self.type is int:
            if not v.is_integer():
                raise DecalmapsError(f"{what} must be a whole number {self.range_text()}, got {_show(value)}")
            return int(v)
        return v


def _opts(*items: Option) -> dict:
    return {o.name: o for o in items}


def _d(name, form, default, group, help, **kw) -> Option:
    """A layer option that is not a number (``form`` says what it is)."""
    return Option(name, kw.pop("type", object), default, form=form, group=group, help=help, **kw)


#: what a layer option's value is, beyond a number: each form has one spec type
#: (scene/spec.py) and one command-line reading (app/layer_options.py)
FORMS = (
    "number",  # a number in the declared range (int or float)
    "choice",  # one of ``choices``
    "flag",  # True / False (the command line: a switch)
    "images",  # the decal map's images: glyph names or image files (the CLI: comma-separated)
    "grid",  # (rows, cols) of a 2D decal map
    "attribute",  # an attribute's name
    "attributes",  # one attribute's name, or two (a 2D map)
    "norm",  # a scale: linear, log, symlog[:T], power[:G]
    "norms",  # one scale or two (a 2D map)
    "range",  # (lo, hi) numbers
    "ranges",  # (lo, hi), or one per attribute of a 2D map
    "colour",  # a colour, or an attribute through a colour map
    "cmap",  # a colour map name
    "alpha",  # a number in [0, 1] or an attribute's name
    "spacing",  # a radius, or (lo, hi)
    "centers",  # a strategy, points or a source of them, lat/lon
    "orient",  # None, "random", a vector attribute or (x, y, z)
    "zoom",  # a zoom law: an exponent or its table
    "halo",  # a halo: True or its table
    "source",  # an array: one number per item (a file on the spec's and command line's faces)
    "points",  # (n, 3) points (the API also takes Samples or {"lat", "lon"}; the spec: a source)
    "texts",  # strings: a list, or FILE.csv:COLUMN in a spec
    "image",  # one image: a file (the API also takes an (h, w, 3|4) array)
    "uv",  # "latlon", or (n_vertices, 2) texture coordinates (a file in a spec)
    "point",  # one point (x, y, z)
    "solid",  # one colour (a name, #rrggbb), never an attribute
    "word",  # a plain word
    "data",  # name -> one value per data point (files in a spec)
    "aggregate",  # one of the aggregates, for all attributes or per attribute name
)

_EVENTS_ONLY = "events need one time per decal (times), which only the API and the spec give"
_NO_POINTS = 'the command line draws no point layer: a spec\'s [[layers]] type = "points" does'
_NO_LABELS = 'the command line draws no labels: a spec\'s [[layers]] type = "labels" does'
_NO_MULTISCALE = (
    "the command line's multiscale layer (--multiscale) summarises the surface's own attributes at "
    "its vertices or cells; data points of their own come from a spec or the API"
)
_LATLON = "the API takes points={'lat': ..., 'lon': ...}"
_AT = "the API takes at= (points, Samples or {'lat': ..., 'lon': ...})"


#: every option of a layer kind, in groups, declared once: the constructor checks them (numbers
#: and choices here, the rest in the layer's ``_check_<name>``), and the spec model's fields, the
#: command-line options, the range checks, the docs table (docs/layers.md) and the fuzz cases are
#: generated from them. Adding an option: one entry here and the constructor's keyword (a test
#: fails until the API, the spec and the command line all have it, or ``faces`` and ``why`` say
#: which do not and why).
def _event_window(*, why: str) -> tuple:
    """The two options of a layer whose items are events: how long one stays shown, and the time
    shown (both API and spec only; ``why`` says why the command line has neither)."""
    return (
        Option(
            "window",
            float,
            1.0,
            0,
            "MAX_LENGTH",
            lo_open=True,
            group="events",
            help="how long an event stays shown",
            faces=("api", "spec"),
            why=why,
        ),
        Option(
            "time",
            float,
            None,
            optional=True,
            group="events",
            help="the time shown (None: every event)",
            faces=("api", "spec"),
            why=why,
        ),
    )


LAYER_OPTIONS: dict[str, dict[str, Option]] = {
    "ColormapLayer": _opts(
        _d("scalars", "attribute", None, "appearance", "attribute to colour by; 'x', 'y' or 'z' colour by a coordinate", required=True),
        _d("cmap", "cmap", None, "appearance", "matplotlib colour map or palette (default viridis / tab10)"),
        _d("clim", "range", None, "appearance", "colour range (default: the data's)", optional=True),
        _d("norm", "norm", "linear", "appearance", "scale of the colour map"),
        Option("opacity", float, 1.0, 0, 1, group="appearance", help="colour-map layer opacity"),
        _d("nan_color", "colour", "gray", "appearance", "colour of undefined values (NaN, undefined codes)"),
        Option("n_colors", int, None, 1, "MAX_CATEGORIES", optional=True, group="appearance", help="quantise the colour map into N bands"),
        _d("categorical", "flag", None, "appearance", "treat the scalars as categories (default: from the data)"),
        _d(
            "visible", "flag", True, "appearance", "draw the layer",
            faces=("api", "spec"), why="a layer given on the command line is shown",
        ),
    ),
    "DecalLayer": _opts(
        # image pick: which images
        _d(
            "decals", "images", None, "image pick",
            "add a decal layer of these images, comma-separated: glyph names (arrow, disc, rings, checkerboard, brush, ...) or PNGs",
            required=True, attr="decal_map",
        ),
        _d(
            "grid", "grid", None, "image pick", "the images form a 2D decal map (rows, cols)",
            faces=("spec", "cli"), why="the API takes a DecalMap(images, shape=(rows, cols))",
        ),
        _d(
            "image_by", "attributes", None, "image pick",
            "pick each decal's image by this attribute (two for a 2D map, with --grid)",
        ),
        _d(
            "clim", "ranges", None, "image pick", "value range of image_by (one per attribute of a 2D map)",
            flag="image_clim", why="--clim is the colour-map layer's",
        ),
        _d("image_norm", "norms", "linear", "image pick", "scale of the image pick's bins (two for a 2D map)"),
        # placement: where
        _d(
            "centers", "centers", "auto", "placement",
            "placement strategy (auto: Poisson up to 100,000 decals, uniform above), or points from FILE.npy / FILE.csv",
        ),
        Option("n_decals", int, None, 1, "MAX_DECALS", optional=True, group="placement", help="number of decals (default 1000)"),
        _d("spacing", "spacing", None, "placement", "poisson: disc radius; importance: radius range"),
        _d("importance", "attribute", None, "placement", "attribute driving importance placement"),
        Option(
            "max_distance", float, None, 0, "MAX_LENGTH", lo_open=True, optional=True, group="placement",
            help="farthest a given centre may be from the surface",
        ),
        Option("seed", int, 0, 0, 2**63 - 1, group="placement", help="placement seed"),
        # size: how big
        Option(
            "radius", float, None, 0, "MAX_LENGTH", lo_open=True, optional=True, per_item=True, group="size",
            help="sphere radius in the surface's units (default: from the area and the count, docs/placement.md)",
        ),
        _d("scale", "attribute", None, "size", "size decals by this attribute"),
        _d("scale_range", "range", None, "size", "value range of the scale attribute", optional=True),
        _d("scale_norm", "norm", "linear", "size", "scale of the scale attribute"),
        _d("factor", "range", (0.3, 1.0), "size", "radius factors at the ends of scale_range"),
        _d(
            "zoom", "zoom", None, "size", "tie decal radii to zoom: scale = (distance / fit distance) ** EXPONENT",
            flag="zoom_decals", why="--zoom is the camera's",
        ),
        # appearance: how opaque, what colour
        _d(
            "opacity", "alpha", 1.0, "appearance", "decal opacity in [0, 1], or an attribute to fade them by",
            flag="decal_opacity", why="--opacity is the colour-map layer's",
        ),
        _d("opacity_range", "range", None, "appearance", "value range of an attribute opacity", optional=True),
        _d("opacity_norm", "norm", "linear", "appearance", "scale of an attribute opacity"),
        _d("opacity_factor", "range", (0.2, 1.0), "appearance", "opacity at the ends of opacity_range"),
        _d("tint", "colour", "white", "appearance", "decal colour multiplier (name, #rrggbb) or an attribute"),
        _d("tint_cmap", "cmap", None, "appearance", "colour map of an attribute tint"),
        _d("tint_clim", "range", None, "appearance", "value range of an attribute tint", optional=True),
        _d("tint_norm", "norm", "linear", "appearance", "scale of an attribute tint"),
        _d("halo", "halo", None, "appearance", "draw a soft halo under the decals"),
        _d(
            "visible", "flag", True, "appearance", "draw the layer",
            faces=("api", "spec"), why="a layer given on the command line is shown",
        ),
        # orientation
        _d("orient", "orient", None, "orientation", "orientation: 'random', a vector attribute name, or x,y,z"),
        _d("deform", "flag", False, "orientation", "deform decals by the orient vector field"),
        # parametrization
        _d(
            "estimator", "choice", "euclidean", "parametrization",
            "radial coordinate estimator (paper Sec. 3.2; 'parabolic' is ours)",
            choices=("euclidean", "cosine", "isophotic", "parabolic", "circular"),
        ),
        Option("b", float, 5.0, 0, 64, group="parametrization", help="isophotic exponent", label="b (the isophotic exponent)"),
        Option(
            "max_angle", float, None, 0, 180, lo_open=True, optional=True, group="parametrization", unit="degrees",
            help="normal guard",
        ),
        # method: how it is drawn
        _d(
            "method", "choice", "direct", "method",
            "how decals are drawn: ours (direct), the paper's (sublayers), the quad baseline",
            choices=("direct", "tiled", "raster", "sublayers", "quads"),
        ),
        _d(
            "criterion", "choice", "overlap", "method", "sphere intersection test of the sub-layer split",
            choices=("overlap", "paper"),
        ),
        _d(
            "order", "choice", None, "method", "draw order: sublayers makes direct reproduce the sub-layer pipeline",
            choices=("sublayers",), optional=True,
        ),
        _d("normal_map", "flag", False, "method", "the images are normal maps"),
        Option("quad_offset", float, 0.01, 0, 10, group="method", help="lift of the quads baseline", unit="radii"),
        _d(
            "exact", "choice", False, "parametrization",
            "geodesic polar coordinates per decal (discrete exponential map), 'auto' where curved",
            choices=(False, True, "auto"),
        ),
        Option(
            "exact_curvature", float, 0.1, 0, 100, group="parametrization",
            help="exact='auto': exact decals where |mean curvature| x radius exceeds this",
        ),
        _d(
            "debug", "choice", None, "method",
            "draw the decals as a debug view: sphere mask, angular or radial coordinate, sub-layer",
            choices=("mask", "angle", "radius", "sublayer"), optional=True,
        ),
        # events
        _d(
            "times", "source", None, "events", "one time per decal",
            faces=("api", "spec"), why="one time per decal centre: the command line places its decals itself",
        ),
        *_event_window(why=_EVENTS_ONLY),
    ),
    "PointLayer": _opts(
        _d(
            "points", "points", None, "placement", "where: points snapped to the surface, or lat / lon",
            required=True, faces=("api", "spec"), why=_NO_POINTS,
        ),
        _d(
            "lat", "source", None, "placement", "latitudes in degrees (with lon)",
            faces=("spec",), why=_LATLON,
        ),
        _d(
            "lon", "source", None, "placement", "longitudes in degrees (with lat)",
            faces=("spec",), why=_LATLON,
        ),
        Option(
            "size", float, 4.0, 0, 1024, lo_open=True, per_item=True, group="size", unit="pixels",
            help="dot diameter on screen", faces=("api", "spec"), why=_NO_POINTS,
        ),
        _d(
            "color", "colour", "red", "appearance", "one colour, one per point, or an attribute through cmap",
            faces=("api", "spec"), why=_NO_POINTS,
        ),
        _d("cmap", "cmap", None, "appearance", "colour map of an attribute colour", faces=("api", "spec"), why=_NO_POINTS),
        _d(
            "clim", "range", None, "appearance", "value range of an attribute colour", optional=True,
            faces=("api", "spec"), why=_NO_POINTS,
        ),
        _d("norm", "norm", "linear", "appearance", "scale of an attribute colour", faces=("api", "spec"), why=_NO_POINTS),
        Option("opacity", float, 1.0, 0, 1, group="appearance", help="layer opacity", faces=("api", "spec"), why=_NO_POINTS),
        Option(
            "max_distance", float, None, 0, "MAX_LENGTH", lo_open=True, optional=True, group="placement",
            help="drop points farther than this from the surface", faces=("api", "spec"), why=_NO_POINTS,
        ),
        _d(
            "zoom", "zoom", None, "size", "grow the dots as the view closes in: sizes / the zoom law's scale",
            faces=("api", "spec"), why=_NO_POINTS,
        ),
        _d("times", "source", None, "events", "one time per point", faces=("api", "spec"), why=_NO_POINTS),
        *_event_window(why=_NO_POINTS),
        _d("visible", "flag", True, "appearance", "draw the layer", faces=("api", "spec"), why=_NO_POINTS),
    ),
    "LabelLayer": _opts(
        _d("texts", "texts", None, "text", "one string per label", required=True, faces=("api", "spec"), why=_NO_LABELS),
        _d(
            "at", "points", None, "placement", "where each label's middle goes: points, Samples or lat / lon",
            required=True, faces=("api",), why="the spec gives it as points, or lat and lon",
        ),
        _d("points", "source", None, "placement", "(n, 3) points of the labels' middles", faces=("spec",), why=_AT),
        _d("lat", "source", None, "placement", "latitudes in degrees (with lon)", faces=("spec",), why=_AT),
        _d("lon", "source", None, "placement", "longitudes in degrees (with lat)", faces=("spec",), why=_AT),
        Option(
            "size", float, None, 0, "MAX_LENGTH", lo_open=True, optional=True, group="size",
            help="glyph cell height at the fit view (default: a 50th of the bounding radius)",
            faces=("api", "spec"), why=_NO_LABELS,
        ),
        _d("color", "solid", "black", "appearance", "text colour", faces=("api", "spec"), why=_NO_LABELS),
        Option("opacity", float, 1.0, 0, 1, group="appearance", help="layer opacity", faces=("api", "spec"), why=_NO_LABELS),
        _d(
            "priority", "source", None, "text", "one number per label: the higher wins where labels overlap",
            faces=("api", "spec"), why=_NO_LABELS,
        ),
        _d(
            "declutter", "flag", True, "text", "hide labels overlapping one of higher priority",
            faces=("api", "spec"), why=_NO_LABELS,
        ),
        _d("halo", "halo", True, "appearance", "an outline that keeps text readable", faces=("api", "spec"), why=_NO_LABELS),
        _d(
            "zoom", "zoom", {"exponent": 1.0, "min_scale": 0.02, "max_scale": 4.0}, "size",
            "size against zoom (default: the text keeps its size on screen)", faces=("api", "spec"), why=_NO_LABELS,
        ),
        Option(
            "max_distance", float, None, 0, "MAX_LENGTH", lo_open=True, optional=True, group="placement",
            help="drop labels farther than this from the surface", faces=("api", "spec"), why=_NO_LABELS,
        ),
        Option(
            "glyph_size", int, 64, 8, 512, group="appearance", unit="texels", help="texels of a glyph cell in the atlas",
            faces=("api", "spec"), why=_NO_LABELS,
        ),
        _d("visible", "flag", True, "appearance", "draw the layer", faces=("api", "spec"), why=_NO_LABELS),
    ),
    "ImageLayer": _opts(
        _d("image", "image", None, "appearance", "drape this image (PNG, JPEG) under the other layers", required=True),
        _d(
            "uv", "uv", "latlon", "placement", "how: lat / lon (an equirectangular image), or per-vertex uv from FILE.npy",
            flag="image_uv", why="--uv alone would not say which layer's",
        ),
        _d(
            "center", "point", (0.0, 0.0, 0.0), "placement", "the globe's centre for uv = latlon",
            faces=("api", "spec"), why="the command line's globes are centred on the origin",
        ),
        Option(
            "opacity", float, 1.0, 0, 1, group="appearance", help="image layer opacity",
            flag="image_opacity", why="--opacity is the colour-map layer's",
        ),
        _d(
            "visible", "flag", True, "appearance", "draw the layer",
            faces=("api", "spec"), why="a layer given on the command line is shown",
        ),
    ),
}  # fmt: skip

#: the decal layer's options a multiscale layer does not take: the levels place and size its
#: decals and order them (coarse first)
MULTISCALE_FIXED = (
    "centers", "n_decals", "spacing", "importance", "radius", "method", "criterion", "order", "zoom", "halo",
    "normal_map", "debug", "times", "window", "time", "max_distance", "quad_offset",
)  # fmt: skip

_MULTISCALE_OWN = _opts(
    _d(
        "points", "source", None, "data", "(m, 3) data point positions (default: the surface's vertices or cells)",
        faces=("api", "spec"), why=_NO_MULTISCALE,
    ),
    _d(
        "data", "data", None, "data", "attribute name -> (m,) values at points (floats, or integer codes)",
        faces=("api", "spec"), why=_NO_MULTISCALE,
    ),
    _d(
        "aggregate", "aggregate", None, "data",
        "what a decal shows of its members: mean, min, max, mode, count (default: mean, or mode of categories)",
        faces=("api", "spec"), why="the command line's layer takes the default (mean, or mode of categories)",
    ),
    # on the command line with --multiscale; prefixed there where the bare name is another option's
    Option(
        "target", float, 32.0, 2, 4096, group="multiscale", help="pixels between neighbouring decals", unit="px",
        flag="level_target",
    ),
    Option(
        "size", float, 0.5, 0, 4, lo_open=True, group="multiscale", help="decal radius per level spacing",
        flag="level_size",
    ),
    Option("coarsest", int, 64, 1, "MAX_DECALS", group="multiscale", help="centres of the coarsest level (about)"),
    Option(
        "finest", int, None, 1, "MAX_DECALS", optional=True, group="multiscale",
        help="centres of the finest level (about; default: one per data point, at most 10^6)",
    ),
    Option(
        "ratio", float, 4.0, 1, 64, lo_open=True, group="multiscale", help="centres per level over the previous",
        flag="level_ratio",
    ),
    Option(
        "candidates", float, 4.0, 1, 64, group="multiscale", help="uniform candidates per finest centre",
        flag="level_candidates",
    ),
    _d("members", "word", "points", "data", "what a data point is called in the legend (cells, events)"),
)  # fmt: skip


def _multiscale_options() -> dict:
    """The multiscale layer's options: the decal layer's images first, its own, then the decal
    layer's mappings (all but :data:`MULTISCALE_FIXED`), reachable where the decal layer's are
    (on the command line the same options, with ``--multiscale``)."""
    own = dict(_MULTISCALE_OWN)
    decal = {n: o for n, o in LAYER_OPTIONS["DecalLayer"].items() if n not in MULTISCALE_FIXED}
    first = {"decals": decal.pop("decals")}
    return {**first, **own, **decal}


LAYER_OPTIONS["MultiscaleDecalLayer"] = _multiscale_options()


#: the declarations, by owner: a layer class, ``Lens``, ``Part`` (a tube), ``camera``,
#: ``render`` and ``animate`` (the command's own options)
OPTIONS: dict[str, dict[str, Option]] = {
    # the layers declared in full: their numbers
    **{owner: {n: o for n, o in t.items() if o.numeric} for owner, t in LAYER_OPTIONS.items()},
    "Lens": _opts(
        Option("radius", float, None, 0, "MAX_PIXELS", lo_open=True, unit="pixels", label="Lens radius"),
        Option("border", float, 3.0, 0, "MAX_PIXELS", unit="pixels", label="Lens border"),
        Option("outline_width", float, 1.5, 0, 1024, unit="pixels", label="Lens outline_width"),
        # a centre this far off any image shows nothing: a typo, not a lens
        Option("center", float, None, "-MAX_PIXELS", "MAX_PIXELS", unit="pixels", label="Lens center"),
    ),
    "Part": _opts(  # a tube around a path
        Option("radius", float, None, 0, "MAX_LENGTH", lo_open=True, per_item=True, label="tube radius"),
        Option("sides", int, 16, 3, "MAX_TUBE_SIDES", label="tube sides"),
    ),
    "camera": _opts(
        Option("azimuth", float, 30.0, -720, 720, unit="degrees", help="about the up axis, or from a named view"),
        # an offset from a named view may pass the pole; the camera's elevation stops at +-89.99
        Option("elevation", float, 20.0, -180, 180, unit="degrees", help="above the horizon, or from a named view"),
        Option("margin", float, 0.05, 0, 0.45, help="fraction of each side left around the silhouette"),
        Option("fov", float, 30.0, 1, 170, unit="degrees", help="vertical field of view"),
        Option("zoom", float, 1.0, 1e-4, 1e4, help="from the fitted view (> 1 is closer)"),
        Option("coordinate", float, None, "-MAX_LENGTH", "MAX_LENGTH", help="of position and target"),
    ),
    "surface": _opts(
        # the vertical exaggeration (automatic for flat data when not given; 1: none)
        Option("z_scale", float, None, 1e-3, 1e3, help="vertical exaggeration"),
    ),
    "render": _opts(
        Option("width", int, 1280, 1, 16384, unit="pixels"),
        Option("height", int, 1024, 1, 16384, unit="pixels"),
        Option("ssaa", int, 1, 1, 4, help="supersampling per direction"),
    ),
    "animate": _opts(
        Option("frames", int, 48, 1, "MAX_FRAMES"),
        # ffmpeg writes the rate with two decimals and a GIF's frame time in milliseconds
        Option("fps", float, 24.0, 0.1, 1000, help="frames per second"),
        Option("orbit", float, 360.0, -36000, 36000, unit="degrees"),
        Option("width", int, 640, 1, 16384, unit="pixels"),
        Option("height", int, 512, 1, 16384, unit="pixels"),
        Option("workers", int, 1, 1, 4096, help="local worker processes (the machine bounds it further)"),
    ),
}


def option(owner: str, name: str) -> Option:
    """The declaration of ``owner``'s option ``name`` (a layer's read from its full declaration
    when it is checked, so a changed table holds at once)."""
    return (LAYER_OPTIONS[owner] if owner in LAYER_OPTIONS else OPTIONS[owner])[name]


def check(owner: str, name: str, value, label: str | None = None):
    """``value`` checked against the declaration of ``owner``'s option ``name``."""
    return option(owner, name).check(value, label)


#: the command line's options with a declaration: (command, argparse dest) -> (owner, option)
CLI = {
    **{
        (cmd, n): ("camera", n) for cmd in ("render", "view", "export") for n in ("azimuth", "elevation", "fov", "zoom")
    },
    **{(cmd, "z_scale"): ("surface", "z_scale") for cmd in ("render", "view", "export")},
    **{(cmd, n): ("render", n) for cmd in ("demo", "render", "view", "export") for n in ("width", "height", "ssaa")},
    **{("animate", n): ("animate", n) for n in OPTIONS["animate"]},
    # a declared layer's numbers the command line reaches, from their declaration
    **{
        (cmd, o.dest): (owner, o.name)
        for cmd in ("render", "view", "export")
        for owner, table in LAYER_OPTIONS.items()
        for o in table.values()
        if o.numeric and "cli" in o.faces
    },
}
# animate takes render's scene options (its own frame size apart)
CLI.update({("animate", n): o for (cmd, n), o in list(CLI.items()) if cmd == "render" and o[0] != "render"})


def cli_errors(command: str, args) -> list[str]:
    """One message per declared option of ``command`` whose parsed value is out of range,
    naming the flag (``--fps must be in [0.1, 1000], got nan``); the command line prints them
    as one error line and exits 1, like any other value it refuses."""
    out = []
    for (cmd, dest), (owner, name) in CLI.items():
        value = getattr(args, dest, None) if cmd == command else None
        if value is None:
            continue
        flag = "--" + dest.replace("_", "-")
        try:
            OPTIONS[owner][name].check(value, flag)
        except DecalmapsError as exc:
            out.append(str(exc))
    return out


def _value_text(o: Option) -> str:
    if o.form == "number":
        kind = "int" if o.type is int else "float"
        return f"{kind}{' (or one per decal)' if o.per_item else ''}, {o.range_text()}"
    if o.form == "choice":
        return " \\| ".join(f"`{c}`" for c in o.choices)
    return _FORM_WORDS.get(o.form, o.form)


#: what the docs table says a form is
_FORM_WORDS = {
    "flag": "true / false",
    "images": "names or image files",
    "grid": "(rows, cols)",
    "attribute": "attribute name",
    "attributes": "attribute name, or two",
    "norm": "scale",
    "norms": "scale, or two",
    "range": "(lo, hi)",
    "ranges": "(lo, hi), or two",
    "colour": "colour or attribute name",
    "cmap": "colour map",
    "alpha": "number in [0, 1] or attribute name",
    "spacing": "radius or (lo, hi)",
    "centers": "strategy, points, lat / lon",
    "orient": "None, random, vector attribute, (x, y, z)",
    "zoom": "exponent or zoom law",
    "halo": "true or a halo",
    "source": "array (a file in a spec)",
    "points": "(n, 3) points, lat / lon",
    "texts": "strings (FILE.csv:COLUMN in a spec)",
    "image": "image file or array",
    "uv": "`latlon` or (n_vertices, 2) array",
    "point": "(x, y, z)",
    "solid": "colour",
    "word": "word",
    "data": "name -> values (files in a spec)",
    "aggregate": "aggregate, or name -> aggregate",
}


def markdown_table(owner: str) -> str:
    """The docs table of ``owner``'s options (docs/layers.md holds it; a test regenerates it and
    compares): name, group, value, default, the command-line option, help; an option that a face
    does not reach says which and why."""
    table = LAYER_OPTIONS[owner]
    # a kind the command line does not draw at all: no column of "none"s (the page says why)
    with_cli = any("cli" in o.faces for o in table.values())
    faces = ("api", "spec", "cli") if with_cli else ("api", "spec")
    rows = [
        f"| option | group | value | default |{' command line |' if with_cli else ''} what it does |",
        "|---|---|---|---|---|" + ("---|" if with_cli else ""),
    ]
    for o in table.values():
        cli = (f" `--{o.dest.replace('_', '-')}` |" if "cli" in o.faces else " none |") if with_cli else ""
        missing = [f for f in faces if f not in o.faces]
        note = f" (not in {', '.join(missing)}: {o.why})" if missing else ""
        default = "" if o.default is None else f"`{o.default!r}`"
        help_ = (o.help + (f", in {o.unit}" if o.unit else "")).replace("|", "\\|")
        rows.append(f"| `{o.name}` | {o.group} | {_value_text(o)} | {default} |{cli} {help_}{note} |")
    return "\n".join(rows) + "\n"


def face_table(owner: str) -> str:
    """The options of ``owner`` that some face does not reach or that the command line names
    otherwise: what docs/architecture.md lists (a test reads it back)."""
    rows = ["| option | API | spec | command line | why |", "|---|---|---|---|---|"]
    for o in LAYER_OPTIONS[owner].values():
        if set(o.faces) == {"api", "spec", "cli"} and o.dest == o.name:
            continue
        cli = f"`--{o.dest.replace('_', '-')}`" if "cli" in o.faces else "no"
        why = o.why
        rows.append(
            f"| `{o.name}` | {'yes' if 'api' in o.faces else 'no'} | {'yes' if 'spec' in o.faces else 'no'} "
            f"| {cli} | {why} |"
        )
    return "\n".join(rows) + "\n"


def update_docs(text: str) -> str:
    """``text`` (a docs page) with every ``<!-- options:OWNER -->`` and ``<!-- faces:OWNER -->``
    block regenerated from the declarations."""
    import re

    makers = {"options": markdown_table, "faces": face_table}

    def block(m):
        return f"<!-- {m[1]}:{m[2]} -->\n{makers[m[1]](m[2])}<!-- /{m[1]}:{m[2]} -->"

    return re.sub(r"<!-- (options|faces):(\w+) -->\n.*?<!-- /\1:\2 -->", block, text, flags=re.S)
