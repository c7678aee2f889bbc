"""The offscreen renderer: G-buffer, layers in order, lighting, read-back.

Per frame: (1) the G-buffer pass draws the surface into world position, normal, triangle id +
barycentrics, and the surface colour (albedo, premultiplied); (2) each visible layer blends
premultiplied "over" onto the albedo, a colour-map layer as a full-screen pass over the
G-buffer, a decal layer by its method; (3) the shade pass lights the albedo and writes the
RGBA8 output. GPU resources for the surface and for each layer's description are built once
and reused while the scene's objects stay the same, so orbiting costs only the passes.

Nothing here computes data mappings: layers describe (``layers.py``), this draws.
"""

from __future__ import annotations

import numpy as np

from ..core.errors import DecalmapsError
from ..scene.layers import ColormapLayer, DecalLayer, PointLayer
from . import gpu
from .context import RenderContext

__all__ = ["Renderer"]

NAN_SENTINEL = np.float32(3e38)
ESTIMATOR_CODE = {"euclidean": 0, "cosine": 1, "isophotic": 2, "parabolic": 3}

FMT_POSITION = "rgba32float"
FMT_NORMAL = "rgba32float"
FMT_FACE = "rgba32uint"
FMT_ALBEDO = "rgba16float"
FMT_SHADING = "rgba16float"
FMT_DEPTH = "depth32float"
FMT_OUTPUT = "rgba8unorm"


