"""The tiled form of the ``direct`` method: decals binned into screen tiles, one resolve pass.

The raster form draws every decal's bounding quad and evaluates every decal at every pixel it
covers, hidden or not (about 99 per visible pixel for 200K decals on the bunny, Table 1). The
tiled form does what game engines' clustered decals do:

1. ``bin_count`` / ``bin_scan`` (compute): per tile of ``TILE`` x ``TILE`` pixels, how many decals'
   screen bounds touch it, and each tile's offset in one entry list. The total is read back
   (4 bytes) to size that list before it is filled;
2. ``bin_reset`` / ``bin_fill`` / ``bin_sort`` (compute, in the frame's command buffer): the decal ids of each tile, sorted front-most first in
   draw order (descending id; the CPU has sorted the records by ``order``);
3. ``decal_tiled`` (one full-screen pass): each pixel walks its tile's list, tests the exact
   sphere mask, evaluates the decals that hold, and stops once covered
   (:data:`~decalmaps.render.layout.SATURATED`); the result is blended over the albedo.

Its cost grows with the pixels and with the decals a pixel needs, not with overdraw. The
image equals the raster form's within 1/510 per channel (the saturation cut) plus float16
rounding of the raster form's per-decal blending; ``tests/test_tiled.py`` checks it.
"""

from __future__ import annotations

import numpy as np
import wgpu

from . import gpu
from .layout import record

__all__ = ["TileBins", "TILE", "encode_tiled"]

#: tile side in pixels
TILE = 16
_WG = 64  # workgroup size of the per-decal and per-tile passes (decal_bin.wgsl)
_MAX_GROUPS = 65535  # WebGPU's guaranteed workgroups per dispatch dimension


