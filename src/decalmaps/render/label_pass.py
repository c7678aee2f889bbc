"""The label layer on the GPU: two decal layers' resources (the glyphs, and their halo) drawn by
the direct decal pass. When the view or the zoom factor changes, the glyphs' centres and
tangents are taken from :meth:`LabelDescription.frame`, and only the glyphs of the labels it
shows are uploaded, packed at the front of the buffers, and drawn: of 10,000 labels on a globe
a few hundred survive the declutter, so the GPU shades those alone. The radii follow the zoom law
through the decal uniform as for any decal layer."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import gpu
from .draw import encode_direct, update_decal_params, zoom_scale
from .resources import DecalResources

__all__ = ["LabelResources", "encode_labels"]


@dataclass
class LabelResources:
    glyphs: DecalResources
    halo: DecalResources | None
    view_key: tuple | None = None  # what the uploaded glyph records were computed for
    shown: np.ndarray | None = None  # (n,) labels the last frame showed
    count: int = 0  # glyphs uploaded (and drawn) for that view

    @property
    def nbytes(self) -> int:
        return self.glyphs.nbytes + (0 if self.halo is None else self.halo.nbytes)

    @classmethod
    def build(cls, renderer, desc, sres) -> "LabelResources":
        glyphs = DecalResources.build(renderer, desc.decal, sres)
        halo = None if desc.halo is None else DecalResources.build(renderer, desc.halo, sres)
        for part in (glyphs, halo):
            if part is not None:
                part.records = part.records.copy()  # the pristine records; each view uploads a subset
        return cls(glyphs, halo)

    def release(self):
        self.glyphs.release()
        if self.halo is not None:
            self.halo.release()


def encode_labels(r, enc, layer, desc, res, cam, scene) -> None:
    scale = zoom_scale(r, layer, cam, scene)
    key = (tuple(cam.position), tuple(cam.target), tuple(cam.up), cam.fov, r.width, r.height, scale)
    if key != res.view_key:
        sres = r._resources_of(scene.surface)
        state = desc.frame(cam, r.width, r.height, scale)
        drawn = np.flatnonzero(state["opacity"] > 0)
        center = sres.to_gpu(state["center"][drawn])
        for part in (res.halo, res.glyphs):
            if part is not None and len(drawn):
                rec = part.records[drawn]
                rec["center"], rec["tangent"], rec["opacity"] = center, state["tangent"][drawn], state["opacity"][drawn]
                gpu.write(r.device, part.decals, rec)
        res.view_key, res.shown, res.count = key, state["shown"], len(drawn)
    for part in (res.halo, res.glyphs):
        if part is not None and res.count:
            update_decal_params(r, layer, part, cam, scene)
            encode_direct(r, enc, part, count=res.count)
