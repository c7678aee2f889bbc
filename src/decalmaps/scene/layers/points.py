"""The point layer: dots of a fixed size on screen at surface points (the paper's fire layer)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...core.colors import to_rgba
from ...core.errors import DecalmapsError
from ...decals import placement
from ...decals.decalset import DecalSet, Samples
from .base import Layer, declared, float_array
from .mapping import norm_value, tints

__all__ = ["PointLayer", "PointDescription"]


@dataclass(frozen=True)
class PointDescription:
    positions: np.ndarray  # (n, 3) world, on the surface
    colors: np.ndarray  # (n, 4) straight alpha
    sizes: np.ndarray  # (n,) diameter in pixels
    times: np.ndarray | None = None  # (n,) event times (``times=``), in the points' order


@declared
class PointLayer(Layer):
    """Dots of a fixed size on screen at surface points (paper Sec. 5.1, the fire layer).

    Parameters
    ----------
    points : (n, 3) array, Samples or {"lat": ..., "lon": ...}
        Where; arrays and geographic positions are snapped to the surface.
    size : float or (n,) array
        Diameter in pixels.
    color : colour, (n, 3|4) array, or str
        One colour, one per point, or a surface attribute mapped through ``cmap`` over ``clim``
        through the scale ``norm`` ("linear", "log", "symlog[:T]", "power[:G]"; read back as a
        :class:`~decalmaps.core.scales.Norm`).
    opacity : float
    max_distance : float, optional
        Drop points farther than this from the surface (instead of refusing them).
    zoom : ZoomLaw, optional
        Grows the dots as the view closes in: sizes are divided by the law's scale, e.g.
        ``ZoomLaw(exponent=0.3)`` makes them 23% larger at half the distance.

    Examples
    --------
    >>> fires = PointLayer({"lat": [10.0], "lon": [20.0]}, size=3, color="red")
    >>> float(fires.size)
    3.0
    """

    _PER_FRAME = frozenset({"visible", "zoom", "time", "window"})

    _OPTIONS = "PointLayer"

    def _check_size(self, value):
        return np.asarray(self._option("size", value), np.float64)

    def _check_norm(self, value):
        return norm_value("norm", value)

    def _check_color(self, value):
        if not isinstance(value, (str, np.ndarray)):
            to_rgba(value, name="color")
        return value

    def _check_points(self, value):
        if isinstance(value, (Samples, dict)):
            if isinstance(value, dict) and set(value) != {"lat", "lon"}:
                raise DecalmapsError(f"points as a dict must be {{'lat': ..., 'lon': ...}}, got keys {sorted(value)}")
            return value
        arr = float_array("points", value, "an (n, 3) array, Samples or {'lat', 'lon'}")
        if arr.ndim != 2 or arr.shape[1] != 3 or len(arr) == 0 or not np.isfinite(arr).all():
            raise DecalmapsError(f"points must be a non-empty finite (n, 3) array, got shape {arr.shape}")
        return arr

    def _describe(self, surface) -> PointDescription:
        p = self.points
        on_far = "drop" if self.max_distance else "raise"
        if isinstance(p, Samples):
            samples = p
        elif isinstance(p, dict):
            samples, _ = placement.geographic(
                surface, p["lat"], p["lon"], max_distance=self.max_distance, on_far=on_far
            )
        else:
            samples, _ = placement.snap(surface, p, max_distance=self.max_distance, on_far=on_far)
        n = len(samples)
        at = DecalSet(
            samples.points,
            np.zeros((n, 3)),
            np.zeros((n, 3)),
            np.ones(n),
            np.zeros(n, np.int64),
            np.ones((n, 4)),
            np.ones(n),
            np.arange(n, dtype=float),
            samples.faces,
            {k: placement.interpolate(surface, k, samples) for k in surface.attributes},
        )
        colors = tints(self.color, self.cmap, self.clim, at, surface, self.norm)
        colors[:, 3] *= self.opacity
        if self.size.ndim and len(self.size) != n:
            raise DecalmapsError(f"size has {len(self.size)} values for {n} points")
        sizes = np.broadcast_to(self.size, (n,)).astype(np.float64)
        times = None
        if self.times is not None:
            if len(self.times) != n:
                raise DecalmapsError(f"times has {len(self.times)} values for {n} points (no point may be dropped)")
            times = self.times
        return PointDescription(np.asarray(samples.points, np.float64), colors, sizes, times)

    def __repr__(self):
        return f"PointLayer(color={self.color!r})"
