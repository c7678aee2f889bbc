"""Legends a scientist can publish: one model of what the scene maps from data, drawn three ways.

:func:`legend_items` turns a scene into a list of items - :class:`ColorBar` (a colour map or tint
with its norm's ticks), :class:`CategoryKey` (named categories), :class:`ImageKey` (the images of a
decal map and their bins, decal size or opacity against the value) and :class:`Note` (a vertical
exaggeration) - and every output draws that list: :func:`draw_legend` with matplotlib, raster for
PNGs, movie frames and the viewer's screenshots, vector (text stays text) for SVG and PDF, and
``app/page.py`` as HTML for the exported page. The ticks are the layer's :class:`Norm` ticks, placed
with the same ``normalize`` that maps the data, so a tick sits where its value is drawn.

A legend never changes the size asked for: :func:`compose` puts it inside the frame, in the corner
that covers the fewest surface pixels (or the one named), or beside the render by giving the render
the width that remains (``"outside right"``). Its text scales with the image height (with a floor,
so it stays readable at 400 px) and sits on a semi-opaque box so it reads over the surface.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np

from ..core.errors import DecalmapsError
from ..core.scales import Norm, format_value
from ..scene.layers.mapping import magnitude, single_colour, value_range
from ..scene.layers.registry import legend_entries as _kind_entries

__all__ = [
    "LEGEND_LOCS",
    "ColorBar",
    "CategoryKey",
    "ImageKey",
    "Note",
    "legend_entries",
    "legend_panels",
    "legend_items",
    "legend_notes",
    "legend_bins",
    "legend_layout",
    "draw_legend",
    "legend_box",
    "legend_image",
    "corner_coverage",
    "compose",
    "legend_frames",
    "legend_margin",
    "render_size",
    "with_legend",
]

#: where a legend goes: a corner inside the frame ("best": the one over the least surface) or
#: beside the render, which then gets the width that remains
LEGEND_LOCS = ("best", "upper right", "upper left", "lower left", "lower right", "outside right", "outside left")
_CORNERS = LEGEND_LOCS[1:5]  # also the order ties are broken in


# ---------------------------------------------------------------------------- the model
@dataclass(frozen=True, eq=False)
class ColorBar:
    """A continuous colour mapping: ``colors`` evenly spaced over the normalized position 0..1
    (the bands of a banded map), the value range and the norm, ticks from :meth:`Norm.ticks`."""

    title: str
    colors: np.ndarray  # (k, 4) float RGBA, low to high
    lo: float
    hi: float
    norm: Norm
    ticks: tuple
    labels: tuple

    @property
    def positions(self) -> np.ndarray:
        """Where each tick sits on the bar, 0 (low end) to 1: the norm's own placement."""
        return self.norm.normalize(np.asarray(self.ticks, np.float64), self.lo, self.hi)


@dataclass(frozen=True, eq=False)
class CategoryKey:
    """Named categories and their colours (``dot``: drawn as dots, for point layers)."""

    title: str
    names: tuple
    colors: tuple  # RGBA tuples
    dot: bool = False


@dataclass(frozen=True, eq=False)
class ImageKey:
    """Decal images with a label each: a decal map's images by bin, or one image at several
    sizes (``sizes`` relative to the largest) or opacities (``alphas``)."""

    title: str
    images: tuple  # (n, n, 4) float straight-alpha RGBA, tinted as drawn
    labels: tuple
    sizes: tuple = ()
    alphas: tuple = ()
    listed: bool = False  # one image per line, its label beside it (long labels: bins)

    def size(self, j: int) -> float:
        return self.sizes[j] if self.sizes else 1.0

    def alpha(self, j: int) -> float:
        return self.alphas[j] if self.alphas else 1.0


@dataclass(frozen=True)
class Note:
    """A line of text the reader needs (a vertical exaggeration)."""

    text: str


def _norm(layer, name):
    # read defensively: a layer kind without this option maps linearly
    value = getattr(layer, name, None)
    if isinstance(value, tuple):  # a 1D pick of a layer that could take a 2D one
        value = value[0] if value else None
    return Norm.parse(value, field=name)


def _full(att):
    return magnitude(att, att.values)  # vectors by length, the undefined code as NaN


def _range(norm, values, clim, name):
    # the range the mapping itself takes (a log one refuses values <= 0 without a clim, as it does)
    return value_range(values, clim, name, norm)


