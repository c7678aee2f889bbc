"""Data -> per-decal numbers and colours: the mappings that layers and legends share.

A per-decal quantity (size, opacity, draw order) is a number, an (n,) array, or an attribute
name mapped from its range on the whole surface onto an output range through a scale
(:class:`~decalmaps.core.scales.Norm`: linear, log, symlog, power), so the same value gives the
same size wherever it is and however many decals sample it. The range is the attribute's on the
surface under that scale (positive for log), or the range the user gave.
"""

from __future__ import annotations

import numpy as np

from ...core.colors import apply_lut, colormap_lut, palette, to_rgba
from ...core.errors import DecalmapsError
from ...core.scales import Norm
from ...core.surface import UNDEFINED

__all__ = [
    "check_clim",
    "is_colour",
    "value_range",
    "magnitude",
    "per_decal",
    "tints",
    "single_colour",
    "norm_value",
    "category_lut",
]

#: colour of undefined values where a layer has no ``nan_color`` of its own (decal tints, points)
UNDEFINED_COLOR = "gray"


def is_colour(text) -> bool:
    """Whether ``text`` names a colour (matplotlib's rules)."""
    from matplotlib.colors import is_color_like

    return is_color_like(text)


def check_clim(clim, name: str = "clim") -> tuple[float, float]:
    """``(lo, hi)`` as floats: finite and increasing (a reversed map is a ``_r`` colour map)."""
    try:
        lo, hi = (float(x) for x in clim)
    except (TypeError, ValueError):
        raise DecalmapsError(f"{name} must be two numbers (lo, hi), got {clim!r}") from None
    if not (np.isfinite(lo) and np.isfinite(hi)):
        raise DecalmapsError(f"{name} must be finite, got {clim}")
    if lo >= hi:
        raise DecalmapsError(
            f"{name} must have lo < hi, got ({lo:g}, {hi:g}); for a reversed colour map use "
            "its '_r' name (e.g. 'viridis_r')"
        )
    return lo, hi


def norm_value(name: str, value) -> Norm:
    """A layer's scale option (``norm``, ``scale_norm``, ...) as a :class:`Norm`."""
    return Norm.parse(value, name)


def value_range(values, clim, name, norm: Norm | None = None) -> tuple[float, float]:
    """``clim`` when given (checked finite), else the finite range of ``values``; under a log
    ``norm`` the values must be positive unless ``clim`` is given (a positive one)."""
    norm = Norm() if norm is None else norm
    if clim is not None:
        return norm.data_range(values, check_clim(clim, f"clim for {name!r}"), name)
    return norm.data_range(values, None, name)


def category_lut(cmap, att) -> np.ndarray:
    """The palette of a categorical attribute, indexed by code (named codes included)."""
    return palette(cmap or "tab10", (max(att.codes) + 1) if att.codes else 1)


def _scaled(att, norm: Norm, name: str) -> None:
    if att.kind == "categorical" and not norm.is_linear:
        raise DecalmapsError(
            f"{name}: attribute is categorical (codes, not amounts): a {norm.kind} scale does not apply; "
            "leave the scale linear"
        )


def magnitude(att, values):
    """Vector attributes are mapped by their length, categorical codes as numbers with NaN for
    the undefined code; others as they are."""
    if att.kind == "vector":
        return np.linalg.norm(values, axis=1)
    if att.kind == "categorical":
        return np.where(np.asarray(values) == UNDEFINED, np.nan, np.asarray(values, np.float64))
    return values


def per_decal(value, ds, surface, name, value_range_, out_range, norm: Norm | None = None):
    """A number, an (n,) array, or an attribute name mapped through ``norm`` (linear by
    default) from ``value_range_`` (the attribute's range on the surface by default) onto
    ``out_range``."""
    if isinstance(value, str):
        norm = Norm() if norm is None else norm
        att = surface[value]
        _scaled(att, norm, name)
        v, full = magnitude(att, ds.data[value]), magnitude(att, att.values)
        lo, hi = value_range(full, value_range_, value, norm)
        t = norm.normalize(v, lo, hi) if hi > lo else np.where(np.isnan(v), np.nan, 1.0)
        if np.isnan(t).any():
            raise DecalmapsError(f"{name}: attribute {value!r} is NaN at {int(np.isnan(t).sum())} decal centres")
        return out_range[0] + (out_range[1] - out_range[0]) * t
    arr = np.asarray(value, dtype=np.float64)
    if arr.ndim == 1 and len(arr) != len(ds):
        raise DecalmapsError(f"{name} has {len(arr)} values for {len(ds)} decals")
    if not np.isfinite(arr).all():
        raise DecalmapsError(f"{name} contains NaN or inf")
    return np.broadcast_to(arr, (len(ds),)).astype(np.float64)


def tints(tint, cmap, clim, ds, surface, norm: Norm | None = None):
    """Per-decal RGBA: a colour, an (n, 4) / (n, 3) array, or an attribute through ``cmap``
    (over ``clim`` through ``norm``; a categorical one through its palette, by code).
    Undefined values (NaN, undefined codes) take :data:`UNDEFINED_COLOR`."""
    if isinstance(tint, str) and tint in surface:
        norm = Norm() if norm is None else norm
        att = surface[tint]
        _scaled(att, norm, "tint / color")
        v = ds.data[tint]
        if att.kind == "categorical":
            codes = np.asarray(v, np.int64)
            out = category_lut(cmap, att)[np.maximum(codes, 0)].astype(np.float64)
            out[codes == UNDEFINED] = to_rgba(UNDEFINED_COLOR)
            return out
        v, full = magnitude(att, v), magnitude(att, att.values)
        lo, hi = value_range(full, clim, tint, norm)
        t = norm.normalize(v, lo, hi)
        nan = np.isnan(t)
        out = apply_lut(np.nan_to_num(t), colormap_lut(cmap or "viridis"))
        out[nan] = to_rgba(UNDEFINED_COLOR)
        return out
    if isinstance(tint, np.ndarray) and tint.ndim == 2:
        if len(tint) != len(ds) or tint.shape[1] not in (3, 4):
            raise DecalmapsError(f"tint array must be ({len(ds)}, 3|4), got {tint.shape}")
        if not np.isfinite(tint).all():
            raise DecalmapsError("tint contains NaN or inf")
        t = np.ones((len(ds), 4))
        t[:, : tint.shape[1]] = np.clip(tint, 0, 1)
        return t
    if isinstance(tint, str) and not is_colour(tint):
        raise DecalmapsError(f"tint: {tint!r} is neither a colour nor an attribute of the surface")
    return np.broadcast_to(np.asarray(to_rgba(tint, name="tint")), (len(ds), 4)).copy()


def single_colour(tint) -> np.ndarray:
    """RGB of a tint that is one colour; white for per-decal tints (legends show the image)."""
    if (isinstance(tint, str) and is_colour(tint)) or isinstance(tint, tuple):
        return np.asarray(to_rgba(tint))[:3]
    return np.ones(3)
