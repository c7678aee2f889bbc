"""Thin wgpu helpers: buffers, textures, bind groups, and the pipeline table.

Bind group layouts are explicit (never ``layout="auto"``) because the G-buffer's float32
textures are read with ``textureLoad`` and must be declared unfilterable; the table
:data:`PIPELINES` lists, for each shader, its bindings in order and its targets.
"""

from __future__ import annotations

import numpy as np
import wgpu

from .shaders import compile_shader

TEX_TARGET = wgpu.TextureUsage.RENDER_ATTACHMENT | wgpu.TextureUsage.TEXTURE_BINDING
_VIS = wgpu.ShaderStage.VERTEX | wgpu.ShaderStage.FRAGMENT

# binding kinds: uniform, storage, tex_f (unfilterable float), tex_u (uint), tex_depth,
# tex_arr (filterable float array), tex_u_arr (uint array), sampler
# what every decal pass binds (decal_common.wgsl)
_DECAL_BINDINGS = ["uniform", "uniform", "storage", "tex_f", "tex_f", "tex_u", "storage", "storage", "tex_arr", "sampler"]

PIPELINES = {
    "gbuffer": {
        "bindings": ["uniform", "uniform", "storage", "storage", "storage"],
        "targets": ["position", "normal", "face", "albedo", "shading"],
        "depth": "write",
    },
    "colormap": {
        "bindings": ["uniform", "tex_u", "storage", "storage", "storage"],
        "targets": ["albedo"], "blend": True,
    },
    "decal_direct": {
        "bindings": _DECAL_BINDINGS,
        "targets": ["albedo"], "blend": True, "depth": "test",
    },
    "decal_quads": {
        "bindings": _DECAL_BINDINGS,
        "targets": ["albedo"], "blend": True, "depth": "test",
    },
    "decal_normal": {
        "bindings": _DECAL_BINDINGS,
        "targets": ["shading"], "blend": True, "depth": "test",
    },
    "decal_debug": {
        "bindings": _DECAL_BINDINGS,
        "targets": ["debug"], "depth": "test",
    },
    "sm_buffer": {
        "bindings": ["uniform", "uniform", "storage", "storage", "tex_depth"],
        "targets": ["sm"], "depth": "write",
    },
    "decal_sublayers": {
        "bindings": _DECAL_BINDINGS + ["tex_u_arr", "tex_f", "uniform"],
        "targets": ["acc"],
    },
    "composite": {
        "bindings": ["tex_f"],
        "targets": ["albedo"], "blend": True,
    },
    "points": {
        "bindings": ["uniform", "uniform", "storage"],
        "targets": ["albedo"], "blend": True, "depth": "test",
    },
    "blit": {
        "bindings": ["tex_f", "tex_f", "uniform"],
        "targets": ["present"],
    },
    "shade": {
        "bindings": ["uniform", "uniform", "tex_f", "tex_f", "tex_f", "tex_u"],
        "targets": ["output"],
    },
}

_PREMULTIPLIED_OVER = {
    "color": {"src_factor": "one", "dst_factor": "one-minus-src-alpha", "operation": "add"},
    "alpha": {"src_factor": "one", "dst_factor": "one-minus-src-alpha", "operation": "add"},
}


def _layout_entry(i, kind):
    e = {"binding": i, "visibility": _VIS}
    if kind == "uniform":
        e["buffer"] = {"type": "uniform"}
    elif kind == "storage":
        e["buffer"] = {"type": "read-only-storage"}
    elif kind == "tex_f":
        e["texture"] = {"sample_type": "unfilterable-float", "view_dimension": "2d"}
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
    """(pipeline, bind group layout) for ``name`` in :data:`PIPELINES`."""
    spec = PIPELINES[name]
    bgl = device.create_bind_group_layout(
        entries=[_layout_entry(i, k) for i, k in enumerate(spec["bindings"])])
    layout = device.create_pipeline_layout(bind_group_layouts=[bgl])
    module = compile_shader(device, f"{name}.wgsl")
    targets = []
    for t in spec["targets"]:
        target = {"format": formats[t]}
        if spec.get("blend"):
            target["blend"] = _PREMULTIPLIED_OVER
        targets.append(target)
    depth = None
    if spec.get("depth") == "write":
        depth = {"format": formats["depth"], "depth_write_enabled": True, "depth_compare": "less"}
    elif spec.get("depth") == "test":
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


def storage(device, array) -> "wgpu.GPUBuffer":
    data = np.ascontiguousarray(array)
    if data.nbytes == 0:
        data = np.zeros(4, np.float32)
    return device.create_buffer_with_data(data=data, usage=wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_DST)


def uniform(device, array) -> "wgpu.GPUBuffer":
    return device.create_buffer_with_data(data=np.ascontiguousarray(array),
                                          usage=wgpu.BufferUsage.UNIFORM | wgpu.BufferUsage.COPY_DST)


def bind_group(device, layout, resources):
    entries = []
    for i, r in enumerate(resources):
        if isinstance(r, wgpu.GPUBuffer):
            entries.append({"binding": i, "resource": {"buffer": r, "offset": 0, "size": r.size}})
        else:
            entries.append({"binding": i, "resource": r})
    return device.create_bind_group(layout=layout, entries=entries)


def attachment(view, *, load: bool = False, clear=(0.0, 0.0, 0.0, 0.0)):
    return {"view": view, "resolve_target": None, "clear_value": clear,
            "load_op": "load" if load else "clear", "store_op": "store"}


def texture_array(device, levels):
    """An rgba8unorm 2D-array texture from float mip levels, each (n, s, s, 4) in [0, 1]."""
    n, s = levels[0].shape[0], levels[0].shape[1]
    tex = device.create_texture(size=(s, s, n), format="rgba8unorm", mip_level_count=len(levels),
                                usage=wgpu.TextureUsage.TEXTURE_BINDING | wgpu.TextureUsage.COPY_DST)
    for level, data in enumerate(levels):
        size = data.shape[1]
        texels = np.ascontiguousarray(np.clip(np.round(data * 255.0), 0, 255).astype(np.uint8))
        device.queue.write_texture({"texture": tex, "mip_level": level, "origin": (0, 0, 0)}, texels,
                                   {"offset": 0, "bytes_per_row": size * 4, "rows_per_image": size},
                                   (size, size, n))
    return tex


def linear_sampler(device):
    return device.create_sampler(mag_filter="linear", min_filter="linear", mipmap_filter="linear",
                                 address_mode_u="clamp-to-edge", address_mode_v="clamp-to-edge")


def read_texture(device, tex, width, height, bytes_per_texel) -> bytes:
    data = device.queue.read_texture({"texture": tex, "mip_level": 0, "origin": (0, 0, 0)},
                                     {"offset": 0, "bytes_per_row": width * bytes_per_texel,
                                      "rows_per_image": height}, (width, height, 1))
    return bytes(data)


def read_texel(device, tex, x, y, bytes_per_texel) -> bytes:
    """One texel, for picking (a full read-back of the G-buffer would cost ~60 MB at 1280x1024)."""
    data = device.queue.read_texture({"texture": tex, "mip_level": 0, "origin": (x, y, 0)},
                                     {"offset": 0, "bytes_per_row": bytes_per_texel, "rows_per_image": 1},
                                     (1, 1, 1))
    return bytes(data)
