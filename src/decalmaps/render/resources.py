"""Typed GPU resources: what the renderer keeps per surface, per layer and per frame.

Each class is built from a description (``scene/layers``) by its ``build`` function and holds
every buffer, texture and bind group it made in named fields, so nothing is created lazily or
looked up by a string key, and :meth:`release` frees exactly what was allocated.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..core.errors import DecalmapsError
from . import gpu
from .layout import NAN_SENTINEL, record

__all__ = [
    "Targets",
    "SurfaceResources",
    "ColormapResources",
    "DecalResources",
    "PointResources",
    "FORMATS",
    "surface_arrays",
    "colormap_arrays",
    "point_arrays",
    "decal_arrays",
    "event_times",
    "zoom_record",
    "events_record",
]

#: texture formats of the G-buffer and the passes' targets
FORMATS = {
    "position": "rgba32float",
    "normal": "rgba32float",
    "face": "rgba32uint",
    "albedo": "rgba16float",
    "shading": "rgba16float",
    "depth": "depth32float",
    "output": "rgba8unorm",
    "lit": "rgba8unorm",  # the frame as the edge AA reads it (a copy of the output)
    "aa_mask": "depth16unorm",  # the edge AA's candidate pixels (edge_mark.wgsl)
    "sm": "r32uint",
    "acc": "rgba16float",
    "debug": "rgba32float",
    "pick": "rgba32uint",
    "final": "rgba8unorm",  # supersampling's downsampled output
}


#: the frame's targets (Targets.build): the G-buffer, the output, and the edge AA's copy and mask
TARGETS = ("position", "normal", "face", "albedo", "shading", "depth", "lit", "output", "aa_mask")
_TEXEL_BYTES = {
    "rgba32float": 16,
    "rgba32uint": 16,
    "rgba16float": 8,
    "depth32float": 4,
    "rgba8unorm": 4,
    "depth16unorm": 2,
}
#: bytes per pixel of the frame's targets (G-buffer 64, lit and output 8, the AA mask 2)
BYTES_PER_PIXEL = sum(_TEXEL_BYTES[FORMATS[name]] for name in TARGETS)
#: bytes of one decal record on the GPU
DECAL_RECORD_BYTES = 64


def _destroy(*objs):
    for obj in objs:
        if obj is not None and hasattr(obj, "destroy"):
            obj.destroy()


# ---------------------------------------------------------------------- arrays, before any GPU
# What the build functions upload, as plain numpy: the renderer and the web export
# (app/export.py) fill their buffers from the same arrays.
def surface_arrays(surface, frame=None):
    """(origin, scale, positions (n, 4) f4, normals (n, 4) f4, faces u4): the surface in the GPU's
    world frame, world = (surface coordinates - origin) / scale; ``frame`` (origin, scale) is
    shared by several surfaces in one scene, else the surface's own centre and radius."""
    origin, scale = (surface.center, surface.radius) if frame is None else (np.asarray(frame[0]), float(frame[1]))
    if not (np.isfinite(scale) and scale > 0):
        raise DecalmapsError(f"the surface has no extent to draw (bounding radius {scale})")
    pos = np.ones((surface.n_vertices, 4), np.float32)
    pos[:, :3] = (surface.vertices - origin) / scale
    nrm = np.zeros((surface.n_vertices, 4), np.float32)
    nrm[:, :3] = surface.normals
    return origin, scale, pos, nrm, surface.faces.astype(np.uint32).ravel()


def colormap_arrays(desc):
    """(ColormapParams record, values f4 with NaN as the sentinel, LUT (k, 4) f4); the values
    and range are the description's shader ones (scaled positions under a non-linear norm)."""
    shader_values = desc.shader_values
    values = np.where(np.isnan(shader_values), NAN_SENTINEL, shader_values).astype(np.float32)
    u = record("ColormapParams")
    u["lo"], u["hi"], u["opacity"], u["bands"] = desc.shader_clim[0], desc.shader_clim[1], desc.opacity, desc.n_colors
    u["nan_color"] = desc.nan_color
    u["per_face"], u["categorical"], u["lut_size"] = desc.per_face, desc.categorical, len(desc.lut)
    return u, values, np.asarray(desc.lut, np.float32)


