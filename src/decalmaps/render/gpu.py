"""Thin wgpu helpers: buffers, textures, bind groups, and pipelines built from the tables of
:mod:`decalmaps.render.layout`.

Bind group layouts are explicit (never ``layout="auto"``) because the G-buffer's float32
textures are read with ``textureLoad`` and must be declared unfilterable. A bind group is made
from a mapping of binding names to resources and checked against the pipeline's table, so a
resource cannot land on another binding's slot.
"""

from __future__ import annotations

import numpy as np
import wgpu

from .layout import PIPELINES
from .shaders import compile_shader

TEX_TARGET = wgpu.TextureUsage.RENDER_ATTACHMENT | wgpu.TextureUsage.TEXTURE_BINDING
_VIS_RENDER = wgpu.ShaderStage.VERTEX | wgpu.ShaderStage.FRAGMENT

PREMULTIPLIED_OVER = {
    "color": {"src_factor": "one", "dst_factor": "one-minus-src-alpha", "operation": "add"},
    "alpha": {"src_factor": "one", "dst_factor": "one-minus-src-alpha", "operation": "add"},
}


def layout_entry(i, kind, visibility=_VIS_RENDER):
    """The bind group layout entry of binding ``i`` of ``kind`` (app/export.py writes the same
    entries into the web page)."""
    e = {"binding": i, "visibility": visibility}
    if kind == "uniform":
        e["buffer"] = {"type": "uniform"}
    elif kind == "storage":
        e["buffer"] = {"type": "read-only-storage"}
    elif kind == "storage_rw":
        e["buffer"] = {"type": "storage"}
    elif kind == "tex_f":
        e["texture"] = {"sample_type": "unfilterable-float", "view_dimension": "2d"}
    elif kind == "tex_filter":
        e["texture"] = {"sample_type": "float", "view_dimension": "2d"}
    elif kind == "tex_u":
        e["texture"] = {"sample_type": "uint", "view_dimension": "2d"}
    elif kind == "tex_depth":
        e["texture"] = {"sample_type": "depth", "view_dimension": "2d"}
    elif kind == "tex_u_arr":
        e["texture"] = {"sample_type": "uint", "view_dimension": "2d-array"}
    elif kind == "tex_arr":
        e["texture"] = {"sample_type": "float", "view_dimension": "2d-array"}
    elif kind == "sampler":
        e["sampler"] = {"type": "filtering"}
    else:  # pragma: no cover - table error
        raise KeyError(kind)
    return e


def build_pipeline(device, name, formats):
    """(pipeline, bind group layout) for ``name`` in :data:`~decalmaps.render.layout.PIPELINES`."""
    spec = PIPELINES[name]
    vis = wgpu.ShaderStage.COMPUTE if spec.compute else _VIS_RENDER
    bgl = device.create_bind_group_layout(entries=[layout_entry(i, b.kind, vis) for i, b in enumerate(spec.bindings)])
    layout = device.create_pipeline_layout(bind_group_layouts=[bgl])
    module = compile_shader(device, name)
    if spec.compute:
        compute = {"module": module, "entry_point": spec.compute}
        return device.create_compute_pipeline(label=name, layout=layout, compute=compute), bgl
    targets = []
    for t in spec.targets:
        target = {"format": formats[t]}
        if spec.blend:
            target["blend"] = PREMULTIPLIED_OVER
        targets.append(target)
    depth = None
    if spec.depth == "write":
        depth = {"format": formats["depth"], "depth_write_enabled": True, "depth_compare": "less"}
    elif spec.depth == "test":
        depth = {"format": formats["depth"], "depth_write_enabled": False, "depth_compare": "less-equal"}
    pipeline = device.create_render_pipeline(
        label=name,
        layout=layout,
        vertex={"module": module, "entry_point": "vs_main", "buffers": []},
        primitive={"topology": "triangle-list", "cull_mode": "none"},
        depth_stencil=depth,
        multisample={"count": 1},
        fragment={"module": module, "entry_point": "fs_main", "targets": targets},
    )
    return pipeline, bgl


def as_bytes(array) -> np.ndarray:
    """A record or array as contiguous bytes for upload."""
    return (
        np.ascontiguousarray(array).view(np.uint8).reshape(-1)
        if np.ndim(array)
        else np.frombuffer(np.asarray(array).tobytes(), np.uint8)
    )


def storage(device, array) -> "wgpu.GPUBuffer":
    data = as_bytes(array)
    if data.nbytes == 0:
        data = np.zeros(16, np.uint8)
    return device.create_buffer_with_data(data=data, usage=wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_DST)


