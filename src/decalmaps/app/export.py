"""A shareable page: the scene drawn in the browser with WebGPU by the package's own WGSL.

The page is a replay, not a second renderer. Export writes a manifest with, for every pipeline
the frame uses, its composed WGSL (:func:`decalmaps.render.shaders.compose`: the generated
prelude of :mod:`decalmaps.render.layout` plus the ``.wgsl`` file) and its binding table; the
bytes of every buffer and texture, built by the same functions the renderer fills its buffers
from (``resources.surface_arrays``, ``colormap_arrays``, ``decal_arrays``, ``point_arrays``,
``passes.shade_record``, ``gpu.rgba8``); and the frame as the renderer's list of passes
(G-buffer, each visible layer's passes in order, shade). ``web/decalmaps.js`` replays that list
and computes only what changes per frame: the camera, the zoom law's radius factor and the
event fade, by the same formulas as ``scene/camera.py`` and ``scene/interaction.py``.

Decal layers of the ``sublayers`` method are drawn by the direct pass in descending sub-layer
order, the order in which ``direct`` reproduces the sub-layer image (docs/methods.md).

Small scenes become one HTML file (the data base64-inlined); above ``inline_limit`` bytes of
data, a folder with ``index.html`` and ``scene.bin`` (served over http, since browsers do not
fetch files from a page opened from disk). The image rendered here is inlined as the page's
fallback where a browser has no WebGPU.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np

from ..core.errors import DecalmapsError, NoGPUError
from ..core.output import atomic_write, check_output
from ..decals.param import ESTIMATORS
from ..render.layout import STRUCTS
from ..scene.interaction import whole_valued
from ..scene.layers import ColormapLayer, DecalLayer, PointLayer
from .page import WebPage, legend_html, page_html, png_data_url

__all__ = ["export_html", "build_page", "show_web", "INLINE_LIMIT"]

#: data above this many bytes makes a folder (index.html + scene.bin) instead of one file
INLINE_LIMIT = 24 * 2**20

#: WebGPU's default limits; the page asks for more only where the scene needs it
_DEFAULT_LIMITS = {
    "maxColorAttachmentBytesPerSample": 32,
    "maxStorageBufferBindingSize": 128 * 2**20,
    "maxBufferSize": 256 * 2**20,
    "maxTextureArrayLayers": 256,
}


def _word(struct: str, field: str, component: int) -> int:
    """The 32-bit word of ``field[component]`` in a record of ``struct`` (layout.STRUCTS)."""
    return STRUCTS[struct].fields[field][1] // 4 + component


# what the page rewrites per frame: the zoom factor in DecalParams.values.z (PointParams.values.x
# takes its inverse), and the event fade on the opacity of the Decal and Point records
_DECAL_ZOOM_WORD, _POINT_ZOOM_WORD = _word("DecalParams", "values", 2), _word("PointParams", "values", 0)
_DECAL_WORDS, _DECAL_OPACITY_WORD = STRUCTS["Decal"].itemsize // 4, _word("Decal", "tangent_opacity", 3)
_POINT_WORDS, _POINT_ALPHA_WORD = STRUCTS["Point"].itemsize // 4, _word("Point", "color", 3)


class _Blob:
    """The page's binary data: arrays appended once each (identical bytes are stored once, so
    the steps of a timeline share what they do not change), 16-byte aligned."""

    def __init__(self):
        self.parts: list[bytes] = []
        self.size = 0
        self._seen: dict[bytes, int] = {}

    def add(self, array, dtype: str = "u1") -> dict:
        from ..render.gpu import as_bytes

        data = as_bytes(array).tobytes()
        key = hashlib.blake2b(data, digest_size=16).digest()
        offset = self._seen.get(key)
        if offset is None:
            offset = self._seen[key] = self.size
            pad = (-len(data)) % 16
            self.parts.append(data + b"\0" * pad)
            self.size += len(data) + pad
        return {"offset": offset, "size": len(data), "dtype": dtype}

    def bytes(self) -> bytes:
        """The data gzip-compressed (the page inflates it with the browser's DecompressionStream):
        records and meshes shrink by half or more, which keeps more scenes in one file."""
        import gzip

        return gzip.compress(b"".join(self.parts), compresslevel=6, mtime=0)


def _camel(d):
    """A wgpu-py descriptor (snake_case keys, flag ints) in WebGPU's JavaScript spelling."""
    if isinstance(d, dict):
        return {k.split("_")[0] + "".join(w.title() for w in k.split("_")[1:]): _camel(v) for k, v in d.items()}
    return int(d) if isinstance(d, int) and not isinstance(d, bool) else d


def _pipeline(name: str) -> dict:
    """A pipeline of layout.PIPELINES as the page builds it: composed WGSL, bind group layout
    entries (the renderer's own, in WebGPU's spelling), targets, blending, depth."""
    from ..render import gpu
    from ..render.layout import PIPELINES
    from ..render.shaders import compose

    p = PIPELINES[name]
    return {
        "code": compose(name),
        "layout": [_camel(gpu.layout_entry(i, b.kind)) for i, b in enumerate(p.bindings)],
        "bindings": list(p.names()),
        "kinds": [b.kind for b in p.bindings],
        "targets": list(p.targets),
        "blend": _camel(gpu.PREMULTIPLIED_OVER) if p.blend else None,
        "depth": p.depth,
    }


def _fullscreen(pass_id, pipeline, target, bindings) -> dict:
    """A full-screen pass of the page's pass list (three vertices, no depth, target cleared)."""
    return {
        "id": pass_id,
        "pipeline": pipeline,
        "targets": [target],
        "clear": True,
        "depth": None,
        "vertices": 3,
        "instances": 1,
        "bindings": bindings,
    }


class _Builder:
    """Turns a scene (every step of its timeline) into the manifest and the blob."""

    def __init__(self, scene, width, height):
        from ..render.resources import surface_arrays

        self.scene, self.W, self.H = scene, width, height
        self.blob = _Blob()
        self.textures: list[dict] = []
        self._texture_keys: dict = {}
        self.pipelines: set[str] = {"gbuffer", "shade", "edge_aa", "blit"}
        self.max_storage = 0
        self.origin, self.scale, pos, nrm, faces = surface_arrays(scene.surface)
        self.positions = self.blob.add(pos, "f4")
        self.normals = self.blob.add(nrm, "f4")
        self.faces = self.blob.add(faces, "u4")
        self._track(pos, nrm, faces)

    def _track(self, *arrays):
        self.max_storage = max([self.max_storage] + [a.nbytes for a in arrays])

    def texture(self, decal_map) -> int:
        from ..render.gpu import rgba8

        levels = decal_map.mip_levels()
        refs = [self.blob.add(rgba8(lv)) for lv in levels]
        key = tuple(r["offset"] for r in refs)
        if key not in self._texture_keys:
            self._texture_keys[key] = len(self.textures)
            self.textures.append({"size": int(levels[0].shape[1]), "layers": int(levels[0].shape[0]), "levels": refs})
        return self._texture_keys[key]

    # ---------------------------------------------------------------- passes
    def frame_passes(self, scene, tag):
        from ..render.layout import record
        from ..render.passes import shade_record

        sp = record("SurfaceParams")
        sp["color"] = scene.surface_color
        gbuffer = {
            "id": f"{tag}:gbuffer",
            "pipeline": "gbuffer",
            "targets": ["position", "normal", "face", "albedo", "shading"],
            "clear": True,
            "depth": "write",
            "vertices": 3 * scene.surface.n_faces,
            "instances": 1,
            "bindings": {
                "u_camera": {"camera": True},
                "u_surface": {"buffer": self.blob.add(sp)},
                "sb_positions": {"buffer": self.positions},
                "sb_normals": {"buffer": self.normals},
                "sb_faces": {"buffer": self.faces},
            },
        }
        shade = _fullscreen(
            f"{tag}:shade",
            "shade",
            "lit",
            {
                "u_camera": {"camera": True},
                "u_shade": {"buffer": self.blob.add(shade_record(scene))},
                "t_albedo": {"target": "albedo"},
                "t_position": {"target": "position"},
                "t_shading": {"target": "shading"},
                "t_face": {"target": "face"},
            },
        )
        aa = record("EdgeParams")
        aa["flags"][0] = 1
        edge = _fullscreen(
            f"{tag}:edge_aa",
            "edge_aa",
            "output",
            {
                "u_camera": {"camera": True},
                "u_aa": {"buffer": self.blob.add(aa)},
                "t_lit": {"target": "lit"},
                "t_position": {"target": "position"},
                "t_normal": {"target": "normal"},
                "t_face": {"target": "face"},
            },
        )
        return gbuffer, shade, edge

    def colormap(self, layer, surface, tag):
        from ..render.resources import colormap_arrays

        u, values, lut = colormap_arrays(layer.describe(surface))
        self._track(values, lut)
        self.pipelines.add("colormap")
        return [
            {
                "id": f"{tag}:cmap",
                "pipeline": "colormap",
                "targets": ["albedo"],
                "clear": False,
                "depth": None,
                "vertices": 3,
                "instances": 1,
                "bindings": {
                    "u_cmap": {"buffer": self.blob.add(u)},
                    "t_face": {"target": "face"},
                    "sb_faces": {"buffer": self.faces},
                    "sb_values": {"buffer": self.blob.add(values, "f4")},
                    "sb_lut": {"buffer": self.blob.add(lut, "f4")},
                },
            }
        ], None

    def points(self, layer, surface, tag):
        from ..render.resources import point_arrays

        desc = layer.describe(surface)
        params, data = point_arrays(desc, self.origin, self.scale)
        self._track(data)
        self.pipelines.add("points")
        p = {
            "id": f"{tag}:points",
            "pipeline": "points",
            "targets": ["albedo"],
            "clear": False,
            "depth": "test",
            "vertices": 6,
            "instances": len(data),
            "bindings": {
                "u_camera": {"camera": True},
                "u_points": {"buffer": self.blob.add(params), "own": f"{tag}:u"},
                "sb_points": {"buffer": self.blob.add(data, "f4"), "own": f"{tag}:records"},
            },
        }
        if layer.zoom is not None:
            p["zoom"] = {"law": _law(layer.zoom), "binding": "u_points", "index": _POINT_ZOOM_WORD, "invert": True}
        if desc.times is not None:
            p["fade"] = self._fade(desc.times, layer, "sb_points", _POINT_WORDS, _POINT_ALPHA_WORD)
        return [p], None

    def _fade(self, times, layer, binding, stride, column):
        return {
            "times": self.blob.add(np.asarray(times, np.float64), "f8"),
            "window": float(layer.window),
            "time": None if layer.time is None else float(layer.time),
            "binding": binding,
            "stride": stride,
            "column": column,
        }

    def _decal_pass(self, layer, desc, ds, tag, part, times):
        from ..render.resources import decal_arrays

        params, data, field = decal_arrays(desc, ds, self.origin, self.scale)
        # the per-frame state passes.update_decal_params writes (the zoom factor, below, per frame)
        params["flags"][0] = ESTIMATORS.index(layer.estimator)
        params["values"][0], params["values"][3] = layer.b, layer.quad_offset
        self._track(data, field)
        bindings = {
            "u_camera": {"camera": True},
            "u_layer": {"buffer": self.blob.add(params), "own": f"{tag}:{part}:u"},
            "sb_decals": {"buffer": self.blob.add(data, "f4"), "own": f"{tag}:{part}:records"},
            "t_position": {"target": "position"},
            "t_normal": {"target": "normal"},
            "t_face": {"target": "face"},
            "sb_faces": {"buffer": self.faces},
            "sb_field": {"buffer": self.blob.add(field, "f4")},
            "t_decals": {"texture": self.texture(desc.decal_map)},
            "smp_decals": {"sampler": True},
        }
        p = {
            "id": f"{tag}:{part}",
            "pipeline": "decal_direct",
            "targets": ["albedo"],
            "clear": False,
            "depth": "test",
            "vertices": 6,
            "instances": len(ds),
            "bindings": bindings,
        }
        if layer.zoom is not None:
            p["zoom"] = {"law": _law(layer.zoom), "binding": "u_layer", "index": _DECAL_ZOOM_WORD, "invert": False}
        if times is not None:
            p["fade"] = self._fade(times, layer, "sb_decals", _DECAL_WORDS, _DECAL_OPACITY_WORD)
        return p

    def decals(self, layer, surface, tag):
        desc = layer.describe(surface)
        ds = desc.decals
        perm = None
        if desc.method == "sublayers":
            # drawn by the direct pass with sub-layer 0 last, on top, as the mapping pass shows
            # it; a debug view keeps the renderer's buffer order (sub-layers ascending), in which
            # its opaque decals overwrite each other
            perm = np.argsort(desc.sublayer if layer.debug else -desc.sublayer, kind="stable")
            ds = ds.take(perm)
        times = desc.decals.data.get("_time") if layer.times is not None else None
        if times is not None and perm is not None:
            times = times[perm]
        passes = []
        if layer.debug is None and layer.halo is not None:
            halo = layer.halo_description(surface)
            hds = halo.decals if perm is None else halo.decals.take(perm)
            passes.append(self._decal_pass(layer, halo, hds, tag, "halo", times))
        main = self._decal_pass(layer, desc, ds, tag, "main", times)
        if layer.debug is not None:
            view = layer.debug_view(surface)
            from ..render.layout import record

            u = record("ViewParams")
            u["flags"] = [view.mode, len(view.lut), 0, 0]
            labels = view.labels if perm is None else view.labels[perm]
            main["pipeline"] = "decal_view"
            main["bindings"] |= {
                "u_view": {"buffer": self.blob.add(u)},
                "sb_lut": {"buffer": self.blob.add(np.asarray(view.lut, np.float32), "f4")},
                "sb_labels": {"buffer": self.blob.add(np.asarray(labels, np.float32), "f4")},
            }
        elif layer.normal_map:
            main["pipeline"], main["targets"] = "decal_normal", ["shading"]
        elif layer.method == "quads":
            main["pipeline"] = "decal_quads"
        passes.append(main)
        for p in passes:
            self.pipelines.add(p["pipeline"])
        self.pipelines.add("decal_pick")
        pick = {
            "pass": len(passes) - 1,
            "index": None if perm is None else self.blob.add(perm.astype(np.uint32), "u4"),
            "image": self.blob.add(desc.decals.decal_index.astype(np.uint32), "u4"),
            "center": self.blob.add(np.asarray(desc.decals.center, np.float32), "f4"),
            "data": {},
        }
        for name, values in desc.decals.data.items():
            v = np.asarray(values, np.float32)  # for the tooltip: float32 holds what it prints
            pick["data"][name] = self.blob.add(v, "f4") | {"dims": 1 if v.ndim == 1 else int(v.shape[1])}
        return passes, pick

    # ---------------------------------------------------------------- steps
    def step(self, scene, k, label):
        gbuffer, shade, edge = self.frame_passes(scene, f"s{k}")
        surface = scene.surface
        layers = []
        for i, layer in enumerate(scene.layers):
            tag = f"s{k}:l{i}"
            if isinstance(layer, ColormapLayer):
                passes, pick = self.colormap(layer, surface, tag)
            elif isinstance(layer, DecalLayer):
                passes, pick = self.decals(layer, surface, tag)
            elif isinstance(layer, PointLayer):
                passes, pick = self.points(layer, surface, tag)
            else:  # pragma: no cover - Scene accepts only these
                raise DecalmapsError(f"layer {i}: {type(layer).__name__} cannot be exported")
            layers.append({"index": i, "passes": passes, "pick": pick})
        attributes = []
        for name in surface.attributes:
            att = surface[name]
            v = np.asarray(att.values, np.float32)
            attributes.append(
                {
                    "name": name,
                    "association": att.association,
                    "kind": att.kind,
                    "dims": 1 if v.ndim == 1 else int(v.shape[1]),
                    "values": self.blob.add(v, "f4"),
                    # for the tooltip (scene/interaction.format_pick): printed as integers, names
                    "whole": whole_valued(att),
                    "categories": [str(c) for c in att.categories],
                }
            )
        return {
            "label": label,
            "gbuffer": gbuffer,
            "shade": shade,
            "edge": edge,
            "layers": layers,
            "attributes": attributes,
        }

    def manifest(self, title: str) -> dict:
        from ..render.context import GBUFFER_BYTES
        from ..render.resources import FORMATS

        scene = self.scene
        if scene.timeline is not None:
            steps = [self.step(scene.at_step(k), k, scene.timeline.labels[k]) for k in range(scene.n_steps)]
        else:
            steps = [self.step(scene, 0, "")]
        events = [np.asarray(layer.times) for layer in scene.layers if getattr(layer, "times", None) is not None]
        cam = scene.camera.for_aspect(self.W / self.H)  # the page's shape, as the renderer's frame
        n_decals = sum(
            p["instances"] for layer in steps[0]["layers"] for p in layer["passes"][-1:] if p["pipeline"] != "colormap"
        )
        limits = dict(_DEFAULT_LIMITS)
        limits["maxColorAttachmentBytesPerSample"] = max(limits["maxColorAttachmentBytesPerSample"], GBUFFER_BYTES)
        limits["maxStorageBufferBindingSize"] = max(limits["maxStorageBufferBindingSize"], self.max_storage)
        limits["maxBufferSize"] = max(limits["maxBufferSize"], self.max_storage)
        limits["maxTextureArrayLayers"] = max([limits["maxTextureArrayLayers"]] + [t["layers"] for t in self.textures])
        face_origin = self.blob.add(np.asarray(scene.surface.face_origin, np.int32), "i4")
        return {
            "version": 1,
            "title": title,
            "width": self.W,
            "height": self.H,
            "formats": FORMATS,
            "target_names": ["position", "normal", "face", "albedo", "shading", "depth", "lit", "output", "pick"],
            "limits": limits,
            "pipelines": {name: _pipeline(name) for name in sorted(self.pipelines)},
            "surface": {
                "origin": [float(x) for x in self.origin],
                "scale": float(self.scale),
                "center": [float(x) for x in scene.surface.center],
                "radius": float(scene.surface.radius),
                "faces": self.faces,
                "face_origin": face_origin,
                # world -> the data's own coordinates, for the tooltip (core/coords.DataCoords)
                "coords": {
                    "matrix": scene.surface.data_coords.matrix.tolist(),
                    "axes": list(scene.surface.data_coords.axes),
                    "units": scene.surface.data_coords.units,
                },
            },
            "camera": {
                "position": cam.position.tolist(),
                "target": cam.target.tolist(),
                "up": cam.up.tolist(),
                "fov": cam.fov,
            },
            "layers": [
                {"label": _layer_label(layer, scene.surface), "visible": bool(layer.visible)} for layer in scene.layers
            ],
            "textures": self.textures,
            "steps": steps,
            "events": None
            if not events
            else [float(min(t.min() for t in events)), float(max(t.max() for t in events))],
            "stats": {"decals": int(n_decals), "faces": int(scene.surface.n_faces)},
        }


def _law(zoom) -> dict:
    return {"exponent": zoom.exponent, "min_scale": zoom.min_scale, "max_scale": zoom.max_scale}


def _layer_label(layer, surface) -> str:
    """What the page's layer list says of a layer: its kind and what data drive it."""
    if isinstance(layer, ColormapLayer):
        return f"colour map: {layer.scalars}"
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


def _static_image(scene, width, height) -> str | None:
    """The scene rendered here, as a data URL (None where this machine has no GPU either)."""
    try:
        from ..render import Renderer

        r = Renderer(width=width, height=height)
        try:
            return png_data_url(r.render(scene))
        finally:
            r.release()
    except NoGPUError:
        return None


def build_page(scene, *, width=1280, height=1024, title="decalmaps", image=True):
    """(manifest, data bytes, page fallback image data URL, legend HTML) of a scene."""
    for name, v in (("width", width), ("height", height)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
            raise DecalmapsError(f"{name} must be a positive integer, got {v!r}")
    # the page replays one surface's passes; refuse what it would silently leave out
    for what, present in (("several surfaces (parts)", scene.parts), ("lenses", scene.lenses)):
        if present:
            raise DecalmapsError(f"a scene with {what} cannot be exported to a page yet (docs/export.md)")
    b = _Builder(scene, int(width), int(height))
    manifest = b.manifest(title)
    data = b.blob.bytes()
    return manifest, data, _static_image(scene, int(width), int(height)) if image else None, legend_html(scene)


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
        scene, width=width, height=height, title=title or (p.stem if p.suffix else p.name), image=image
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