def legend_bins(layer, surface):
    """(value range per image, label) of a decal layer whose images are picked by one attribute:
    the bins are equal steps of the image norm, so on a log scale they are equal in decades."""
    names = layer.image_names()
    if len(names) != 1:
        return None
    full = _full(surface[names[0]])
    norm = _norm(layer, "image_norm")
    lo, hi = _range(norm, full, layer.clim, names[0])
    edges = norm.inverse(np.linspace(0.0, 1.0, layer.decal_map.n_images + 1), lo, hi)
    edges[0], edges[-1] = lo, hi
    return [(edges[i], edges[i + 1]) for i in range(len(edges) - 1)], names[0]


def legend_entries(scene, *, visible_only: bool = True) -> list[tuple[str, object, str | None]]:
    """(channel, layer, attribute) of every data-driven channel of the scene's (visible) layers,
    in layer order: ``cmap``, ``debug``, ``decals`` (images by data), ``size``, ``opacity``,
    ``tint``, ``points`` (a point layer; its attribute when its colour follows one)."""
    surf = scene.surface
    entries = []
    for layer in scene.layers:
        if visible_only and not getattr(layer, "visible", True):
            continue
        entries += [(channel, layer, attribute) for channel, attribute in _kind_entries(layer, surf)]
    return entries


def legend_panels(scene, *, visible_only: bool = True) -> list[tuple[str, object]]:
    """(kind, layer) of the colour maps, debug views, decal maps picked by data and point layers,
    one per layer (kept for callers of the panel-per-layer legend; new code reads
    :func:`legend_items`)."""
    kinds = ("cmap", "debug", "decals", "points")
    return [(k, layer) for k, layer, _ in legend_entries(scene, visible_only=visible_only) if k in kinds]


def _bar(title, lut, lo, hi, norm, n_colors=0) -> ColorBar:
    from ..core.colors import apply_lut

    lut = np.asarray(lut, np.float64)
    if n_colors:
        lut = apply_lut((np.arange(n_colors) + 0.5) / n_colors, lut).astype(np.float64)
    for most in range(6, 1, -1):  # fewer ticks until no two labels touch on the narrowest bar
        ticks, labels = norm.ticks(lo, hi, max_ticks=most)
        if _labels_fit(norm.normalize(np.asarray(ticks, np.float64), lo, hi), labels):
            break
    return ColorBar(title, lut, float(lo), float(hi), norm, tuple(float(t) for t in ticks), tuple(labels))


def _labels_fit(positions, labels) -> bool:
    """Whether centred tick labels (at 0.85 em, as drawn) keep a third of an em apart on a bar of the
    least width a legend gives it."""
    half = [0.5 * 0.85 * _text_width_px(s, 64.0) / 64.0 for s in labels]
    gaps = np.diff(np.asarray(positions, np.float64)) * _BAR_W
    return bool(np.all(gaps >= np.add(half[:-1], half[1:]) + 0.35))


def _label(att, code) -> str:
    """A category's name, else its code as an integer."""
    if hasattr(att, "label"):
        return att.label(code)
    cats = tuple(getattr(att, "categories", ()) or ())
    return str(cats[code]) if 0 <= code < len(cats) and cats[code] else str(int(code))


def _categories(layer, surf) -> CategoryKey:
    """The colour map's categories by name, in code order, and "undefined" where some are."""
    desc = layer.describe(surf)
    att = surf[layer.scalars]
    codes = desc.codes or tuple(int(c) for c in np.unique(desc.values[np.isfinite(desc.values)]))
    names = [_label(att, c) for c in codes]
    colors = [tuple(float(x) for x in desc.lut[c % len(desc.lut)]) for c in codes]
    if getattr(desc, "has_undefined", False):
        names.append("undefined")
        colors.append(tuple(float(x) for x in desc.nan_color))
    return CategoryKey(layer.scalars, tuple(names), tuple(colors))


def _attribute_categories(title, att, cmap, *, dot=False) -> CategoryKey:
    """Decal tints or point colours by a categorical attribute: its palette indexed by code."""
    from ..core.colors import palette

    codes = tuple(getattr(att, "codes", ())) or tuple(int(c) for c in np.unique(att.values) if c >= 0)
    lut = palette(cmap or "tab10", max(codes) + 1 if codes else 1)
    names = tuple(_label(att, c) for c in codes)
    return CategoryKey(title, names, tuple(tuple(float(x) for x in lut[c]) for c in codes), dot=dot)


def _category_images(layer, surf, name) -> ImageKey:
    """The images a categorical attribute picks, each with the names of the codes that pick it
    (the layer's own binning of the codes, so the key says what the picture shows)."""
    att = surf[name]
    codes = tuple(getattr(att, "codes", ())) or tuple(int(c) for c in np.unique(att.values) if c >= 0)
    picked = layer.images_of(surf, np.asarray(codes, att.values.dtype))  # what the layer draws
    images, labels = [], []
    for j in range(layer.decal_map.n_images):
        names = [_label(att, c) for c, i in zip(codes, picked) if i == j]
        if names:
            images.append(_decal_image(layer, j))
            labels.append(", ".join(names))
    return ImageKey(f"{name} (decal image)", tuple(images), tuple(labels), listed=True)


