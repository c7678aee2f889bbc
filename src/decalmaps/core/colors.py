"""Colours and colour maps by the names scientists know (matplotlib's registry).

Colour convention (docs/conventions.md): every colour is sRGB-encoded RGBA in [0, 1], and
layers blend on the encoded values, as matplotlib, VTK and ParaView do; the output PNG holds
the same values, so a colour map's colours appear unchanged where a layer is opaque and unlit.
"""

from __future__ import annotations

import numpy as np

from .errors import DecalmapsError

__all__ = ["to_rgba", "colormap_lut", "palette", "apply_lut"]

#: Entries of a continuous colour-map lookup table on the GPU.
LUT_SIZE = 256


def to_rgba(color, *, name: str = "color") -> tuple[float, float, float, float]:
    """Parse a colour (name, hex string, RGB or RGBA tuple in [0, 1]) to an RGBA tuple."""
    from matplotlib.colors import to_rgba as _to_rgba

    try:
        return tuple(float(x) for x in _to_rgba(color))
    except (ValueError, TypeError):
        raise DecalmapsError(f"{name}: {color!r} is not a colour (a name, '#rrggbb' or RGB(A) in [0, 1])") from None


def _get_cmap(name):
    import matplotlib

    if not isinstance(name, str):
        if callable(name) and hasattr(name, "N"):  # a matplotlib Colormap object
            return name
        raise DecalmapsError(
            f"cmap must be a colour map name (e.g. 'viridis'), a Colormap or a list of colours, got {name!r}"
        )
    try:
        return matplotlib.colormaps[name]
    except KeyError:
        raise DecalmapsError(f"cmap: unknown colour map {name!r} (any matplotlib name, e.g. 'viridis')") from None


def colormap_lut(cmap="viridis", n: int = LUT_SIZE) -> np.ndarray:
    """(n, 4) float32 RGBA samples of a continuous colour map at ``i / (n - 1)``."""
    cm = _get_cmap(cmap)
    return np.asarray(cm(np.linspace(0.0, 1.0, n)), dtype=np.float32)


def palette(cmap="tab10", n: int | None = None) -> np.ndarray:
    """(k, 4) float32 colours of a qualitative palette (a matplotlib name or a list of colours)."""
    if isinstance(cmap, (list, tuple)):
        cols = np.array([to_rgba(c, name="cmap") for c in cmap], dtype=np.float32)
    else:
        cm = _get_cmap(cmap)
        k = getattr(cm, "N", 256)
        if k > 64:  # a continuous map used as a palette: sample n distinct colours
            k = n or 10
            cols = np.asarray(cm(np.linspace(0, 1, k)), dtype=np.float32)
        else:
            cols = np.asarray(cm(np.arange(k)), dtype=np.float32)
    if n is not None and len(cols) < n:
        cols = np.resize(cols, (n, 4))  # cycle, as matplotlib's property cycle does
    return cols


def apply_lut(t, lut) -> np.ndarray:
    """Linear interpolation in a LUT at normalised positions ``t`` in [0, 1] (the GPU's rule)."""
    lut = np.asarray(lut, dtype=np.float64)
    t = np.asarray(t, dtype=np.float64)
    if np.isnan(t).any():
        raise DecalmapsError(f"apply_lut: {int(np.isnan(t).sum())} values are NaN")
    x = np.clip(t, 0.0, 1.0) * (len(lut) - 1)
    i0 = np.minimum(np.floor(x).astype(int), len(lut) - 2)
    f = (x - i0)[..., None]
    return (1 - f) * lut[i0] + f * lut[i0 + 1]
