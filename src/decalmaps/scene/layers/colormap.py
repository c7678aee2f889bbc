"""The colour-map layer: one attribute through a colour map (continuous) or palette (categories).

Categories are never interpolated across faces: a per-vertex category takes the nearest corner's
value, a per-face one its face's; undefined codes draw in ``nan_color``.
:meth:`ColormapDescription.colors_at` is the numpy twin of ``render/wgsl/colormap.wgsl``.

Scales (``norm``): under a non-linear scale the GPU gets the scaled position ``t`` in [0, 1] of
each vertex (or face) and a range of (0, 1), not the raw value, so the shader's linear lookup
stays as it is and interpolation across a triangle happens in the scaled space. That is what
ParaView / VTK do for a log colour map (texture coordinates per vertex), it keeps decades evenly
spread inside a triangle just as they are along the colour bar, and the exported page draws the
same because it runs the same WGSL on the same buffers. A linear scale keeps the raw values.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...core.colors import apply_lut, colormap_lut, palette, to_rgba
from ...core.errors import DecalmapsError
from ...core.limits import MAX_CATEGORIES
from ...core.scales import Norm
from ...core.surface import UNDEFINED
from .base import Layer, declared, number
from .mapping import norm_value, value_range

__all__ = ["ColormapLayer", "ColormapDescription"]


@dataclass(frozen=True)
class ColormapDescription:
    values: np.ndarray  # float32, per vertex or per triangle; NaN kept (undefined codes are NaN)
    per_face: bool
    categorical: bool
    lut: np.ndarray  # (k, 4) float32; a categorical one is indexed by code
    clim: tuple  # the value range in data units (the colour bar's ends); (0, k) for categories
    n_colors: int  # 0 = continuous
    nan_color: tuple
    opacity: float
    norm: Norm = Norm()  # the scale from clim to the colour map's [0, 1]
    codes: tuple = ()  # categorical: the defined codes (in the data or named), sorted
    has_undefined: bool = False  # some shown value is undefined (NaN or an undefined code)

    @property
    def shader_values(self) -> np.ndarray:
        """The float32 values the GPU interpolates: raw under a linear scale, else the scaled
        position in [0, 1] (see the module docstring); NaN kept."""
        if self.categorical or self.norm.is_linear:
            return self.values
        return self.norm.normalize(self.values, *self.clim).astype(np.float32)

    @property
    def shader_clim(self) -> tuple:
        """The range the GPU maps ``shader_values`` linearly from."""
        if self.categorical or self.norm.is_linear:
            return self.clim
        return (0.0, 1.0)

    def colors_at(self, triangles: np.ndarray, face: np.ndarray, bary: np.ndarray) -> np.ndarray:
        """Straight-alpha RGBA at surface points given by triangle ids and barycentrics."""
        values = self.shader_values
        if self.per_face:
            s = values[face].astype(np.float64)
            nan = np.isnan(s)
        else:
            corners = values[triangles[face]].astype(np.float64)  # (n, 3)
            if self.categorical:  # only the corner that gives the category can make it undefined
                s = corners[np.arange(len(face)), np.argmax(bary, axis=1)]
                nan = np.isnan(s)
            else:
                nan = np.isnan(corners).any(axis=1)
                s = np.einsum("nk,nk->n", bary, np.nan_to_num(corners))
        if self.categorical:
            rgba = self.lut[np.round(np.nan_to_num(s)).astype(np.int64) % len(self.lut)].astype(np.float64)
        else:
            lo, hi = self.shader_clim
            t = (s - lo) / (hi - lo) if hi > lo else np.full(s.shape, 0.5)
            if self.n_colors:
                k = self.n_colors
                t = (np.minimum(np.floor(np.clip(t, 0, 1) * k), k - 1) + 0.5) / k
            rgba = apply_lut(np.nan_to_num(t), self.lut)  # NaN rows take nan_color below
        rgba[nan] = self.nan_color
        out = rgba.copy()
        out[:, 3] *= self.opacity
        return out


@declared
class ColormapLayer(Layer):
    """Colour the surface by an attribute.

    Parameters
    ----------
    scalars : str
        Attribute name (point or cell data).
    cmap : str or list of colours
        A matplotlib colour map (continuous data) or palette (categorical data).
    clim : (float, float), optional
        Value range mapped to the colour map; the data range by default (its positive range
        under a log scale, which refuses values <= 0 unless ``clim`` is given: then they are
        drawn at its low end).
    norm : {"linear", "log", "symlog", "symlog:T", "power:G"} or Norm
        The scale from ``clim`` to the colour map (docs/layers.md, "Scales"); read back as a
        :class:`~decalmaps.core.scales.Norm`. Continuous data only.
    opacity : float
    nan_color : colour
        Colour of undefined values: NaN, and the undefined entry of a categorical attribute.
    n_colors : int, optional
        Quantise a continuous map into this many bands.
    categorical : bool, optional
        Force categorical (palette) or continuous treatment; by default from the data.

    Examples
    --------
    >>> layer = ColormapLayer("temperature", cmap="coolwarm", clim=(0, 40))
    >>> layer.clim
    (0.0, 40.0)
    >>> ColormapLayer("PERMX", norm="log").norm
    Norm('log')
    """

    _OPTIONS = "ColormapLayer"

    def _check_scalars(self, value):
        if not isinstance(value, str):
            raise DecalmapsError(f"scalars must be an attribute name, got {type(value).__name__}")
        return value

    def _check_norm(self, value):
        return norm_value("norm", value)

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
        if att.kind == "categorical":  # the undefined code is no value, drawn in nan_color either way
            values = np.where(values == UNDEFINED, np.float32(np.nan), values)
        codes, norm = (), self.norm
        if categorical:
            if not norm.is_linear:
                raise DecalmapsError(
                    f"ColormapLayer: attribute {self.scalars!r} is categorical: a {norm.kind} scale does not "
                    "apply (leave norm linear, or categorical=False for a continuous map)"
                )
            finite = values[np.isfinite(values)]
            if finite.size and not np.all(finite == np.round(finite)):
                raise DecalmapsError(
                    f"categorical=True: attribute {self.scalars!r} has values that are not whole numbers "
                    f"(e.g. {float(finite[finite != np.round(finite)][0]):g})"
                )
            if finite.size and finite.min() < 0:
                raise DecalmapsError(
                    f"categorical attribute {self.scalars!r} has negative codes "
                    f"(min {int(finite.min())}); use codes 0, 1, 2, ... (NaN for undefined)"
                )
            named = att.codes if att.kind == "categorical" else ()
            codes = tuple(int(c) for c in np.union1d(np.unique(finite).astype(np.int64), np.asarray(named, np.int64)))
            n_cat = max(codes) + 1 if codes else 1
            if n_cat > MAX_CATEGORIES:
                raise DecalmapsError(
                    f"categorical attribute {self.scalars!r} has code {n_cat - 1}; a colour map "
                    f"holds at most {MAX_CATEGORIES} categories (codes 0..{MAX_CATEGORIES - 1})"
                )
            lut = palette(self.cmap or "tab10", n_cat)  # indexed by code, as category_lut
            clim = (0.0, float(len(lut)))
        else:
            lut = colormap_lut(self.cmap or "viridis")
            clim = value_range(values, self.clim, self.scalars, norm)
        return ColormapDescription(
            values,
            per_face,
            categorical,
            lut,
            clim,
            int(self.n_colors or 0),
            to_rgba(self.nan_color, name="nan_color"),
            self.opacity,
            norm,
            codes,
            bool(np.isnan(values).any()),
        )

    def __repr__(self):
        return f"ColormapLayer({self.scalars!r}, cmap={self.cmap!r})"