def event_times(times, n: int):
    """(per-record event times in f4, their origin): the times relative to the first, so float32
    keeps their spacing however far they lie from 0 (the clock is written relative to the same
    origin, ``events_record``); zeros and origin 0 without events."""
    if times is None:
        return np.zeros(n, np.float32), 0.0
    t = np.asarray(times, np.float64)
    origin = float(t.min()) if len(t) else 0.0
    return (t - origin).astype(np.float32), origin


def zoom_record(law, fit_distance: float) -> np.ndarray:
    """The ZoomLaw fields of a layer's params: the law (``None``: exponent 0, no law) and the
    camera distance that frames the surface, in the GPU's world units."""
    u = record("ZoomLaw")
    if law is not None:
        u["exponent"], u["min_scale"], u["max_scale"] = law.exponent, law.min_scale, law.max_scale
        u["fit_distance"] = fit_distance
    return u


def events_record(layer, origin: float) -> np.ndarray:
    """The Events fields of a layer's params: its clock (relative to the records' time origin)
    and window; off without events or without a clock."""
    u = record("Events")
    if getattr(layer, "times", None) is not None and layer.time is not None:
        u["time"], u["window"], u["on"] = float(layer.time) - origin, layer.window, 1
    return u


def point_arrays(desc, origin, scale):
    """(PointParams record, Point records, event time origin) of a point layer; the
    per-frame fields (size scale, zoom, events) are set per frame."""
    data = record("Point", len(desc.sizes))
    data["position"] = (np.asarray(desc.positions, np.float64) - origin) / scale
    data["size"] = desc.sizes
    data["color"] = desc.colors
    data["time"], time_origin = event_times(desc.times, len(data))
    params = record("PointParams")
    params["size_scale"] = 1.0
    return params, data, time_origin


def decal_arrays(desc, ds, origin, scale):
    """(DecalParams record, Decal records of ``ds`` in draw order, deformation field (m, 4) f4,
    event time origin) of a decal layer's description; per-frame parameters (estimator, zoom,
    events) are set per frame."""
    data = record("Decal", len(ds))
    data["center"] = (np.asarray(ds.center, np.float64) - origin) / scale
    data["radius"] = ds.radius / scale
    data["normal"] = ds.normal
    data["image"] = ds.decal_index
    data["tangent"] = ds.tangent_u
    data["opacity"] = ds.opacity
    data["tint"] = ds.tint
    data["time"], time_origin = event_times(ds.data.get("_time"), len(ds))
    field_values = np.zeros((1 if desc.deform_values is None else len(desc.deform_values), 4), np.float32)
    if desc.deform_values is not None:  # only directions matter: a unit-sized field keeps float32 range
        top = float(np.abs(desc.deform_values).max())
        field_values[:, :3] = desc.deform_values / (top if top > 0 else 1.0)
    params = record("DecalParams")
    params["deform"], params["deform_per_face"] = desc.deform_values is not None, desc.deform_per_face
    params["normal_guard"], params["cos_max_angle"] = (
        desc.max_angle is not None,
        np.cos(np.radians(desc.max_angle or 180.0)),
    )
    params["isophotic_b"] = desc.b
    return params, data, field_values, time_origin


@dataclass
class Targets:
    """The frame's render targets at one size, and their views."""

    width: int
    height: int
    textures: dict
    views: dict

    @classmethod
    def build(cls, device, width, height) -> "Targets":
        import wgpu

        copy = wgpu.TextureUsage.COPY_SRC
        textures = {
            name: gpu.texture(
                device,
                size=(width, height, 1),
                format=FORMATS[name],
                usage=gpu.TEX_TARGET
                | (0 if name in ("shading", "depth") else copy)  # the AA mask: read back by its test
                | (wgpu.TextureUsage.COPY_DST if name == "lit" else 0),  # the edge AA's copy of the frame
            )
            for name in TARGETS
        }
        return cls(width, height, textures, {k: gpu.view(t) for k, t in textures.items()})

    def release(self):
        _destroy(*self.textures.values())


