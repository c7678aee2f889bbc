"""Lenses: screen-space circles inside which the scene shows another set of layers (Decal-Lenses,
Rocha et al., TVCG 2019: a focus region for layered decals).

A lens is a description only: a centre and a radius in pixels, a soft border of a few pixels,
and the layers it shows on the scene's first surface (other parts keep their own layers). The
same layer object may appear outside and inside (its GPU resources are shared), and a copy with
another colour map or size shows *another mapping* of the same data. The arithmetic of moving
and resizing a lens with the mouse lives here too (:class:`LensDrag`), so the viewer only routes
events and tests can check the rules without a window.
"""

from __future__ import annotations

import numpy as np

from ..core import options
from ..core.colors import to_rgba
from ..core.errors import DecalmapsError
from .layers import check_layers

__all__ = ["Lens", "LensDrag", "lens_mask"]


def lens_mask(x, y, center, radius, border) -> np.ndarray:
    """Weight of the lens at pixel centres (x, y): 1 inside ``radius - border``, 0 beyond
    ``radius``, a smoothstep between: the numpy twin of ``render/wgsl/lens.wgsl``."""
    d = np.hypot(np.asarray(x, np.float64) - center[0], np.asarray(y, np.float64) - center[1])
    if border <= 0:
        return (d <= radius).astype(np.float64)
    t = np.clip((radius - d) / border, 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


class Lens:
    """A circular focus region on screen showing other layers.

    Parameters
    ----------
    center : (x, y)
        Centre in pixels (origin top-left, +y down), in the rendered image's pixels.
    radius : float
        Radius in pixels.
    layers : list of layers
        What the scene's first surface shows inside the lens, instead of the scene's layers.
    border : float
        Width in pixels of the soft edge (0: a hard edge).
    outline : colour or None
        A ring just inside the radius that shows where the lens is.
    outline_width : float
        Its width in pixels.

    Examples
    --------
    >>> lens = Lens((320, 240), 100, layers=[])
    >>> lens.contains(330, 250), lens.contains(0, 0)
    (True, False)
    """

    def __init__(
        self,
        center,
        radius,
        *,
        layers=(),
        border: float = 3.0,
        outline="white",
        outline_width: float = 1.5,
        visible: bool = True,
    ):
        self.center, self.radius, self.layers, self.border, self.visible = center, radius, layers, border, visible
        self.outline, self.outline_width = outline, outline_width

    def __setattr__(self, name, value):
        check = getattr(type(self), f"_check_{name}", None)
        object.__setattr__(self, name, check(self, value) if check is not None else value)

    def _check_center(self, value):
        try:
            c = np.asarray(value, np.float64)
        except (TypeError, ValueError):
            raise DecalmapsError(f"Lens center must be (x, y) pixels, got {value!r}") from None
        if c.shape != (2,):
            raise DecalmapsError(f"Lens center must be finite (x, y) pixels, got {value!r}")
        # each coordinate as given (numpy reads "1" and True as numbers)
        raw = value if isinstance(value, (list, tuple)) else c
        return tuple(options.check("Lens", "center", x, f"Lens center {axis}") for x, axis in zip(raw, "xy"))

    def _check_radius(self, value):
        return options.check("Lens", "radius", value)

    def _check_border(self, value):
        return options.check("Lens", "border", value)

    def _check_layers(self, value):
        return check_layers(value, "Lens layers")

    def _check_outline(self, value):
        if value is not None:
            to_rgba(value, name="Lens outline")
        return value

    def _check_outline_width(self, value):
        return options.check("Lens", "outline_width", value)

    def _check_visible(self, value):
        return bool(value)

    def contains(self, x, y) -> bool:
        """Whether the pixel ``(x, y)`` lies inside the lens's circle."""
        return bool(np.hypot(x - self.center[0], y - self.center[1]) <= self.radius)

    def bounds(self, width: int, height: int) -> tuple[int, int, int, int] | None:
        """The pixel rectangle (x, y, w, h) the lens touches inside a width x height image, or None."""
        x0, y0 = (
            max(int(np.floor(self.center[0] - self.radius)), 0),
            max(int(np.floor(self.center[1] - self.radius)), 0),
        )
        x1 = min(int(np.ceil(self.center[0] + self.radius)) + 1, width)
        y1 = min(int(np.ceil(self.center[1] + self.radius)) + 1, height)
        return (x0, y0, x1 - x0, y1 - y0) if x1 > x0 and y1 > y0 else None

    def __repr__(self):
        return f"Lens(center={self.center}, radius={self.radius:g}, {len(self.layers)} layers)"


class LensDrag:
    """Moving and resizing lenses with the mouse: a press inside a lens's rim band (``grip``
    pixels either side of the circle) resizes it, a press further inside moves it; the lens on
    top (last in the list) wins. ``press`` returns whether a lens took the press (the viewer then
    does not orbit)."""

    def __init__(self, lenses, *, grip: float = 6.0, min_radius: float = 8.0):
        self.lenses, self.grip, self.min_radius = lenses, grip, min_radius
        self.active, self.mode, self._last = None, None, None

    def press(self, x, y) -> bool:
        for lens in reversed(self.lenses):
            if not lens.visible:
                continue
            d = float(np.hypot(x - lens.center[0], y - lens.center[1]))
            if abs(d - lens.radius) <= self.grip:
                self.active, self.mode = lens, "resize"
            elif d < lens.radius:
                self.active, self.mode = lens, "move"
            else:
                continue
            self._last = (x, y)
            return True
        return False

    def move(self, x, y) -> bool:
        """Follow the pointer; True when a lens changed."""
        lens = self.active
        if lens is None:
            return False
        if self.mode == "move":
            lens.center = (lens.center[0] + x - self._last[0], lens.center[1] + y - self._last[1])
        else:
            lens.radius = max(float(np.hypot(x - lens.center[0], y - lens.center[1])), self.min_radius)
        self._last = (x, y)
        return True

    def release(self) -> None:
        self.active, self.mode, self._last = None, None, None
