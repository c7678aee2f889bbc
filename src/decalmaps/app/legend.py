"""Legends a scientist can publish: colour bars, category keys and decal-map keys.

:func:`legend_entries` lists every channel of the scene that data drives - a colour map's
colours, a decal layer's images, sizes, opacities and tints, a point layer's colours - and
:func:`legend_image` draws, with matplotlib (Agg, no display), one panel per entry: a colour bar
for a continuous colour map or tint (with ``clim`` and bands), a key of patches for categories,
for images picked by data each image beside the value range of its bin (the decal map read as a
legend, like the paper's Figs. 11 and 14), for sizes and opacities the layer's image at four
values of the attribute. :func:`with_legend` puts the legend beside a rendered image; the viewer
shows the same panel over the live view (key G).
"""

from __future__ import annotations

import numpy as np

from ..scene.layers import ColormapLayer, DecalLayer, PointLayer
from ..scene.layers.mapping import single_colour, value_range

__all__ = ["legend_entries", "legend_notes", "legend_panels", "legend_bins", "legend_image", "with_legend"]


def legend_bins(layer, surface):
    """(value range per image, label) of a decal layer whose images are picked by data."""
    names = layer.image_names()
    if len(names) != 1:
        return None
    att = surface[names[0]]
    full = att.values if att.kind != "vector" else np.linalg.norm(att.values, axis=1)
    lo, hi = value_range(full, layer.clim, names[0])
    k = layer.decal_map.n_images
    edges = np.linspace(lo, hi, k + 1)
    return [(edges[i], edges[i + 1]) for i in range(k)], names[0]


def legend_entries(scene, *, visible_only: bool = True) -> list[tuple[str, object, str | None]]:
    """(channel, layer, attribute) of every data-driven channel of the scene's (visible) layers,
    in layer order: ``cmap``, ``debug``, ``decals`` (images by data), ``size``, ``opacity``,
    ``tint``, ``points`` (a point layer; its attribute when its colour follows one)."""
    surf = scene.surface
    entries = []
    for layer in scene.layers:
        if visible_only and not getattr(layer, "visible", True):
            continue
        if isinstance(layer, ColormapLayer):
            entries.append(("cmap", layer, layer.scalars))
        elif isinstance(layer, DecalLayer) and layer.debug is not None:
            entries.append(("debug", layer, None))
        elif isinstance(layer, DecalLayer):
            bins = legend_bins(layer, surf) if layer.image_by is not None else None
            if bins:
                entries.append(("decals", layer, bins[1]))
            if isinstance(layer.scale, str):
                entries.append(("size", layer, layer.scale))
            if isinstance(layer.opacity, str):
                entries.append(("opacity", layer, layer.opacity))
            if isinstance(layer.tint, str) and layer.tint in surf:
                entries.append(("tint", layer, layer.tint))
        elif isinstance(layer, PointLayer):
            entries.append(
                ("points", layer, layer.color if isinstance(layer.color, str) and layer.color in surf else None)
            )
    return entries


def legend_notes(scene) -> list[str]:
    """Lines a legend states about the view itself: the vertical exaggeration (``Scene.z_scale``)."""
    z = float(getattr(scene, "z_scale", 1.0))
    return [f"vertical exaggeration x{z:g}"] if z != 1 else []


def legend_panels(scene, *, visible_only: bool = True) -> list[tuple[str, object]]:
    """(kind, layer) of the layers the web page keys (app/export.py): colour maps, debug views,
    decal maps picked by data, point layers; one per layer, in layer order."""
    kinds = ("cmap", "debug", "decals", "points")
    return [(k, layer) for k, layer, _ in legend_entries(scene, visible_only=visible_only) if k in kinds]


def _ramp(layer, surf, attribute, value_range_, out_range, k=4):
    """``k`` attribute values over the layer's mapping range and the factor each maps to."""
    att = surf[attribute]
    full = att.values if att.kind != "vector" else np.linalg.norm(att.values, axis=1)
    lo, hi = value_range(full, value_range_, attribute)
    values = np.linspace(lo, hi, k)
    return values, np.linspace(out_range[0], out_range[1], k)


