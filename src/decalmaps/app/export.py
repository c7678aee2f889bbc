"""A shareable page: the scene drawn in the browser with WebGPU by the package's own plan.

Export does not describe passes: it renders the scene once with a *portable* renderer (no CPU
decision that holds only for the exported camera) and serialises the frame plan that render
recorded (:mod:`decalmaps.render.plan`, docs/frame-plan.md): every buffer, texture, sampler,
pipeline and bind group the frame used, with their bytes in one gzip blob, the commands in
order, and the ``camera`` field the page rewrites when it orbits. A timeline's steps are
recorded the same way; a step whose commands pair with the first step's becomes writes into the
first step's buffers (the blob stores identical bytes once), any other carries its own frame.
``web/decalmaps.js`` is a generic player of plans plus its UI, which reads the rest of the page
manifest (docs/frame-plan.md: the home camera, layer labels, the tooltip's data and one recorded
picking pass per decal layer).

Small scenes become one HTML file (the data base64-inlined); above ``inline_limit`` bytes of
data, a folder with ``index.html`` and ``scene.bin`` (served over http, since browsers do not
fetch files from a page opened from disk). The image rendered here is inlined as the page's
fallback where a browser has no WebGPU.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..core.errors import DecalmapsError, NoGPUError
from ..core.output import atomic_write, check_output
from ..scene.interaction import whole_valued
from ..scene.layers import ColormapLayer, DecalLayer, PointLayer
from .page import WebPage, legend_html, page_html, png_data_url

__all__ = ["export_html", "build_page", "record_plan", "show_web", "INLINE_LIMIT"]

#: data above this many bytes makes a folder (index.html + scene.bin) instead of one file
INLINE_LIMIT = 24 * 2**20

#: WebGPU's default limits; the page asks for more only where the scene needs it
_DEFAULT_LIMITS = {
    "maxColorAttachmentBytesPerSample": 32,
    "maxStorageBufferBindingSize": 128 * 2**20,
    "maxBufferSize": 256 * 2**20,
    "maxTextureArrayLayers": 256,
    "maxTextureDimension2D": 8192,
}


def _limits(tables) -> dict:
    """The WebGPU limits a plan's tables need, where they exceed the defaults."""
    from ..render.context import GBUFFER_BYTES

    limits = dict(_DEFAULT_LIMITS)
    limits["maxColorAttachmentBytesPerSample"] = max(limits["maxColorAttachmentBytesPerSample"], GBUFFER_BYTES)
    biggest = max([b["size"] for b in tables["buffers"]] + [0])
    limits["maxStorageBufferBindingSize"] = max(limits["maxStorageBufferBindingSize"], biggest)
    limits["maxBufferSize"] = max(limits["maxBufferSize"], biggest)
    layers = [t["size"][2] for t in tables["textures"]]
    limits["maxTextureArrayLayers"] = max([limits["maxTextureArrayLayers"]] + layers)
    side = [max(t["size"][:2]) for t in tables["textures"]]
    limits["maxTextureDimension2D"] = max([limits["maxTextureDimension2D"]] + side)
    return limits


def _attributes(surface, blob) -> list:
    """The surface's attributes as the page's tooltip reads them."""
    out = []
    for name in surface.attributes:
        att = surface[name]
        v = np.asarray(att.values, np.float32)
        out.append(
            {
                "name": name,
                "association": att.association,
                "kind": att.kind,
                "dims": 1 if v.ndim == 1 else int(v.shape[1]),
                "values": blob.add(v, "f4"),
                # for the tooltip (scene/interaction.format_pick): printed as integers, names
                "whole": whole_valued(att),
                "categories": [str(c) for c in att.categories],
            }
        )
    return out


