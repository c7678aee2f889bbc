"""Interaction without a window: the orbit controller, the zoom law of decal radii, and the
words of a pick (details on demand).

Kept apart from the viewer (and from the GPU) so that every rule a user feels - how a drag
turns the camera, how far a wheel step zooms, how decals grow and shrink with zoom, what a click
reports - is plain arithmetic that tests can check. The exported page's script words a pick by
the same rules (web/decalmaps.js ``formatPick``), and a test holds the two to the same text.

A pick is reported in the data's own coordinates (``East 463,512.3 m, North ..., depth 1,626.4
m`` for a grid, before any exaggeration; ``x, y, z`` for a mesh), with the unit where the file
gives one; numbers with seven significant digits at most, thousands grouped, trailing zeros
dropped; attributes whose values are all whole numbers (a grid's I, J, K, codes) as integers,
categories with their names.
"""

from __future__ import annotations

from dataclasses import dataclass
from decimal import ROUND_HALF_UP, Decimal

import numpy as np

from ..core.errors import DecalmapsError
from .camera import Camera

__all__ = ["OrbitController", "ZoomLaw", "format_number", "format_pick", "whole_valued"]


@dataclass(frozen=True)
class ZoomLaw:
    """Decal radius as a function of zoom (paper Sec. 5.1, details on demand).

    ``scale = clip((distance / fit_distance) ** exponent, min_scale, max_scale)`` multiplies the
    layer's radius, so the radius is the base radius at the fit view. ``exponent = 1`` keeps the
    decals' size on screen constant (larger on the surface in an overview, smaller close up);
    ``0`` switches the law off; values between blend the two. The renderer's shaders compute
    the same factor from the law's fields each frame (``zoom_law`` in render/wgsl/frame.wgsl);
    this method is their reference.

    Parameters
    ----------
    exponent : float
        Of the distance ratio.
    min_scale, max_scale : float
        Bounds of the radius factor.
    """

    exponent: float = 1.0
    min_scale: float = 0.1
    max_scale: float = 4.0

    def __post_init__(self):
        if not (np.isfinite(self.exponent) and 0.0 <= self.exponent <= 2.0):
            raise DecalmapsError(f"ZoomLaw.exponent must be in [0, 2], got {self.exponent}")
        if not (0.0 < self.min_scale <= 1.0 <= self.max_scale):
            raise DecalmapsError(
                f"ZoomLaw needs 0 < min_scale <= 1 <= max_scale, got {self.min_scale}, {self.max_scale}"
            )

    def scale(self, distance: float, fit_distance: float) -> float:
        """The decal radius factor at camera ``distance``, relative to the distance that frames the surface."""
        ratio = max(float(distance), 1e-300) / max(float(fit_distance), 1e-300)
        return float(np.clip(ratio**self.exponent, self.min_scale, self.max_scale))


class OrbitController:
    """Orbit (left drag), pan (right or middle drag), zoom (wheel) about a target.

    The camera's azimuth and elevation are the state; elevation stays within +-89 degrees, so
    the view never flips over a pole. Drags are in pixels: a drag across the window height turns
    the camera by 180 degrees, a pan moves the target by what the drag covers at the target's
    depth, and each wheel notch zooms by 10% (``dy = -100``, scrolling up, zooms in).

    Parameters
    ----------
    camera : Camera
        The camera it moves (in place); its state at construction is what :meth:`reset` returns to.
    surface : Surface, optional
        What :meth:`fit` frames; it also bounds the zoom.
    aspect : float
        Width / height of the view.
    """

    def __init__(self, camera: Camera, *, surface=None, aspect: float = 1.25):
        self.home = camera.copy()
        self.camera = camera
        self.surface = surface
        self.aspect = aspect

    @property
    def fit_distance(self) -> float:
        """The camera distance that frames the whole surface (the zoom law's reference)."""
        if self.surface is None:
            return self.home.distance
        return float(Camera.fit_distance(self.surface.radius, self.camera.fov, self.aspect))

    def orbit(self, dx: float, dy: float, height: float) -> None:
        """Rotate about the target by a mouse drag of ``(dx, dy)`` pixels in a view ``height`` pixels high."""
        k = 180.0 / max(height, 1.0)
        self.camera.orbit(-dx * k, dy * k)

    def pan(self, dx: float, dy: float, height: float) -> None:
        """Move the camera and target so the surface follows a drag of ``(dx, dy)`` pixels."""
        cam = self.camera
        world_per_px = 2 * cam.distance * np.tan(np.radians(cam.fov) / 2) / max(height, 1.0)
        view = cam.view_matrix()
        right, up = view[0, :3], view[1, :3]
        shift = (-dx * right + dy * up) * world_per_px
        cam.position = cam.position + shift
        cam.target = cam.target + shift

    def zoom(self, wheel_dy: float) -> None:
        """Move towards or away from the target by a wheel step, within limits set by the surface's size."""
        factor = 1.1 ** (-wheel_dy / 100.0)
        d = self.camera.distance / factor
        lo = (self.surface.radius * 1e-3) if self.surface is not None else 1e-6
        hi = self.fit_distance * 50
        self.camera.zoom(self.camera.distance / float(np.clip(d, lo, hi)))

    def reset(self) -> None:
        """Return to the camera the controller started with."""
        h = self.home
        self.camera.position, self.camera.target, self.camera.up = h.position.copy(), h.target.copy(), h.up.copy()

    def fit(self) -> None:
        """Frame the whole surface from the current viewing direction."""
        if self.surface is None:
            return self.reset()
        az, el = self.camera.angles()
        fitted = Camera.fit(
            self.surface, azimuth=az, elevation=el, fov=self.camera.fov, up=self.camera.up, aspect=self.aspect
        )
        self.camera.position, self.camera.target = fitted.position, fitted.target