def _image_row(fig, top, slot, width, height, layer, values, factors, *, by):
    """The layer's first image at ``k`` sizes (``by="size"``) or opacities, each over its value,
    on a grey ground so white glyphs show."""
    img = layer.decal_map.images[0].copy()
    img[..., :3] *= single_colour(layer.tint)
    k = len(values)
    cell = min(0.9 / k, slot * 0.55 * height / width)
    cell_h = cell * width / height
    bottom = top - slot * 0.2 - cell_h
    for j, (v, f) in enumerate(zip(values, factors)):
        s = cell * (f / max(factors.max(), 1e-9) if by == "size" else 1.0)
        left = 0.05 + j * (0.9 / k)
        ax = fig.add_axes([left + 0.5 * (cell - s), bottom + 0.5 * (cell - s) * width / height, s, s * width / height])
        shown = img.copy()
        if by == "opacity":
            shown[..., 3] *= f
        ax.set_facecolor((0.72, 0.72, 0.72))
        ax.imshow(np.clip(shown, 0, 1))
        ax.set_xticks([])
        ax.set_yticks([])
        for sp in ax.spines.values():
            sp.set_visible(False)
        fig.text(left + 0.5 * cell, bottom - 0.01, f"{v:.3g}", fontsize=7, ha="center", va="top")


def _colorbar(fig, plt, top, slot, lut, clim, label):
    from matplotlib.colors import ListedColormap, Normalize

    ax = fig.add_axes([0.12, top - slot * 0.55, 0.76, min(0.035, slot * 0.12)])
    cb = fig.colorbar(
        plt.cm.ScalarMappable(norm=Normalize(*clim), cmap=ListedColormap(lut)), cax=ax, orientation="horizontal"
    )
    cb.set_label(label, fontsize=10)
    cb.ax.tick_params(labelsize=8)


