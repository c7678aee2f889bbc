"""The offscreen renderer: G-buffer, layers in order, lighting, read-back.

A frame is recorded, then played: the pass functions draw into a :class:`~decalmaps.render.plan.Recorder`
(``self.plan`` keeps the last recording) and :func:`~decalmaps.render.plan.play` submits it, so
export serialises the very commands drawn here (docs/frame-plan.md). ``portable`` makes a frame
take no CPU decision that only holds for its camera (export sets it).

Per frame: (1) the G-buffer pass draws the surface into world position, normal, triangle id +
barycentrics, and the surface colour (albedo, premultiplied); (2) each visible layer blends
premultiplied "over" onto the albedo by the pass its kind maps to (``passes.LAYER_PASSES``);
(3) the shade pass lights the albedo and writes the RGBA8 output. GPU resources for the surface
and for each layer's description are built once (``resources.py``) and reused while the
scene's objects stay the same, so orbiting costs only the passes.

One Renderer may be shared by threads: a lock makes each call (render, pick, read-back) whole,
so a frame never mixes two threads' cameras. Nothing here computes data mappings and nothing is
written into the user's scene or layers.
"""

from __future__ import annotations

import threading
import weakref
from dataclasses import dataclass

import numpy as np

from ..core.errors import DecalmapsError
from ..core.limits import check_memory
from ..scene.layers import DecalLayer
from ..scene.scene import part_scene
from . import gpu, passes, plan, resources
from .context import RenderContext
from .layout import record

__all__ = ["Renderer", "downsample"]


def downsample(img: np.ndarray, s: int) -> np.ndarray:
    """An (h s, w s, 4) uint8 RGBA image averaged over s x s blocks, in premultiplied alpha (so
    a transparent background adds no colour to the edges)."""
    h, w = img.shape[0] // s, img.shape[1] // s
    x = img.astype(np.float32).reshape(h, s, w, s, 4)
    a = x[..., 3:] / 255.0
    premul = np.concatenate([x[..., :3] * a, a], axis=-1).mean(axis=(1, 3))
    alpha = premul[..., 3:]
    rgb = np.where(alpha > 0, premul[..., :3] / np.maximum(alpha, 1e-12), 0.0)
    out = np.concatenate([rgb, alpha * 255.0], axis=-1)
    return np.clip(np.round(out), 0, 255).astype(np.uint8)


@dataclass
class _LayerEntry:
    """The GPU resources built for one layer. The layer is held by weak reference: a layer the
    program has dropped frees its resources at the next frame (a loop that builds new layers
    each frame runs in constant memory), and an id reused by a new object never matches it."""

    ref: weakref.ref
    desc: object
    res: object
    sres: object = None  # the surface resources it was built on
    finalizer: object = None  # notes the layer's death in the renderer's list of dead keys

    def release(self) -> None:
        if self.finalizer is not None:
            self.finalizer.detach()
        self.res.release()


def _synchronized(method):
    def wrapper(self, *args, **kwargs):
        with self._lock:
            return method(self, *args, **kwargs)

    wrapper.__name__, wrapper.__doc__ = method.__name__, method.__doc__
    return wrapper