#: short forms of the length units readers report
_UNIT_ABBREV = {"metres": "m", "meters": "m", "feet": "ft", "cm": "cm", "km": "km"}


def format_number(v, digits: int = 7) -> str:
    """A number as a person reads it: at most ``digits`` significant digits, thousands grouped,
    no trailing zeros (``463512.3125`` -> ``463,512.3``, ``0.25`` -> ``0.25``, ``32.0`` -> ``32``);
    very small or very large magnitudes in scientific notation.

    >>> format_number(463512.3125), format_number(32.0), format_number(-8130.0), format_number(2.5e-7)
    ('463,512.3', '32', '-8,130', '2.5e-07')
    """
    v = float(v)
    if not np.isfinite(v):
        return "NaN" if np.isnan(v) else ("inf" if v > 0 else "-inf")
    if v == 0:
        return "0"
    a = abs(v)
    if a >= 1e15 or a < 1e-4:
        mant, _, exp = f"{v:.{digits - 1}e}".partition("e")
        mant = mant.rstrip("0").rstrip(".") if "." in mant else mant
        return f"{mant}e{exp}"
    decimals = max(0, digits - (int(np.floor(np.log10(a))) + 1))
    # half away from zero on the exact binary value, as the page's toFixed rounds (Python's own
    # formatting rounds half to even: 463512.25 would read .2 here and .3 there)
    exact = Decimal(v).quantize(Decimal(1).scaleb(-decimals), rounding=ROUND_HALF_UP)
    text = f"{exact:,f}"
    if "." in text:
        text = text.rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def whole_valued(att) -> bool:
    """Whether an attribute prints as integers: categorical, or every finite value whole."""
    if att.kind == "categorical":
        return True
    v = np.asarray(att.values, np.float64)
    v = v[np.isfinite(v)]
    return bool(v.size) and bool(np.all(v == np.round(v))) and bool(np.all(np.abs(v) < 2**53))


def format_value(value, att=None) -> str:
    """One attribute value for a tooltip: a category's name (and code), an integer, a number or a
    vector."""
    if np.ndim(value):
        return "(" + ", ".join(format_number(x) for x in np.ravel(value)) + ")"
    if att is not None and att.kind == "categorical" and np.isfinite(float(value)):
        code = int(round(float(value)))
        label = att.label(code)  # the name, else the code, else "undefined"
        return f"{label} ({code})" if label not in (str(code), "undefined") else label
    if att is not None and whole_valued(att) and np.isfinite(float(value)):
        return str(int(round(float(value))))
    return format_number(value)


def _unit_of(att) -> str:
    """`` unit`` after a value whose attribute has one (never after a category's name)."""
    unit = getattr(att, "unit", "") if att is not None and att.kind != "categorical" else ""
    return f" {unit}" if unit else ""


def format_pick(info, surface=None) -> str:
    """The words of a :func:`~decalmaps.render.picking.pick`: the point in the data's own
    coordinates (with the unit), a grid cell's I, J, K (1-based, as reservoir engineers count),
    the attributes there, and the decals over the point."""
    if info is None:
        return "pick: background"
    atts = surface.attributes if surface is not None else {}
    coords = info.get("coords") or {"values": info["point"], "axes": ("x", "y", "z"), "units": ""}
    unit = _UNIT_ABBREV.get(coords["units"], coords["units"])
    where = ", ".join(
        f"{axis} {format_number(v)}{' ' + unit if unit else ''}" for axis, v in zip(coords["axes"], coords["values"])
    )
    lines = [f"pick: point {where}; face {info['face']}"]
    values = dict(info["values"])
    if all(k in values for k in "IJK") and all(np.isfinite(float(values[k])) for k in "IJK"):
        ijk = "  ".join(f"{k} {int(round(float(values.pop(k))))}" for k in "IJK")
        lines.append(f"  cell {ijk} (1-based)")
    lines += [f"  {k} = {format_value(v, atts.get(k))}{_unit_of(atts.get(k))}" for k, v in values.items()]
    for d in info["decals"]:
        data = ", ".join(f"{k} = {format_value(v, atts.get(k))}" for k, v in d["data"].items())
        lines.append(f"  layer {d['layer'] + 1}: decal {d['decal']} (image {d['image']}){' ' + data if data else ''}")
    return "\n".join(lines)