def _decal_image(layer, k=0) -> np.ndarray:
    img = np.array(layer.decal_map.images[k], dtype=np.float64)
    img[..., :3] *= single_colour(layer.tint)
    return np.clip(img, 0.0, 1.0)


def _ramp(layer, surf, attribute, norm_name, value_range_, out_range):
    """Readable values of ``attribute`` over the layer's range (its norm's ticks, at most four)
    and the factor each maps to through that norm."""
    norm = _norm(layer, norm_name)
    full = _full(surf[attribute])
    lo, hi = _range(norm, full, value_range_, attribute)
    values, labels = norm.ticks(lo, hi, max_ticks=4)
    for finer in (6, 8):  # two sizes say little: finer steps, if still few enough to draw
        if len(values) < 3:
            values, labels = norm.ticks(lo, hi, max_ticks=finer)
    if len(values) < 2 or len(values) > 5:
        values = norm.inverse(np.linspace(0.0, 1.0, 4), lo, hi)
        labels = [format_value(x) for x in values]
    t = norm.normalize(values, lo, hi)
    factors = out_range[0] + (out_range[1] - out_range[0]) * t
    return list(labels), np.asarray(factors, np.float64)


def legend_items(scene, *, visible_only: bool = True) -> list:
    """The scene's legend as a list of items, in layer order, and a :class:`Note` for a
    vertical exaggeration the scene carries: what every drawer (raster, vector, HTML) draws."""
    from ..core.colors import colormap_lut

    surf = scene.surface
    items = []
    for kind, layer, attribute in legend_entries(scene, visible_only=visible_only):
        if kind == "cmap":
            att = surf[layer.scalars]
            categorical = att.kind == "categorical" if layer.categorical is None else bool(layer.categorical)
            if categorical:
                items.append(_categories(layer, surf))
                continue
            desc = layer.describe(surf)
            norm = getattr(desc, "norm", None) or _norm(layer, "norm")
            items.append(_bar(layer.scalars, desc.lut, *desc.clim, norm, desc.n_colors))
        elif kind == "tint":
            att = surf[attribute]
            if att.kind == "categorical":
                items.append(_attribute_categories(f"{attribute} (decal colour)", att, layer.tint_cmap))
                continue
            norm = _norm(layer, "tint_norm")
            lo, hi = _range(norm, _full(att), layer.tint_clim, attribute)
            items.append(_bar(f"{attribute} (decal colour)", colormap_lut(layer.tint_cmap or "viridis"), lo, hi, norm))
        elif kind == "points":
            if attribute is None:
                desc = layer.describe(surf)
                col = tuple(float(x) for x in desc.colors[0])
                items.append(CategoryKey("points", (f"{len(desc.sizes)} points",), (col,), dot=True))
                continue
            att = surf[attribute]
            if att.kind == "categorical":
                items.append(_attribute_categories(f"{attribute} (points)", att, layer.cmap, dot=True))
                continue
            norm = _norm(layer, "norm")
            lo, hi = _range(norm, att.values, layer.clim, attribute)
            items.append(_bar(f"{attribute} (points)", colormap_lut(layer.cmap or "viridis"), lo, hi, norm))
        elif kind == "debug":
            from ..scene.layers.debug import DEBUG_VIEWS

            view = layer.debug_view(surf)
            if view.name in ("angle", "radius"):
                lo, hi = (-180.0, 180.0) if view.name == "angle" else (0.0, 1.0)
                label = "theta (degrees)" if view.name == "angle" else f"r / R ({layer.estimator})"
                items.append(_bar(f"debug view: {label}", view.lut, lo, hi, Norm()))
            else:
                n = int(view.labels.max()) + 1 if len(view.labels) else 0
                what = "decals" if view.name == "mask" else "sub-layers"
                items.append(Note(f"debug view: {view.name} ({DEBUG_VIEWS[view.name][2]}; {n} {what})"))
        elif kind == "decals" and surf[attribute].kind == "categorical":
            items.append(_category_images(layer, surf, attribute))
        elif kind == "decals":
            ranges, name = legend_bins(layer, surf)
            imgs = tuple(_decal_image(layer, j) for j in range(len(ranges)))
            labels = tuple(f"{format_value(lo)} to {format_value(hi)}" for lo, hi in ranges)
            items.append(ImageKey(f"{name} (decal image)", imgs, labels, listed=True))
        elif kind in ("size", "opacity"):
            if kind == "size":
                labels, f = _ramp(layer, surf, attribute, "scale_norm", layer.scale_range, layer.factor)
                extra = {"sizes": tuple(f / max(float(f.max()), 1e-9))}
            else:
                labels, f = _ramp(layer, surf, attribute, "opacity_norm", layer.opacity_range, layer.opacity_factor)
                extra = {"alphas": tuple(np.clip(f, 0.0, 1.0))}
            img = _decal_image(layer)
            items.append(ImageKey(f"{attribute} (decal {kind})", tuple(img for _ in labels), tuple(labels), **extra))
        elif kind == "orient":
            items.append(ImageKey("decal direction", (_decal_image(layer),), (f"along {attribute}",), listed=True))
    items += _part_items(scene, items, visible_only)
    items += [Note(text) for text in legend_notes(scene)]
    return items


