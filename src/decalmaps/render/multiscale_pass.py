"""The multiscale decal pass: a decal layer's resources plus each record's level buffer and the
layer's multiscale uniform, drawn by ``decal_multiscale.wgsl`` (the direct method's quads, each
weighted in the vertex stage by its level; see :mod:`decalmaps.scene.layers.multiscale`).

The level selection runs on the GPU from the camera uniform (the exported page's player would
need no code of its own for it). The CPU only culls: the records are sorted by level and, within
a level, in Morton order, cut into chunks of :data:`CHUNK` records with a bounding sphere each;
per frame a chunk is skipped when its sphere is outside the view frustum or when no depth in its
range gives its level a weight above 0 (the same tent as the shader's). The rest is drawn as
few runs of consecutive chunks, so a frame's vertex work follows what the view can show, not
the hierarchy's size: the fitted view draws the coarse levels, a close-up the fine levels nearby.
"""

from __future__ import annotations

import numpy as np

from . import gpu, plan
from .draw import begin_pass, update_decal_params
from .layout import record
from .resources import DecalResources, _destroy

__all__ = ["MultiscaleResources", "encode_multiscale", "multiscale_record", "visible_runs", "CHUNK"]

#: records per culling chunk: small enough to follow the view, few enough to test per frame
CHUNK = 256


def multiscale_record(layer, desc, ssaa: int = 1) -> np.ndarray:
    """The MultiscaleParams uniform of a frame: target in frame pixels, levels, log2 step."""
    u = record("MultiscaleParams")
    u["target_px"], u["levels"], u["log2_step"] = layer.target * ssaa, len(desc.spacing), np.log2(desc.step)
    return u


def _chunks(level, centres, radii):
    """(first record, count, level, sphere centre (3,), sphere radius) of each chunk: runs of
    at most CHUNK records of one level."""
    starts = np.flatnonzero(np.r_[True, np.diff(level) != 0])
    first = np.concatenate([np.arange(a, b, CHUNK) for a, b in zip(starts, np.r_[starts[1:], len(level)])])
    end = np.minimum(first + CHUNK, np.r_[first[1:], len(level)])
    sums = np.add.reduceat(centres, first, axis=0)
    mid = sums / (end - first)[:, None]
    owner = np.repeat(np.arange(len(first)), end - first)
    reach = np.linalg.norm(centres - mid[owner], axis=1) + radii
    return first, end - first, level[first], mid, np.maximum.reduceat(reach, first)


def visible_runs(chunks, spacing, view, proj_yy, height, near, target, step, n_levels, aspect):
    """(first, count) runs of the chunks a view may show: inside the frustum and with a depth
    at which their level's weight is above 0. ``view``: world -> view matrix (4, 4) in the
    records' units; ``proj_yy``: the projection's [1, 1] (1 / tan(fov / 2)); ``height``,
    ``target``: frame pixels."""
    first, count, level, mid, reach = chunks
    c = mid @ view[:3, :3].T + view[:3, 3]
    z = -c[:, 2]
    ty, tx = 1.0 / proj_yy, aspect / proj_yy
    # the sphere against the four side planes (normals of unit length in view space) and behind the eye
    inside = z + reach > near
    for t, comp in ((tx, 0), (ty, 1)):
        k = 1.0 / np.sqrt(1.0 + t * t)
        inside &= (t * z - c[:, comp]) * k > -reach
        inside &= (t * z + c[:, comp]) * k > -reach
    z_lo, z_hi = np.maximum(z - reach, near), np.maximum(z + reach, near)
    focal = proj_yy * 0.5 * height  # frame pixels per unit at depth 1, as the shader's
    px_hi, px_lo = spacing[level] * focal / z_lo, spacing[level] * focal / z_hi
    x_hi, x_lo = np.log2(px_hi / target) / np.log2(step), np.log2(px_lo / target) / np.log2(step)
    shows = (x_hi > -1) & (x_lo < 1)
    shows |= (level == 0) & (x_lo < 1)
    shows |= (level == n_levels - 1) & (x_hi > -1)
    keep = np.flatnonzero(inside & shows)
    if len(keep) == 0:
        return []
    # merge chunks that follow each other into one draw
    breaks = np.flatnonzero(first[keep][1:] != (first[keep] + count[keep])[:-1]) + 1
    runs = []
    for part in np.split(keep, breaks):
        runs.append((int(first[part[0]]), int(first[part[-1]] + count[part[-1]] - first[part[0]])))
    return runs


class MultiscaleResources(DecalResources):
    """A multiscale layer on the GPU: the decal records of every level, and per record its
    level, its level's spacing and the next level's (``sb_levels``)."""

    levels: object = None
    ms_uniform: object = None
    ms_params: np.ndarray = None
    chunks: tuple = None  # culling chunks (see _chunks)
    spacing_gpu: np.ndarray = None  # each level's spacing in the records' units
    drawn: int = 0  # records drawn in the last frame (after culling)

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
        step = desc.step
        # a record is drawn at most `step` times its radius (the cross-fade's size on screen)
        res.chunks = _chunks(desc.level, res.records["center"].astype(np.float64),
                             res.records["radius"].astype(np.float64) * step)  # fmt: skip
        res.spacing_gpu = desc.spacing / sres.scale
        res.bind_group = renderer.bind_group("decal_multiscale", **res.multiscale_bindings())
        return res

    def multiscale_bindings(self) -> dict:
        return {**self.bindings, "u_multiscale": self.ms_uniform, "sb_levels": self.levels}

    def pick_pass(self, renderer) -> tuple:
        """The page's picking pass over the records as the frame draws them: each at its level's
        alpha (the weight of the picking rule) and radius (decal_multiscale_pick)."""
        group = renderer.bind_group("decal_multiscale_pick", **self.multiscale_bindings())
        return renderer.pipeline("decal_multiscale_pick"), group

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
    # the frame's camera record, what the shader reads (the renderer set it before the passes)
    cam_u = plan.camera_record(r.camera_value)
    view = np.asarray(cam_u["view"], np.float64).T  # the record holds the transpose
    proj = np.asarray(cam_u["proj"], np.float64).T
    (w, h), near = (float(v) for v in cam_u["viewport"]), float(cam_u["near"])
    # a portable plan (the exported page) is played from other cameras: every record is drawn
    # and the vertex stage alone picks the levels, which it does for any camera
    runs = [(0, res.n)] if r.portable else visible_runs(
        res.chunks, res.spacing_gpu, view, proj[1, 1], h, near, float(u["target_px"]),
        float(desc.step), len(desc.spacing), w / h)  # fmt: skip
    res.drawn = sum(n for _, n in runs)
    rp = begin_pass(r, enc, "albedo", depth=True)
    rp.set_pipeline(r.pipeline("decal_multiscale"))
    rp.set_bind_group(0, res.bind_group)
    for first, n in runs:
        rp.draw(6, n, 0, first)  # instance_index counts from `first`: the records' own index
    rp.end()