def _pick(r, ser, scene, pick_view) -> list:
    """What the page's picking needs of each visible decal layer: a recorded pass that draws
    its decals' ids (``decal_pick``) into ``pick_view`` (the player clips it to the pixel
    asked), their order in the buffer, and their data for the tooltip."""
    from ..render import gpu
    from ..render.plan import Recorder

    out = []
    for i, layer in enumerate(scene.layers):
        if not isinstance(layer, DecalLayer) or not layer.visible:
            continue
        desc, res = r.layer_resources(layer, scene.surface)
        rec = Recorder()
        depth = {"view": r.targets.views["depth"], "depth_read_only": True}
        rp = rec.begin_render_pass(color_attachments=[gpu.attachment(pick_view)], depth_stencil_attachment=depth)
        pipeline, group = res.pick_pass(r)
        rp.set_pipeline(pipeline)
        rp.set_bind_group(0, group)
        rp.draw(6, res.n)
        commands, _ = ser.frame(rec.finish())
        for d in commands[0]["draws"]:
            d["scissor"] = "pixel"
        ds = desc.decals
        perm = np.argsort(desc.sublayer, kind="stable") if desc.method == "sublayers" else None
        blob = ser.blob
        pick = {
            "layer": i,
            "commands": commands,
            "texture": ser.view(pick_view),
            "index": None if perm is None else blob.add(perm.astype(np.uint32), "u4"),
            "image": blob.add(ds.decal_index.astype(np.uint32), "u4"),
            "center": blob.add(np.asarray(ds.center, np.float32), "f4"),
            "data": {},
        }
        for name, values in ds.data.items():
            v = np.asarray(values, np.float32)  # for the tooltip: float32 holds what it prints
            pick["data"][name] = blob.add(v, "f4") | {"dims": 1 if v.ndim == 1 else int(v.shape[1])}
        out.append(pick)
    return out


def _structs(names) -> dict:
    """The layouts of the structs fields write (offsets and WGSL types, render/layout.py)."""
    from ..render.layout import LAYOUTS

    return {
        name: {
            "size": int(LAYOUTS[name].dtype.itemsize),
            "fields": {
                f: {"offset": int(LAYOUTS[name].dtype.fields[f][1]), "type": t} for f, t in LAYOUTS[name].fields
            },
        }
        for name in names
    }


def _clocks(r, ser, scene) -> list:
    """The ``clock`` fields: the Events record in the params of each layer with events."""
    from ..render.layout import STRUCTS

    fields = []
    for i, layer in enumerate(scene.layers):
        if getattr(layer, "times", None) is None or not layer.visible:
            continue
        parts = [r.layer_resources(layer, scene.surface)[1]]
        if isinstance(layer, DecalLayer) and layer.halo is not None and layer.debug is None:
            parts.append(r.layer_resources(layer, scene.surface, part="halo")[1])
        struct = "DecalParams" if isinstance(layer, DecalLayer) else "PointParams"
        for res in parts:
            value = {"time": layer.time, "window": float(layer.window), "origin": float(res.time_origin)}
            fields.append(
                {
                    "name": "clock",
                    "layer": i,
                    "buffer": ser.buffer(res.uniform),
                    "offset": int(STRUCTS[struct].fields["events"][1]),
                    "struct": "Events",
                    "formula": "clock",
                    "value": value,
                    "range": [float(np.min(layer.times)), float(np.max(layer.times))],
                }
            )
    return fields


def record_plan(scene, *, width=1280, height=1024, ssaa=1, edge_aa=True):
    """(page manifest with its ``plan``, blob bytes, the first step's image) of ``scene``:
    docs/frame-plan.md."""
    from ..render import Renderer, gpu

    with gpu.keeping():  # the renderer's buffers and textures keep their bytes for the blob
        return _record(scene, Renderer(width=width, height=height, ssaa=ssaa, edge_aa=edge_aa))


