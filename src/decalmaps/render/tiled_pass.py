"""The tiled form of the ``direct`` method: decals binned into screen tiles, one resolve pass.

The raster form draws every decal's bounding quad and evaluates every decal at every pixel it
covers, hidden or not (about 99 per visible pixel for 200K decals on the bunny, Table 1). The
tiled form does what game engines' clustered decals do:

0. ``bin_box`` (compute): per tile of ``TILE`` x ``TILE`` pixels, the box of its visible
   surface points from the G-buffer;
1. ``bin_count`` / ``bin_scan`` (compute): per tile and per run of consecutive decals
   (:data:`CHUNKS` runs), how many decals' screen bounds touch it with a sphere that meets its
   box, and each (tile, run)'s offset in one entry list of fixed capacity
   (:func:`entry_estimate`, from the decal set and the screen);
2. ``bin_fill`` (compute): one invocation per run writes its decals' ids, highest first, so each
   tile's list is front-most first in draw order (descending id; the CPU has sorted the records
   by ``order``) without a sort;
3. ``decal_tiled`` (one full-screen pass): each pixel walks its tile's list, tests the exact
   sphere mask, evaluates the decals that hold, and stops once covered
   (:data:`~decalmaps.render.layout.SATURATED`); the result is blended over the albedo;
4. an indirect draw of the raster form, whose instance count the scan wrote: zero, or every
   decal where the entries overflowed the capacity (then steps 2 and 3 draw nothing).

All of it is in the frame's one command buffer: no step waits on a read-back, so a frame can
be recorded once and replayed. The overflow rule keeps every frame exact; it only costs speed,
in the rare frame (a zoom far past the one the capacity was sized for) that needs it.

Its cost grows with the pixels and with the decals a pixel needs, not with overdraw. The
image equals the raster form's within 1/510 per channel (the saturation cut) plus float16
rounding of the raster form's per-decal blending; ``tests/test_tiled.py`` checks it.
"""

from __future__ import annotations

import numpy as np
import wgpu

from . import gpu
from .draw import begin_pass
from .layout import record

__all__ = ["TileBins", "TILE", "encode_tiled", "entry_estimate", "overdraw"]

#: tile side in pixels
TILE = 16
_WG = 64  # workgroup size of the per-decal and per-run passes (decal_bin.wgsl)
#: runs of consecutive decals filled in parallel, each tile's list ordered by them (decal_bin.wgsl)
CHUNKS = 128
BOX_WORDS = 6  # per tile: its box's min and max corner (decal_bin.wgsl)
_MAX_GROUPS = 65535  # WebGPU's guaranteed workgroups per dispatch dimension


