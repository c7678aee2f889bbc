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

``view`` holds the inputs of the plan's "camera" formula (:func:`camera_inputs`); ``pick``
the surface and decal data the tooltip reads (in the data's own units, as ``Renderer.pick``).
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

__all__ = ["camera_inputs", "legend_html", "page_html", "png_data_url", "WebPage"]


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


# -------------------------------------------------------------------- a bridge plan
# Until app/export.py serialises the renderer's recorded plan (docs/frame-plan.md), page_html
# translates export's pass-list manifest into a version-1 plan: the same composed WGSL, bind
# tables and bytes, as tables and commands the generic player plays. Throwaway: it goes when
# export writes the plan itself (a manifest with "plan" is taken as it is).
def _struct_layouts():
    from ..render.layout import STRUCTS

    wgsl = {((4,), "f"): "vec4<f32>", ((4,), "u"): "vec4<u32>", ((4, 4), "f"): "mat4x4<f32>"}
    return {
        name: {
            "size": dt.itemsize,
            "fields": {
                f: {"offset": dt.fields[f][1], "type": wgsl[(dt.fields[f][0].shape, dt.fields[f][0].base.kind)]}
                for f in dt.names
            },
        }
        for name, dt in STRUCTS.items()
    }


def bridge_page(manifest: dict) -> dict:
    """The page manifest (app/page.py) of export's pass-list ``manifest``, its plan built from
    the passes (step 0's resources; later steps as buffer writes of what differs)."""
    from ..render.resources import FORMATS

    W, H = manifest["width"], manifest["height"]
    plan = {"version": 1, "size": [W, H], "ssaa": 1, "limits": manifest["limits"], "structs": _struct_layouts()}
    buffers, textures, groups = [], [], []
    target = {}
    for name in manifest["target_names"]:
        target[name] = f"t:{name}"
        usage = ["render_attachment", "texture_binding", "copy_src"]
        textures.append({"id": target[name], "size": [W, H, 1], "format": FORMATS[name], "usage": usage})
    for k, t in enumerate(manifest["textures"]):
        size, usage = [t["size"], t["size"], t["layers"]], ["texture_binding", "copy_dst"]
        textures.append(
            {
                "id": f"dm{k}",
                "size": size,
                "format": "rgba8unorm",
                "mip_levels": len(t["levels"]),
                "usage": usage,
                "data": t["levels"],
            }
        )
    cam = {"id": "camera", "size": 224, "usage": ["uniform", "copy_dst"], "data": None}
    buffers.append(cam)
    sampler = {"magFilter": "linear", "minFilter": "linear", "mipmapFilter": "linear"}
    sampler |= {"addressModeU": "clamp-to-edge", "addressModeV": "clamp-to-edge"}
    plan["samplers"] = [{"id": "s0", "descriptor": sampler}]
    by_key = {}

    def buffer(ref, usage, own):
        key = own or f"{ref['offset']}:{ref['size']}:{usage}"
        if key not in by_key:
            by_key[key] = f"b{len(buffers)}"
            buffers.append({"id": by_key[key], "size": max(16, ref["size"]), "usage": [usage], "data": ref})
        return by_key[key]

    def group(p, pipeline):
        entries = []
        info = manifest["pipelines"][pipeline]
        for i, (name, kind) in enumerate(zip(info["bindings"], info["kinds"])):
            spec = p["bindings"][name]
            if spec.get("camera"):
                entries.append({"binding": i, "buffer": "camera"})
            elif "target" in spec:
                entries.append({"binding": i, "texture": target[spec["target"]]})
            elif spec.get("sampler"):
                entries.append({"binding": i, "sampler": "s0"})
            elif "texture" in spec:
                entries.append({"binding": i, "texture": f"dm{spec['texture']}", "view": {"dimension": "2d-array"}})
            else:
                usage = "uniform" if kind == "uniform" else "storage"
                entries.append({"binding": i, "buffer": buffer(spec["buffer"], usage, spec.get("own"))})
        groups.append({"id": f"g{len(groups)}", "pipeline": pipeline, "entries": entries})
        return groups[-1]["id"]

    def command(p, layer=None, pipeline=None, **draw):
        depth = {"write": {"view": target["depth"], "load": "clear", "clear": 1.0, "store": "store"}}
        depth["test"] = {"view": target["depth"], "read_only": True}
        colors = [
            {"view": target[t], "load": "clear" if p["clear"] else "load", "clear": [0, 0, 0, 0]} for t in p["targets"]
        ]
        pipe = pipeline or p["pipeline"]
        d = {
            "pipeline": pipe,
            "bind": group(p, pipe),
            "scissor": None,
            "vertices": p["vertices"],
            "instances": p["instances"],
        }
        return {"op": "render", "color": colors, "depth": depth.get(p["depth"]), "draws": [d | draw], "layer": layer}

    def step_passes(step):
        yield step["gbuffer"], None
        for i, layer in enumerate(step["layers"]):
            for p in layer["passes"]:
                yield p, i
        yield step["shade"], None
        yield step["edge"], None

    steps = manifest["steps"]
    plan["frame"] = [command(p, i) for p, i in step_passes(steps[0])]
    plan["output"] = target["output"]
    plan["buffers"], plan["textures"], plan["bind_groups"] = buffers, textures, groups
    plan["fields"] = [{"name": "camera", "buffer": "camera", "struct": "Camera", "formula": "camera"}]
    plan["steps"] = []
    for step in steps:
        writes = []
        for (p0, _), (p, _) in zip(step_passes(steps[0]), step_passes(step)):
            for name, spec in p["bindings"].items():
                ref0 = p0["bindings"][name].get("buffer")
                if spec.get("buffer") and spec["buffer"] != ref0:
                    key = next(
                        k
                        for k in by_key
                        if k == p0["bindings"][name].get("own") or k.startswith(f"{ref0['offset']}:{ref0['size']}:")
                    )
                    writes.append({"buffer": by_key[key], "data": spec["buffer"]})
        plan["steps"].append({"time": None, "label": step["label"], "writes": writes})
    pipelines = {}
    for key, info in manifest["pipelines"].items():
        if key == "blit":  # the player copies the output into the canvas; no pipeline presents
            continue
        blend = info["blend"]
        targets = [{"format": FORMATS[t], "blend": blend} for t in info["targets"]]
        depth = {"write": {"format": "depth32float", "write": True, "compare": "less"}}
        depth["test"] = {"format": "depth32float", "write": False, "compare": "less-equal"}
        pipelines[key] = {
            "compute": None,
            "code": info["code"],
            "layout": info["layout"],
            "targets": targets,
            "depth": depth.get(info["depth"]),
        }
    plan["pipelines"] = pipelines
    pick_layers = []
    for i, layer in enumerate(steps[0]["layers"]):
        pk = layer["pick"]
        if pk is None:
            continue
        p = layer["passes"][pk["pass"]]
        pick_pass = dict(p, targets=["pick"], clear=True)
        cmd = command(pick_pass, None, "decal_pick", scissor="pixel")
        pick_layers.append(
            {"layer": i, "commands": [cmd], "texture": target["pick"]}
            | {k: pk[k] for k in ("index", "image", "center", "data")}
        )
    s = manifest["surface"]
    world = {k: s[k] for k in ("origin", "scale", "center", "radius")}
    pick = {
        "face": target["face"],
        "position": target["position"],
        "faces": s["faces"],
        "face_origin": s["face_origin"],
    }
    pick |= {"coords": s["coords"], "steps": [st["attributes"] for st in steps], "decals": pick_layers}
    return {
        "title": manifest["title"],
        "credits": manifest.get("credits"),
        "plan": plan,
        "data": manifest["data"],
        "view": {"camera": manifest["camera"], "world": world},
        "layers": manifest["layers"],
        "pick": pick,
        "stats": manifest["stats"],
    }


def camera_inputs(scene, world, width: int, height: int) -> dict:
    """The inputs of the plan's "camera" formula the page starts from: the home camera (the
    scene's, fitted to the page's shape as the renderer fits it) and the GPU world frame
    ``world`` = (origin, scale) with the scene's bounding sphere (the near/far policy)."""
    cam = scene.camera.for_aspect(width / height)
    origin, scale = world
    return {
        "camera": {
            "position": cam.position.tolist(),
            "target": cam.target.tolist(),
            "up": cam.up.tolist(),
            "fov": cam.fov,
        },
        "world": {
            "origin": [float(x) for x in origin],
            "scale": float(scale),
            "center": [float(x) for x in scene.extent.center],
            "radius": float(scene.extent.radius),
        },
    }


def page_html(manifest: dict, *, data: bytes | None, image: str | None, legend: str) -> str:
    """The page: the page manifest (the plan and the UI's data, see the module's docstring),
    the data (inlined when given), the fallback image and the module, from ``web/page.html``."""
    m = manifest if "plan" in manifest else bridge_page(manifest)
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