def _item_key(item) -> tuple:
    if isinstance(item, ColorBar):
        return ("bar", item.title, item.lo, item.hi)
    if isinstance(item, CategoryKey):
        return ("categories", item.title, item.names)
    return (type(item).__name__, getattr(item, "title", None), getattr(item, "text", None))


def _part_items(scene, items, visible_only) -> list:
    """The items of the parts' layers (a well coloured by a log, a horizon by depth), each once:
    four wells coloured by the same log on the same range share one colour bar."""
    from ..scene.scene import part_scene

    seen = {_item_key(i) for i in items}
    out = []
    for part in getattr(scene, "parts", ()):
        for item in legend_items(part_scene(scene, part), visible_only=visible_only):
            if isinstance(item, Note) or _item_key(item) in seen:
                continue
            seen.add(_item_key(item))
            out.append(item)
    return out


def legend_notes(scene) -> list[str]:
    """Lines a legend states about the view itself: the vertical exaggeration the surface is
    drawn with (``Scene.z_scale``), when it is not 1."""
    z = getattr(scene, "z_scale", None)
    if z is None:
        z = getattr(scene, "vertical_exaggeration", None)
    if isinstance(z, (int, float, np.number)) and np.isfinite(z) and float(z) != 1.0:
        return [f"vertical exaggeration \u00d7{format_value(float(z))}"]
    return []


# ---------------------------------------------------------------------------- layout
_PAD, _GAP, _TITLE, _LINE = 0.6, 0.55, 1.35, 1.3  # in ems (the font's pixel size)
_BAR_W, _BAR_H, _TICK, _CELL, _ICON, _ROW = 11.0, 0.9, 0.35, 2.6, 1.3, 1.5
_FONT_FLOOR_PX, _FONT_OF_HEIGHT = 10.0, 1.0 / 46.0
_MARGIN_OF_SIDE = 0.02  # the gap between a corner legend and the frame's edges


@dataclass
class LegendLayout:
    """A legend's size in pixels at font size ``font_px``, and each item's top and height in ems."""

    font_px: float
    width: int
    height: int
    rows: list = field(default_factory=list)  # (item, top em, height em, cell width em)


@functools.lru_cache(maxsize=4096)
def _text_width_px(text: str, font_px: float, bold: bool = False) -> float:
    from matplotlib.backends.backend_agg import RendererAgg
    from matplotlib.font_manager import FontProperties

    prop = FontProperties(size=font_px, weight="bold" if bold else "normal")
    w, _, _ = _measurer(RendererAgg).get_text_width_height_descent(text, prop, ismath=False)
    return float(w)


@functools.lru_cache(maxsize=1)
def _measurer(renderer_class):
    return renderer_class(1, 1, 72)


def _item_size_em(item, em_of) -> tuple[float, float, float]:
    """(width, height, decal cell width) of an item in ems; ``em_of(text)`` measures text."""
    title_w = em_of(getattr(item, "title", ""), bold=True) if not isinstance(item, Note) else 0.0
    if isinstance(item, ColorBar):
        last = 0.5 * max((em_of(s) for s in item.labels), default=0.0)
        return max(_BAR_W, title_w) + last, _TITLE + _BAR_H + _TICK + _LINE, 0.0
    if isinstance(item, CategoryKey):
        return max(title_w, 1.4 + max(em_of(s) for s in item.names)), _TITLE + _LINE * len(item.names), 0.0
    if isinstance(item, ImageKey) and item.listed:
        return max(title_w, _ICON + 0.5 + max(em_of(s) for s in item.labels)), _TITLE + _ROW * len(item.labels), 0.0
    if isinstance(item, ImageKey):
        cell = max(_CELL, 0.4 + max(em_of(s) for s in item.labels))
        return max(title_w, cell * len(item.labels)), _TITLE + 2.3 + 0.3 + _LINE, cell
    return em_of(item.text), _LINE, 0.0


