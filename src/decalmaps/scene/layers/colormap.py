"""The colour-map layer: one attribute through a colour map (continuous) or palette (categories).

Categories are never interpolated across faces: a per-vertex category takes the nearest corner's
value, a per-face one its face's. :meth:`ColormapDescription.colors_at` is the numpy twin of
``render/wgsl/colormap.wgsl``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...core.colors import apply_lut, colormap_lut, palette, to_rgba
from ...core.errors import DecalmapsError
from ...core.limits import MAX_CATEGORIES
from .base import Layer, number
from .mapping import value_range

__all__ = ["ColormapLayer", "ColormapDescription"]


@dataclass(frozen=True)
class ColormapDescription:
    values: np.ndarray  # float32, per vertex or per triangle; NaN kept
    per_face: bool
    categorical: bool
    lut: np.ndarray  # (k, 4) float32
    clim: tuple
    n_colors: int  # 0 = continuous
    nan_color: tuple
    opacity: float

    def colors_at(self, triangles: np.ndarray, face: np.ndarray, bary: np.ndarray) -> np.ndarray:
        """Straight-alpha RGBA at surface points given by triangle ids and barycentrics."""
        if self.per_face:
            s = self.values[face].astype(np.float64)
            nan = np.isnan(s)
        else:
            corners = self.values[triangles[face]].astype(np.float64)  # (n, 3)
            nan = np.isnan(corners).any(axis=1)
            if self.categorical:
                s = corners[np.arange(len(face)), np.argmax(bary, axis=1)]
            else:
                s = np.einsum("nk,nk->n", bary, np.nan_to_num(corners))
        if self.categorical:
            rgba = self.lut[np.round(np.nan_to_num(s)).astype(np.int64) % len(self.lut)].astype(np.float64)
        else:
            lo, hi = self.clim
            t = (s - lo) / (hi - lo) if hi > lo else np.full(s.shape, 0.5)
            if self.n_colors:
                k = self.n_colors
                t = (np.minimum(np.floor(np.clip(t, 0, 1) * k), k - 1) + 0.5) / k
            rgba = apply_lut(np.nan_to_num(t), self.lut)  # NaN rows take nan_color below
        rgba[nan] = self.nan_color
        out = rgba.copy()
        out[:, 3] *= self.opacity
        return out


class ColormapLayer(Layer):
    """Colour the surface by an attribute.

    Parameters
    ----------
    scalars : str
        Attribute name (point or cell data).
    cmap : str or list of colours
        A matplotlib colour map (continuous data) or palette (categorical data).
    clim : (float, float), optional
        Value range mapped to the colour map; the data range by default.
    opacity : float
    nan_color : colour
    n_colors : int, optional
        Quantise a continuous map into this many bands.
    categorical : bool, optional
        Force categorical (palette) or continuous treatment; by default from the data.

    Examples
    --------
    >>> layer = ColormapLayer("temperature", cmap="coolwarm", clim=(0, 40))
    >>> layer.clim
    (0.0, 40.0)
    """

    _OPTIONS = "ColormapLayer"

    def __init__(
        self,
        scalars: str,
        *,
        cmap=None,
        clim=None,
        opacity: float = 1.0,
        nan_color="gray",
        n_colors: int | None = None,
        categorical: bool | None = None,
        visible: bool = True,
    ):
        self.scalars, self.cmap, self.clim = scalars, cmap, clim
        self.opacity, self.nan_color, self.n_colors = opacity, nan_color, n_colors
        self.categorical, self.visible = categorical, visible
        self._finish_init()

    def _check_scalars(self, value):
        if not isinstance(value, str):
            raise DecalmapsError(f"scalars must be an attribute name, got {type(value).__name__}")
        return value

    def _check_categorical(self, value):
        if value is not None and not isinstance(value, (bool, np.bool_)):
            raise DecalmapsError(f"categorical must be True, False or None, got {value!r}")
        return value

    def _check_nan_color(self, value):
        to_rgba(value, name="nan_color")
        return value

    def _check_n_colors(self, value):
        if value is None:
            return None
        v = number("n_colors", value, integer=True)
        if not 1 <= v <= 4096:
            raise DecalmapsError(f"n_colors must be in 1..4096, got {value}")
        return v

    def _describe(self, surface) -> ColormapDescription:
        att = surface[self.scalars]
        if att.kind == "vector":
            raise DecalmapsError(f"ColormapLayer: attribute {self.scalars!r} is a vector; colour by a scalar")
        categorical = att.kind == "categorical" if self.categorical is None else bool(self.categorical)
        per_face = att.association == "cell"
        values = surface.triangle_values(self.scalars) if per_face else att.values
        values = np.asarray(values, dtype=np.float32)
        if categorical:
            if np.isnan(values).any():
                raise DecalmapsError(f"categorical attribute {self.scalars!r} contains NaN")
            codes = values.astype(np.int64)
            if codes.size and codes.min() < 0:
                raise DecalmapsError(
                    f"categorical attribute {self.scalars!r} has negative codes "
                    f"(min {int(codes.min())}); use codes 0, 1, 2, ..."
                )
            n_cat = int(codes.max()) + 1 if codes.size else 1
            if n_cat > MAX_CATEGORIES:
                raise DecalmapsError(
                    f"categorical attribute {self.scalars!r} has code {n_cat - 1}; a colour map "
                    f"holds at most {MAX_CATEGORIES} categories (codes 0..{MAX_CATEGORIES - 1})"
                )
            lut = palette(self.cmap or "tab10", n_cat)
            clim = (0.0, float(len(lut)))
        else:
            lut = colormap_lut(self.cmap or "viridis")
            clim = value_range(values, self.clim, self.scalars)
        return ColormapDescription(
            values,
            per_face,
            categorical,
            lut,
            clim,
            int(self.n_colors or 0),
            to_rgba(self.nan_color, name="nan_color"),
            self.opacity,
        )

    def __repr__(self):
        return f"ColormapLayer({self.scalars!r}, cmap={self.cmap!r})"
