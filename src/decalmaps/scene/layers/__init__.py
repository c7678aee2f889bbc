"""Layers: data -> what to draw, one module per kind. A layer describes itself (``describe``);
the renderer draws descriptions and computes no data mappings.

Keyword names follow PyVista / matplotlib (``scalars``, ``cmap``, ``clim``, ``opacity``,
``nan_color``, ``n_colors``; ``orient``, ``scale``, ``factor`` from ``glyph()``). Every argument
after the first is keyword-only and unknown keywords are rejected by Python itself.
"""

from .base import Layer
from .colormap import ColormapDescription, ColormapLayer
from .decal import DecalDescription, DecalLayer
from .halo import Halo
from .image import ImageDescription, ImageLayer
from .labels import LabelDescription, LabelLayer
from .points import PointDescription, PointLayer
from .registry import KINDS, LayerKind, check_layers, kind_of

__all__ = [
    "Layer",
    "ColormapLayer",
    "DecalLayer",
    "PointLayer",
    "ImageLayer",
    "LabelLayer",
    "Halo",
    "ColormapDescription",
    "DecalDescription",
    "PointDescription",
    "ImageDescription",
    "LabelDescription",
    "check_layers",
    "LayerKind",
    "KINDS",
    "kind_of",
]
