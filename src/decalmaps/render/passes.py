"""The passes of a frame, one function each, and the registry that maps a layer kind to the
function that draws it (instead of an isinstance chain in the frame loop).

Every pass function takes the renderer, the command encoder, and what it draws; none of them
creates resources (``resources.py`` does) or computes data mappings (``scene/layers`` do).
"""

from __future__ import annotations

import numpy as np

from ..scene.layers import ColormapLayer, DecalLayer, ImageLayer, LabelLayer, MultiscaleDecalLayer, PointLayer
from . import gpu
from .draw import begin_pass, draw, encode_direct, frame_fields, update_decal_params, write_params
from .exact_pass import encode_exact, prepare_exact
from .image_pass import ImageResources, encode_image
from .label_pass import LabelResources, encode_labels
from .layout import record
from .multiscale_pass import MultiscaleResources, encode_multiscale
from .tiled_pass import encode_tiled, overdraw

__all__ = ["encode_gbuffer", "encode_shade", "LAYER_PASSES", "direct_form", "draw"]


def encode_gbuffer(r, enc, sres, *, load_depth: bool = False, front: bool = False) -> None:
    """The surface into the G-buffer. Several parts: first each part's depth (``load_depth``
    after the first), then each part with ``front``, which keeps the depth and draws only where
    the part's depth equals it, i.e. where the part is in front of every other."""
    v = r.targets.views
    depth = {"view": v["depth"], "depth_clear_value": 1.0, "depth_load_op": "clear", "depth_store_op": "store"}
    if load_depth or front:
        depth["depth_load_op"] = "load"
    rp = enc.begin_render_pass(
        color_attachments=[gpu.attachment(v[k]) for k in ("position", "normal", "face", "albedo", "shading")],
        depth_stencil_attachment=depth,
    )
    dense = "_dense" if is_dense(r, sres) else ""
    draw(rp, r.pipeline(f"gbuffer{dense}_front" if front else f"gbuffer{dense}"), sres.bind_group, 3 * sres.n_faces)


def is_dense(r, sres) -> bool:
    """Whether the surface's vertex invocations (3 per triangle) outnumber the frame's pixels:
    its G-buffer then finds each triangle's plane per fragment, not per vertex (the same
    arithmetic either way; docs/performance.md, "Where a 10 M-triangle frame goes")."""
    return 3 * sres.n_faces > r.targets.width * r.targets.height


def encode_shade(r, enc, *, over: bool = False, view=None) -> None:
    """Light the albedo into the output; ``over`` keeps the output where no surface is drawn
    (later parts). Into another ``view`` (a lens's): cleared transparent, then the surface only."""
    load = over and view is None
    rp = enc.begin_render_pass(color_attachments=[gpu.attachment(view or r.targets.views["output"], load=load)])
    draw(rp, r.pipeline("shade"), r.shade_over_bind_group if over or view is not None else r.shade_bind_group, 3)