@dataclass
class SurfaceResources:
    surface: object
    # GPU world = (surface coordinates - origin) / scale: a unit-sized frame at the origin, so
    # any finite float64 coordinates (1e-20 or 1e25 across) keep their float32 digits
    origin: np.ndarray
    scale: float
    n_faces: int
    positions: object
    normals: object
    faces: object
    params: object  # SurfaceParams uniform
    bind_group: object = None
    bbox: np.ndarray = None  # (2, 3) GPU-world bounding box, made on first use (edge AA)

    @classmethod
    def build(cls, renderer, surface, *, frame=None) -> "SurfaceResources":
        """``frame``: (origin, scale) of the GPU world shared by a scene's parts; the surface's own
        centre and bounding radius by default."""
        device = renderer.device
        origin, scale, pos, nrm, faces = surface_arrays(surface, frame)
        res = cls(
            surface,
            origin,
            scale,
            surface.n_faces,
            gpu.storage(device, pos),
            gpu.storage(device, nrm),
            gpu.storage(device, faces),
            gpu.uniform(device, record("SurfaceParams")),
        )
        res.bind_group = renderer.bind_group(
            "gbuffer",
            u_camera=renderer.camera_buffer,
            u_surface=res.params,
            sb_positions=res.positions,
            sb_normals=res.normals,
            sb_faces=res.faces,
        )
        return res

    def in_frame(self, frame) -> bool:
        """Whether these resources use ``frame`` (None: the surface's own)."""
        origin, scale = (self.surface.center, self.surface.radius) if frame is None else frame
        return bool(np.array_equal(self.origin, origin) and self.scale == scale)

    def to_gpu(self, points) -> np.ndarray:
        """Surface coordinates -> the GPU's world frame."""
        return (np.asarray(points, np.float64) - self.origin) / self.scale

    def from_gpu(self, points) -> np.ndarray:
        return np.asarray(points, np.float64) * self.scale + self.origin

    def release(self):
        _destroy(self.positions, self.normals, self.faces, self.params)


@dataclass
class ColormapResources:
    bind_group: object
    buffers: tuple
    nbytes: int

    @classmethod
    def build(cls, renderer, desc, sres) -> "ColormapResources":
        if len(desc.lut) < 2 and not desc.categorical:
            raise DecalmapsError("a continuous colour map needs at least 2 colours")
        device = renderer.device
        u, values, lut = colormap_arrays(desc)
        bufs = (gpu.uniform(device, u), gpu.storage(device, values), gpu.storage(device, lut))
        bg = renderer.bind_group(
            "colormap",
            u_cmap=bufs[0],
            t_face=renderer.targets.views["face"],
            sb_faces=sres.faces,
            sb_values=bufs[1],
            sb_lut=bufs[2],
        )
        return cls(bg, bufs, values.nbytes + desc.lut.nbytes)

    def release(self):
        _destroy(*self.buffers)


@dataclass
class PointResources:
    n: int
    params: np.ndarray  # PointParams record as last uploaded
    uniform: object
    points: object
    bind_group: object
    nbytes: int
    records: np.ndarray = None
    time_origin: float = 0.0  # what the records' event times are relative to

    @classmethod
    def build(cls, renderer, desc, sres) -> "PointResources":
        device = renderer.device
        n = len(desc.sizes)
        params, data, time_origin = point_arrays(desc, sres.origin, sres.scale)
        uni, buf = gpu.uniform(device, params), gpu.storage(device, data)
        bg = renderer.bind_group("points", u_camera=renderer.camera_buffer, u_points=uni, sb_points=buf)
        res = cls(n, params, uni, buf, bg, data.nbytes)
        res.records, res.time_origin = data, time_origin
        return res

    def release(self):
        _destroy(self.uniform, self.points)