def uniform(device, array) -> "wgpu.GPUBuffer":
    return device.create_buffer_with_data(
        data=as_bytes(array), usage=wgpu.BufferUsage.UNIFORM | wgpu.BufferUsage.COPY_DST
    )


def write(device, buffer, array) -> None:
    """Upload a record (or array) into a buffer made by :func:`uniform` or :func:`storage`."""
    device.queue.write_buffer(buffer, 0, as_bytes(array))


def bind_group(device, layout, name, resources: dict):
    """A bind group of pipeline ``name`` from {binding name: buffer, view or sampler}; every
    binding of the table must be given, and nothing else."""
    expected = PIPELINES[name].names()
    if set(resources) != set(expected):
        missing, extra = set(expected) - set(resources), set(resources) - set(expected)
        raise KeyError(f"bind group {name}: missing {sorted(missing)}, unknown {sorted(extra)}")
    entries = []
    for i, r in enumerate(resources[n] for n in expected):
        if isinstance(r, wgpu.GPUBuffer):
            entries.append({"binding": i, "resource": {"buffer": r, "offset": 0, "size": r.size}})
        else:
            entries.append({"binding": i, "resource": r})
    return device.create_bind_group(layout=layout, entries=entries)


def attachment(view, *, load: bool = False, clear=(0.0, 0.0, 0.0, 0.0)):
    return {
        "view": view,
        "resolve_target": None,
        "clear_value": clear,
        "load_op": "load" if load else "clear",
        "store_op": "store",
    }


def rgba8(level) -> np.ndarray:
    """A float mip level in [0, 1] as the rgba8unorm texels uploaded (contiguous uint8)."""
    return np.ascontiguousarray(np.clip(np.round(level * 255.0), 0, 255).astype(np.uint8))


def texture_array(device, levels):
    """An rgba8unorm 2D-array texture from float mip levels, each (n, s, s, 4) in [0, 1]."""
    n, s = levels[0].shape[0], levels[0].shape[1]
    tex = device.create_texture(
        size=(s, s, n),
        format="rgba8unorm",
        mip_level_count=len(levels),
        usage=wgpu.TextureUsage.TEXTURE_BINDING | wgpu.TextureUsage.COPY_DST,
    )
    for level, data in enumerate(levels):
        size = data.shape[1]
        texels = rgba8(data)
        device.queue.write_texture(
            {"texture": tex, "mip_level": level, "origin": (0, 0, 0)},
            texels,
            {"offset": 0, "bytes_per_row": size * 4, "rows_per_image": size},
            (size, size, n),
        )
    return tex


def linear_sampler(device, *, wrap_u: bool = False):
    """Trilinear, clamped at the edges (``wrap_u``: repeating in u, for longitude)."""
    return device.create_sampler(
        mag_filter="linear",
        min_filter="linear",
        mipmap_filter="linear",
        address_mode_u="repeat" if wrap_u else "clamp-to-edge",
        address_mode_v="clamp-to-edge",
    )


def texture_2d(device, levels):
    """An rgba8unorm 2D texture from uint8 mip levels, each (h, w, 4), level 0 first."""
    h, w = levels[0].shape[:2]
    tex = device.create_texture(
        size=(w, h, 1),
        format="rgba8unorm",
        mip_level_count=len(levels),
        usage=wgpu.TextureUsage.TEXTURE_BINDING | wgpu.TextureUsage.COPY_DST,
    )
    for level, data in enumerate(levels):
        lh, lw = data.shape[:2]
        device.queue.write_texture(
            {"texture": tex, "mip_level": level, "origin": (0, 0, 0)},
            np.ascontiguousarray(data, np.uint8),
            {"offset": 0, "bytes_per_row": lw * 4, "rows_per_image": lh},
            (lw, lh, 1),
        )
    return tex


def read_texture(device, tex, width, height, bytes_per_texel) -> bytes:
    data = device.queue.read_texture(
        {"texture": tex, "mip_level": 0, "origin": (0, 0, 0)},
        {"offset": 0, "bytes_per_row": width * bytes_per_texel, "rows_per_image": height},
        (width, height, 1),
    )
    return bytes(data)


def read_texel(device, tex, x, y, bytes_per_texel) -> bytes:
    """One texel, for picking (a full read-back of the G-buffer would cost ~60 MB at 1280x1024)."""
    data = device.queue.read_texture(
        {"texture": tex, "mip_level": 0, "origin": (x, y, 0)},
        {"offset": 0, "bytes_per_row": bytes_per_texel, "rows_per_image": 1},
        (1, 1, 1),
    )
    return bytes(data)