class Renderer:
    """Draws a :class:`~decalmaps.Scene` offscreen.

    Parameters
    ----------
    width, height : int
        Output size in pixels.
    context : RenderContext, optional
        The GPU device; a new one by default. Share one between renderers to share pipelines.
    sublayer_budget_mb : float
        GPU memory the sub-layer pipeline may use for SM-buffer layers at once; more sub-layers
        than fit are processed in chunks.
    edge_aa : bool
        Anti-alias silhouettes and creases in a post pass (default; a few per cent of a frame,
        docs/methods.md). Settable between frames.
    ssaa : int
        Supersampling: the frame is drawn at ``ssaa`` times the size in each direction and
        averaged down (silhouettes and creases without stair steps, at ``ssaa**2`` times the
        pixels). Point sizes stay in output pixels; :meth:`read_gbuffer`, :meth:`read_albedo`
        and :meth:`decal_coordinates` return the supersampled frame.

    Each frame is recorded as a plan and played (docs/frame-plan.md): ``plan`` is the last
    frame's recording and ``camera_value`` its camera field; set ``portable`` to make frames
    that take no CPU decision bound to their camera (what export serialises).

    Thread safety: every public method holds the renderer's lock, so threads sharing one
    renderer get correct, whole frames (one at a time).

    Examples
    --------
    >>> from decalmaps import ColormapLayer, Scene, shapes
    >>> surf = shapes.icosphere(subdivisions=2)
    >>> scene = Scene(surf.with_data(point_data={"z": surf.vertices[:, 2]}), layers=[ColormapLayer("z")])
    >>> r = Renderer(width=64, height=48)
    >>> rgba = r.render(scene)
    >>> rgba.shape, rgba.dtype
    ((48, 64, 4), dtype('uint8'))
    """

    def __init__(
        self,
        *,
        width: int = 1280,
        height: int = 1024,
        context: RenderContext | None = None,
        sublayer_budget_mb: float = 1024.0,
        ssaa: int = 1,
        edge_aa: bool = True,
    ):
        if not isinstance(ssaa, (int, np.integer)) or isinstance(ssaa, bool) or not 1 <= ssaa <= 4:
            raise DecalmapsError(f"ssaa must be an integer from 1 to 4, got {ssaa!r}")
        self.ssaa = int(ssaa)
        self.edge_buffer = None
        self._size = (0, 0)
        self._lock = threading.RLock()
        self.ctx = context or RenderContext()
        self.device = self.ctx.device
        self.sublayer_budget = int(sublayer_budget_mb * 2**20)
        self.camera_buffer = gpu.uniform(self.device, record("Camera"))
        self.shade_buffer = gpu.uniform(self.device, record("ShadeParams"))
        self.edge_aa = edge_aa
        self.shade_over_buffer = gpu.uniform(self.device, record("ShadeParams"))  # later parts, lenses
        self.sampler = gpu.linear_sampler(self.device)
        self.targets = None
        self.portable = False  # no camera-bound CPU decision (edge AA box, tiled read-back)
        self.plan: plan.Plan | None = None  # the last frame's recording
        self.camera_value: dict | None = None  # its camera field (plan.camera_record)
        self.down_buffer = gpu.uniform(self.device, record("Downsample"))
        self._surface: resources.SurfaceResources | None = None
        self._parts: dict = {}  # id(surface) -> SurfaceResources of a scene's other parts
        self._lens = None  # lens_pass.LensTargets, made for the first lens
        self.scissor = None  # (x, y, w, h) the layer passes are clipped to (a lens's box)
        self._layers: dict = {}  # (id(layer), part) -> _LayerEntry
        self._dead: list = []  # keys of layers that died; their resources are freed next frame
        self._last = None  # (surface, SurfaceResources, {layer id: DecalResources}) of the last frame
        self.last_camera = None  # the camera the last frame was drawn from (picking)
        self._debug_texture = None
        self.resize(width, height)

    @property
    def width(self) -> int:
        """Output width in pixels (the targets are ``ssaa`` times wider)."""
        return self._size[0]

    @property
    def height(self) -> int:
        """Output height in pixels."""
        return self._size[1]

    # ------------------------------------------------------------------ targets and pipelines
    @_synchronized
    def resize(self, width: int, height: int) -> None:
        """Change the output size (positive integers within the device's texture limit)."""
        for name, v in (("width", width), ("height", height)):
            if not isinstance(v, (int, np.integer)) or v < 1:
                raise DecalmapsError(f"{name} must be a positive integer, got {v!r}")
        max_dim = self.ctx.limits["max-texture-dimension-2d"]
        s = self.ssaa
        if width * s > max_dim or height * s > max_dim:
            what = f"{width}x{height}" + (f" with ssaa={s}" if s > 1 else "")
            raise DecalmapsError(f"{what} exceeds the device's texture limit {max_dim}")
        # the G-buffer, output and edge AA targets (resources.BYTES_PER_PIXEL) plus a read-back
        # copy; lavapipe and integrated GPUs take it from the host's memory, and no discrete GPU
        # has more to spare
        check_memory(width * height * s * s * (resources.BYTES_PER_PIXEL + 4), f"a {width}x{height} frame")
        if self.targets is not None:
            self.targets.release()
            self.targets = None
        try:
            self.targets = resources.Targets.build(self.device, int(width) * s, int(height) * s)
            self._size = (int(width), int(height))
        except Exception as exc:  # wgpu reports out-of-memory and a missing driver alike
            from .context import target_error

            raise target_error(exc, width, height, self.ctx.adapter.info) from None
        v = self.targets.views
        self.edge_bind_group = self.bind_group(
            "edge_aa",
            u_camera=self.camera_buffer,
            u_aa=self.edge_buffer,
            t_lit=v["lit"],
            t_position=v["position"],
            t_normal=v["normal"],
            t_face=v["face"],
        )
        self.shade_bind_group, self.shade_over_bind_group = (
            self.bind_group(
                "shade",
                u_camera=self.camera_buffer,
                u_shade=buffer,
                t_albedo=v["albedo"],
                t_position=v["position"],
                t_shading=v["shading"],
                t_face=v["face"],
            )
            for buffer in (self.shade_buffer, self.shade_over_buffer)
        )
        if getattr(self, "_final", None) is not None:
            self._final.destroy()
        self._final = None  # supersampling: the output averaged down, by the plan's last pass
        if s > 1:
            import wgpu

            u = record("Downsample")
            u["factor"] = s
            gpu.write(self.device, self.down_buffer, u)
            usage = gpu.TEX_TARGET | wgpu.TextureUsage.COPY_SRC
            self._final = gpu.texture(
                self.device, size=(width, height, 1), format=resources.FORMATS["final"], usage=usage
            )
            self._final_view = gpu.view(self._final)
            self.down_bind_group = self.bind_group("downsample", u_down=self.down_buffer, t_src=v["output"])
        if self._lens is not None:
            self._lens.release()
            self._lens = None
        self._release_layers()  # their bind groups hold views of the old targets
        if self._debug_texture is not None:
            self._debug_texture.destroy()
            self._debug_texture = None
        self._last = None

    @property
    def edge_aa(self) -> bool:
        """Whether silhouettes and creases are anti-aliased in a post pass."""
        return self._edge_aa

    @edge_aa.setter
    def edge_aa(self, on: bool) -> None:
        if not isinstance(on, (bool, np.bool_)):
            raise DecalmapsError(f"edge_aa must be True or False, got {on!r}")
        self._edge_aa = bool(on)
        u = record("EdgeParams")
        u["on"] = on
        if self.edge_buffer is None:
            self.edge_buffer = gpu.uniform(self.device, u)
        else:
            gpu.write(self.device, self.edge_buffer, u)

    def pipeline(self, name):
        """The compiled render pipeline ``name`` of :data:`~decalmaps.render.layout.PIPELINES`."""
        return self._pipeline_and_layout(name)[0]

    def _pipeline_and_layout(self, name):
        if name not in self.ctx.pipelines:
            self.ctx.pipelines[name] = gpu.build_pipeline(self.device, name, resources.FORMATS)
        return self.ctx.pipelines[name]

    def bind_group(self, name, **resources_by_binding):
        """A bind group for pipeline ``name`` from its bindings by name."""
        return gpu.bind_group(self.device, self._pipeline_and_layout(name)[1], name, resources_by_binding)

    # ------------------------------------------------------------------ resources
    def _surface_resources(self, surface, frame=None) -> resources.SurfaceResources:
        """The resources of the scene's first surface (``frame``: the scene's GPU world frame,
        (origin, scale), when it has several parts; the surface's own otherwise)."""
        if self._surface is None or self._surface.surface is not surface or not self._surface.in_frame(frame):
            self._release_layers()
            if self._surface is not None:
                self._surface.release()
            self._surface = resources.SurfaceResources.build(self, surface, frame=frame)
        return self._surface

    def _part_resources(self, surfaces, frame) -> list:
        """Resources of the scene's other parts, in one frame; those of parts gone are freed."""
        keep = {}
        for surface in surfaces:
            sres = self._parts.pop(id(surface), None) or keep.get(id(surface))
            if sres is None or sres.surface is not surface or not sres.in_frame(frame):
                if sres is not None:
                    sres.release()
                sres = resources.SurfaceResources.build(self, surface, frame=frame)
            keep[id(surface)] = sres
        for sres in self._parts.values():
            sres.release()
        self._parts = keep
        return [keep[id(s)] for s in surfaces]

    def _resources_of(self, surface) -> resources.SurfaceResources:
        if self._surface is not None and self._surface.surface is surface:
            return self._surface
        part = self._parts.get(id(surface))
        return part if part is not None and part.surface is surface else self._surface_resources(surface)

    def layer_resources(self, layer, surface, *, part: str = "main"):
        """(description, resources) of a layer (``part="halo"``: its halo), built on first use."""
        if part == "main" and isinstance(layer, DecalLayer):
            self.check_decal_count(layer.expected_count(surface))
        desc = layer.describe(surface) if part == "main" else layer.halo_description(surface)
        self._free_dead_layers()
        key = (id(layer), part)
        sres = self._resources_of(surface)
        entry = self._layers.get(key)
        if entry is not None and entry.ref() is layer and entry.desc is desc and entry.sres is sres:
            return desc, entry.res
        if entry is not None:
            del self._layers[key]
            entry.release()
        kind = next(passes.LAYER_PASSES[c] for c in type(layer).__mro__ if c in passes.LAYER_PASSES)
        res_class = getattr(resources, kind[0]) if isinstance(kind[0], str) else kind[0]
        res = res_class.build(self, desc, sres)
        # the finalizer holds the list, not the renderer: a dropped renderer is not kept alive
        entry = _LayerEntry(weakref.ref(layer), desc, res, sres, weakref.finalize(layer, self._dead.append, key))
        entry.finalizer.atexit = False
        self._layers[key] = entry
        return desc, res

    def _free_dead_layers(self) -> None:
        """Free the resources of layers that died since the last call (a finalizer only notes
        the key: it may run in any thread, at any time, and GPU calls belong under the lock)."""
        while self._dead:
            key = self._dead.pop()
            entry = self._layers.get(key)
            if entry is not None and entry.ref() is None:
                del self._layers[key]
                entry.release()

    def check_decal_count(self, n) -> None:
        """Refuse, before placing anything, a decal count the device cannot hold in one buffer."""
        limit = self.ctx.limits["max-storage-buffer-binding-size"] // resources.DECAL_RECORD_BYTES
        if n is not None and n > limit:
            raise DecalmapsError(
                f"{n:,} decals in one layer exceed this GPU's limit of {limit:,} "
                f"(max-storage-buffer-binding-size {self.ctx.limits['max-storage-buffer-binding-size']:,} "
                f"bytes, {resources.DECAL_RECORD_BYTES} per decal); split them into several layers"
            )

    def _release_layers(self) -> None:
        for entry in self._layers.values():
            entry.release()
        self._layers.clear()
        self._dead.clear()

    @_synchronized
    def release_layer(self, layer) -> None:
        """Free the GPU memory held for ``layer`` (it is rebuilt if the layer is drawn again)."""
        for part in ("main", "halo"):
            entry = self._layers.pop((id(layer), part), None)
            if entry is not None:
                entry.release()

    @_synchronized
    def layer_memory(self, layer) -> int:
        """Bytes of GPU memory this renderer allocated for a layer (after a render)."""
        return sum(e.res.nbytes for k, e in self._layers.items() if k[0] == id(layer) and e.ref() is layer)

    @_synchronized
    def release(self) -> None:
        """Free the GPU memory this renderer holds (targets, layer and surface resources)."""
        self._release_layers()
        if self._surface is not None:
            self._surface.release()
            self._surface = None
        for sres in self._parts.values():
            sres.release()
        self._parts = {}
        if self._lens is not None:
            self._lens.release()
            self._lens = None
        if self._final is not None:
            self._final.destroy()
        self.targets.release()

    # ------------------------------------------------------------------ frame
    def _camera_value(self, scene, cam, sres) -> dict:
        """The camera field of this frame (plan.camera_record's inputs, in the GPU's world)."""
        extent = scene.extent
        cam.near_far(extent.center, extent.radius)  # refuses a camera too far to draw anything
        return {
            "eye": sres.to_gpu(cam.position).tolist(),
            "target": sres.to_gpu(cam.target).tolist(),
            "up": [float(x) for x in cam.up],
            "fov": float(cam.fov),
            "center": sres.to_gpu(extent.center).tolist(),
            "radius": float(extent.radius / sres.scale),
            "viewport": [self.targets.width, self.targets.height],
        }

    @_synchronized
    def render(self, scene, *, camera=None, read: bool = True):
        """Draw ``scene`` (from ``camera`` or the scene's) and return (h, w, 4) uint8 RGBA."""
        # an unmoved default camera is refitted to this frame's aspect (a legend beside the render,
        # a window or a page of another shape than the one it was fitted for)
        cam = camera or scene.camera.for_aspect(self.width / self.height)
        # several parts share one GPU world frame (their union's); one surface keeps its own
        frame = (scene.extent.center, scene.extent.radius) if scene.parts else None
        sres = self._surface_resources(scene.surface, frame)
        parts = [
            (part_scene(scene, p), r)
            for p, r in zip(scene.parts, self._part_resources([p.surface for p in scene.parts], frame))
        ]
        self.camera_value = self._camera_value(scene, cam, sres)
        camera_record = plan.camera_record(self.camera_value)
        gpu.write(self.device, self.camera_buffer, camera_record)
        for view, r in [*parts, (scene, sres)]:
            surface_params = record("SurfaceParams")
            surface_params["color"] = view.surface_color
            gpu.write(self.device, r.params, surface_params)
        gpu.write(self.device, self.shade_buffer, passes.shade_record(scene))
        gpu.write(self.device, self.shade_over_buffer, passes.shade_record(scene, over=True))

        drawn = self._drawn(scene, scene.layers)
        enc = plan.Recorder()
        if parts:  # every part's depth first, then each part where it is in front
            for k, (_, r) in enumerate([*parts, (scene, sres)]):
                passes.encode_gbuffer(self, enc, r, load_depth=k > 0)
        for k, (view, r) in enumerate(parts):
            self.encode_surface(enc, view, r, self._drawn(view, view.layers), cam, front=True, over=k > 0)
        self.encode_surface(enc, scene, sres, drawn, cam, front=bool(parts), over=bool(parts), tag=True)
        # edge AA on the main frame, while the G-buffer is its own (a lens redraws it); the
        # lenses' insides are composited after it, not anti-aliased
        if self.edge_aa:
            whole = (0, 0, self.targets.width, self.targets.height)
            passes.encode_edge_aa(self, enc, whole if self.portable else passes.screen_rect(self, sres, camera_record))
        if any(lens.visible for lens in scene.lenses):
            from .lens_pass import encode_lenses

            encode_lenses(self, enc, scene, sres, cam, front=bool(parts))
        if self._final is not None:
            rp = enc.begin_render_pass(color_attachments=[gpu.attachment(self._final_view)])
            passes.draw(rp, self.pipeline("downsample"), self.down_bind_group, 3)
        self.plan = enc.finish(output=self._final or self.targets.textures["output"])
        plan.play(self.device, self.plan)
        self.last_camera = cam.copy()  # the scene's camera may move before a pick (a wheel's zoom)
        self._last = (
            scene.surface,
            sres,
            {id(layer): res for _, layer, _, res in drawn if isinstance(layer, DecalLayer)},
        )
        return self.read_output() if read else None

    def _drawn(self, scene, layers) -> list:
        """(pass function, layer, description, resources) of the visible layers, built now."""
        drawn = []
        for layer in layers:
            if getattr(layer, "visible", True):
                desc, res = self.layer_resources(layer, scene.surface)
                draw = next(passes.LAYER_PASSES[c][1] for c in type(layer).__mro__ if c in passes.LAYER_PASSES)
                drawn.append((draw, layer, desc, res))
        return drawn

    def encode_surface(self, enc, scene, sres, drawn, cam, *, front=False, over=False, view=None, tag=False) -> None:
        """One surface's G-buffer, its layers, and its lit colour into the output (or ``view``).
        ``front``: only where it is in front of the depth already drawn (several parts);
        ``over``: keep the output where this surface is not (later parts); ``tag``: mark each
        layer's passes in the plan with the layer's index in ``scene.layers`` (the page's
        layer toggles skip them)."""
        passes.encode_gbuffer(self, enc, sres, front=front)
        for draw, layer, desc, res in drawn:
            if tag:
                enc.layer = next(i for i, other in enumerate(scene.layers) if other is layer)
            draw(self, enc, layer, desc, res, cam, scene)
            enc.layer = None
        passes.encode_shade(self, enc, over=over, view=view)

    @_synchronized
    def radius_scale(self, layer) -> float:
        """The zoom law's radius factor the last frame drew ``layer`` with (1 without a law)."""
        if self._last is None or id(layer) not in self._last[2]:
            raise DecalmapsError("radius_scale() needs a frame that drew this decal layer")
        return self._last[2][id(layer)].radius_scale

    @_synchronized
    def pick(self, scene, x: float, y: float) -> dict | None:
        """What the last frame of ``scene`` shows at pixel (x, y); see :func:`decalmaps.render.picking.pick`."""
        from .picking import pick

        return pick(self, scene, x, y)

    @_synchronized
    def decal_coordinates(self, scene, layer, *, camera=None) -> dict:
        """Per-pixel radial coordinate and uv of a decal layer, in float32, straight from the
        parametrization (no texture, no 8-bit output): for studies and tests.

        Returns ``r`` (h, w) and ``uv`` (h, w, 2), NaN where no decal's sphere covers the pixel
        (where several do, the last in draw order), plus the G-buffer of :meth:`read_gbuffer`.
        """
        if layer not in scene.layers or not isinstance(layer, DecalLayer):
            raise DecalmapsError("decal_coordinates needs a DecalLayer of the scene")
        self.render(scene, camera=camera, read=False)
        desc, res = self.layer_resources(layer, scene.surface)
        group = res.bind_group or self.bind_group("decal_direct", **res.bindings)
        if self._debug_texture is None:
            import wgpu

            self._debug_texture = self.device.create_texture(
                size=(self.targets.width, self.targets.height, 1),
                format=resources.FORMATS["debug"],
                usage=gpu.TEX_TARGET | wgpu.TextureUsage.COPY_SRC,
            )
        enc = self.device.create_command_encoder()
        rp = enc.begin_render_pass(
            color_attachments=[gpu.attachment(self._debug_texture.create_view())],
            depth_stencil_attachment={"view": self.targets.views["depth"], "depth_read_only": True},
        )
        rp.set_pipeline(self.pipeline("decal_debug"))
        rp.set_bind_group(0, group)
        rp.draw(6, res.n)
        rp.end()
        self.device.queue.submit([enc.finish()])
        out = self._read(self._debug_texture, 16, np.float32, 4).astype(np.float64)
        hit = out[..., 3] > 0.5
        g = self.read_gbuffer()
        g["r"] = np.where(hit, out[..., 0] * self._last[1].scale, np.nan)
        g["uv"] = np.where(hit[..., None], out[..., 1:3], np.nan)
        return g

    # ------------------------------------------------------------------ read-back
    def _read(self, tex, bytes_per_texel, dtype, channels):
        w, h = self.targets.width, self.targets.height
        raw = gpu.read_texture(self.device, tex, w, h, bytes_per_texel)
        return np.frombuffer(raw, dtype=dtype).reshape(h, w, channels)

    @_synchronized
    def read_output(self) -> np.ndarray:
        """The last frame as (h, w, 4) uint8 RGBA (averaged down from the supersampled frame)."""
        if self._final is not None:
            raw = gpu.read_texture(self.device, self._final, self.width, self.height, 4)
            return np.frombuffer(raw, np.uint8).reshape(self.height, self.width, 4).copy()
        return self._read(self.targets.textures["output"], 4, np.uint8, 4).copy()

    @_synchronized
    def read_albedo(self) -> np.ndarray:
        """The composited, unlit colour of the last frame, (h, w, 4) float32 premultiplied."""
        return self._read(self.targets.textures["albedo"], 8, np.float16, 4).astype(np.float32)

    @_synchronized
    def read_gbuffer(self) -> dict:
        """The last frame's G-buffer in the surface's own coordinates.

        Returns a dict with ``position`` and ``normal`` (h, w, 3) float64, ``face`` (h, w) int64
        triangle id (-1 on the background) and ``bary`` (h, w, 3).
        """
        if self._last is None:
            raise DecalmapsError("nothing rendered yet")
        t = self.targets.textures
        pos = self._read(t["position"], 16, np.float32, 4)
        nrm = self._read(t["normal"], 16, np.float32, 4)
        face = self._read(t["face"], 16, np.uint32, 4)
        b12 = face[..., 1:3].copy().view(np.float32).astype(np.float64)
        bary = np.concatenate([1.0 - b12.sum(-1, keepdims=True), b12], axis=-1)
        return {
            "position": self._last[1].from_gpu(pos[..., :3]),
            "normal": nrm[..., :3].astype(np.float64),
            "face": face[..., 0].astype(np.int64) - 1,
            "bary": bary,
        }