def _groups(n: int) -> tuple[int, int, int]:
    """A 2D dispatch of at least ``n`` workgroups (flat index gid.x + gid.y * groups.x)."""
    if n <= _MAX_GROUPS:
        return max(n, 1), 1, 1
    return _MAX_GROUPS, -(-n // _MAX_GROUPS), 1


class TileBins:
    """The tile grid, counters and entry list of one decal layer at the renderer's size."""

    def __init__(self, renderer, res, capacity: int):
        device = renderer.device
        self.size = (renderer.targets.width, renderer.targets.height)
        self.tiles_x, self.tiles_y = -(-self.size[0] // TILE), -(-self.size[1] // TILE)
        self.n_tiles = self.tiles_x * self.tiles_y
        rw = wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_DST | wgpu.BufferUsage.COPY_SRC
        # per tile, the box of its visible surface points (6 words: decal_bin.wgsl, box_main)
        self.boxes = gpu.buffer(device, 4 * BOX_WORDS * self.n_tiles, rw)
        # per tile, CHUNKS counters of the decal runs, made write cursors by the scan
        self.cursor = gpu.buffer(device, 4 * CHUNKS * self.n_tiles, rw)
        # each tile's offset, the total, then the raster form's draw_indirect arguments
        self.offsets = gpu.buffer(device, 4 * (self.n_tiles + 5), rw | wgpu.BufferUsage.INDIRECT)
        self.uniform = gpu.uniform(device, record("Bins"))
        self.entries = None
        self.capacity = 0
        self.max_entries = renderer.ctx.limits["max-storage-buffer-binding-size"] // 4
        self.resize(renderer, res, capacity)

    @property
    def nbytes(self) -> int:
        return 4 * ((CHUNKS + 1 + BOX_WORDS) * self.n_tiles + 5) + 4 * self.capacity

    def resize(self, renderer, res, capacity: int) -> None:
        """A new entry list of ``capacity`` entries (at most one storage buffer's)."""
        if self.entries is not None:
            self.entries.destroy()
        self.capacity = int(min(max(capacity, 1), self.max_entries))
        usage = wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_SRC
        self.entries = gpu.buffer(renderer.device, 4 * self.capacity, usage)
        u = record("Bins")
        u["tiles_x"], u["tiles_y"], u["tile_size"], u["n_decals"] = self.tiles_x, self.tiles_y, TILE, res.n
        u["width"], u["height"], u["capacity"], u["n_tiles"] = *self.size, self.capacity, self.n_tiles
        gpu.write(renderer.device, self.uniform, u)
        bins = {"u_bins": self.uniform}
        self.bin_group = renderer.bind_group(
            "bin_count",
            **{k: res.bindings[k] for k in ("u_camera", "u_layer", "sb_decals", "t_position")},
            **bins,
            rw_boxes=self.boxes,
            rw_cursor=self.cursor,
            rw_offsets=self.offsets,
            rw_entries=self.entries,
        )
        self.resolve_group = renderer.bind_group(
            "decal_tiled", **res.bindings, **bins, sb_offsets=self.offsets, sb_entries=self.entries
        )

    def read_total(self, renderer) -> int:
        """The (decal, tile) entries of the last frame: a read-back for tests and diagnostics,
        never made by a frame. Above :attr:`capacity`, that frame drew the raster form."""
        raw = renderer.device.queue.read_buffer(self.offsets, 4 * self.n_tiles, 4)
        return int(np.frombuffer(raw, np.uint32)[0])

    def encode(self, renderer, enc, res, target_view) -> None:
        enc.clear_buffer(self.cursor)
        cp = enc.begin_compute_pass()
        cp.set_bind_group(0, self.bin_group)
        for name, groups in (
            ("bin_box", _groups(self.n_tiles)),
            ("bin_count", _groups(-(-res.n // _WG))),
            ("bin_scan", (1, 1, 1)),
            ("bin_fill", (CHUNKS // _WG, 1, 1)),
        ):
            cp.set_pipeline(renderer.pipeline(name))
            cp.dispatch_workgroups(*groups)
        cp.end()
        rp = enc.begin_render_pass(color_attachments=[gpu.attachment(target_view, load=True)])
        rp.set_pipeline(renderer.pipeline("decal_tiled"))
        rp.set_bind_group(0, self.resolve_group)
        rp.draw(3)
        rp.end()
        # the overflow rule: the raster form, with as many instances as the scan wrote (0 or n)
        rp = begin_pass(renderer, enc, "albedo", depth=True)
        rp.set_pipeline(renderer.pipeline("decal_direct"))
        rp.set_bind_group(0, res.bind_group)
        rp.draw_indirect(self.offsets, 4 * (self.n_tiles + 1))
        rp.end()

    def release(self) -> None:
        for b in (self.boxes, self.cursor, self.offsets, self.uniform, self.entries):
            if b is not None:
                b.destroy()


#: entry capacity over the estimate: the sample's error, and a little room to zoom in
CAPACITY_MARGIN = 1.5


def encode_tiled(renderer, enc, res, view) -> None:
    """Draw decal resources ``res`` onto the albedo by the tiled form. ``view``: (eye, forward,
    focal length in pixels) in the GPU frame, to size the entry list (:func:`entry_estimate`):
    it is made anew only where the estimate outgrows it, or falls below a quarter of it."""
    if res.n == 0:
        return
    w, h = renderer.targets.width, renderer.targets.height
    need = int(CAPACITY_MARGIN * entry_estimate(res, *view, w, h)) + 64
    bins = res.tiles
    if bins is None or bins.size != (w, h):
        if bins is not None:
            bins.release()
        bins = res.tiles = TileBins(renderer, res, need)
    elif (need > bins.capacity and bins.capacity < bins.max_entries) or 4 * need < bins.capacity:
        bins.resize(renderer, res, need)
    bins.encode(renderer, enc, res, renderer.targets.views["albedo"])


def _sample(res, sample: int):
    rec = res.records
    if len(rec) > sample:
        rec = rec[np.linspace(0, len(rec) - 1, sample).astype(np.int64)]
    return rec["center"], rec["radius"] * res.radius_scale, res.n / max(len(rec), 1)


def entry_estimate(res, eye, forward, focal_px: float, width: int, height: int, *, sample: int = 4096) -> float:
    """The (decal, tile) entries the binning's screen rectangles make, from at most ``sample``
    decals: each decal's sphere on screen (its tangent cone's half-angle, widened by the
    binning's pixel and by the perspective stretch of off-centre spheres), rounded out to whole
    tiles; decals around the eye fill the grid. An estimate, and of more than the binning keeps:
    the box test drops hidden decals and rectangle corners, which only the G-buffer knows (a
    third to a seventh of the rectangles' entries are kept in the tests' scenes and Table 1), so
    the capacity is generous; the overflow rule covers where it falls short."""
    centers, radius, scale = _sample(res, sample)
    tiles_x, tiles_y = -(-width // TILE), -(-height // TILE)
    rel = centers - eye
    z = rel @ forward
    dist2 = np.einsum("ij,ij->i", rel, rel)
    with np.errstate(divide="ignore", invalid="ignore"):
        rho = focal_px * radius / np.sqrt(np.maximum(z * z - radius * radius, 1e-30))
        stretch = np.sqrt(np.maximum(dist2, 1e-30)) / np.maximum(z, 1e-30)  # 1 on the axis
        side = (2.0 * rho * stretch * stretch + 2.0) / TILE + 1.0
    near = ~(z > radius)
    nx = np.where(near, tiles_x, np.minimum(side, tiles_x))
    ny = np.where(near, tiles_y, np.minimum(side, tiles_y))
    return float((nx * ny).sum()) * scale


def overdraw(res, eye, forward, focal_px: float, width: int, height: int, *, sample: int = 4096) -> float:
    """Estimated decals per pixel of the frame: the screen area of the decals' spheres (about
    half of which face the camera) over the frame's, from at most ``sample`` decals."""
    centers, radius, scale = _sample(res, sample)
    z = (centers - eye) @ forward
    frame = float(width * height)
    with np.errstate(divide="ignore", invalid="ignore"):
        area = np.where(z > radius, np.pi * (radius * focal_px / z) ** 2, frame)
    return float(np.minimum(area, frame).sum()) * scale / (2.0 * frame)
