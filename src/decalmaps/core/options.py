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

__all__ = ["Option", "OPTIONS", "option", "check", "CLI", "cli_errors"]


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


_EVENTS = (  # decal and point layers: each decal or point an event at a time
    Option("window", float, 1.0, 0, "MAX_LENGTH", lo_open=True, group="events", help="how long an event stays shown"),
    Option("time", float, None, optional=True, group="events", help="the time shown (None: every event)"),
)
_OPACITY = Option("opacity", float, 1.0, 0, 1, group="appearance", help="layer opacity")
_MAX_DISTANCE = Option(
    "max_distance", float, None, 0, "MAX_LENGTH", lo_open=True, optional=True, group="placement",
    help="farthest a sample may be from the surface",
)  # fmt: skip

#: the declarations, by owner: a layer class, ``Lens``, ``Part`` (a tube), ``camera``,
#: ``render`` and ``animate`` (the command's own options)
OPTIONS: dict[str, dict[str, Option]] = {
    "ColormapLayer": _opts(
        _OPACITY,
        Option("n_colors", int, None, 1, "MAX_CATEGORIES", optional=True, group="appearance", help="colour bands"),
    ),
    "DecalLayer": _opts(
        Option("n_decals", int, None, 1, "MAX_DECALS", optional=True, group="placement", help="number of decals"),
        Option("seed", int, 0, 0, 2**63 - 1, group="placement", help="placement seed"),
        Option(
            "radius",
            float,
            None,
            0,
            "MAX_LENGTH",
            lo_open=True,
            optional=True,
            per_item=True,
            group="size",
            help="sphere radius in the surface's units",
        ),
        Option(
            "b",
            float,
            5.0,
            0,
            64,
            group="parametrization",
            help="isophotic exponent",
            label="b (the isophotic exponent)",
        ),
        Option("max_angle", float, None, 0, 180, lo_open=True, optional=True, group="parametrization", unit="degrees"),
        Option("quad_offset", float, 0.01, 0, 10, group="method", help="lift of the quads", unit="radii"),
        Option(
            "exact_curvature",
            float,
            0.1,
            0,
            100,
            group="parametrization",
            help="exact='auto': exact decals where |mean curvature| x radius exceeds this",
        ),
        _MAX_DISTANCE,
        *_EVENTS,
    ),
    "PointLayer": _opts(
        Option("size", float, 4.0, 0, 1024, lo_open=True, per_item=True, group="size", unit="pixels"),
        _OPACITY,
        _MAX_DISTANCE,
        *_EVENTS,
    ),
    "LabelLayer": _opts(
        Option("size", float, None, 0, "MAX_LENGTH", lo_open=True, optional=True, group="size", help="cell height"),
        Option("glyph_size", int, 64, 8, 512, group="appearance", unit="texels"),
        _OPACITY,
        _MAX_DISTANCE,
    ),
    "ImageLayer": _opts(_OPACITY),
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
    """The declaration of ``owner``'s option ``name``."""
    return OPTIONS[owner][name]


def check(owner: str, name: str, value, label: str | None = None):
    """``value`` checked against the declaration of ``owner``'s option ``name``."""
    return OPTIONS[owner][name].check(value, label)


#: the command line's options with a declaration: (command, argparse dest) -> (owner, option)
CLI = {
    **{
        (cmd, n): ("camera", n) for cmd in ("render", "view", "export") for n in ("azimuth", "elevation", "fov", "zoom")
    },
    **{(cmd, "z_scale"): ("surface", "z_scale") for cmd in ("render", "view", "export")},
    **{(cmd, n): ("render", n) for cmd in ("demo", "render", "view", "export") for n in ("width", "height", "ssaa")},
    **{("animate", n): ("animate", n) for n in OPTIONS["animate"]},
    **{(cmd, "opacity"): ("ColormapLayer", "opacity") for cmd in ("render", "view", "export")},
    **{(cmd, "image_opacity"): ("ImageLayer", "opacity") for cmd in ("render", "view", "export")},
    **{(cmd, "n_decals"): ("DecalLayer", "n_decals") for cmd in ("render", "view", "export")},
    **{(cmd, "b"): ("DecalLayer", "b") for cmd in ("render", "view", "export")},
    **{(cmd, "max_angle"): ("DecalLayer", "max_angle") for cmd in ("render", "view", "export")},
    **{(cmd, "quad_offset"): ("DecalLayer", "quad_offset") for cmd in ("render", "view", "export")},
    **{(cmd, "seed"): ("DecalLayer", "seed") for cmd in ("render", "view", "export")},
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
