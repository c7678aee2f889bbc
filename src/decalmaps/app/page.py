"""The exported page's HTML: the template ``web/page.html`` filled with the page manifest, the
data, the module ``web/decalmaps.js``, the fallback image, and the legend as HTML (the items of
:func:`decalmaps.app.legend.legend_items`, the model every picture's legend is drawn from).

The page manifest is the frame plan (docs/frame-plan.md) plus what the UI needs beside it::

    {"title": str, "credits": str | None,
     "plan": {...},                       # the frame plan, version 1, with "structs" and "output"
     "data": {"inline": true} | {"url": "scene.bin"},
     "view": {"camera": {"position", "target", "up", "fov"},        # the home camera
              "world": {"origin", "scale", "center", "radius"}},    # GPU frame, bounding sphere
     "layers": [{"label": str, "visible": bool}],                   # draws carry "layer": i
     "pick": {"face": texture id, "position": texture id, "faces": BLOB, "face_origin": BLOB,
              "coords": {"matrix", "axes", "units"}, "attributes": [...] | "steps": [[...], ...],
              "decals": [{"layer", "commands", "texture", "index", "image", "center", "data"}]},
     "stats": {"decals": int, "faces": int}}

``view`` is what the page's camera field is computed from (the orbit state starts at the home
camera; the field's value is it in the GPU's world frame); ``pick`` the surface and decal data
the tooltip reads (in the data's own units, as ``Renderer.pick`` gives them).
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


def _rgba8(img) -> np.ndarray:
    return np.clip(np.round(np.clip(np.asarray(img, np.float64), 0, 1) * 255), 0, 255).astype(np.uint8)


def _colour_bar(item) -> str:
    bar = _rgba8(np.asarray(item.colors)[None, :, :])
    # each tick at the position its value is drawn with (the norm's), not evenly spread
    ticks = "".join(
        f'<span style="left:{100.0 * float(p):.3f}%">{html.escape(label)}</span>'
        for p, label in zip(item.positions, item.labels)
    )
    title = html.escape(item.title)
    return (
        f'<div class="dm-key"><div class="dm-key-title">{title}</div>'
        f'<img class="dm-bar" alt="colour bar of {title}" src="{png_data_url(np.repeat(bar, 2, 0))}">'
        f'<div class="dm-ticks">{ticks}</div></div>'
    )


def _category_key(item) -> str:
    dot = " dm-dot" if item.dot else ""
    rows = "".join(
        f'<li><span class="dm-swatch{dot}" style="background:{_css_colour(c)}"></span>{html.escape(n)}</li>'
        for n, c in zip(item.names, item.colors)
    )
    return f'<div class="dm-key"><div class="dm-key-title">{html.escape(item.title)}</div><ul>{rows}</ul></div>'


def _image_key(item) -> str:
    cells = []
    for j, (img, label) in enumerate(zip(item.images, item.labels)):
        style = f' style="width:{100.0 * item.size(j):.1f}%;opacity:{item.alpha(j):.3f}"'
        alt = html.escape(f"{item.title}: {label}")
        cells.append(
            f'<figure><div class="dm-decal-cell"><img alt="{alt}"{style} src="{png_data_url(_rgba8(img))}"></div>'
            f"<figcaption>{html.escape(label)}</figcaption></figure>"
        )
    kind = " dm-decal-list" if item.listed else ""
    return (
        f'<div class="dm-key"><div class="dm-key-title">{html.escape(item.title)}</div>'
        f'<div class="dm-decal-key{kind}">{"".join(cells)}</div></div>'
    )


def _note(item) -> str:
    return f'<p class="dm-note">{html.escape(item.text)}</p>'


def legend_html(scene) -> str:
    """The scene's legend as HTML, from the same model as every picture's
    (:func:`decalmaps.app.legend.legend_items`, every layer, shown or not: the page toggles
    them): colour bars with the norm's ticks, category keys with names, decal-map keys, decal
    size and opacity keys, notes."""
    from . import legend

    # one drawer per item type of the model (a new type without one is a KeyError, not a gap)
    drawers = {
        legend.ColorBar: _colour_bar,
        legend.CategoryKey: _category_key,
        legend.ImageKey: _image_key,
        legend.Note: _note,
    }
    return "".join(drawers[type(item)](item) for item in legend.legend_items(scene, visible_only=False))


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
    """The page: the page manifest (the plan and the UI's data, see the module's docstring),
    the data (inlined when given), the fallback image and the module, from ``web/page.html``."""
    m = manifest
    plan = m["plan"]
    width, height = plan["size"]
    layers = "".join(
        f'<li><label><input type="checkbox" class="dm-layer" data-index="{i}"{" checked" if lay["visible"] else ""}> '
        f"{i + 1}. {html.escape(lay['label'])}</label></li>"
        for i, lay in enumerate(m["layers"])
    )
    n_steps = len(plan.get("steps") or [])
    clock = next((f for f in plan["fields"] if f.get("formula") == "clock" and f.get("range")), None)
    time = ""
    if n_steps > 1 or clock is not None:
        top = n_steps - 1 if n_steps > 1 else 99
        start = 0 if n_steps > 1 else top
        time = (
            f'<h3>Time</h3><input type="range" class="dm-time" min="0" max="{top}" step="1" value="{start}">'
            '<div class="dm-time-label"></div>'
        )
    credits = f'<p class="dm-credits">Data: {html.escape(m["credits"])}</p>' if m.get("credits") else ""
    fallback = f'<img class="dm-static" hidden alt="the scene rendered at export" src="{image}">' if image else ""
    return string.Template(_web_file("page.html")).substitute(
        title=html.escape(m["title"]),
        width=width,
        height=height,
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