def _groups(n: int) -> tuple[int, int, int]:
    """A 2D dispatch of at least ``n`` workgroups (flat index gid.x + gid.y * groups.x)."""
    if n <= _MAX_GROUPS:
        return max(n, 1), 1, 1
    return _MAX_GROUPS, -(-n // _MAX_GROUPS), 1


class TileBins:
    """The tile grid, counters and entry list of one decal layer at the renderer's size."""

    def __init__(self, renderer, res):
        device = renderer.device
        self.size = (renderer.targets.width, renderer.targets.height)
        self.tiles_x, self.tiles_y = -(-self.size[0] // TILE), -(-self.size[1] // TILE)
        self.n_tiles = self.tiles_x * self.tiles_y
        rw = wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_DST | wgpu.BufferUsage.COPY_SRC
        self.counts = gpu.buffer(device, 4 * self.n_tiles, rw)
        self.cursor = gpu.buffer(device, 4 * self.n_tiles, rw)
        self.offsets = gpu.buffer(device, 4 * (self.n_tiles + 1), rw)
        self.uniform = gpu.uniform(device, record("Bins"))
        self.entries = None
        self.capacity = 0
        self.max_entries = renderer.ctx.limits["max-storage-buffer-binding-size"] // 4
        self._grow(renderer, res, 8 * max(res.n, 1))

    @property
    def nbytes(self) -> int:
        return 4 * (3 * self.n_tiles + 1) + 4 * self.capacity

    def _grow(self, renderer, res, capacity: int) -> None:
        if self.entries is not None:
            self.entries.destroy()
        self.capacity = int(min(capacity, self.max_entries))
        usage = wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_SRC
        self.entries = gpu.buffer(renderer.device, 4 * max(self.capacity, 1), usage)
        u = record("Bins")
        u["grid"] = [self.tiles_x, self.tiles_y, TILE, res.n]
        u["size"] = [*self.size, self.capacity, self.n_tiles]
        gpu.write(renderer.device, self.uniform, u)
        bins = {"u_bins": self.uniform}
        self.bin_group = renderer.bind_group(
            "bin_count",
            **{k: res.bindings[k] for k in ("u_camera", "u_layer", "sb_decals")},
            **bins,
            rw_counts=self.counts,
            rw_cursor=self.cursor,
            rw_offsets=self.offsets,
            rw_entries=self.entries,
        )
        self.resolve_group = renderer.bind_group(
            "decal_tiled", **res.bindings, **bins, sb_offsets=self.offsets, sb_entries=self.entries
        )

    def count(self, renderer, res) -> int:
        """Bin the decals' screen bounds and return how many (decal, tile) entries they make."""
        enc = renderer.device.create_command_encoder()
        enc.clear_buffer(self.counts)
        cp = enc.begin_compute_pass()
        cp.set_bind_group(0, self.bin_group)
        cp.set_pipeline(renderer.pipeline("bin_count"))
        cp.dispatch_workgroups(*_groups(-(-res.n // _WG)))
        cp.set_pipeline(renderer.pipeline("bin_scan"))
        cp.dispatch_workgroups(1)
        cp.end()
        renderer.device.queue.submit([enc.finish()])
        raw = renderer.device.queue.read_buffer(self.offsets, 4 * self.n_tiles, 4)
        return int(np.frombuffer(raw, np.uint32)[0])

    def fits(self, renderer, res, total: int) -> bool:
        """Make room for ``total`` entries; False where one buffer cannot hold them."""
        if total > self.max_entries:
            return False
        if total > self.capacity:
            self._grow(renderer, res, max(total + total // 4, 2 * self.capacity))
        return True

    def encode(self, renderer, enc, res, target_view) -> None:
        cp = enc.begin_compute_pass()
        cp.set_bind_group(0, self.bin_group)
        cp.set_pipeline(renderer.pipeline("bin_reset"))
        cp.dispatch_workgroups(*_groups(-(-self.n_tiles // _WG)))
        cp.set_pipeline(renderer.pipeline("bin_fill"))
        cp.dispatch_workgroups(*_groups(-(-res.n // _WG)))
        cp.set_pipeline(renderer.pipeline("bin_sort"))
        cp.dispatch_workgroups(*_groups(self.n_tiles))
        cp.end()
        rp = enc.begin_render_pass(color_attachments=[gpu.attachment(target_view, load=True)])
        rp.set_pipeline(renderer.pipeline("decal_tiled"))
        rp.set_bind_group(0, self.resolve_group)
        rp.draw(3)
        rp.end()

    def release(self) -> None:
        for b in (self.counts, self.cursor, self.offsets, self.uniform, self.entries):
            if b is not None:
                b.destroy()


def encode_tiled(renderer, enc, res) -> bool:
    """Draw decal resources ``res`` onto the albedo by the tiled form; False (nothing drawn)
    where its entry list would not fit one storage buffer, so the caller draws the raster form."""
    if res.n == 0:
        return True
    bins = res.tiles
    if bins is None or bins.size != (renderer.targets.width, renderer.targets.height):
        if bins is not None:
            bins.release()
        bins = res.tiles = TileBins(renderer, res)
    if not bins.fits(renderer, res, bins.count(renderer, res)):
        return False
    bins.encode(renderer, enc, res, renderer.targets.views["albedo"])
    return True


def overdraw(res, eye, forward, focal_px: float, width: int, height: int, *, sample: int = 4096) -> float:
    """Estimated decals per pixel of the frame: the screen area of the decals' spheres (about
    half of which face the camera) over the frame's, from at most ``sample`` decals."""
    rec = res.records
    if len(rec) > sample:
        rec = rec[np.linspace(0, len(rec) - 1, sample).astype(np.int64)]
    z = (rec["center"] - eye) @ forward
    radius = rec["radius"] * res.radius_scale
    frame = float(width * height)
    with np.errstate(divide="ignore", invalid="ignore"):
        area = np.where(z > radius, np.pi * (radius * focal_px / z) ** 2, frame)
    return float(np.minimum(area, frame).sum()) * (res.n / max(len(rec), 1)) / (2.0 * frame)