def legend_layout(items, width: int, height: int, *, font_px: float | None = None, max_width=None) -> LegendLayout:
    """The size of the legend of ``items`` for a ``width`` x ``height`` frame: text 1/46 of the
    height (at least 10 px), shrunk to fit ``max_width`` (45% of the width by default) and the
    frame's height."""
    if font_px is None:
        font_px = max(_FONT_FLOOR_PX, height * _FONT_OF_HEIGHT)
    max_w = 0.45 * width if max_width is None else float(max_width)
    max_h = height * (1.0 - 2 * _MARGIN_OF_SIDE)
    measure = 64.0  # text widths scale with the font size: measure once, in ems

    def em_of(s, bold=False):
        return _text_width_px(s, measure, bold) / measure if s else 0.0

    sizes = [_item_size_em(it, em_of) for it in items]
    w_em = max((s[0] for s in sizes), default=0.0) + 2 * _PAD
    h_em = sum(s[1] for s in sizes) + _GAP * max(len(sizes) - 1, 0) + 2 * _PAD
    fits = min(max_w / w_em, max_h / h_em)
    if fits < _FONT_FLOOR_PX and max_width is None:  # a narrow frame: rather more width than tiny text
        fits = min(max(max_w, min(0.6 * width, _FONT_FLOOR_PX * w_em)) / w_em, max_h / h_em)
    font_px = min(font_px, fits)  # a legend that does not fit the frame helps no one
    rows, top = [], _PAD
    for it, (_, h, cell) in zip(items, sizes):
        rows.append((it, top, h, cell))
        top += h + _GAP
    return LegendLayout(float(font_px), int(np.ceil(w_em * font_px)), int(np.ceil(h_em * font_px)), rows)


# ---------------------------------------------------------------------------- the matplotlib drawer
def _ink(background) -> tuple:
    r, g, b = (float(x) for x in background[:3])
    return (0.0, 0.0, 0.0) if 0.2126 * r + 0.7152 * g + 0.0722 * b > 0.5 else (1.0, 1.0, 1.0)