class Renderer:
    """Draws a :class:`~decalmaps.Scene` offscreen.

    Parameters
    ----------
    width, height : int
        Output size in pixels.
    context : RenderContext, optional
        The GPU device; a new one by default.

    Examples
    --------
    >>> r = Renderer(width=640, height=512)  # doctest: +SKIP
    >>> rgba = r.render(scene)  # (512, 640, 4) uint8  # doctest: +SKIP
    """

    def __init__(self, *, width: int = 1280, height: int = 1024, context: RenderContext | None = None,
                 sublayer_budget_mb: float = 1024.0):
        self.ctx = context or RenderContext()
        #: GPU memory the sub-layer pipeline may use for SM-buffer layers at once; more
        #: sub-layers than fit are processed in chunks
        self.sublayer_budget = int(sublayer_budget_mb * 2**20)
        self.device = self.ctx.device
        self._surface_res = None
        self._layer_res: dict[int, tuple] = {}
        self.resize(width, height)

    # ------------------------------------------------------------------ targets
    def resize(self, width: int, height: int) -> None:
        for name, v in (("width", width), ("height", height)):
            if not isinstance(v, (int, np.integer)) or v < 1:
                raise DecalmapsError(f"{name} must be a positive integer, got {v!r}")
        max_dim = self.ctx.limits["max-texture-dimension-2d"]
        if width > max_dim or height > max_dim:
            raise DecalmapsError(f"{width}x{height} exceeds the device's texture limit {max_dim}")
        self.width, self.height = int(width), int(height)
        usage = gpu.TEX_TARGET
        size = (self.width, self.height, 1)
        mk = lambda fmt, extra=0: self.device.create_texture(size=size, format=fmt, usage=usage | extra)
        copy = self.ctx.wgpu.TextureUsage.COPY_SRC
        self.t_position = mk(FMT_POSITION, copy)
        self.t_normal = mk(FMT_NORMAL, copy)
        self.t_face = mk(FMT_FACE, copy)
        self.t_albedo = mk(FMT_ALBEDO, copy)
        self.t_shading = mk(FMT_SHADING)
        self.t_depth = mk(FMT_DEPTH)
        self.t_output = mk(FMT_OUTPUT, copy)
        self._views = {k: getattr(self, k).create_view() for k in
                       ("t_position", "t_normal", "t_face", "t_albedo", "t_shading", "t_depth", "t_output")}
        self._last = None
        self._t_debug = None
        # bind groups hold views of the old targets
        self._layer_res = {}
        for attr in ("_shade_buf", "_shade_bg"):
            self.__dict__.pop(attr, None)

    # ------------------------------------------------------------------ resources
    def _surface_resources(self, surface):
        if self._surface_res is not None and self._surface_res[0] is surface:
            return self._surface_res[1]
        origin = surface.center
        pos = np.ones((surface.n_vertices, 4), np.float32)
        pos[:, :3] = surface.vertices - origin
        nrm = np.zeros((surface.n_vertices, 4), np.float32)
        nrm[:, :3] = surface.normals
        res = {
            "origin": origin,
            "n_faces": surface.n_faces,
            "positions": gpu.storage(self.device, pos),
            "normals": gpu.storage(self.device, nrm),
            "faces": gpu.storage(self.device, surface.faces.astype(np.uint32).ravel()),
        }
        self._surface_res = (surface, res)
        self._layer_res.clear()
        return res

    def _layer_resources(self, layer, surface, sres, *, part: str = "main"):
        desc = layer.describe(surface) if part == "main" else layer.halo_description(surface)
        key = id(layer) if part == "main" else (id(layer), part)
        cached = self._layer_res.get(key)
        if cached is not None and cached[0] is layer and cached[1] is desc:
            return desc, cached[2]
        if isinstance(layer, ColormapLayer):
            res = self._colormap_resources(desc, sres)
        elif isinstance(layer, PointLayer):
            res = self._point_resources(desc, sres)
        else:
            res = self._decal_resources(desc, sres)
        self._layer_res[key] = (layer, desc, res)
        return desc, res

    def _colormap_resources(self, desc, sres):
        values = np.where(np.isnan(desc.values), NAN_SENTINEL, desc.values).astype(np.float32)
        params = np.zeros(12, np.float32)
        params[0:4] = [desc.clim[0], desc.clim[1], desc.opacity, desc.n_colors]
        params[4:8] = desc.nan_color
        flags = params[8:12].view(np.uint32)
        flags[:3] = [int(desc.per_face), int(desc.categorical), len(desc.lut)]
        if len(desc.lut) < 2 and not desc.categorical:
            raise DecalmapsError("a continuous colour map needs at least 2 colours")
        uniform = gpu.uniform(self.device, params)
        values_buf = gpu.storage(self.device, values)
        lut_buf = gpu.storage(self.device, np.asarray(desc.lut, np.float32))
        bg = gpu.bind_group(self.device, self._pipeline("colormap")[1], [
            uniform, self._views["t_face"], sres["faces"], values_buf, lut_buf])
        return {"bind_group": bg, "keep": (uniform, values_buf, lut_buf)}

    def _point_resources(self, desc, sres):
        n = len(desc.sizes)
        data = np.empty((n, 8), np.float32)
        data[:, 0:3] = desc.positions - sres["origin"]
        data[:, 3] = desc.sizes
        data[:, 4:8] = desc.colors
        buf = gpu.storage(self.device, data)
        params = np.array([1.0, 0, 0, 0], np.float32)
        uniform = gpu.uniform(self.device, params)
        bg = gpu.bind_group(self.device, self._pipeline("points")[1], [self._camera_buf, uniform, buf])
        return {"bind_group": bg, "n": n, "uniform": uniform, "params": params, "keep": (buf,), "bytes": data.nbytes}

    def _decal_resources(self, desc, sres):
        ds = desc.decals
        n = len(ds)
        if n * 64 > self.ctx.limits["max-storage-buffer-binding-size"]:
            raise DecalmapsError(f"{n} decals exceed the device's storage-buffer limit")
        if desc.decal_map.n_images > self.ctx.limits["max-texture-array-layers"]:
            raise DecalmapsError(f"the decal map has {desc.decal_map.n_images} images, more than the "
                                 f"device's {self.ctx.limits['max-texture-array-layers']} array layers")
        if np.any(ds.decal_index < 0) or np.any(ds.decal_index >= desc.decal_map.n_images):
            raise DecalmapsError(f"decal_index out of range for a map of {desc.decal_map.n_images} images")
        if desc.method == "sublayers":
            # grouped by sub-layer; each SM pass draws one contiguous instance range
            ds = ds.take(np.argsort(desc.sublayer, kind="stable"))
        data = np.empty((n, 16), np.float32)
        data[:, 0:3] = ds.center - sres["origin"]
        data[:, 3] = ds.radius
        data[:, 4:7] = ds.normal
        data[:, 7] = ds.decal_index
        data[:, 8:11] = ds.tangent_u
        data[:, 11] = ds.opacity
        data[:, 12:16] = ds.tint
        decals_buf = gpu.storage(self.device, data)
        if desc.deform_values is not None:
            field = np.zeros((len(desc.deform_values), 4), np.float32)
            field[:, :3] = desc.deform_values
        else:
            field = np.zeros((1, 4), np.float32)
        field_buf = gpu.storage(self.device, field)
        levels = desc.decal_map.mip_levels()
        tex = gpu.texture_array(self.device, levels)
        params = np.zeros(8, np.float32)
        flags = params[0:4].view(np.uint32)
        flags[:] = [ESTIMATOR_CODE[desc.estimator], int(desc.deform_values is not None),
                    int(desc.deform_per_face), int(desc.max_angle is not None)]
        params[4:8] = [desc.b, np.cos(np.radians(desc.max_angle or 180.0)), 1.0, 0.0]
        uniform = gpu.uniform(self.device, params)
        resources = [self._camera_buf, uniform, decals_buf, self._views["t_position"], self._views["t_normal"],
                     self._views["t_face"], sres["faces"], field_buf, tex.create_view(dimension="2d-array"),
                     gpu.linear_sampler(self.device)]
        res = {"n": n, "uniform": uniform, "params": params, "decals": decals_buf, "resources": resources,
               "keep": (field_buf, tex),
               "bytes": data.nbytes + field.nbytes + sum(l.nbytes // 4 for l in levels)}  # rgba8 on the GPU
        if desc.method == "sublayers":
            from .sublayer_pass import SublayerResources

            res["sublayers"] = SublayerResources(self, desc, res)
            res["bytes"] += res["sublayers"].bytes
        else:
            res["bind_group"] = gpu.bind_group(self.device, self._pipeline("decal_direct")[1], resources)
        return res

    # ------------------------------------------------------------------ pipelines
    def _pipeline(self, name):
        key = name
        if key not in self.ctx.pipelines:
            self.ctx.pipelines[key] = gpu.build_pipeline(self.device, name, {
                "position": FMT_POSITION, "normal": FMT_NORMAL, "face": FMT_FACE,
                "albedo": FMT_ALBEDO, "shading": FMT_SHADING, "depth": FMT_DEPTH, "output": FMT_OUTPUT,
                "sm": "r32uint", "acc": "rgba16float", "debug": "rgba32float"})
        return self.ctx.pipelines[key]

    # ------------------------------------------------------------------ frame
    def _camera_uniform(self, scene, camera, origin):
        from ..scene.camera import look_at

        cam = camera or scene.camera
        eye = cam.position - origin
        view = look_at(eye, cam.target - origin, cam.up)
        near, far = cam.near_far(scene.surface.center, scene.surface.radius)
        proj = cam.projection_matrix(self.width / self.height, near, far)
        data = np.zeros(56, np.float32)
        data[0:16] = (proj @ view).T.ravel()  # WGSL matrices are column-major
        data[16:32] = view.T.ravel()
        data[32:48] = proj.T.ravel()
        data[48:51] = eye
        data[52:56] = [self.width, self.height, near, far]
        return data

    def render(self, scene, *, camera=None, read: bool = True):
        """Draw ``scene`` (from ``camera`` or the scene's) and return (h, w, 4) uint8 RGBA."""
        device = self.device
        sres = self._surface_resources(scene.surface)
        cam_data = self._camera_uniform(scene, camera, sres["origin"])
        if not hasattr(self, "_camera_buf"):
            self._camera_buf = gpu.uniform(device, cam_data)
        device.queue.write_buffer(self._camera_buf, 0, cam_data)

        surf_params = np.asarray(scene.surface_color, np.float32)
        if "surface_params" not in sres:
            sres["surface_params"] = gpu.uniform(device, surf_params)
            sres["gbuffer_bg"] = gpu.bind_group(device, self._pipeline("gbuffer")[1], [
                self._camera_buf, sres["surface_params"], sres["positions"], sres["normals"], sres["faces"]])
        device.queue.write_buffer(sres["surface_params"], 0, surf_params)

        layers = []
        for layer in scene.layers:
            if getattr(layer, "visible", True):
                layers.append((layer, *self._layer_resources(layer, scene.surface, sres)))

        enc = device.create_command_encoder()
        v = self._views
        # 1. G-buffer
        rp = enc.begin_render_pass(
            color_attachments=[gpu.attachment(v["t_position"]), gpu.attachment(v["t_normal"]),
                               gpu.attachment(v["t_face"]), gpu.attachment(v["t_albedo"]),
                               gpu.attachment(v["t_shading"])],
            depth_stencil_attachment={"view": v["t_depth"], "depth_clear_value": 1.0,
                                      "depth_load_op": "clear", "depth_store_op": "store"})
        rp.set_pipeline(self._pipeline("gbuffer")[0])
        rp.set_bind_group(0, sres["gbuffer_bg"])
        rp.draw(3 * sres["n_faces"], 1)
        rp.end()
        # 2. layers, in order
        for layer, desc, res in layers:
            if isinstance(layer, ColormapLayer):
                rp = enc.begin_render_pass(color_attachments=[gpu.attachment(v["t_albedo"], load=True)])
                rp.set_pipeline(self._pipeline("colormap")[0])
                rp.set_bind_group(0, res["bind_group"])
                rp.draw(3, 1)
                rp.end()
            elif isinstance(layer, PointLayer):
                self._encode_points(enc, layer, res, camera or scene.camera, scene)
            elif isinstance(layer, DecalLayer):
                if layer.halo is not None:
                    _, halo = self._layer_resources(layer, scene.surface, sres, part="halo")
                    self._update_decal_params(layer, halo, camera or scene.camera, scene)
                    self._encode_direct(enc, halo)
                self._update_decal_params(layer, res, camera or scene.camera, scene)
                if "sublayers" in res:
                    res["sublayers"].encode(enc)
                elif layer.normal_map:
                    self._encode_direct(enc, res, pipeline="decal_normal", target="t_shading")
                elif layer.method == "quads":
                    self._encode_direct(enc, res, pipeline="decal_quads")
                else:
                    self._encode_direct(enc, res)
        # 3. shade
        shade = np.zeros(12, np.float32)
        lt = scene.lighting
        shade[0:4] = [lt.ambient, lt.diffuse, lt.specular, lt.shininess]
        shade[4:8] = scene.background
        shade[8:12].view(np.uint32)[0] = int(lt.enabled)
        if not hasattr(self, "_shade_buf"):
            self._shade_buf = gpu.uniform(device, shade)
            self._shade_bg = gpu.bind_group(device, self._pipeline("shade")[1], [
                self._camera_buf, self._shade_buf, v["t_albedo"], v["t_position"], v["t_shading"], v["t_face"]])
        device.queue.write_buffer(self._shade_buf, 0, shade)
        rp = enc.begin_render_pass(color_attachments=[gpu.attachment(v["t_output"])])
        rp.set_pipeline(self._pipeline("shade")[0])
        rp.set_bind_group(0, self._shade_bg)
        rp.draw(3, 1)
        rp.end()
        device.queue.submit([enc.finish()])
        self._last = {"origin": sres["origin"], "surface": scene.surface}
        if not read:
            return None
        return self.read_output()

    def decal_coordinates(self, scene, layer, *, camera=None) -> dict:
        """Per-pixel radial coordinate and uv of a decal layer, in float32, straight from the
        parametrization (no texture, no 8-bit output): for studies and tests.

        Returns ``r`` (h, w) and ``uv`` (h, w, 2), NaN where no decal's sphere covers the pixel
        (where several do, the last in draw order), plus the G-buffer of :meth:`read_gbuffer`.
        """
        if layer not in scene.layers or not isinstance(layer, DecalLayer):
            raise DecalmapsError("decal_coordinates needs a DecalLayer of the scene")
        self.render(scene, camera=camera, read=False)
        sres = self._surface_res[1]
        desc, res = self._layer_resources(layer, scene.surface, sres)
        if "bind_group" not in res:  # a sub-layer layer: build the direct bind group for it
            res["bind_group"] = gpu.bind_group(self.device, self._pipeline("decal_direct")[1], res["resources"])
        if getattr(self, "_t_debug", None) is None:
            self._t_debug = self.device.create_texture(size=(self.width, self.height, 1), format="rgba32float",
                                                       usage=gpu.TEX_TARGET | self.ctx.wgpu.TextureUsage.COPY_SRC)
        enc = self.device.create_command_encoder()
        rp = enc.begin_render_pass(color_attachments=[gpu.attachment(self._t_debug.create_view())],
                                   depth_stencil_attachment={"view": self._views["t_depth"], "depth_read_only": True})
        rp.set_pipeline(self._pipeline("decal_debug")[0])
        rp.set_bind_group(0, res["bind_group"])
        rp.draw(6, res["n"])
        rp.end()
        self.device.queue.submit([enc.finish()])
        out = self._read(self._t_debug, 16, np.float32, 4).astype(np.float64)
        hit = out[..., 3] > 0.5
        g = self.read_gbuffer()
        g["r"] = np.where(hit, out[..., 0], np.nan)
        g["uv"] = np.where(hit[..., None], out[..., 1:3], np.nan)
        return g

    def layer_memory(self, layer) -> int:
        """Bytes of GPU memory this renderer allocated for a layer (after a render)."""
        total = 0
        for key in (id(layer), (id(layer), "halo")):
            cached = self._layer_res.get(key)
            total += 0 if cached is None else int(cached[2].get("bytes", 0))
        return total

    def _encode_points(self, enc, layer, res, cam, scene):
        from ..scene.camera import Camera

        scale = 1.0
        if layer.zoom is not None:
            fit = Camera.fit_distance(scene.surface.radius, cam.fov, self.width / self.height)
            scale = 1.0 / layer.zoom.scale(cam.distance, fit)
        if res["params"][0] != scale:
            res["params"][0] = scale
            self.device.queue.write_buffer(res["uniform"], 0, res["params"])
        v = self._views
        rp = enc.begin_render_pass(
            color_attachments=[gpu.attachment(v["t_albedo"], load=True)],
            depth_stencil_attachment={"view": v["t_depth"], "depth_read_only": True})
        rp.set_pipeline(self._pipeline("points")[0])
        rp.set_bind_group(0, res["bind_group"])
        rp.draw(6, res["n"])
        rp.end()

    def _encode_direct(self, enc, res, *, pipeline="decal_direct", target="t_albedo"):
        v = self._views
        rp = enc.begin_render_pass(
            color_attachments=[gpu.attachment(v[target], load=True)],
            depth_stencil_attachment={"view": v["t_depth"], "depth_read_only": True})
        rp.set_pipeline(self._pipeline(pipeline)[0])
        rp.set_bind_group(0, res["bind_group"])
        rp.draw(6, res["n"])
        rp.end()

    def _update_decal_params(self, layer, res, cam, scene):
        """Per-frame layer state: estimator, isophotic b, and the zoom law's radius scale."""
        from ..scene.camera import Camera

        scale = 1.0
        if layer.zoom is not None:
            fit = Camera.fit_distance(scene.surface.radius, cam.fov, self.width / self.height)
            scale = layer.zoom.scale(cam.distance, fit)
        layer.radius_scale = scale
        params = res["params"].copy()
        params[0:4].view(np.uint32)[0] = ESTIMATOR_CODE[layer.estimator]
        params[4], params[6], params[7] = layer.b, scale, layer.quad_offset
        if not np.array_equal(params, res["params"]):
            res["params"] = params
            self.device.queue.write_buffer(res["uniform"], 0, params)

    # ------------------------------------------------------------------ picking
    def pick(self, scene, x: float, y: float) -> dict | None:
        """What the last frame of ``scene`` shows at pixel (x, y): None on the background, else
        the surface point, the user's face and its attributes there, and for each visible decal
        layer (top first) the decal covering the point, with its data.
        """
        from ..decals import param, placement

        if self._last is None or self._last["surface"] is not scene.surface:
            raise DecalmapsError("pick() needs the scene rendered by this renderer first")
        xi, yi = int(x), int(y)
        if not (0 <= xi < self.width and 0 <= yi < self.height):
            raise DecalmapsError(f"pixel ({x}, {y}) outside the {self.width}x{self.height} image")
        face = np.frombuffer(gpu.read_texel(self.device, self.t_face, xi, yi, 16), np.uint32)
        if face[0] == 0:
            return None
        pos = np.frombuffer(gpu.read_texel(self.device, self.t_position, xi, yi, 16), np.float32)
        surf = scene.surface
        tri = int(face[0]) - 1
        b12 = face[1:3].view(np.float32).astype(np.float64)
        bary = np.array([1 - b12.sum(), b12[0], b12[1]])
        samples = placement.Samples(pos[None, :3].astype(np.float64) + self._last["origin"], np.array([tri]), bary[None])
        point = samples.points[0]
        values = {name: placement.interpolate(surf, name, samples)[0] for name in surf.attributes}
        decals = []
        for li in range(len(scene.layers) - 1, -1, -1):
            layer = scene.layers[li]
            if not isinstance(layer, DecalLayer) or not layer.visible:
                continue
            desc = layer.describe(surf)
            ds = desc.decals
            R = ds.radius * float(getattr(layer, "radius_scale", 1.0))
            near = np.flatnonzero(np.linalg.norm(ds.center - point, axis=1) <= R)
            n_p = surf.normals[surf.faces[tri]].T @ bary
            n_p /= np.linalg.norm(n_p)
            V_p = None
            if desc.deform_values is not None:  # the field at the point, as the shader interpolates it
                V = desc.deform_values.astype(np.float64)
                V_p = V[tri] if desc.deform_per_face else V[surf.faces[tri]].T @ bary
            for k in near[::-1]:  # the last drawn is on top
                uv, inside = param.decal_uv(point, n_p, ds.center[k], ds.normal[k], ds.tangent_u[k], R[k],
                                            estimator=layer.estimator, b=layer.b, V_p=V_p,
                                            max_angle=desc.max_angle)
                if not inside:
                    continue
                img = layer.decal_map.images[ds.decal_index[k]]
                s = img.shape[0]
                alpha = img[min(int((1 - uv[1]) * s), s - 1), min(int(uv[0] * s), s - 1), 3]
                if alpha * ds.opacity[k] * ds.tint[k, 3] > 0.01:
                    decals.append({"layer": li, "decal": int(k), "image": int(ds.decal_index[k]),
                                   "center": ds.center[k], "uv": uv, "data": {n: v[k] for n, v in ds.data.items()}})
                    break
        return {"pixel": (xi, yi), "point": point, "triangle": tri, "face": int(surf.face_origin[tri]),
                "bary": bary, "values": values, "decals": decals}

    def release(self) -> None:
        """Free the GPU memory this renderer holds (targets, layer and surface resources)."""
        for res in [c[2] for c in self._layer_res.values()]:
            for obj in res.get("keep", ()):
                if hasattr(obj, "destroy"):
                    obj.destroy()
        self._layer_res.clear()
        self._surface_res = None
        for name in ("t_position", "t_normal", "t_face", "t_albedo", "t_shading", "t_depth", "t_output"):
            getattr(self, name).destroy()

    # ------------------------------------------------------------------ read-back
    def _read(self, tex, bytes_per_texel, dtype, channels):
        raw = gpu.read_texture(self.device, tex, self.width, self.height, bytes_per_texel)
        return np.frombuffer(raw, dtype=dtype).reshape(self.height, self.width, channels)

    def read_output(self) -> np.ndarray:
        """The last frame as (h, w, 4) uint8 RGBA."""
        return self._read(self.t_output, 4, np.uint8, 4).copy()

    def read_albedo(self) -> np.ndarray:
        """The composited, unlit colour of the last frame, (h, w, 4) float32 premultiplied."""
        return self._read(self.t_albedo, 8, np.float16, 4).astype(np.float32)

    def read_gbuffer(self) -> dict:
        """The last frame's G-buffer in the surface's own coordinates.

        Returns a dict with ``position`` and ``normal`` (h, w, 3) float64, ``face`` (h, w) int64
        triangle id (-1 on the background) and ``bary`` (h, w, 3).
        """
        if self._last is None:
            raise DecalmapsError("nothing rendered yet")
        pos = self._read(self.t_position, 16, np.float32, 4)
        nrm = self._read(self.t_normal, 16, np.float32, 4)
        face = self._read(self.t_face, 16, np.uint32, 4)
        b12 = face[..., 1:3].copy().view(np.float32).astype(np.float64)
        bary = np.concatenate([1.0 - b12.sum(-1, keepdims=True), b12], axis=-1)
        return {
            "position": pos[..., :3].astype(np.float64) + self._last["origin"],
            "normal": nrm[..., :3].astype(np.float64),
            "face": face[..., 0].astype(np.int64) - 1,
            "bary": bary,
        }
