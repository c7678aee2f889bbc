"""Layers: data -> what to draw, one module per kind. A layer describes itself (``describe``);
the renderer draws descriptions and computes no data mappings.

Keyword names follow PyVista / matplotlib (``scalars``, ``cmap``, ``clim``, ``opacity``,
``nan_color``, ``n_colors``; ``orient``, ``scale``, ``factor`` from ``glyph()``). Every argument
after the first is keyword-only and unknown keywords are rejected by Python itself.
"""

from ...core.errors import DecalmapsError
from .base import Layer
from .colormap import ColormapDescription, ColormapLayer
from .decal import DecalDescription, DecalLayer
from .halo import Halo
from .image import ImageDescription, ImageLayer
from .labels import LabelDescription, LabelLayer
from .multiscale import MultiscaleDecalLayer, MultiscaleDescription
from .points import PointDescription, PointLayer

__all__ = [
    "Layer",
    "ColormapLayer",
    "DecalLayer",
    "PointLayer",
    "ImageLayer",
    "LabelLayer",
    "MultiscaleDecalLayer",
    "Halo",
    "ColormapDescription",
    "DecalDescription",
    "PointDescription",
    "ImageDescription",
    "LabelDescription",
    "MultiscaleDescription",
    "check_layers",
]

#: the layer kinds a scene, a part or a lens draws
KINDS = (ColormapLayer, DecalLayer, PointLayer, ImageLayer, LabelLayer)


def check_layers(layers, where: str) -> list:
    """``layers`` as a list, each one of :data:`KINDS`; otherwise an error naming ``where[i]``."""
    layers = list(layers)
    for i, layer in enumerate(layers):
        if not isinstance(layer, KINDS):
            names = ", ".join(k.__name__ for k in KINDS[:-1]) + " or " + KINDS[-1].__name__
            raise DecalmapsError(f"{where}[{i}] is a {type(layer).__name__}, not a {names}")
    return layers
