"""The image layer on the GPU: its resources (the premultiplied mip chain, the texture
coordinates, the uniform) and its full-screen pass (``wgsl/image.wgsl``)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.errors import DecalmapsError
from . import gpu
from .draw import begin_pass, draw
from .layout import record

__all__ = ["ImageResources", "encode_image"]


@dataclass
class ImageResources:
    bind_group: object
    uniform: object
    uv: object
    texture: object
    sampler: object
    nbytes: int

    @classmethod
    def build(cls, renderer, desc, sres) -> "ImageResources":
        device = renderer.device
        h, w = desc.image.shape[:2]
        limit = renderer.ctx.limits["max-texture-dimension-2d"]
        if max(h, w) > limit:
            raise DecalmapsError(f"the image is {w}x{h} pixels, more than this GPU's {limit}; shrink it first")
        levels = desc.mip_levels()
        u = record("ImageParams")
        u["center"], u["opacity"], u["by_uv"] = sres.to_gpu(desc.center), desc.opacity, desc.uv is not None
        uv = np.zeros((1, 2), np.float32) if desc.uv is None else desc.uv
        uni, uv_buf = gpu.uniform(device, u), gpu.storage(device, np.ascontiguousarray(uv, np.float32))
        tex = gpu.texture_2d(device, levels)
        sampler = gpu.linear_sampler(device, wrap_u=desc.uv is None)
        v = renderer.targets.views
        bg = renderer.bind_group(
            "image",
            u_image=uni,
            t_face=v["face"],
            t_position=v["position"],
            sb_faces=sres.faces,
            sb_uv=uv_buf,
            t_image=gpu.view(tex),
            smp_image=sampler,
        )
        return cls(bg, uni, uv_buf, tex, sampler, sum(lv.nbytes for lv in levels) + uv.nbytes)

    def release(self):
        for obj in (self.uniform, self.uv, self.texture):
            obj.destroy()


def encode_image(r, enc, layer, desc, res, cam, scene) -> None:
    draw(begin_pass(r, enc, "albedo"), r.pipeline("image"), res.bind_group, 3)