def screen_rect(r, sres, camera_record) -> tuple[int, int, int, int] | None:
    """The pixel rectangle (x, y, w, h) of the frame that a surface's bounding box covers (with a
    margin of two pixels), or None where it covers none."""
    if sres.bbox is None:
        v = sres.surface.vertices
        sres.bbox = sres.to_gpu(np.array([v.min(axis=0), v.max(axis=0)]))
    lo, hi = sres.bbox
    corners = np.array([[x, y, z, 1.0] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    clip = corners @ camera_record["view_proj"]  # the record holds the transpose
    w, h = r.targets.width, r.targets.height
    if np.any(clip[:, 3] <= 1e-9):
        return 0, 0, w, h  # the box reaches behind the eye
    ndc = clip[:, :2] / clip[:, 3:]
    x0, x1 = (np.array([ndc[:, 0].min(), ndc[:, 0].max()]) + 1) * 0.5 * w
    y0, y1 = (1 - np.array([ndc[:, 1].max(), ndc[:, 1].min()])) * 0.5 * h
    x0, y0 = max(int(np.floor(x0)) - 2, 0), max(int(np.floor(y0)) - 2, 0)
    x1, y1 = min(int(np.ceil(x1)) + 2, w), min(int(np.ceil(y1)) + 2, h)
    return (x0, y0, x1 - x0, y1 - y0) if x1 > x0 and y1 > y0 else None


#: how far from a pixel the edge AA reads (wgsl/edge_aa.wgsl: 12 along the edge, 1 across)
EDGE_REACH = 13


def encode_edge_aa(r, enc, rect) -> None:
    """Anti-alias the frame's geometric edges (``Renderer.edge_aa``) inside ``rect`` (the main
    surface's screen rectangle, where its G-buffer can have edges).

    The output, as every part left it, is copied into ``lit`` there (and as far around as the
    blend reads, :data:`EDGE_REACH`). Two passes then narrow a depth mask (``aa_mask``) to the
    edge pixels: those with contrast to a neighbour (edge_mark.wgsl: 5 texels of every pixel),
    then those of them on a geometric edge of the G-buffer (edge_geometry.wgsl); the last pass
    reads the copy and writes the smoothed pixels into the output where the mask holds
    (edge_aa.wgsl). Lavapipe predicates branches, so one shader would pay for all its tests in
    every pixel; the depth test before a shader skips whole blocks of pixels instead
    (benchmarks/edge_aa_pass.py, docs/performance.md)."""
    if not r.edge_aa or rect is None:
        return
    t, v = r.targets.textures, r.targets.views
    # the blend reads up to EDGE_REACH pixels beyond the pixel it smooths: the copy covers them
    x0, y0 = max(rect[0] - EDGE_REACH, 0), max(rect[1] - EDGE_REACH, 0)
    x1 = min(rect[0] + rect[2] + EDGE_REACH, r.targets.width)
    y1 = min(rect[1] + rect[3] + EDGE_REACH, r.targets.height)
    enc.copy_texture_to_texture(
        {"texture": t["output"], "origin": (x0, y0, 0)},
        {"texture": t["lit"], "origin": (x0, y0, 0)},
        (x1 - x0, y1 - y0, 1),
    )
    mask = {"view": v["aa_mask"], "depth_clear_value": 1.0, "depth_load_op": "clear", "depth_store_op": "store"}
    rp = enc.begin_render_pass(color_attachments=[], depth_stencil_attachment=mask)
    rp.set_scissor_rect(*rect)
    for name in ("edge_mark", "edge_geometry"):
        rp.set_pipeline(r.pipeline(name))
        rp.set_bind_group(0, r.edge_bind_group)
        rp.draw(3)
    rp.end()
    rp = enc.begin_render_pass(
        color_attachments=[gpu.attachment(v["output"], load=True)],
        depth_stencil_attachment={"view": v["aa_mask"], "depth_read_only": True},
    )
    rp.set_scissor_rect(*rect)
    draw(rp, r.pipeline("edge_aa"), r.edge_bind_group, 3)


def _encode_colormap(r, enc, layer, desc, res, cam, scene) -> None:
    draw(begin_pass(r, enc, "albedo"), r.pipeline("colormap"), res.bind_group, 3)


def _encode_points(r, enc, layer, desc, res, cam, scene) -> None:
    params = res.params.copy()
    params["size_scale"] = r.ssaa  # sizes in output pixels
    frame_fields(r, layer, res, cam, scene, params)
    write_params(r, res, params)
    draw(begin_pass(r, enc, "albedo", depth=True), r.pipeline("points"), res.bind_group, 6, res.n)


def _encode_debug_view(r, enc, layer, desc, res, scene) -> None:
    view = layer.debug_view(scene.surface)
    group = res.view_groups.get(view.name)
    if group is None or group[0] is not view:
        labels = view.labels
        if res.sublayers is not None:  # that buffer holds the decals grouped by sub-layer
            labels = labels[np.argsort(desc.sublayer, kind="stable")]
        u = record("ViewParams")
        u["mode"], u["lut_size"] = view.mode, len(view.lut)
        bufs = (gpu.uniform(r.device, u), gpu.storage(r.device, view.lut), gpu.storage(r.device, labels.astype("f4")))
        bind = r.bind_group("decal_view", **res.bindings, u_view=bufs[0], sb_lut=bufs[1], sb_labels=bufs[2])
        if group is not None:
            for b in group[2]:
                b.destroy()
        group = res.view_groups[view.name] = (view, bind, bufs)
    draw(begin_pass(r, enc, "albedo", depth=True), r.pipeline("decal_view"), group[1], 6, res.n)


#: above this many decals per frame pixel (estimated) ``method="direct"`` takes the tiled form;
#: measured on lavapipe (docs/methods.md): the raster form wins below about 2, the tiled above
TILED_ABOVE_OVERDRAW = 2.0


def _view(r, cam, scene) -> tuple:
    """(eye, forward, focal length in pixels) of the frame, in the GPU frame of the surface."""
    sres = r._resources_of(scene.surface)  # the frame the layer's records were built in
    eye, target = sres.to_gpu(cam.position), sres.to_gpu(cam.target)
    forward = (target - eye) / np.linalg.norm(target - eye)
    return eye, forward, r.targets.height / 2 / np.tan(np.radians(cam.fov) / 2)


def direct_form(r, layer, res, cam, scene) -> str:
    """``"tiled"`` or ``"raster"``: how a layer of the direct method is drawn this frame
    (docs/methods.md). ``method="direct"`` picks by the estimated overdraw."""
    if layer.method in ("tiled", "raster"):
        return layer.method
    if layer.normal_map:
        return "raster"
    res.overdraw = overdraw(res, *_view(r, cam, scene), r.targets.width, r.targets.height)
    return "tiled" if res.overdraw > TILED_ABOVE_OVERDRAW else "raster"


def _encode_direct_form(r, enc, layer, res, cam, scene) -> None:
    res.form = direct_form(r, layer, res, cam, scene)
    if res.form == "tiled":  # no read-back: where its lists overflow it draws the raster form itself
        encode_tiled(r, enc, res, _view(r, cam, scene))
    else:
        encode_direct(r, enc, res)


def _encode_decals(r, enc, layer, desc, res, cam, scene) -> None:
    if layer.debug is not None:
        update_decal_params(r, layer, res, cam, scene)
        _encode_debug_view(r, enc, layer, desc, res, scene)
        return
    if layer.halo is not None:
        _, halo = r.layer_resources(layer, scene.surface, part="halo")
        update_decal_params(r, layer, halo, cam, scene)
        _encode_direct_form(r, enc, layer, halo, cam, scene)
    update_decal_params(r, layer, res, cam, scene)
    exact = prepare_exact(r, layer, desc, res, scene) if getattr(layer, "exact", False) else None  # first
    if res.sublayers is not None:
        res.sublayers.encode(enc)
    elif layer.normal_map:
        encode_direct(r, enc, res, pipeline="decal_normal", target="shading")
    elif layer.method == "quads":
        encode_direct(r, enc, res, pipeline="decal_quads")
    else:
        _encode_direct_form(r, enc, layer, res, cam, scene)
    encode_exact(r, enc, exact)


#: layer class -> (resource class or its name in resources.py, pass function); the most derived
#: class of a layer's type that is listed here draws it
LAYER_PASSES = {
    ColormapLayer: ("ColormapResources", _encode_colormap),
    PointLayer: ("PointResources", _encode_points),
    DecalLayer: ("DecalResources", _encode_decals),
    ImageLayer: (ImageResources, encode_image),
    LabelLayer: (LabelResources, encode_labels),
    MultiscaleDecalLayer: (MultiscaleResources, encode_multiscale),
}


def shade_record(scene, *, over: bool = False) -> np.ndarray:
    u = record("ShadeParams")
    lt = scene.lighting
    u["ambient"], u["diffuse"], u["specular"], u["shininess"] = lt.ambient, lt.diffuse, lt.specular, lt.shininess
    u["background"] = scene.background
    u["lighting"], u["over"] = lt.enabled, over
    return u
