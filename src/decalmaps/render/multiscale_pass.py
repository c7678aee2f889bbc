"""The multiscale decal pass: a decal layer's resources plus each record's level buffer and the
layer's multiscale uniform, drawn by ``decal_multiscale.wgsl`` (the direct method's quads, each
weighted in the vertex stage by its level; see :mod:`decalmaps.scene.layers.multiscale`).

The level selection runs on the GPU from the camera uniform, so a frame costs one instanced
draw whatever the zoom, and the exported page's player would need no code of its own for it.
"""

from __future__ import annotations

import numpy as np

from . import gpu
from .draw import begin_pass, draw, update_decal_params
from .layout import record
from .resources import DecalResources, _destroy

__all__ = ["MultiscaleResources", "encode_multiscale", "multiscale_record"]


def multiscale_record(layer, desc, ssaa: int = 1) -> np.ndarray:
    """The MultiscaleParams uniform of a frame: target in frame pixels, levels, log2 step."""
    u = record("MultiscaleParams")
    u["values"] = [layer.target * ssaa, len(desc.spacing), np.log2(desc.step), 0.0]
    return u


class MultiscaleResources(DecalResources):
    """A multiscale layer on the GPU: the decal records of every level, and per record its
    level, its level's spacing and the next level's (``sb_levels``)."""

    levels: object = None
    ms_uniform: object = None
    ms_params: np.ndarray = None

    @classmethod
    def build(cls, renderer, desc, sres) -> "MultiscaleResources":
        res = super().build(renderer, desc, sres)
        rec = np.zeros((len(desc.level), 4), np.float32)
        rec[:, 0] = desc.level
        rec[:, 1] = desc.spacing[desc.level] / sres.scale  # the GPU's units, as the records' radii
        rec[:, 2] = np.append(desc.spacing[1:], 0.0)[desc.level] / sres.scale  # the next level's; 0: none
        res.levels = gpu.storage(renderer.device, rec)
        res.ms_params = record("MultiscaleParams")
        res.ms_uniform = gpu.uniform(renderer.device, res.ms_params)
        res.static_bytes += rec.nbytes
        res.bind_group = renderer.bind_group(
            "decal_multiscale", **res.bindings, u_multiscale=res.ms_uniform, sb_levels=res.levels
        )
        return res

    def release(self):
        super().release()
        _destroy(self.levels, self.ms_uniform)


def encode_multiscale(r, enc, layer, desc, res, cam, scene) -> None:
    update_decal_params(r, layer, res, cam, scene)
    u = multiscale_record(layer, desc, r.ssaa)
    if u.tobytes() != res.ms_params.tobytes():
        res.ms_params = u
        gpu.write(r.device, res.ms_uniform, u)
    res.form = "raster"
    draw(begin_pass(r, enc, "albedo", depth=True), r.pipeline("decal_multiscale"), res.bind_group, 6, res.n)
