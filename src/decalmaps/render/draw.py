"""Helpers every pass shares: opening a render pass on a frame target, one draw, and the
per-frame fields of a layer's params (estimator, zoom law, clock) that the direct, label, halo
and point draws all write the same way. Kept below ``passes.py`` so the passes of their own modules
(images, labels) use them without importing the pass registry that imports them.
"""

from __future__ import annotations

from ..decals.param import ESTIMATORS
from ..scene.camera import Camera
from . import gpu
from .resources import events_record, zoom_record

__all__ = [
    "begin_pass",
    "draw",
    "zoom_scale",
    "fit_distance",
    "frame_fields",
    "write_params",
    "update_decal_params",
    "encode_direct",
]


def begin_pass(r, enc, target: str, *, depth: bool = False):
    rp = enc.begin_render_pass(
        color_attachments=[gpu.attachment(r.targets.views[target], load=True)],
        depth_stencil_attachment={"view": r.targets.views["depth"], "depth_read_only": True} if depth else None,
    )
    if r.scissor is not None:  # a lens draws its layers only where it shows them
        rp.set_scissor_rect(*r.scissor)
    return rp


def draw(rp, pipeline, bind_group, vertices, instances=1):
    rp.set_pipeline(pipeline)
    rp.set_bind_group(0, bind_group)
    rp.draw(vertices, instances)
    rp.end()


def zoom_scale(r, layer, cam, scene) -> float:
    """The zoom law's radius factor of ``layer`` for this frame (1 without a law): the numpy
    reference of the shaders' ``zoom_factor`` (wgsl/frame.wgsl), which picking and the choice
    of the direct method's form read."""
    if layer.zoom is None:
        return 1.0
    return layer.zoom.scale(cam.distance, fit_distance(r, cam, scene))


def fit_distance(r, cam, scene) -> float:
    """The camera distance that frames ``scene``'s surface at this frame's aspect (the zoom
    law's reference), in the surface's units."""
    return float(Camera.fit_distance(scene.surface.radius, cam.fov, r.width / r.height))


def frame_fields(r, layer, res, cam, scene, params) -> None:
    """The named fields of a layer's params that the shaders' per-frame formulas read: the
    zoom law with its fit distance (in the GPU's world units, as the camera's eye and target)
    and the layer's clock for its events."""
    scale = r._resources_of(scene.surface).scale  # the camera record's world frame
    params["zoom"] = zoom_record(getattr(layer, "zoom", None), fit_distance(r, cam, scene) / scale)
    params["events"] = events_record(layer, res.time_origin)


def write_params(r, res, params) -> None:
    """Upload a layer's params record when it changed."""
    if params.tobytes() != res.params.tobytes():
        res.params = params
        gpu.write(r.device, res.uniform, params)


def update_decal_params(r, layer, res, cam, scene) -> None:
    """Per-frame layer state (estimator, isophotic b, quad lift, zoom law, clock) into the
    uniform; the radius factor the shaders compute is kept in ``res`` for picking (never
    written into the user's layer)."""
    res.radius_scale = zoom_scale(r, layer, cam, scene)
    params = res.params.copy()
    params["estimator"] = ESTIMATORS.index(layer.estimator)
    params["isophotic_b"], params["quad_offset"] = layer.b, layer.quad_offset
    frame_fields(r, layer, res, cam, scene, params)
    write_params(r, res, params)


def encode_direct(r, enc, res, *, pipeline="decal_direct", target="albedo", count=None) -> None:
    """``count``: draw the first ``count`` decals of the buffer (labels upload the visible ones)."""
    draw(
        begin_pass(r, enc, target, depth=True),
        r.pipeline(pipeline),
        res.bind_group,
        6,
        res.n if count is None else count,
    )
