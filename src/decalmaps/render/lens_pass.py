"""Lenses on the GPU: per lens, the scene's first surface again with the lens's layers (its
G-buffer redrawn, the layer passes clipped to the lens's box), lit into a lens texture, then
blended over the output inside the circle (``wgsl/lens.wgsl``). Parts other than the first keep
what the main frame drew, and where they are in front the lens texture stays transparent."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..core.colors import to_rgba
from . import gpu
from .layout import record
from .resources import FORMATS

__all__ = ["LensTargets", "encode_lenses"]


@dataclass
class LensTargets:
    """The lens texture (the output's size and format) and one uniform + bind group per lens."""

    texture: object
    view: object
    slots: list = field(default_factory=list)  # (uniform buffer, bind group)

    @classmethod
    def build(cls, r) -> "LensTargets":
        size = (r.targets.width, r.targets.height, 1)  # supersampled with the frame
        tex = gpu.texture(r.device, size=size, format=FORMATS["output"], usage=gpu.TEX_TARGET)
        return cls(tex, gpu.view(tex))

    def slot(self, r, i):
        while len(self.slots) <= i:
            buf = gpu.uniform(r.device, record("LensParams"))
            self.slots.append((buf, r.bind_group("lens", u_lens=buf, t_lens=self.view)))
        return self.slots[i]

    def release(self):
        self.texture.destroy()
        for buf, _ in self.slots:
            buf.destroy()


def lens_record(lens, s: int = 1) -> np.ndarray:
    """The lens's uniform, in the pixels of a frame supersampled ``s`` times."""
    u = record("LensParams")
    u["center"], u["radius"], u["border"] = np.multiply(s, lens.center), s * lens.radius, s * lens.border
    if lens.outline is not None:
        u["outline"] = to_rgba(lens.outline, name="Lens outline")
        u["outline_width"] = s * lens.outline_width
    return u


def encode_lenses(r, enc, scene, sres, cam, *, front: bool) -> None:
    if r._lens is None:
        r._lens = LensTargets.build(r)
    k = 0
    for lens in scene.lenses:
        box = lens.bounds(r.width, r.height) if lens.visible else None
        if box is None:
            continue
        box = tuple(r.ssaa * v for v in box)  # output pixels -> the frame's
        drawn = r._drawn(scene, lens.layers)
        r.scissor = box
        try:
            r.encode_surface(enc, scene, sres, drawn, cam, front=front, view=r._lens.view)
        finally:
            r.scissor = None
        buf, group = r._lens.slot(r, k)
        k += 1
        gpu.write(r.device, buf, lens_record(lens, r.ssaa))
        rp = enc.begin_render_pass(color_attachments=[gpu.attachment(r.targets.views["output"], load=True)])
        rp.set_scissor_rect(*box)
        rp.set_pipeline(r.pipeline("lens"))
        rp.set_bind_group(0, group)
        rp.draw(3, 1)
        rp.end()