def legend_image(scene, *, height: int = 1024, width: int = 320, dpi: int = 100) -> np.ndarray:
    """An (height, width, 4) uint8 legend of :func:`legend_entries`: one panel per channel."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap, Normalize
    from matplotlib.patches import Patch

    surf = scene.surface
    panels = legend_entries(scene)
    fig = plt.figure(figsize=(width / dpi, height / dpi), dpi=dpi)
    fig.patch.set_facecolor(scene.background[:3])
    n = max(len(panels), 1)
    slot = 1.0 / n
    for i, (kind, layer, attribute) in enumerate(panels):
        top = 1.0 - i * slot
        if kind in ("size", "opacity"):
            out = layer.factor if kind == "size" else layer.opacity_factor
            rng = layer.scale_range if kind == "size" else layer.opacity_range
            values, factors = _ramp(layer, surf, attribute, rng, out)
            fig.text(
                0.05,
                top - slot * 0.08,
                f"{attribute} ({'decal size' if kind == 'size' else 'decal opacity'})",
                fontsize=10,
                va="top",
            )
            _image_row(fig, top, slot, width, height, layer, values, factors, by=kind)
        elif kind == "tint":
            from ..core.colors import colormap_lut

            att = surf[attribute]
            full = att.values if att.kind != "vector" else np.linalg.norm(att.values, axis=1)
            _colorbar(
                fig,
                plt,
                top,
                slot,
                colormap_lut(layer.tint_cmap or "viridis"),
                value_range(full, layer.tint_clim, attribute),
                f"{attribute} (decal colour)",
            )
        elif kind == "points" and attribute is not None:
            from ..core.colors import colormap_lut

            _colorbar(
                fig,
                plt,
                top,
                slot,
                colormap_lut(layer.cmap or "viridis"),
                value_range(surf[attribute].values, layer.clim, attribute),
                f"{attribute} (points)",
            )
        elif kind == "cmap":
            desc = layer.describe(surf)
            if desc.categorical:
                att = surf[layer.scalars]
                codes = np.unique(desc.values.astype(int))
                labels = [att.categories[c] if att.categories else str(c) for c in codes]
                ax = fig.add_axes([0.05, top - slot * 0.95, 0.9, slot * 0.9])
                ax.axis("off")
                ax.legend(
                    handles=[Patch(color=desc.lut[c % len(desc.lut)], label=lab) for c, lab in zip(codes, labels)],
                    loc="upper left",
                    title=layer.scalars,
                    frameon=False,
                    fontsize=9,
                )
            else:
                ax = fig.add_axes([0.12, top - slot * 0.55, 0.76, min(0.035, slot * 0.12)])
                lut = desc.lut
                if desc.n_colors:
                    k = desc.n_colors
                    from ..core.colors import apply_lut

                    lut = apply_lut((np.arange(k) + 0.5) / k, desc.lut)
                cb = fig.colorbar(
                    plt.cm.ScalarMappable(norm=Normalize(*desc.clim), cmap=ListedColormap(lut)),
                    cax=ax,
                    orientation="horizontal",
                )
                cb.set_label(layer.scalars, fontsize=10)
                cb.ax.tick_params(labelsize=8)
        elif kind == "debug":
            from ..scene.layers.debug import DEBUG_VIEWS

            view = layer.debug_view(surf)
            meaning = DEBUG_VIEWS[view.name][2]
            if view.name in ("angle", "radius"):
                ax = fig.add_axes([0.12, top - slot * 0.55, 0.76, min(0.035, slot * 0.12)])
                lo, hi = (-180.0, 180.0) if view.name == "angle" else (0.0, 1.0)
                cb = fig.colorbar(
                    plt.cm.ScalarMappable(norm=Normalize(lo, hi), cmap=ListedColormap(view.lut)),
                    cax=ax,
                    orientation="horizontal",
                )
                label = "theta (degrees)" if view.name == "angle" else f"r / R ({layer.estimator})"
                cb.set_label(f"debug view: {label}", fontsize=10)
                cb.ax.tick_params(labelsize=8)
            else:
                n = int(view.labels.max()) + 1 if len(view.labels) else 0
                fig.text(0.05, top - slot * 0.08, f"debug view: {view.name}", fontsize=10, va="top")
                fig.text(
                    0.05,
                    top - slot * 0.08 - 0.03,
                    f"{meaning}; {n} {'decals' if view.name == 'mask' else 'sub-layers'}",
                    fontsize=8,
                    va="top",
                    wrap=True,
                )
        elif kind == "decals":
            ranges, name = legend_bins(layer, surf)
            k = len(ranges)
            fig.text(0.05, top - slot * 0.08, f"{name} (decals)", fontsize=10, va="top")
            cell = min(0.9 / k, slot * 0.6 * height / width)
            for j, ((lo, hi), img) in enumerate(zip(ranges, layer.decal_map.images)):
                ax = fig.add_axes(
                    [0.05 + j * (0.9 / k), top - slot * 0.2 - cell * width / height, cell, cell * width / height]
                )
                tinted = img.copy()
                tinted[..., :3] *= single_colour(layer.tint)
                ax.set_facecolor((0.72, 0.72, 0.72))  # white glyphs show
                ax.imshow(np.clip(tinted, 0, 1))
                ax.set_xticks([])
                ax.set_yticks([])
                for s in ax.spines.values():
                    s.set_visible(False)
                ax.set_xlabel(f"{lo:.3g} to {hi:.3g}", fontsize=7)
        else:
            desc = layer.describe(surf)
            ax = fig.add_axes([0.05, top - slot * 0.5, 0.9, slot * 0.4])
            ax.axis("off")
            ax.scatter([0.05], [0.5], s=float(np.mean(desc.sizes)) ** 2, color=desc.colors[0, :3])
            ax.text(0.12, 0.5, f"points ({len(desc.sizes)})", va="center", fontsize=9)
            ax.set_xlim(0, 1)
            ax.set_ylim(0, 1)
    for j, note in enumerate(legend_notes(scene)):
        fig.text(0.05, 0.01 + 0.025 * j, note, fontsize=9, va="bottom")
    fig.canvas.draw()
    rgba = np.asarray(fig.canvas.buffer_rgba()).copy()
    plt.close(fig)
    return rgba


def with_legend(image: np.ndarray, scene, *, width: int = 320) -> np.ndarray:
    """The rendered image with the scene's legend to its right."""
    leg = legend_image(scene, height=image.shape[0], width=width)
    if leg.shape[0] != image.shape[0]:
        from PIL import Image

        leg = np.asarray(Image.fromarray(leg).resize((leg.shape[1] * image.shape[0] // leg.shape[0], image.shape[0])))
    return np.concatenate([image, leg[..., : image.shape[2]]], axis=1)