@dataclass
class DecalResources:
    """One decal layer (or its halo) on the GPU: the decal records, the deformation field, the
    decal map's texture array, the layer uniform, and the bindings every decal pass shares."""

    n: int
    params: np.ndarray  # DecalParams record as last uploaded
    uniform: object
    decals: object
    field: object
    texture: object
    bindings: dict  # the shared decal bindings, by name (layout._DECAL)
    static_bytes: int  # records, field, decal map
    radius_scale: float = 1.0  # the zoom law's factor of the last frame (picking reads it)
    records: np.ndarray = None  # the decal records as uploaded
    time_origin: float = 0.0  # what the records' event times are relative to
    bind_group: object = None  # direct / quads / normal passes
    sublayers: object = None  # SublayerResources for method "sublayers"
    tiles: object = None  # TileBins of the tiled direct form, made on its first frame
    form: str | None = None  # the direct method's form of the last frame: "tiled" or "raster"
    overdraw: float | None = None  # its estimated decals per frame pixel (method "direct")
    view_groups: dict = field(default_factory=dict)  # debug view name -> (view, bind group, buffers)

    @classmethod
    def build(cls, renderer, desc, sres) -> "DecalResources":
        device, limits = renderer.device, renderer.ctx.limits
        ds = desc.decals
        n = len(ds)
        renderer.check_decal_count(n)
        if desc.decal_map.n_images > limits["max-texture-array-layers"]:
            raise DecalmapsError(
                f"the decal map has {desc.decal_map.n_images} images, more than the "
                f"device's {limits['max-texture-array-layers']} array layers"
            )
        if np.any(ds.decal_index < 0) or np.any(ds.decal_index >= desc.decal_map.n_images):
            raise DecalmapsError(f"decal_index out of range for a map of {desc.decal_map.n_images} images")
        if desc.method == "sublayers":
            ds = ds.take(np.argsort(desc.sublayer, kind="stable"))  # each SM pass draws one contiguous range
        params, data, field_values, time_origin = decal_arrays(desc, ds, sres.origin, sres.scale)
        levels = desc.decal_map.mip_levels()
        uni = gpu.uniform(device, params)
        decals_buf, field_buf = gpu.storage(device, data), gpu.storage(device, field_values)
        tex = gpu.texture_array(device, levels)
        views = renderer.targets.views
        bindings = {
            "u_camera": renderer.camera_buffer,
            "u_layer": uni,
            "sb_decals": decals_buf,
            "t_position": views["position"],
            "t_normal": views["normal"],
            "t_face": views["face"],
            "sb_faces": sres.faces,
            "sb_field": field_buf,
            "t_decals": gpu.view(tex, dimension="2d-array"),
            "smp_decals": renderer.sampler,
        }
        nbytes = data.nbytes + field_values.nbytes + sum(lv.nbytes // 4 for lv in levels)  # rgba8 on the GPU
        res = cls(n, params, uni, decals_buf, field_buf, tex, bindings, nbytes)
        res.records, res.time_origin = data, time_origin
        if desc.method == "sublayers":
            from .sublayer_pass import SublayerResources

            res.sublayers = SublayerResources(renderer, desc, res)
        else:
            res.bind_group = renderer.bind_group("decal_direct", **bindings)
        return res

    def pick_pass(self, renderer) -> tuple:
        """(pipeline, bind group) of the page's picking pass over these decals (decal_pick)."""
        return renderer.pipeline("decal_pick"), renderer.bind_group("decal_pick", **self.bindings)

    @property
    def nbytes(self) -> int:
        """GPU memory held now (the tile lists grow with the view)."""
        parts = (self.sublayers, self.tiles)
        return self.static_bytes + sum(p.nbytes for p in parts if p is not None)

    def release(self):
        _destroy(self.uniform, self.decals, self.field, self.texture)
        for _, _, bufs in self.view_groups.values():
            _destroy(*bufs)
        # exact decals' patch buffers (render/exact_pass.py): False where the layer has none
        for part in (self.sublayers, self.tiles, getattr(self, "exact", None)):
            if part is not None and part is not False:
                part.release()
