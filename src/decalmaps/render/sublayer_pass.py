"""The paper's sub-layer pipeline (Sec. 4.2-4.4) on WebGPU, the faithful reference.

Per decal layer: decals sorted by sub-layer (Algorithm 1, CPU); per sub-layer one SM-buffer
render pass into one layer of an r32uint texture array (WebGPU has no layered rendering, so
the paper's single LFBO draw becomes one pass per array layer); then one full-screen mapping
pass walks the sub-layers front to back and composites "under", stopping at opacity 0.99.
When the sub-layers do not fit the device's array-layer limit or the memory budget, they are
processed in chunks, front to back, through a ping-pong pair of accumulation textures; the
result is blended "over" the albedo like any layer.

Memory and passes grow with the number of sub-layers (4 bytes per pixel per sub-layer in a
chunk, one render pass each); the `direct` method's cost does not.
"""

from __future__ import annotations

import numpy as np

from ..core.shapes import _unit_icosphere
from . import gpu
from .layout import record

__all__ = ["SublayerResources", "coarse_sphere"]


def coarse_sphere(subdivisions: int = 1) -> np.ndarray:
    """De-indexed (3 m, 4) float32 vertices of an icosphere scaled to circumscribe the unit
    sphere (every face plane at distance >= 1 from the centre), outward winding."""
    v, f = _unit_icosphere(subdivisions)
    tri = v[f]
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    inradius = float(np.min(np.einsum("ij,ij->i", normal, tri[:, 0])))
    out = np.ones((tri.shape[0] * 3, 4), np.float32)
    out[:, :3] = tri.reshape(-1, 3) / inradius
    return out


class SublayerResources:
    """GPU resources of one decal layer drawn with the sub-layer pipeline."""

    def __init__(self, renderer, desc, common):
        device = renderer.device
        self.renderer = renderer
        w, h = renderer.targets.width, renderer.targets.height
        labels = desc.sublayer
        n_sub = desc.n_sublayers
        self.counts = np.bincount(labels, minlength=n_sub)
        self.offsets = np.concatenate([[0], np.cumsum(self.counts)[:-1]])
        max_layers = renderer.ctx.limits["max-texture-array-layers"]
        per_layer = w * h * 4
        self.chunk = int(max(1, min(n_sub, max_layers, renderer.sublayer_budget // per_layer)))
        self.n_sub = n_sub
        usage = gpu.TEX_TARGET
        self.t_sm = gpu.texture(device, size=(w, h, self.chunk), format="r32uint", usage=usage)
        self.sm_views = [
            gpu.view(self.t_sm, dimension="2d", base_array_layer=k, array_layer_count=1) for k in range(self.chunk)
        ]
        self.t_sm_depth = gpu.texture(device, size=(w, h, 1), format="depth32float", usage=usage)
        self.sm_depth_view = gpu.view(self.t_sm_depth)
        self.t_acc = [gpu.texture(device, size=(w, h, 1), format="rgba16float", usage=usage) for _ in range(2)]
        self.acc_views = [gpu.view(t) for t in self.t_acc]
        self.sphere = gpu.storage(device, coarse_sphere())
        self.n_sphere_vertices = self.sphere.size // 16
        self.sm_bind_group = renderer.bind_group(
            "sm_buffer",
            u_camera=renderer.camera_buffer,
            u_layer=common.uniform,
            sb_decals=common.decals,
            sb_sphere=self.sphere,
            t_depth=renderer.targets.views["depth"],
        )
        sm_array = gpu.view(self.t_sm, dimension="2d-array")
        full = self.chunk
        last = n_sub - (int(np.ceil(n_sub / self.chunk)) - 1) * self.chunk
        self.chunk_uniforms = {}
        for c in {full, last}:
            chunk = record("Chunk")
            chunk["count"] = c
            self.chunk_uniforms[c] = gpu.uniform(device, chunk)
        self.map_groups = {}
        for parity in (0, 1):
            for c, buf in self.chunk_uniforms.items():
                self.map_groups[parity, c] = renderer.bind_group(
                    "decal_sublayers",
                    **common.bindings,
                    t_sm=sm_array,
                    t_prev=self.acc_views[parity],
                    u_chunk=buf,
                )
        self.composite_groups = [renderer.bind_group("composite", t_src=v) for v in self.acc_views]
        self.nbytes = w * h * 4 * self.chunk + w * h * 4 + 2 * w * h * 8  # SM array, SM depth, accumulation

    def encode(self, enc):
        r = self.renderer
        # clear the first accumulation texture
        parity = 0
        rp = enc.begin_render_pass(color_attachments=[gpu.attachment(self.acc_views[0])])
        rp.end()
        for start in range(0, self.n_sub, self.chunk):
            count = min(self.chunk, self.n_sub - start)
            for k in range(count):
                sub = start + k
                rp = enc.begin_render_pass(
                    color_attachments=[gpu.attachment(self.sm_views[k])],
                    depth_stencil_attachment={
                        "view": self.sm_depth_view,
                        "depth_clear_value": 1.0,
                        "depth_load_op": "clear",
                        "depth_store_op": "discard",
                    },
                )
                rp.set_pipeline(r.pipeline("sm_buffer"))
                rp.set_bind_group(0, self.sm_bind_group)
                rp.draw(self.n_sphere_vertices, int(self.counts[sub]), 0, int(self.offsets[sub]))
                rp.end()
            rp = enc.begin_render_pass(color_attachments=[gpu.attachment(self.acc_views[1 - parity])])
            rp.set_pipeline(r.pipeline("decal_sublayers"))
            rp.set_bind_group(0, self.map_groups[parity, count])
            rp.draw(3, 1)
            rp.end()
            parity = 1 - parity
        rp = enc.begin_render_pass(color_attachments=[gpu.attachment(r.targets.views["albedo"], load=True)])
        rp.set_pipeline(r.pipeline("composite"))
        rp.set_bind_group(0, self.composite_groups[parity])
        rp.draw(3, 1)
        rp.end()

    def release(self):
        for obj in (self.t_sm, self.t_sm_depth, *self.t_acc, self.sphere, *self.chunk_uniforms.values()):
            obj.destroy()
