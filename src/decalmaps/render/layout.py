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
    "LAYOUTS",
    "Struct",
    "PIPELINES",
    "Binding",
    "Pipeline",
    "CONSTANTS",
    "NAN_SENTINEL",
    "SATURATED",
    "record",
    "prelude",
    "wgsl_structs",
]

#: WGSL scalar / vector / matrix type -> (numpy base, shape, alignment, size) by the WGSL
#: spec's table (memory layout, "Alignment and Size"): vec3 aligns to 16 but occupies 12 bytes
_TYPES: dict[str, tuple[str, tuple[int, ...], int, int]] = {
    "f32": ("<f4", (), 4, 4),
    "u32": ("<u4", (), 4, 4),
    "i32": ("<i4", (), 4, 4),
    "vec2<f32>": ("<f4", (2,), 8, 8),
    "vec2<u32>": ("<u4", (2,), 8, 8),
    "vec3<f32>": ("<f4", (3,), 16, 12),
    "vec3<u32>": ("<u4", (3,), 16, 12),
    "vec4<f32>": ("<f4", (4,), 16, 16),
    "vec4<u32>": ("<u4", (4,), 16, 16),
    "mat4x4<f32>": ("<f4", (4, 4), 16, 64),
}


def _round_up(k: int, n: int) -> int:
    return -(-n // k) * k


@dataclass(frozen=True)
class Struct:
    """One struct declared once: ``fields`` as (name, WGSL type or the name of a struct declared
    before). ``uniform``: bound as ``var<uniform>`` (or nested in one), which asks a nested
    struct to start at a multiple of 16 and take a multiple of 16 bytes (emitted as ``@align``
    / ``@size``) and rounds the record up to 16 bytes."""

    name: str
    fields: tuple[tuple[str, str], ...]
    uniform: bool = True
    dtype: np.dtype = None  # generated
    align: int = 4  # generated: AlignOf(S) in WGSL
    size: int = 0  # generated: SizeOf(S) in WGSL (the numpy itemsize may round further)
    aligns: tuple[int, ...] = ()  # generated: each field's alignment
    attrs: tuple[str, ...] = ()  # generated: each field's @align / @size attributes, "" if none


def _pad(names, formats, offsets, end: int, offset: int) -> int:
    """Name the gap between ``end`` and ``offset`` (``_pad<end>``, bytes): numpy treats unnamed
    gaps as undefined and may fill them with stray bytes on assignment, which would make equal
    records compare unequal and the uploaded bytes vary."""
    if offset > end:
        names.append(f"_pad{end}")
        formats.append((np.dtype("u1"), (offset - end,)))
        offsets.append(end)
    return offset


def _layout(name: str, fields, uniform: bool, known: dict) -> Struct:
    names, formats, offsets, aligns, attrs = [], [], [], [], []
    offset, align = 0, 1
    for field, wgsl in fields:
        if wgsl in _TYPES:
            base, shape, a, size = _TYPES[wgsl]
            fmt, attr = (np.dtype(base), shape) if shape else np.dtype(base), ""
        elif wgsl in known:
            inner = known[wgsl]
            a, size, fmt, attr = inner.align, inner.size, inner.dtype, ""
            if uniform:  # WGSL's uniform address space: nested structs at 16, spanning 16s
                a, size = _round_up(16, a), _round_up(16, size)
                attr = f"@align({a}) @size({size}) "
            elif inner.dtype.itemsize != size:
                raise AssertionError(f"{name}.{field}: a uniform struct's padded record nests in uniforms only")
        else:
            raise AssertionError(f"{name}.{field}: no WGSL layout for type {wgsl!r}")
        offset = _pad(names, formats, offsets, offset, _round_up(a, offset))
        names.append(field)
        formats.append(fmt)
        offsets.append(offset)
        aligns.append(a)
        attrs.append(attr)
        offset += size
        align = max(align, a)
    size = _round_up(align, offset)
    itemsize = _round_up(16, size) if uniform else size
    _pad(names, formats, offsets, offset, itemsize)
    dtype = np.dtype({"names": names, "formats": formats, "offsets": offsets, "itemsize": itemsize})
    return Struct(name, tuple(fields), uniform, dtype, align, size, tuple(aligns), tuple(attrs))


def _declare(*structs: tuple) -> dict[str, Struct]:
    out: dict[str, Struct] = {}
    for name, fields, *uniform in structs:
        out[name] = _layout(name, fields, uniform[0] if uniform else True, out)
    return out


#: every uniform and record struct, declared once: WGSL struct and numpy dtype generated
#: (laid out by WGSL's rules: explicit offsets, padding and itemsize in the dtype)
LAYOUTS: dict[str, Struct] = _declare(
    # the zoom law (scene.interaction.ZoomLaw): radius factor
    # clip((|eye - focus| / fit_distance) ** exponent, min_scale, max_scale); exponent 0: off
    ("ZoomLaw", (("exponent", "f32"), ("min_scale", "f32"), ("max_scale", "f32"), ("fit_distance", "f32"))),
    # the event fade (scene.timeline.event_fade) of a layer's clock `time`; on = 0: no clock
    ("Events", (("time", "f32"), ("window", "f32"), ("on", "u32"))),
    (
        "Camera",
        (
            ("view_proj", "mat4x4<f32>"),
            ("view", "mat4x4<f32>"),
            ("proj", "mat4x4<f32>"),
            ("eye", "vec3<f32>"),  # world
            ("near", "f32"),
            (
                "focus",
                "vec3<f32>",
            ),  # world, the camera target (a WGSL keyword); |eye - focus| is the zoom law's distance
            ("far", "f32"),
            ("viewport", "vec2<f32>"),  # width, height in pixels
        ),
    ),
    ("SurfaceParams", (("color", "vec4<f32>"),)),
    (
        "ColormapParams",
        (
            ("nan_color", "vec4<f32>"),
            ("lo", "f32"),  # the shader range of the values
            ("hi", "f32"),
            ("opacity", "f32"),
            ("bands", "f32"),  # discrete colours (0: continuous)
            ("per_face", "u32"),
            ("categorical", "u32"),
            ("lut_size", "u32"),
        ),
    ),
    (
        "Decal",
        (
            ("center", "vec3<f32>"),  # world
            ("radius", "f32"),  # world, before the zoom law
            ("normal", "vec3<f32>"),
            ("image", "u32"),  # layer of the decal map's texture array
            ("tangent", "vec3<f32>"),  # u_c
            ("opacity", "f32"),  # before the event fade
            ("tint", "vec4<f32>"),
            ("time", "f32"),  # the decal's event time (layers with events)
        ),
        False,
    ),
    (
        "DecalParams",
        (
            ("estimator", "u32"),  # ESTIMATOR_*
            ("deform", "u32"),  # 1: deformed by the vector field sb_field
            ("deform_per_face", "u32"),  # 1: the field is per face, else per vertex
            ("normal_guard", "u32"),  # 1: reject where n_p . n_c < cos_max_angle
            ("isophotic_b", "f32"),
            ("cos_max_angle", "f32"),
            ("quad_offset", "f32"),  # the quads method's lift along the normal, in units of R
            ("zoom", "ZoomLaw"),
            ("events", "Events"),
        ),
    ),
    (
        "Point",
        (("position", "vec3<f32>"), ("size", "f32"), ("color", "vec4<f32>"), ("time", "f32")),
        False,
    ),
    # sizes in output pixels: times size_scale (supersampling) over the zoom law's factor
    ("PointParams", (("size_scale", "f32"), ("zoom", "ZoomLaw"), ("events", "Events"))),
    (
        "ShadeParams",
        (
            ("background", "vec4<f32>"),
            ("ambient", "f32"),
            ("diffuse", "f32"),
            ("specular", "f32"),
            ("shininess", "f32"),
            ("lighting", "u32"),  # 0: the albedo unlit
            ("over", "u32"),  # 1: keep the output where no surface (later parts, lenses)
        ),
    ),
    ("BlitParams", (("srgb", "u32"), ("overlay", "u32"))),
    ("EdgeParams", (("on", "u32"),)),  # edge anti-aliasing
    ("Chunk", (("count", "u32"),)),  # sub-layers in this chunk of the mapping pass
    ("ViewParams", (("mode", "u32"), ("lut_size", "u32"))),  # debug view
    # tiled direct method: grid = tiles across, tiles down, tile size (pixels), decals;
    # size = width, height, entry capacity, tiles
    # the tiled direct method's grid: tiles across and down, tile size (pixels), decals; the frame
    # size, the entry list's capacity, tiles
    (
        "Bins",
        tuple(
            (f, "u32")
            for f in ("tiles_x", "tiles_y", "tile_size", "n_decals", "width", "height", "capacity", "n_tiles")
        ),
    ),
    (
        "LensParams",  # pixels of the (supersampled) frame
        (
            ("center", "vec2<f32>"),
            ("radius", "f32"),
            ("border", "f32"),
            ("outline", "vec4<f32>"),
            ("outline_width", "f32"),
        ),
    ),
    (
        "ImageParams",
        (("center", "vec3<f32>"), ("opacity", "f32"), ("by_uv", "u32")),  # globe centre (world); 1: mesh uv
    ),
    ("Downsample", (("factor", "u32"),)),  # supersampling: the frame's pixels per output pixel, each way
    # multiscale decals: the target spacing (frame pixels), the number of levels, log2 of the
    # spacing step between levels
    ("MultiscaleParams", (("target_px", "f32"), ("levels", "f32"), ("log2_step", "f32"))),
)

#: WGSL struct name -> its numpy dtype (the record a uniform or storage buffer is filled from)
STRUCTS: dict[str, np.dtype] = {name: s.dtype for name, s in LAYOUTS.items()}


def _check_layout() -> None:
    """The generated records keep WGSL's rules: every field at a multiple of its alignment,
    none overlapping, the record a whole number of the struct's alignment."""
    for s in LAYOUTS.values():
        dt, end = s.dtype, 0
        for (field, _), align in zip(s.fields, s.aligns):
            sub, offset = dt.fields[field]
            if offset % align or offset < end:
                raise AssertionError(f"{s.name}.{field}: offset {offset} breaks WGSL's alignment {align}")
            end = offset + sub.itemsize
        if sum(dt.fields[f][0].itemsize for f in dt.names) != dt.itemsize:
            raise AssertionError(f"{s.name}: a byte of the record belongs to no field")
        if dt.itemsize % s.align or (s.uniform and dt.itemsize % 16):
            raise AssertionError(f"{s.name}: record size {dt.itemsize} is not a multiple of its alignment")


_check_layout()


def record(struct: str, n: int | None = None) -> np.ndarray:
    """A zeroed uniform record (``n`` None) or an array of ``n`` records of ``struct``."""
    return np.zeros(() if n is None else (n,), STRUCTS[struct])


def _wgsl_struct(s: Struct) -> str:
    fields = "".join(f"    {attr}{f}: {t},\n" for (f, t), attr in zip(s.fields, s.attrs))
    return f"struct {s.name} {{\n{fields}}};\n"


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
#: the address space of the params records (``u_`` bindings). Uniform loads at constant offsets
#: cost lavapipe (Mesa's CPU Vulkan driver, of CI and of machines without a GPU) one scalar
#: load for all the lanes of a fragment batch, where a storage load is a bounds-checked load per
#: lane: bound as read-only storage the params cost a quarter of a lavapipe frame
#: (benchmarks/results/frame_time.md). But Mesa 22's lavapipe inlines a uniform value that an
#: ``if`` or a loop's exit tests when the test reads nothing but uniforms and constants: it
#: compiles a new variant of the shader on every draw and never frees the old one (0.4 MB a
#: pass and frame). So no shader branches on params alone: a test of a params field either
#: becomes ``select()`` or also reads a per-invocation value the compiler cannot fold (a texel
#: no earlier test decided, the fragment's position); tests/test_params_not_inlined.py draws
#: every pass frame after frame and holds the memory to it.
UNIFORM_SPACE = "var<uniform>"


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
            "uniform": UNIFORM_SPACE,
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
    #: None, "write" (less), "test" (less-equal, read-only), or a mask's: "mark" (always,
    #: written where the fragment is not discarded), "narrow" (greater, written: drawn behind
    #: the mark, it keeps the marked fragments it does not discard) and "marked" (equal,
    #: read-only: drawn at the narrowed depth, it runs only there)
    depth: str | None = None
    depth_target: str = "depth"  # the depth texture (its format) the pipeline draws with
    vertex: str = "vs_main"  # the vertex entry point (fullscreen.wgsl: vs_behind, at depth 0.5)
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

#: a multiscale layer's passes: a decal layer's bindings, its uniform and each record's levels
_MULTISCALE = _DECAL + (B("u_multiscale", "MultiscaleParams"), B("sb_levels", "array<vec4<f32>>"))

#: the edge AA's passes (they share one bind group)
_EDGE = (
    _CAMERA,
    B("u_aa", "EdgeParams"),
    B("t_lit", "texture_2d<f32>"),
    B("t_position", "texture_2d<f32>"),
    B("t_normal", "texture_2d<f32>"),
    B("t_face", "texture_2d<u32>"),
)

_BINS = (
    _CAMERA,
    B("u_layer", "DecalParams"),
    B("sb_decals", "array<Decal>"),
    B("u_bins", "Bins"),
    B("t_position", "texture_2d<f32>"),  # the G-buffer: each tile's box of visible points
    B("rw_boxes", "array<atomic<u32>>"),
    B("rw_cursor", "array<atomic<u32>>"),
    B("rw_offsets", "array<u32>"),
    B("rw_entries", "array<u32>"),
)

_GBUFFER = (
    _CAMERA,
    B("u_surface", "SurfaceParams"),
    B("sb_positions", "array<vec4<f32>>"),
    B("sb_normals", "array<vec4<f32>>"),
    B("sb_faces", "array<u32>"),
)

PIPELINES: dict[str, Pipeline] = {
    # the surface into the G-buffer; "_front": a part of a scene of several, drawn where its depth
    # equals the depth of all parts; "_dense": the form for meshes with more vertex invocations
    # than pixels (passes.is_dense)
    **{
        f"gbuffer{dense}{front}": Pipeline(
            _GBUFFER,
            ("position", "normal", "face", "albedo", "shading"),
            depth="test" if front else "write",
            shader=f"gbuffer{dense}.wgsl",
        )
        for dense in ("", "_dense")
        for front in ("", "_front")
    },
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
        for step in ("box", "count", "scan", "fill")
    },
    "decal_tiled": Pipeline(
        _DECAL + (B("u_bins", "Bins"), B("sb_offsets", "array<u32>"), B("sb_entries", "array<u32>")),
        ("albedo",),
        blend=True,
    ),
    "decal_normal": Pipeline(_DECAL, ("shading",), blend=True, depth="test"),
    # exact decals: the patches' triangles, per corner (x, y, surface vertex, decal)
    "decal_exact": Pipeline(
        _DECAL + (B("sb_positions", "array<vec4<f32>>"), B("sb_exact", "array<vec4<f32>>")),
        ("albedo",),
        blend=True,
        depth="test",
    ),
    # multiscale decals: the direct quads, each record weighted by its level (sb_levels: level, spacing)
    "decal_multiscale": Pipeline(_MULTISCALE, ("albedo",), blend=True, depth="test"),
    "decal_multiscale_pick": Pipeline(_MULTISCALE, ("pick",), depth="test"),  # the web page's picking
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
    # edge AA (passes.encode_edge_aa): the pixels with contrast, those of them on a geometric
    # edge, then those smoothed
    "edge_mark": Pipeline(_EDGE, (), depth="mark", depth_target="aa_mask"),
    "edge_geometry": Pipeline(_EDGE, (), depth="narrow", depth_target="aa_mask", vertex="vs_behind"),
    "edge_aa": Pipeline(_EDGE, ("output",), depth="marked", depth_target="aa_mask", vertex="vs_behind"),
}


def wgsl_structs(names) -> str:
    """The WGSL declarations of structs ``names``, each after the structs it nests, once each."""
    used: list[str] = []

    def use(name):
        for _, t in LAYOUTS[name].fields:
            if t in LAYOUTS:
                use(t)
        if name not in used:
            used.append(name)

    for name in names:
        use(name)
    return "".join(_wgsl_struct(LAYOUTS[s]) for s in used)


def _struct_names(pipeline: Pipeline) -> list[str]:
    used = []
    for b in pipeline.bindings:
        for name in STRUCTS:
            if name == b.type or f"<{name}>" in b.type:
                used.append(name)
    if any(b.name == "sb_decals" for b in pipeline.bindings):
        used.append("Decal")
    return used


def prelude(name: str) -> str:
    """The generated head of pipeline ``name``'s shader: constants, structs, bindings."""
    p = PIPELINES[name]
    out = ["// ---- generated by decalmaps.render.layout: constants, structs, bindings\n"]
    out += [_wgsl_const(k, *v) for k, v in CONSTANTS.items()]
    out.append(wgsl_structs(_struct_names(p)))
    out += [b.declaration(i) for i, b in enumerate(p.bindings)]
    out.append("// ---- end of generated code\n")
    return "".join(out)