def _record(scene, r):
    import wgpu

    from ..render import gpu
    from ..render.plan import Serialiser
    from ..render.resources import FORMATS

    width, height, ssaa = r.width, r.height, r.ssaa
    try:
        r.portable = True
        ser = Serialiser(FORMATS)
        n_steps = scene.n_steps if scene.timeline is not None else 1
        frames, attributes = {}, {}
        # the first step last: the renderer then holds its resources, which the camera and
        # clock fields and the picking passes name (the plan's own frame is the first step's)
        for k in [*range(1, n_steps), 0]:
            view = scene.at_step(k) if scene.timeline is not None else scene
            image = r.render(view)
            frames[k] = ser.frame(r.plan)
            attributes[k] = _attributes(view.surface, ser.blob)
        first, output, camera = view, ser.texture(r.plan.output), dict(r.camera_value)
        frames = [frames[k] for k in range(n_steps)]
        attributes = [attributes[k] for k in range(n_steps)]
        fields = [
            {
                "name": "camera",
                "buffer": ser.ids[r.camera_buffer],
                "offset": 0,
                "struct": "Camera",
                "formula": "camera",
                "value": camera,
            },
            *_clocks(r, ser, first),
        ]
        size = (r.targets.width, r.targets.height, 1)
        usage = gpu.TEX_TARGET | wgpu.TextureUsage.COPY_SRC
        pick_view = gpu.view(gpu.texture(r.device, size=size, format=FORMATS["pick"], usage=usage))
        decal_picks = _pick(r, ser, first, pick_view)
        targets = {name: ser.texture(r.targets.textures[name]) for name in ("face", "position")}
        sres = r._surface
        world = (sres.origin, sres.scale)
    finally:
        r.release()
    steps = ser.steps(frames, scene.timeline.labels if scene.timeline is not None else [""])
    base = frames[0][0]
    kept = ser.reachable([base, [s["frame"] for s in steps], fields, output, decal_picks, targets])
    plan = {
        "version": 1,
        "size": [int(width), int(height)],
        "ssaa": int(ssaa),
        "limits": _limits(kept),
        "structs": _structs(["Camera", "Events"]),
        **kept,
        "frame": base,
        "output": output,
        "fields": fields,
        "steps": steps,
    }
    return _page(scene, plan, width, height, world, attributes, decal_picks, targets, ser.blob), ser.blob.bytes(), image


def _page(scene, plan, width, height, world, attributes, decal_picks, targets, blob) -> dict:
    """The page manifest: the plan, and what the page's UI reads beside it (app/page.py)."""
    cam = scene.camera.for_aspect(width / height)  # the page's shape, as the renderer's frame
    events = [np.asarray(layer.times) for layer in scene.layers if getattr(layer, "times", None) is not None]
    n_decals = sum(len(layer.describe(scene.surface).decals) for layer in scene.layers if isinstance(layer, DecalLayer))
    surface = scene.surface
    origin, scale = world
    return {
        "title": "decalmaps",
        "credits": None,
        "plan": plan,
        "view": {
            "camera": {
                "position": cam.position.tolist(),
                "target": cam.target.tolist(),
                "up": cam.up.tolist(),
                "fov": cam.fov,
            },
            # the GPU's world = (scene coordinates - origin) / scale; the camera field is in it
            "world": {
                "origin": [float(x) for x in origin],
                "scale": float(scale),
                "center": [float(x) for x in scene.extent.center],
                "radius": float(scene.extent.radius),
            },
        },
        "layers": [{"label": _layer_label(layer, surface), "visible": bool(layer.visible)} for layer in scene.layers],
        "pick": {
            **targets,
            "faces": blob.add(surface.faces.astype(np.uint32).ravel(), "u4"),
            "face_origin": blob.add(np.asarray(surface.face_origin, np.int32), "i4"),
            # world -> the data's own coordinates, for the tooltip (core/coords.DataCoords)
            "coords": {
                "matrix": surface.data_coords.matrix.tolist(),
                "axes": list(surface.data_coords.axes),
                "units": surface.data_coords.units,
            },
            "steps": attributes,
            "decals": decal_picks,
        },
        "stats": {"decals": int(n_decals), "faces": int(surface.n_faces)},
        # what the page of app/page.py before the plan player reads (its time slider)
        "width": int(width),
        "height": int(height),
        "steps": plan["steps"],
        "events": None if not events else [float(min(t.min() for t in events)), float(max(t.max() for t in events))],
    }


def _layer_label(layer, surface) -> str:
    """What the page's layer list says of a layer: its kind and what data drive it."""
    if isinstance(layer, ColormapLayer):
        return f"colour map: {layer.scalars}"
    if not isinstance(layer, (PointLayer, DecalLayer)):  # labels, an image: what they say of themselves
        return repr(layer)
    n = len(layer.describe(surface).sizes if isinstance(layer, PointLayer) else layer.describe(surface).decals)
    if isinstance(layer, PointLayer):
        return f"{n:,} points"
    words = [f"{n:,} {'normal-map ' if layer.normal_map else ''}decals"]
    if layer.image_names():
        words.append(f"{layer.decal_map.n_images} images by {' and '.join(layer.image_names())}")
    for key, what in (("orient", "along"), ("scale", "sized by"), ("opacity", "faded by"), ("tint", "tinted by")):
        value = getattr(layer, key)
        if isinstance(value, str) and value != "random" and (key != "tint" or layer.tint_cmap is not None):
            words.append(f"{what} {value}")
    if layer.debug:
        words.append(f"{layer.debug} view")
    return ", ".join(words)