def draw_legend(fig, layout: LegendLayout, x0: float, y0: float, *, background=(1, 1, 1, 1), frame=True):
    """Draw the legend into the matplotlib figure ``fig`` with its top left at pixel ``(x0, y0)``
    (from the figure's top left): text as text, bars and keys as patches and images, so the
    same drawing serves a raster (Agg) and a vector (SVG, PDF) figure."""
    from matplotlib.image import BboxImage
    from matplotlib.lines import Line2D
    from matplotlib.patches import Rectangle
    from matplotlib.transforms import Bbox, TransformedBbox

    W, H = fig.get_size_inches() * fig.dpi
    em = layout.font_px
    pt = em * 72.0 / fig.dpi
    ink = _ink(background)
    muted = (0.45,) * 3 if ink[0] == 0.0 else (0.7,) * 3

    def fx(x):
        return (x0 + x * em) / W

    def fy(y):
        return 1.0 - (y0 + y * em) / H

    def text(x, y, s, **kw):
        kw.setdefault("color", ink)
        t = fig.text(fx(x), fy(y), s, fontsize=kw.pop("size", 1.0) * pt, va=kw.pop("va", "top"), parse_math=False, **kw)
        if hasattr(t, "set_fontfeatures"):  # no ligatures: a PDF's "fl" glyph has no text behind it
            t.set_fontfeatures(["-liga", "-clig"])

    def image(img, x, y, w, h, alpha=1.0):
        # an image artist on the figure itself (an axes per image would cost 0.1 s each)
        where = TransformedBbox(Bbox.from_bounds(fx(x), fy(y + h), w * em / W, h * em / H), fig.transFigure)
        art = BboxImage(where, interpolation="nearest", alpha=alpha, zorder=3)
        art.set_data(np.asarray(img, np.float64))
        fig.add_artist(art)

    def box(x, y, w, h, **kw):
        fig.add_artist(Rectangle((fx(x), fy(y + h)), w * em / W, h * em / H, transform=fig.transFigure, **kw))

    width_em = layout.width / em
    if frame:
        ground = tuple(background[:3])
        box(0, 0, width_em, layout.height / em, facecolor=ground, alpha=0.82, edgecolor="none", zorder=-1)
        lw = max(0.5, pt / 14)  # in points; the outline inset by its width so no edge is clipped
        inset = lw / 72.0 * fig.dpi / em
        box(
            inset,
            inset,
            width_em - 2 * inset,
            layout.height / em - 2 * inset,
            facecolor="none",
            edgecolor=muted,
            linewidth=lw,
        )
    inner = width_em - 2 * _PAD
    for item, top, _h, cell in layout.rows:
        x = _PAD
        if isinstance(item, Note):
            text(x, top + 0.15, item.text, size=0.9)
            continue
        text(x, top, item.title, weight="bold")
        y = top + _TITLE
        if isinstance(item, ColorBar):
            bw = inner - 0.5 * max((_text_width_px(s, 64.0) / 64.0 for s in item.labels), default=0.0)
            bar = np.asarray(item.colors, np.float64)[None, :, :]
            image(np.clip(bar, 0, 1), x, y, bw, _BAR_H)
            box(x, y, bw, _BAR_H, facecolor="none", edgecolor=muted, linewidth=max(0.5, pt / 14), zorder=4)
            for pos, label in zip(item.positions, item.labels):
                tx = x + float(pos) * bw
                fig.add_artist(
                    Line2D(
                        [fx(tx)] * 2,
                        [fy(y + _BAR_H), fy(y + _BAR_H + _TICK)],
                        transform=fig.transFigure,
                        color=ink,
                        linewidth=max(0.5, pt / 12),
                    )
                )
                text(tx, y + _BAR_H + _TICK + 0.05, label, size=0.85, ha="center")
        elif isinstance(item, CategoryKey):
            for j, (name, col) in enumerate(zip(item.names, item.colors)):
                yy = y + j * _LINE + 0.15
                if item.dot:
                    from matplotlib.patches import Ellipse

                    fig.add_artist(
                        Ellipse(
                            (fx(x + 0.45), fy(yy + 0.45)),
                            0.9 * em / W,
                            0.9 * em / H,
                            transform=fig.transFigure,
                            facecolor=col[:3],
                            edgecolor=muted,
                        )
                    )
                else:
                    box(x, yy, 0.9, 0.9, facecolor=col[:3], edgecolor=muted, linewidth=max(0.5, pt / 14))
                text(x + 1.4, yy + 0.45, name, size=0.9, va="center")
        elif isinstance(item, ImageKey) and item.listed:
            for j, (img, label) in enumerate(zip(item.images, item.labels)):
                yy = y + j * _ROW + 0.05
                box(x, yy, _ICON, _ICON, facecolor=(0.72, 0.72, 0.72), edgecolor="none")
                image(img, x, yy, _ICON, _ICON, alpha=item.alpha(j))
                text(x + _ICON + 0.5, yy + 0.5 * _ICON, label, size=0.9, va="center")
        elif isinstance(item, ImageKey):
            side = 2.3
            for j, (img, label) in enumerate(zip(item.images, item.labels)):
                cx = x + j * cell + 0.5 * cell
                box(cx - side / 2, y, side, side, facecolor=(0.72, 0.72, 0.72), edgecolor="none")  # white glyphs show
                s = side * item.size(j)
                image(img, cx - s / 2, y + (side - s) / 2, s, s, alpha=item.alpha(j))
                text(cx, y + side + 0.3, label, size=0.85, ha="center")


def _figure(width: int, height: int, dpi: float = 100.0):
    from matplotlib.figure import Figure

    return Figure(figsize=(width / dpi, height / dpi), dpi=dpi)


def _agg_rgba(fig, width: int, height: int) -> np.ndarray:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    rgba = np.asarray(canvas.buffer_rgba())
    out = np.zeros((height, width, 4), np.uint8)  # a size off by a rounding is cropped or padded
    h, w = min(height, rgba.shape[0]), min(width, rgba.shape[1])
    out[:h, :w] = rgba[:h, :w]
    return out


def legend_box(layout: LegendLayout, *, background=(1, 1, 1, 1), frame=True) -> np.ndarray:
    """The legend drawn alone as (height, width, 4) uint8 RGBA, transparent around its box."""
    fig = _figure(layout.width, layout.height)
    fig.patch.set_alpha(0.0)
    draw_legend(fig, layout, 0, 0, background=background, frame=frame)
    return _agg_rgba(fig, layout.width, layout.height)


def legend_image(scene, *, height: int = 1024, width: int = 320) -> np.ndarray:
    """An (height, width, 4) uint8 picture of the scene's legend alone (the box, scaled to fit)."""
    items = legend_items(scene)
    out = np.zeros((height, width, 4), np.uint8)
    if not items:
        return out
    lay = legend_layout(items, width, height, font_px=max(_FONT_FLOOR_PX, height * _FONT_OF_HEIGHT), max_width=width)
    box = legend_box(lay, background=scene.background)
    h, w = min(height, box.shape[0]), min(width, box.shape[1])
    out[:h, :w] = box[:h, :w]
    return out


