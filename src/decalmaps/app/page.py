"""The exported page's HTML: the template ``web/page.html`` filled with the manifest, the data,
the module ``web/decalmaps.js``, the fallback image, and the legend as HTML (the panels
:mod:`decalmaps.app.legend` chooses, drawn as colour bars, keys and decal-map keys).
"""

from __future__ import annotations

import base64
import html
import io
import json
import string
from importlib import resources as importlib_resources

import numpy as np

from ..core.output import atomic_write

__all__ = ["legend_html", "page_html", "png_data_url", "WebPage"]


# -------------------------------------------------------------------- legend as HTML
def png_data_url(rgba) -> str:
    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(rgba)).save(buf, format="PNG")
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode("ascii")


def _css_colour(rgba) -> str:
    r, g, b, a = (float(x) for x in rgba)
    return f"rgba({round(r * 255)}, {round(g * 255)}, {round(b * 255)}, {a:.3f})"


def _colour_bar(lut, lo, hi, label) -> str:
    bar = np.clip(np.round(np.asarray(lut, np.float64)[None, :, :] * 255), 0, 255).astype(np.uint8)
    ticks = "".join(f"<span>{v:.4g}</span>" for v in np.linspace(lo, hi, 5))
    return (
        f'<div class="dm-key"><div class="dm-key-title">{html.escape(label)}</div>'
        f'<img class="dm-bar" alt="colour bar of {html.escape(label)}" src="{png_data_url(np.repeat(bar, 2, 0))}">'
        f'<div class="dm-ticks">{ticks}</div></div>'
    )


def legend_html(scene) -> str:
    """The legend of :func:`decalmaps.app.legend.legend_image` as HTML: colour bars, category
    keys, decal-map keys (each image beside its value range), debug views and point layers."""
    from ..core.colors import apply_lut
    from ..scene.layers.debug import DEBUG_VIEWS
    from ..scene.layers.mapping import single_colour
    from .legend import legend_bins, legend_panels

    surf = scene.surface
    out = []
    for kind, layer in legend_panels(scene, visible_only=False):
        if kind == "cmap":
            desc = layer.describe(surf)
            if desc.categorical:
                att = surf[layer.scalars]
                codes = np.unique(desc.values.astype(int))
                items = "".join(
                    f'<li><span class="dm-swatch" style="background:{_css_colour(desc.lut[c % len(desc.lut)])}"></span>'
                    f"{html.escape(att.categories[c] if att.categories else str(c))}</li>"
                    for c in codes
                )
                out.append(
                    f'<div class="dm-key"><div class="dm-key-title">{html.escape(layer.scalars)}</div><ul>{items}</ul></div>'
                )
            else:
                lut = desc.lut
                if desc.n_colors:
                    k = desc.n_colors
                    lut = apply_lut((np.arange(k) + 0.5) / k, desc.lut)
                out.append(_colour_bar(lut, desc.clim[0], desc.clim[1], layer.scalars))
        elif kind == "debug":
            view = layer.debug_view(surf)
            if view.name in ("angle", "radius"):
                lo, hi = (-180.0, 180.0) if view.name == "angle" else (0.0, 1.0)
                label = "theta (degrees)" if view.name == "angle" else f"r / R ({layer.estimator})"
                out.append(_colour_bar(view.lut, lo, hi, f"debug view: {label}"))
            else:
                out.append(
                    f'<div class="dm-key"><div class="dm-key-title">debug view: {view.name}</div>'
                    f"<p>{html.escape(DEBUG_VIEWS[view.name][2])}</p></div>"
                )
        elif kind == "decals":
            ranges, name = legend_bins(layer, surf)
            cells = []
            for (lo, hi), img in zip(ranges, layer.decal_map.images):
                tinted = img.copy()
                tinted[..., :3] *= single_colour(layer.tint)
                rgba = np.clip(np.round(np.clip(tinted, 0, 1) * 255), 0, 255).astype(np.uint8)
                cells.append(
                    f'<figure><img alt="decal for {lo:.3g} to {hi:.3g}" src="{png_data_url(rgba)}">'
                    f"<figcaption>{lo:.3g} to {hi:.3g}</figcaption></figure>"
                )
            out.append(
                f'<div class="dm-key"><div class="dm-key-title">{html.escape(name)} (decals)</div>'
                f'<div class="dm-decal-key">{"".join(cells)}</div></div>'
            )
        else:
            desc = layer.describe(surf)
            out.append(
                f'<div class="dm-key"><span class="dm-swatch dm-dot" style="background:{_css_colour(desc.colors[0])}">'
                f"</span>points ({len(desc.sizes)})</div>"
            )
    return "".join(out)


