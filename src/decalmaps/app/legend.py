"""Legends a scientist can publish: colour bars, category keys and decal-map keys.

:func:`legend_image` draws, with matplotlib (Agg, no display), one panel per layer that maps
data: a colour bar for a continuous colour map (with ``clim`` and bands), a key of patches for
categories, and for a decal layer whose images are picked by data, each image beside the value
range of its bin (the decal map read as a legend, like the paper's Figs. 11 and 14).
:func:`with_legend` puts the legend beside a rendered image.
"""

from __future__ import annotations

import numpy as np

from ..scene.layers import ColormapLayer, DecalLayer, PointLayer
from ..scene.layers.mapping import single_colour, value_range

__all__ = ["legend_image", "legend_panels", "legend_bins", "with_legend"]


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


def legend_panels(scene, *, visible_only: bool = True) -> list[tuple[str, object]]:
    """(kind, layer) of each layer with a legend, in layer order: ``cmap`` (colour bar or
    category key), ``debug`` (a debug view's key), ``decals`` (a decal map picked by data, read as
    a key) or ``points``."""
    surf = scene.surface
    panels = []
    for layer in scene.layers:
        if visible_only and not getattr(layer, "visible", True):
            continue
        if isinstance(layer, ColormapLayer):
            panels.append(("cmap", layer))
        elif isinstance(layer, DecalLayer) and layer.debug is not None:
            panels.append(("debug", layer))
        elif isinstance(layer, DecalLayer) and layer.image_by is not None and legend_bins(layer, surf):
            panels.append(("decals", layer))
        elif isinstance(layer, PointLayer):
            panels.append(("points", layer))
    return panels


def legend_image(scene, *, height: int = 1024, width: int = 320, dpi: int = 100) -> np.ndarray:
    """An (height, width, 4) uint8 legend for the scene's visible data-mapping layers."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap, Normalize
    from matplotlib.patches import Patch

    surf = scene.surface
    panels = legend_panels(scene)
    fig = plt.figure(figsize=(width / dpi, height / dpi), dpi=dpi)
    fig.patch.set_facecolor(scene.background[:3])
    n = max(len(panels), 1)
    slot = 1.0 / n
    for i, (kind, layer) in enumerate(panels):
        top = 1.0 - i * slot
        if kind == "cmap":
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