# ---------------------------------------------------------------------------- placement
def coverage_of(image, background) -> np.ndarray:
    """(h, w) bool: the pixels the render drew something on (its alpha where the background is
    transparent, else where it differs from the background colour)."""
    img = np.asarray(image)
    bg = np.round(np.asarray(background, np.float64) * 255)
    if bg[3] < 255:
        return img[..., 3] > 0
    return (np.abs(img[..., :3].astype(np.int16) - bg[:3].astype(np.int16)) > 3).any(axis=2)


def _corner_xy(corner: str, size, box, margin) -> tuple[int, int]:
    W, H = size
    bw, bh = box
    x = margin if corner.endswith("left") else W - margin - bw
    y = margin if corner.startswith("upper") else H - margin - bh
    return int(max(x, 0)), int(max(y, 0))


def corner_coverage(coverage, box, margin: int | None = None) -> dict:
    """Surface pixels a ``box = (width, height)`` legend would cover in each corner of a frame
    whose (h, w) coverage mask is ``coverage``."""
    cov = np.asarray(coverage, bool)
    H, W = cov.shape
    margin = _margin(W, H) if margin is None else margin
    out = {}
    for c in _CORNERS:
        x, y = _corner_xy(c, (W, H), box, margin)
        out[c] = int(cov[y : y + box[1], x : x + box[0]].sum())
    return out


def _margin(W, H) -> int:
    """The gap between a corner legend and the frame's edges, in pixels."""
    return int(round(_MARGIN_OF_SIDE * min(W, H)))


legend_margin = _margin


def check_loc(loc) -> str:
    """A legend place: True or None mean ``"best"``; else one of :data:`LEGEND_LOCS`."""
    if loc is True or loc is None:
        return "best"
    if isinstance(loc, str) and " ".join(loc.lower().replace("-", " ").split()) in LEGEND_LOCS:
        return " ".join(loc.lower().replace("-", " ").split())
    raise DecalmapsError(f"legend location must be one of {', '.join(repr(x) for x in LEGEND_LOCS)}, got {loc!r}")


@dataclass
class Composition:
    """A figure of the size asked for: the render at ``offset`` and, when the scene has a legend,
    its ``layout`` with the top left at ``legend_xy`` (``frame``: drawn on its box)."""

    size: tuple
    image: np.ndarray
    offset: tuple
    background: tuple
    layout: LegendLayout | None = None
    legend_xy: tuple | None = None
    loc: str | None = None
    frame: bool = True
    box: np.ndarray | None = None  # the legend drawn, kept for the next frame of a movie

    def raster(self) -> np.ndarray:
        """(h, w, 4) uint8: the render with the legend composited over (or beside) it."""
        W, H = self.size
        if self.offset == (0, 0) and self.image.shape[:2] == (H, W):
            out = self.image.copy()
        else:
            out = np.empty((H, W, 4), np.uint8)
            out[:] = np.round(np.asarray(self.background, np.float64) * 255).astype(np.uint8)
            x, y = self.offset
            out[y : y + self.image.shape[0], x : x + self.image.shape[1]] = self.image
        if self.layout is None:
            return out
        if self.box is None:
            self.box = legend_box(self.layout, background=self.background, frame=self.frame)
        box = self.box
        x, y = self.legend_xy
        h, w = min(box.shape[0], H - y), min(box.shape[1], W - x)
        a = box[:h, :w, 3:4].astype(np.float64) / 255.0
        region = out[y : y + h, x : x + w].astype(np.float64)
        region[..., :3] = box[:h, :w, :3] * a + region[..., :3] * (1.0 - a)
        region[..., 3:4] = 255.0 * a + region[..., 3:4] * (1.0 - a)
        out[y : y + h, x : x + w] = np.round(region).astype(np.uint8)
        return out

    def figure(self, dpi: float = 100.0):
        """A matplotlib figure of the same size: the render embedded pixel for pixel, the legend
        drawn as text and patches (vector in SVG and PDF)."""
        W, H = self.size
        fig = _figure(W, H, dpi)
        fig.patch.set_facecolor(tuple(self.background[:3]))
        fig.patch.set_alpha(float(self.background[3]))
        x, y = self.offset
        # figimage places pixels at the figure's dpi: the render keeps its exact pixel size
        fig.figimage(self.image, xo=x, yo=H - y - self.image.shape[0], origin="upper", resize=False)
        if self.layout is not None:
            draw_legend(fig, self.layout, *self.legend_xy, background=self.background, frame=self.frame)
        return fig


