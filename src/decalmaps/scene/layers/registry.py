"""One registry of layer kinds: what the spec, the builder, the legend, picking, the command line
and the viewer need to know about a kind, asked by kind instead of by an isinstance chain.

A :class:`LayerKind` names its class, its spec model (by name: ``scene/spec.py`` builds its
union of layer tables from this list), the *names* of its render resources and passes (the GPU
side keeps its own ``render.passes.LAYER_PASSES`` keyed by class: scene never imports render, and
a test holds the two tables to each other), its picking description (the name of the picker in
``render/picking.py``, or None: not picked), its legend entries and its data scales (what
``--log`` switches). A subclass of a listed class is that kind unless it is listed itself (the
most derived listed class of its MRO wins), so a new kind of decal layer draws, picks and
legends as a decal layer until it says otherwise. Adding a kind is one :func:`register` call
here, its spec model, a builder in ``scene/builder.py`` and a pass in ``render/passes.py``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

from ...core.errors import DecalmapsError
from .colormap import ColormapLayer
from .decal import DecalLayer
from .image import ImageLayer
from .labels import LabelLayer
from .multiscale import MultiscaleDecalLayer
from .points import PointLayer

__all__ = ["LayerKind", "KINDS", "register", "kind_of", "kind_named", "layers_of", "legend_entries", "check_layers"]


@dataclass(frozen=True)
class LayerKind:
    """One kind of layer.

    ``name`` is the spec's ``type`` and the word lenses and the command line use; ``spec`` the
    name of its model in :mod:`decalmaps.scene.spec`; ``resources`` and ``passes`` the names of
    its GPU resources and passes in ``render/``; ``picking`` the picker ``render/picking.py``
    runs for it (None: a pick reports nothing of it); ``legend`` (layer, surface) -> the
    (channel, attribute) entries it adds to a legend; ``scales`` the (attribute, norm, command
    line option) triples ``--log`` may switch to a log scale.
    """

    name: str
    cls: type
    spec: str
    resources: str
    passes: tuple[str, ...]
    picking: str | None = None
    legend: Callable = field(default=lambda layer, surface: [], compare=False)
    scales: tuple[tuple[str, str, str | None], ...] = ()


def _in(surface, name) -> bool:
    return isinstance(name, str) and name in surface


def _colormap_legend(layer, surface):
    return [("cmap", layer.scalars)]


def _decal_legend(layer, surface):
    if layer.debug is not None:
        return [("debug", None)]
    out = []
    names = layer.image_names()
    binned = len(names) == 1  # a 2D map has no one-axis key
    if binned:
        out.append(("decals", names[0]))
    for channel in ("scale", "opacity"):
        if isinstance(getattr(layer, channel), str):
            out.append(("size" if channel == "scale" else channel, getattr(layer, channel)))
    if _in(surface, layer.tint):
        out.append(("tint", layer.tint))
    if not binned and _in(surface, layer.orient):
        out.append(("orient", layer.orient))
    return out


def _point_legend(layer, surface):
    return [("points", layer.color if _in(surface, layer.color) else None)]


#: the kinds, in the order the spec's union and messages list them
KINDS: list[LayerKind] = []


def register(kind: LayerKind) -> LayerKind:
    """Add a kind (a new name and class; a subclass may be registered as a kind of its own)."""
    if any(k.name == kind.name or k.cls is kind.cls for k in KINDS):
        raise DecalmapsError(f"layer kind {kind.name!r} ({kind.cls.__name__}) is registered already")
    KINDS.append(kind)
    _BY_CLASS.clear()
    return kind


_BY_CLASS: dict[type, LayerKind] = {}

register(
    LayerKind(
        "colormap",
        ColormapLayer,
        "ColormapSpec",
        "ColormapResources",
        ("colormap",),
        legend=_colormap_legend,
        scales=(("scalars", "norm", "norm"),),
    )
)
register(
    LayerKind(
        "decals",
        DecalLayer,
        "DecalSpec",
        "DecalResources",
        ("decals", "halo"),
        picking="top_decal",
        legend=_decal_legend,
        scales=(
            ("scale", "scale_norm", "scale_norm"),
            ("opacity", "opacity_norm", "opacity_norm"),
            ("tint", "tint_norm", "tint_norm"),
            ("image_by", "image_norm", "image_norm"),
        ),
    )
)
register(
    LayerKind(
        "points",
        PointLayer,
        "PointSpec",
        "PointResources",
        ("points",),
        legend=_point_legend,
        scales=(("color", "norm", None),),  # no point options on the command line
    )
)
register(LayerKind("image", ImageLayer, "ImageSpec", "ImageResources", ("image",)))
register(LayerKind("labels", LabelLayer, "LabelSpec", "LabelResources", ("labels", "halo")))
# a decal layer of its own spec type: legended and --log switched as decals are, picked as the
# frame drew its records (each at its level's alpha and radius)
_decals = next(k for k in KINDS if k.name == "decals")
register(
    LayerKind(
        "multiscale",
        MultiscaleDecalLayer,
        "MultiscaleSpec",
        "MultiscaleResources",
        ("multiscale",),
        picking="top_multiscale",
        legend=_decals.legend,
        scales=_decals.scales,
    )
)


def kind_of(layer) -> LayerKind | None:
    """The kind of ``layer`` (a layer or a layer class): its most derived registered class; None
    for what is no layer."""
    cls = layer if isinstance(layer, type) else type(layer)
    if cls not in _BY_CLASS:
        by_cls = {k.cls: k for k in KINDS}
        _BY_CLASS[cls] = next((by_cls[c] for c in cls.__mro__ if c in by_cls), None)
    return _BY_CLASS[cls]


def kind_named(name: str) -> LayerKind:
    """The kind whose spec ``type`` is ``name``."""
    for k in KINDS:
        if k.name == name:
            return k
    raise DecalmapsError(f"no layer kind {name!r}; the kinds are {', '.join(k.name for k in KINDS)}")


def layers_of(layers, name: str) -> list:
    """The layers of kind ``name`` (subclasses included, registered as kinds of their own or
    not: a multiscale layer is one of the decal layers), in order."""
    cls = kind_named(name).cls
    return [layer for layer in layers if isinstance(layer, cls)]


def legend_entries(layer, surface) -> list[tuple[str, str | None]]:
    """The (channel, attribute) legend entries of ``layer`` on ``surface``, from its kind."""
    return list(kind_of(layer).legend(layer, surface))


def check_layers(layers, where: str) -> list:
    """``layers`` as a list, each of a registered kind; otherwise an error naming ``where[i]``."""
    layers = list(layers)
    for i, layer in enumerate(layers):
        if kind_of(layer) is None:
            names = ", ".join(k.cls.__name__ for k in KINDS[:-1]) + " or " + KINDS[-1].cls.__name__
            raise DecalmapsError(f"{where}[{i}] is a {type(layer).__name__}, not a {names}")
    return layers
