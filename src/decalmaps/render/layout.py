"""GPU data layouts declared once: uniform and record structs as numpy structured dtypes, each
pipeline's bindings as a named table, and the constants WGSL shares with Python.

The WGSL side is generated from these tables (:func:`prelude`): the shader files declare no
``@binding`` and no uniform struct of their own, so the binding order, the struct layout and the
constants cannot drift apart from the Python that fills them. A uniform is filled as one numpy
record (``np.zeros((), CAMERA)``, fields by name) and uploaded as its bytes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..decals import param

__all__ = [
    "STRUCTS",
    "PIPELINES",
    "Binding",
    "Pipeline",
    "CONSTANTS",
    "NAN_SENTINEL",
    "SATURATED",
    "record",
    "prelude",
]

_F4, _U4 = np.dtype("<f4"), np.dtype("<u4")
_VEC4F, _VEC4U, _MAT4 = (_F4, (4,)), (_U4, (4,)), (_F4, (4, 4))

#: WGSL struct name -> numpy dtype; every field a vec4 or mat4, so the std140-like WGSL layout
#: is the packed numpy layout (checked at import by _check_layout)
STRUCTS: dict[str, np.dtype] = {
    "Camera": np.dtype(
        [("view_proj", _MAT4), ("view", _MAT4), ("proj", _MAT4), ("eye", _VEC4F), ("viewport", _VEC4F)]
    ),  # viewport: width, height (pixels), near, far
    "SurfaceParams": np.dtype([("color", _VEC4F)]),
    "ColormapParams": np.dtype([("range", _VEC4F), ("nan_color", _VEC4F), ("flags", _VEC4U)]),
    "Decal": np.dtype(
        [("center_radius", _VEC4F), ("normal_image", _VEC4F), ("tangent_opacity", _VEC4F), ("tint", _VEC4F)]
    ),
    "DecalParams": np.dtype([("flags", _VEC4U), ("values", _VEC4F)]),
    "Point": np.dtype([("position_size", _VEC4F), ("color", _VEC4F)]),
    "PointParams": np.dtype([("values", _VEC4F)]),
    "ShadeParams": np.dtype([("light", _VEC4F), ("background", _VEC4F), ("flags", _VEC4U)]),
    "BlitParams": np.dtype([("flags", _VEC4U)]),
    "EdgeParams": np.dtype([("flags", _VEC4U)]),  # edge anti-aliasing: on
    "Chunk": np.dtype([("count", _VEC4U)]),
    "ViewParams": np.dtype([("flags", _VEC4U)]),  # debug view: mode, LUT size
    # tiled direct method: grid = tiles across, tiles down, tile size (pixels), decals;
    # size = width, height, entry capacity, tiles
    "Bins": np.dtype([("grid", _VEC4U), ("size", _VEC4U)]),
    "LensParams": np.dtype([("circle", _VEC4F), ("outline", _VEC4F), ("values", _VEC4F)]),  # cx, cy, r, border
    "ImageParams": np.dtype([("center_opacity", _VEC4F), ("flags", _VEC4U)]),  # globe centre (world), opacity; mode
    "Downsample": np.dtype([("factor", _VEC4U)]),  # supersampling factor
}

_WGSL_FIELD = {((4,), "f"): "vec4<f32>", ((4,), "u"): "vec4<u32>", ((4, 4), "f"): "mat4x4<f32>"}


def _check_layout() -> None:
    for name, dt in STRUCTS.items():
        offset = 0
        for field in dt.names:
            sub = dt.fields[field][0]
            if (sub.shape, sub.base.kind) not in _WGSL_FIELD or dt.fields[field][1] != offset:
                raise AssertionError(f"{name}.{field}: only packed vec4 / mat4 fields keep numpy = WGSL layout")
            offset += sub.itemsize


_check_layout()


def record(struct: str, n: int | None = None) -> np.ndarray:
    """A zeroed uniform record (``n`` None) or an array of ``n`` records of ``struct``."""
    return np.zeros(() if n is None else (n,), STRUCTS[struct])


def _wgsl_struct(name: str, dt: np.dtype) -> str:
    fields = "".join(f"    {f}: {_WGSL_FIELD[(dt.fields[f][0].shape, dt.fields[f][0].base.kind)]},\n" for f in dt.names)
    return f"struct {name} {{\n{fields}}};\n"


# ---------------------------------------------------------------------- constants
#: where the colour-map values are NaN the CPU writes this (WGSL compilers may assume no NaN)
NAN_SENTINEL = 3e38

#: coverage at which the tiled direct method stops adding decals under a pixel
SATURATED = 0.998

#: name -> (WGSL type, value): injected into every shader
CONSTANTS: dict[str, tuple[str, float | int]] = {
    **{f"ESTIMATOR_{name.upper()}": ("u32", code) for code, name in enumerate(param.ESTIMATORS)},
    "COSINE_SERIES_THRESHOLD": ("f32", param.COSINE_SERIES_THRESHOLD),
    "PARABOLIC_SERIES_THRESHOLD": ("f32", param.PARABOLIC_SERIES_THRESHOLD),
    "CIRCULAR_SERIES_THRESHOLD": ("f32", param.CIRCULAR_SERIES_THRESHOLD),
    "NAN_SENTINEL": ("f32", NAN_SENTINEL),
    # the tiled direct method stops a pixel at this coverage: what it leaves out is below 1/510
    "SATURATED": ("f32", SATURATED),
}


def _wgsl_const(name, kind, value) -> str:
    literal = f"{int(value)}u" if kind == "u32" else repr(float(value))
    return f"const {name}: {kind} = {literal};\n"


# ---------------------------------------------------------------------- bindings
@dataclass(frozen=True)
class Binding:
    """One binding: its WGSL name (prefix: ``u_`` uniform, ``sb_`` read-only storage, ``rw_``
    read-write storage (compute only), ``t_`` texture, ``smp_`` sampler) and type; the kind of
    layout entry follows from both."""

    name: str
    type: str
    filterable: bool = False  # a float texture sampled with filtering (not read by textureLoad)

    @property
    def kind(self) -> str:
        if self.name.startswith("u_"):
            return "uniform"
        if self.name.startswith("sb_"):
            return "storage"
        if self.name.startswith("rw_"):
            return "storage_rw"
        if self.name.startswith("smp_"):
            return "sampler"
        if self.filterable:
            return "tex_filter"
        return {
            "texture_2d<f32>": "tex_f",
            "texture_2d<u32>": "tex_u",
            "texture_depth_2d": "tex_depth",
            "texture_2d_array<f32>": "tex_arr",
            "texture_2d_array<u32>": "tex_u_arr",
        }[self.type]

    def declaration(self, index: int) -> str:
        space = {
            "uniform": "var<uniform>",
            "storage": "var<storage, read>",
            "storage_rw": "var<storage, read_write>",
        }.get(self.kind, "var")
        return f"@group(0) @binding({index}) {space} {self.name}: {self.type};\n"


@dataclass(frozen=True)
class Pipeline:
    """A render pipeline (its shader file, bindings in order, colour targets, blending, depth),
    or, with ``compute`` set to an entry point, a compute pipeline."""

    bindings: tuple[Binding, ...]
    targets: tuple[str, ...] = ()
    blend: bool = False
    depth: str | None = None  # None, "write" (less) or "test" (less-equal, read-only)
    shader: str | None = None  # default: <name>.wgsl
    compute: str | None = None  # the entry point of a compute pipeline

    def names(self) -> tuple[str, ...]:
        return tuple(b.name for b in self.bindings)


B = Binding
_CAMERA = B("u_camera", "Camera")
_DECAL = (
    _CAMERA,
    B("u_layer", "DecalParams"),
    B("sb_decals", "array<Decal>"),
    B("t_position", "texture_2d<f32>"),
    B("t_normal", "texture_2d<f32>"),
    B("t_face", "texture_2d<u32>"),
    B("sb_faces", "array<u32>"),
    B("sb_field", "array<vec4<f32>>"),
    B("t_decals", "texture_2d_array<f32>"),
    B("smp_decals", "sampler"),
)

_BINS = (
    _CAMERA,
    B("u_layer", "DecalParams"),
    B("sb_decals", "array<Decal>"),
    B("u_bins", "Bins"),
    B("rw_counts", "array<atomic<u32>>"),
    B("rw_cursor", "array<atomic<u32>>"),
    B("rw_offsets", "array<u32>"),
    B("rw_entries", "array<u32>"),
)

PIPELINES: dict[str, Pipeline] = {
    "gbuffer": Pipeline(
        (
            _CAMERA,
            B("u_surface", "SurfaceParams"),
            B("sb_positions", "array<vec4<f32>>"),
            B("sb_normals", "array<vec4<f32>>"),
            B("sb_faces", "array<u32>"),
        ),
        ("position", "normal", "face", "albedo", "shading"),
        depth="write",
    ),
    # a part of a scene of several, drawn where its depth equals the depth of all parts
    "gbuffer_front": Pipeline(
        (
            _CAMERA,
            B("u_surface", "SurfaceParams"),
            B("sb_positions", "array<vec4<f32>>"),
            B("sb_normals", "array<vec4<f32>>"),
            B("sb_faces", "array<u32>"),
        ),
        ("position", "normal", "face", "albedo", "shading"),
        depth="test",
        shader="gbuffer.wgsl",
    ),
    "colormap": Pipeline(
        (
            B("u_cmap", "ColormapParams"),
            B("t_face", "texture_2d<u32>"),
            B("sb_faces", "array<u32>"),
            B("sb_values", "array<f32>"),
            B("sb_lut", "array<vec4<f32>>"),
        ),
        ("albedo",),
        blend=True,
    ),
    "decal_direct": Pipeline(_DECAL, ("albedo",), blend=True, depth="test"),
    "decal_quads": Pipeline(_DECAL, ("albedo",), blend=True, depth="test"),
    "decal_floor": Pipeline(_DECAL, ("albedo",), blend=True, depth="test"),  # benchmarks: the raster floor
    **{
        f"bin_{step}": Pipeline(_BINS, shader="decal_bin.wgsl", compute=f"{step}_main")
        for step in ("count", "scan", "reset", "fill", "sort")
    },
    "decal_tiled": Pipeline(
        _DECAL + (B("u_bins", "Bins"), B("sb_offsets", "array<u32>"), B("sb_entries", "array<u32>")),
        ("albedo",),
        blend=True,
    ),
    "decal_normal": Pipeline(_DECAL, ("shading",), blend=True, depth="test"),
    "decal_debug": Pipeline(_DECAL, ("debug",), depth="test"),
    "decal_pick": Pipeline(_DECAL, ("pick",), depth="test"),  # the web page's picking
    "decal_view": Pipeline(
        _DECAL + (B("u_view", "ViewParams"), B("sb_lut", "array<vec4<f32>>"), B("sb_labels", "array<f32>")),
        ("albedo",),
        blend=True,
        depth="test",
    ),
    "sm_buffer": Pipeline(
        (
            _CAMERA,
            B("u_layer", "DecalParams"),
            B("sb_decals", "array<Decal>"),
            B("sb_sphere", "array<vec4<f32>>"),
            B("t_depth", "texture_depth_2d"),
        ),
        ("sm",),
        depth="write",
    ),
    "decal_sublayers": Pipeline(
        _DECAL + (B("t_sm", "texture_2d_array<u32>"), B("t_prev", "texture_2d<f32>"), B("u_chunk", "Chunk")), ("acc",)
    ),
    "composite": Pipeline((B("t_src", "texture_2d<f32>"),), ("albedo",), blend=True),
    "points": Pipeline(
        (_CAMERA, B("u_points", "PointParams"), B("sb_points", "array<Point>")), ("albedo",), blend=True, depth="test"
    ),
    "image": Pipeline(
        (
            B("u_image", "ImageParams"),
            B("t_face", "texture_2d<u32>"),
            B("t_position", "texture_2d<f32>"),
            B("sb_faces", "array<u32>"),
            B("sb_uv", "array<vec2<f32>>"),
            B("t_image", "texture_2d<f32>", filterable=True),
            B("smp_image", "sampler"),
        ),
        ("albedo",),
        blend=True,
    ),
    "downsample": Pipeline((B("u_down", "Downsample"), B("t_src", "texture_2d<f32>")), ("final",)),
    "lens": Pipeline((B("u_lens", "LensParams"), B("t_lens", "texture_2d<f32>")), ("output",), blend=True),
    "blit": Pipeline(
        (B("t_frame", "texture_2d<f32>"), B("t_overlay", "texture_2d<f32>"), B("u_blit", "BlitParams")), ("present",)
    ),
    "shade": Pipeline(
        (
            _CAMERA,
            B("u_shade", "ShadeParams"),
            B("t_albedo", "texture_2d<f32>"),
            B("t_position", "texture_2d<f32>"),
            B("t_shading", "texture_2d<f32>"),
            B("t_face", "texture_2d<u32>"),
        ),
        ("output",),
    ),
    "edge_aa": Pipeline(
        (
            _CAMERA,
            B("u_aa", "EdgeParams"),
            B("t_lit", "texture_2d<f32>"),
            B("t_position", "texture_2d<f32>"),
            B("t_normal", "texture_2d<f32>"),
            B("t_face", "texture_2d<u32>"),
        ),
        ("output",),
    ),
}


def _struct_names(pipeline: Pipeline) -> list[str]:
    used = []
    for b in pipeline.bindings:
        for name in STRUCTS:
            if name == b.type or f"<{name}>" in b.type:
                used.append(name)
    if any(b.name == "sb_decals" for b in pipeline.bindings):
        used.append("Decal")
    return list(dict.fromkeys(used))


def prelude(name: str) -> str:
    """The generated head of pipeline ``name``'s shader: constants, structs, bindings."""
    p = PIPELINES[name]
    out = ["// ---- generated by decalmaps.render.layout: constants, structs, bindings\n"]
    out += [_wgsl_const(k, *v) for k, v in CONSTANTS.items()]
    out += [_wgsl_struct(s, STRUCTS[s]) for s in _struct_names(p)]
    out += [b.declaration(i) for i, b in enumerate(p.bindings)]
    out.append("// ---- end of generated code\n")
    return "".join(out)