def _beside(items, width, height):
    """(layout, panel width, margin) of a legend beside the render."""
    lay = legend_layout(items, width, height, max_width=0.4 * width)
    margin = _margin(width, height)
    panel = lay.width + 2 * margin
    if width - panel < 1:
        raise DecalmapsError(f"legend outside: a {width} px wide figure leaves no room for the render")
    return lay, panel, margin


def render_size(items, width: int, height: int, loc="best") -> tuple[int, int]:
    """The size the render gets in a ``width`` x ``height`` figure with the legend at ``loc``."""
    if items and check_loc(loc).startswith("outside"):
        return int(width) - _beside(items, int(width), int(height))[1], int(height)
    return int(width), int(height)


def compose(scene, width: int, height: int, render, *, loc="best", items=None, corner=None, avoid=()) -> Composition:
    """Render ``scene`` with its legend into a ``width`` x ``height`` figure.

    ``render(w, h)`` returns the rendered (h, w, 4) uint8 image, or ``(image, coverage)`` with an
    (h, w) mask of the surface pixels. Inside the frame the legend takes the corner ``loc``
    names, or with ``"best"`` the one over the fewest surface pixels (``corner`` fixes it, as a
    movie does for all its frames); ``"outside right"`` / ``"outside left"`` render the scene
    narrower and set the legend beside it, so the figure is the size asked for either way.
    ``avoid``: corners ``"best"`` leaves to something else (the map furniture).
    """
    loc = check_loc(loc)
    width, height = int(width), int(height)
    items = legend_items(scene) if items is None else items
    bg = tuple(float(x) for x in scene.background)

    def rendered(w, h):
        out = render(w, h)
        img, cov = out if isinstance(out, tuple) else (out, None)
        return np.asarray(img), cov

    if not items:
        img, _ = rendered(width, height)
        return Composition((width, height), img, (0, 0), bg)
    if loc.startswith("outside"):
        lay, panel, margin = _beside(items, width, height)
        img, _ = rendered(width - panel, height)
        right = loc == "outside right"
        offset = (0, 0) if right else (panel, 0)
        xy = ((width - panel + margin) if right else margin, max(margin, (height - lay.height) // 2))
        return Composition((width, height), img, offset, bg, lay, xy, loc, frame=False)
    lay = legend_layout(items, width, height)
    img, cov = rendered(width, height)
    margin = _margin(width, height)
    if corner is None:
        corner = loc
        if loc == "best":
            cov = coverage_of(img, bg) if cov is None else cov
            counts = corner_coverage(cov, (lay.width, lay.height), margin)
            free = [c for c in _CORNERS if c not in avoid] or list(_CORNERS)
            corner = min(free, key=lambda c: counts[c])  # ties: the first in _CORNERS
    return Composition(
        (width, height),
        img,
        (0, 0),
        bg,
        lay,
        _corner_xy(corner, (width, height), (lay.width, lay.height), margin),
        corner,
    )


def with_legend(image: np.ndarray, scene, *, loc="best") -> np.ndarray:
    """An already rendered image with the scene's legend inside it (a corner: the image cannot be
    rendered narrower here, so ``"outside ..."`` is refused)."""
    loc = check_loc(loc)
    if loc.startswith("outside"):
        raise DecalmapsError(f"legend {loc!r} needs the scene rendered narrower: use compose() or save_figure()")
    img = np.asarray(image)
    return compose(scene, img.shape[1], img.shape[0], lambda w, h: img, loc=loc).raster()


def legend_frames(scene, frames_at, width: int, height: int, *, loc="best"):
    """The frames of a movie with the scene's legend, each ``width`` x ``height``.

    ``frames_at(w, h)`` yields the rendered frames at the size the legend leaves (the full size
    for a corner, narrower beside it). The legend is drawn once and keeps one place for the whole
    movie: with ``"best"`` the corner over the least surface in the first frame (a legend that
    jumped between corners as the camera moved would distract from the data).
    """
    loc = check_loc(loc)
    items = legend_items(scene)
    if not items:
        yield from frames_at(int(width), int(height))
        return
    first = None
    for frame in frames_at(*render_size(items, width, height, loc)):
        if first is None:
            first = compose(scene, width, height, lambda w, h, f=frame: f, loc=loc, items=items)
            yield first.raster()
            continue
        comp = Composition(
            first.size,
            np.asarray(frame),
            first.offset,
            first.background,
            first.layout,
            first.legend_xy,
            first.loc,
            first.frame,
            first.box,
        )
        yield comp.raster()
