"""Data -> per-decal numbers and colours: the mappings that layers and legends share.

A per-decal quantity (size, opacity, draw order) is a number, an (n,) array, or an attribute
name mapped linearly from its range on the whole surface onto an output range, so the same value
gives the same size wherever it is and however many decals sample it.
"""

from __future__ import annotations

import numpy as np

from ...core.colors import apply_lut, colormap_lut, palette, to_rgba
from ...core.errors import DecalmapsError

__all__ = ["check_clim", "is_colour", "value_range", "magnitude", "per_decal", "tints", "single_colour"]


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


def value_range(values, clim, name) -> tuple[float, float]:
    """``clim`` when given (checked finite), else the finite range of ``values``."""
    if clim is not None:
        return check_clim(clim, f"clim for {name!r}")
    finite = np.asarray(values, np.float64)
    finite = finite[np.isfinite(finite)]
    if finite.size == 0:
        raise DecalmapsError(f"attribute {name!r} has no finite values to take a range from")
    return float(finite.min()), float(finite.max())


def magnitude(att, values):
    """Vector attributes are mapped by their length; others as they are."""
    return np.linalg.norm(values, axis=1) if att.kind == "vector" else values


def per_decal(value, ds, surface, name, value_range_, out_range):
    """A number, an (n,) array, or an attribute name mapped linearly from ``value_range_`` (the
    attribute's range on the surface by default) onto ``out_range``."""
    if isinstance(value, str):
        att = surface[value]
        v, full = magnitude(att, ds.data[value]), magnitude(att, att.values)
        lo, hi = value_range(full, value_range_, value)
        t = np.clip((v - lo) / (hi - lo), 0, 1) if hi > lo else np.ones_like(v)
        if np.isnan(t).any():
            raise DecalmapsError(f"{name}: attribute {value!r} is NaN at {int(np.isnan(t).sum())} decal centres")
        return out_range[0] + (out_range[1] - out_range[0]) * t
    arr = np.asarray(value, dtype=np.float64)
    if arr.ndim == 1 and len(arr) != len(ds):
        raise DecalmapsError(f"{name} has {len(arr)} values for {len(ds)} decals")
    if not np.isfinite(arr).all():
        raise DecalmapsError(f"{name} contains NaN or inf")
    return np.broadcast_to(arr, (len(ds),)).astype(np.float64)


def tints(tint, cmap, clim, ds, surface):
    """Per-decal RGBA: a colour, an (n, 4) / (n, 3) array, or an attribute through ``cmap``."""
    if isinstance(tint, str) and tint in surface:
        att = surface[tint]
        v = ds.data[tint]
        if np.isnan(np.asarray(v, np.float64)).any():
            raise DecalmapsError(
                f"tint / color: attribute {tint!r} is NaN at {int(np.isnan(v).sum())} decal or point positions"
            )
        if att.kind == "categorical":
            return palette(cmap or "tab10", int(att.values.max()) + 1)[v.astype(np.int64)].astype(np.float64)
        v, full = magnitude(att, v), magnitude(att, att.values)
        lo, hi = value_range(full, clim, tint)
        return apply_lut(
            np.where(hi > lo, (v - lo) / (hi - lo if hi > lo else 1.0), 0.5), colormap_lut(cmap or "viridis")
        )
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
