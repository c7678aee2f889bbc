"""Helpers every pass shares: opening a render pass on a frame target, one draw, and the
per-frame state of a decal buffer (zoom factor, event fade, estimator) that the direct, label and
halo draws all write the same way. Kept below ``passes.py`` so the passes of their own modules
(images, labels) use them without importing the pass registry that imports them.
"""

from __future__ import annotations

import numpy as np

from ..decals.param import ESTIMATORS
from ..scene.camera import Camera
from ..scene.timeline import event_fade
from . import gpu

__all__ = ["begin_pass", "draw", "zoom_scale", "apply_fade", "update_decal_params", "encode_direct"]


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
    """The zoom law's radius factor of ``layer`` for this frame (1 without a law)."""
    if layer.zoom is None:
        return 1.0
    fit = Camera.fit_distance(scene.surface.radius, cam.fov, r.width / r.height)
    return layer.zoom.scale(cam.distance, fit)


def apply_fade(r, res, times, layer, column, base, buffer) -> None:
    """Events: the records' opacity times each event's fade at the layer's clock (uploaded only
    when it changed)."""
    if times is None:
        return
    fade = event_fade(times, layer.time, layer.window)
    if res.fade is not None and np.array_equal(fade, res.fade):
        return
    res.fade = fade
    column[:] = base * fade
    gpu.write(r.device, buffer, res.records)


def update_decal_params(r, layer, res, cam, scene) -> None:
    """Per-frame layer state (estimator, isophotic b, zoom factor, quad lift) into the uniform;
    the factor is kept in ``res`` (never written into the user's layer)."""
    res.radius_scale = zoom_scale(r, layer, cam, scene)
    desc = layer.describe(scene.surface)
    times = desc.decals.data.get("_time") if getattr(layer, "times", None) is not None else None
    apply_fade(r, res, times, layer, res.records["tangent_opacity"][:, 3], res.base_opacity, res.decals)
    params = res.params.copy()
    params["flags"][0] = ESTIMATORS.index(layer.estimator)
    params["values"][0], params["values"][2], params["values"][3] = layer.b, res.radius_scale, layer.quad_offset
    if params.tobytes() != res.params.tobytes():
        res.params = params
        gpu.write(r.device, res.uniform, params)


def encode_direct(r, enc, res, *, pipeline="decal_direct", target="albedo", count=None) -> None:
    """``count``: draw the first ``count`` decals of the buffer (labels upload the visible ones)."""
    draw(
        begin_pass(r, enc, target, depth=True),
        r.pipeline(pipeline),
        res.bind_group,
        6,
        res.n if count is None else count,
    )