def build_page(scene, *, width=1280, height=1024, title="decalmaps", image=True, ssaa=1, edge_aa=True):
    """(page manifest, data bytes, page fallback image data URL, legend HTML) of a scene."""
    for name, v in (("width", width), ("height", height)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
            raise DecalmapsError(f"{name} must be a positive integer, got {v!r}")
    try:
        doc, data, img = record_plan(scene, width=int(width), height=int(height), ssaa=ssaa, edge_aa=edge_aa)
    except NoGPUError as exc:
        raise NoGPUError(f"export records the frame with the renderer, which needs a GPU: {exc}") from None
    doc["title"] = title
    return doc, data, png_data_url(img) if image else None, legend_html(scene)


def export_html(
    scene,
    path,
    *,
    width: int = 1280,
    height: int = 1024,
    form: str = "auto",
    title: str | None = None,
    image: bool = True,
    inline_limit: int = INLINE_LIMIT,
    credits: str | None = None,
    ssaa: int = 1,
    edge_aa: bool = True,
) -> str:
    """Write ``scene`` as a web page that draws it with WebGPU; returns the HTML file written.

    Parameters
    ----------
    path : str or Path
        ``scene.html`` for one file; for the folder form (``form="folder"``, or ``"auto"``
        when the data exceed ``inline_limit`` bytes), the folder ``scene/`` (the path without
        ``.html``) gets ``index.html`` and ``scene.bin``.
    width, height : int
        The frame's size in pixels (the page draws at this size).
    form : {"auto", "single", "folder"}
    image : bool
        Render the scene here and inline the PNG, shown where a browser has no WebGPU.
    credits : str, optional
        The data's credits, shown under the title.
    ssaa, edge_aa
        As :class:`~decalmaps.render.Renderer`'s: the page draws at ``ssaa`` times the size
        and its plan's last pass averages down.

    Examples
    --------
    >>> from decalmaps import ColormapLayer, Scene, shapes
    >>> surf = shapes.icosphere(subdivisions=2)
    >>> scene = Scene(surf.with_data(point_data={"z": surf.vertices[:, 2]}), layers=[ColormapLayer("z")])
    >>> page = export_html(scene, getfixture("tmp_path") / "sphere.html", width=64, height=48)
    >>> Path(page).read_text().startswith("<!doctype html>")
    True
    """
    if form not in ("auto", "single", "folder"):
        raise DecalmapsError(f"form must be 'auto', 'single' or 'folder', got {form!r}")
    p = Path(path)
    if p.suffix and p.suffix.lower() != ".html":
        raise DecalmapsError(f"the page is written as NAME.html (or into a folder NAME/), got {str(p)!r}")
    check_output(p if p.suffix else p / "index.html", what="output page")
    manifest, data, png, legend = build_page(
        scene,
        width=width,
        height=height,
        title=title or (p.stem if p.suffix else p.name),
        image=image,
        ssaa=ssaa,
        edge_aa=edge_aa,
    )
    manifest["credits"] = credits
    folder = form == "folder" or p.suffix.lower() != ".html" or (form == "auto" and len(data) > inline_limit)
    if not folder:
        manifest["data"] = {"inline": True}
        with atomic_write(p, "w") as fh:
            fh.write(page_html(manifest, data=data, image=png, legend=legend))
        return str(p)
    out = p.with_suffix("") if p.suffix.lower() == ".html" else p
    check_output(out, folder=True, what="output folder")
    manifest["data"] = {"inline": False, "url": "scene.bin"}
    with atomic_write(out / "scene.bin") as fh:
        fh.write(data)
    with atomic_write(out / "index.html", "w") as fh:
        fh.write(page_html(manifest, data=None, image=png, legend=legend))
    return str(out / "index.html")


def show_web(scene, *, size=(960, 768), height=None, **kwargs) -> WebPage:
    """``scene.show(backend="web")``: the exported page as a notebook output (let it be the
    cell's last value)."""
    w, h = size
    manifest, data, png, legend = build_page(scene, width=w, height=h, title="decalmaps", **kwargs)
    manifest["data"] = {"inline": True}
    return WebPage(page_html(manifest, data=data, image=png, legend=legend), height or h + 120)