# -------------------------------------------------------------------- the page
def _web_file(name: str) -> str:
    return importlib_resources.files("decalmaps").joinpath("web", name).read_text(encoding="utf-8")


#: characters JSON may hold that HTML's script-data parser reads: "</script" ends the element,
#: "<!--" then "<script" puts the parser in its double-escaped state (the element then ends at
#: the page's last "</script>", and the player never runs), "&" and ">" are escaped for good
#: measure (the page may be pasted into an attribute), U+2028/9 end lines in older JavaScript
_HTML_UNSAFE = str.maketrans({"<": "\\u003c", ">": "\\u003e", "&": "\\u0026", "\u2028": "\\u2028", "\u2029": "\\u2029"})


def script_json(obj) -> str:
    """``obj`` as JSON safe inside an HTML ``<script>`` element: every ``<``, ``>``, ``&``,
    U+2028 and U+2029 as a ``\\u`` escape, so no string can end or re-state the element;
    ``JSON.parse`` (and ``json.loads``) read back the same value.

    Examples
    --------
    >>> script_json({"title": "<!--<script>&"})
    '{"title":"\\\\u003c!--\\\\u003cscript\\\\u003e\\\\u0026"}'
    """
    return json.dumps(obj, separators=(",", ":")).translate(_HTML_UNSAFE)


def page_html(manifest: dict, *, data: bytes | None, image: str | None, legend: str) -> str:
    """The page: the manifest, the data (inlined when given), the fallback image and the
    module, from the template ``web/page.html``."""
    m = manifest
    layers = "".join(
        f'<li><label><input type="checkbox" class="dm-layer" data-index="{i}"{" checked" if lay["visible"] else ""}> '
        f"{i + 1}. {html.escape(lay['label'])}</label></li>"
        for i, lay in enumerate(m["layers"])
    )
    time = ""
    if len(m["steps"]) > 1 or m["events"]:
        top = len(m["steps"]) - 1 if len(m["steps"]) > 1 else 99
        start = 0 if len(m["steps"]) > 1 else top
        time = (
            f'<h3>Time</h3><input type="range" class="dm-time" min="0" max="{top}" step="1" value="{start}">'
            '<div class="dm-time-label"></div>'
        )
    credits = f'<p class="dm-credits">Data: {html.escape(m["credits"])}</p>' if m.get("credits") else ""
    fallback = f'<img class="dm-static" hidden alt="the scene rendered at export" src="{image}">' if image else ""
    return string.Template(_web_file("page.html")).substitute(
        title=html.escape(m["title"]),
        width=m["width"],
        height=m["height"],
        style=_web_file("page.css"),
        layers=layers,
        credits=credits,
        time=time,
        legend=legend,
        fallback=fallback,
        manifest=script_json(m),
        data=base64.b64encode(data).decode("ascii") if data is not None else "",
        module=_web_file("decalmaps.js").replace("</script", "<\\/script"),
    )


class WebPage:
    """The page as a notebook output: Jupyter shows any object with ``_repr_html_``, here an
    iframe whose ``srcdoc`` is the single-file page (no IPython import needed)."""

    def __init__(self, document: str, height: int):
        self.document, self.height = document, height

    def _repr_html_(self) -> str:
        return (
            f'<iframe srcdoc="{html.escape(self.document, quote=True)}" '
            f'style="width:100%;height:{self.height}px;border:0"></iframe>'
        )

    def save(self, path) -> str:
        """Write the page to an HTML file; returns the path."""
        with atomic_write(path, "w") as fh:
            fh.write(self.document)
        return str(path)
