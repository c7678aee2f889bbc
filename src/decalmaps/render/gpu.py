"""Thin wgpu helpers: buffers, textures, bind groups, and pipelines built from the tables of
:mod:`decalmaps.render.layout`.

Bind group layouts are explicit (never ``layout="auto"``) because the G-buffer's float32
textures are read with ``textureLoad`` and must be declared unfilterable. A bind group is made
from a mapping of binding names to resources and checked against the pipeline's table, so a
resource cannot land on another binding's slot.

Every object made here is entered in :data:`REGISTRY` with what a frame plan needs to serialise
it (``render/plan.py``): a buffer's latest bytes (kept up to date by :func:`write`), a
texture's mip levels, a view's and a sampler's descriptor, a bind group's pipeline and
entries, a pipeline's key. Objects made around these helpers cannot be exported.
"""

from __future__ import annotations

import weakref
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np
import wgpu

from .layout import PIPELINES
from .shaders import compile_shader, compose

TEX_TARGET = wgpu.TextureUsage.RENDER_ATTACHMENT | wgpu.TextureUsage.TEXTURE_BINDING
_VIS_RENDER = wgpu.ShaderStage.VERTEX | wgpu.ShaderStage.FRAGMENT

PREMULTIPLIED_OVER = {
    "color": {"src_factor": "one", "dst_factor": "one-minus-src-alpha", "operation": "add"},
    "alpha": {"src_factor": "one", "dst_factor": "one-minus-src-alpha", "operation": "add"},
}


@dataclass
class Entry:
    """What :data:`REGISTRY` knows of one GPU object. ``kind``: buffer, texture, view, sampler,
    bind_group or pipeline; ``desc``: a view's or sampler's descriptor, a bind group's
    ``(pipeline key, [(binding, resource)])``, a pipeline's key, a view's texture is ``source``;
    ``data``: a buffer's bytes (uint8, its size) or a texture's mip levels (uint8 each)."""

    kind: str
    desc: object = None
    data: object = None
    source: object = None
    kept: bool = False  # made while bytes were kept (a buffer's or texture's data is whole)


#: GPU object -> :class:`Entry`; weak, so a released resource leaves it
REGISTRY: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()

_keeping = [0]  # > 0 inside keeping(): buffers and textures keep their bytes for a plan


@contextmanager
def keeping():
    """Inside, buffers and textures made here keep a copy of their bytes (for serialising a
    plan; export builds its renderer inside). Outside, only descriptors are kept, so an
    interactive renderer holds no second copy of its meshes and records."""
    _keeping[0] += 1
    try:
        yield
    finally:
        _keeping[0] -= 1


def _register(obj, kind, desc=None, data=None, source=None):
    keep = _keeping[0] > 0
    REGISTRY[obj] = Entry(kind, desc, data if keep else None, source, keep)
    return obj


def buffer(device, size: int, usage) -> "wgpu.GPUBuffer":
    """An empty buffer (``size`` bytes), registered for plans (its bytes: what passes write)."""
    return _register(device.create_buffer(size=int(size), usage=usage), "buffer")


def texture(device, *, size, format, usage, mip_level_count: int = 1) -> "wgpu.GPUTexture":
    """A 2D (array) texture, registered for plans (no data: a target the frame draws into)."""
    tex = device.create_texture(
        size=tuple(int(v) for v in size), format=format, usage=usage, mip_level_count=mip_level_count
    )
    return _register(tex, "texture", data=None)


def view(tex, **desc) -> "wgpu.GPUTextureView":
    """A view of ``tex`` (wgpu-py's ``create_view`` keywords), registered with its descriptor."""
    return _register(tex.create_view(**desc), "view", desc=desc, source=tex)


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


#: a pipeline's depth mode (layout.Pipeline.depth): (depth written, comparison)
DEPTH_STATES = {
    "write": (True, "less"),
    "test": (False, "less-equal"),
    "mark": (True, "always"),
    "narrow": (True, "greater"),
    "marked": (False, "equal"),
}


def pipeline_descriptor(name, formats) -> dict:
    """Pipeline ``name`` of :data:`~decalmaps.render.layout.PIPELINES` as plain data (wgpu-py
    spelling): composed WGSL, bind group layout entries, colour targets with blending, depth
    state, compute entry point. A plan carries it; :func:`create_pipeline` builds from it."""
    spec = PIPELINES[name]
    vis = wgpu.ShaderStage.COMPUTE if spec.compute else _VIS_RENDER
    targets = []
    for t in spec.targets:
        targets.append({"format": formats[t], "blend": PREMULTIPLIED_OVER if spec.blend else None})
    depth = None
    if spec.depth is not None:
        write, compare = DEPTH_STATES[spec.depth]
        depth = {"format": formats[spec.depth_target], "depth_write_enabled": write, "depth_compare": compare}
    return {
        "compute": spec.compute or None,
        "code": compose(name),
        "layout": [layout_entry(i, b.kind, int(vis)) for i, b in enumerate(spec.bindings)],
        "targets": targets,
        "depth": depth,
        "vertex": spec.vertex,
    }


def create_pipeline(device, desc, label=None):
    """(pipeline, bind group layout) from a :func:`pipeline_descriptor`."""
    bgl = device.create_bind_group_layout(entries=desc["layout"])
    layout = device.create_pipeline_layout(bind_group_layouts=[bgl])
    module = compile_shader(device, label or "pipeline", desc["code"])
    if desc["compute"]:
        compute = {"module": module, "entry_point": desc["compute"]}
        return device.create_compute_pipeline(label=label or "", layout=layout, compute=compute), bgl
    targets = [{k: v for k, v in t.items() if k != "blend" or v is not None} for t in desc["targets"]]
    pipeline = device.create_render_pipeline(
        label=label or "",
        layout=layout,
        vertex={"module": module, "entry_point": desc.get("vertex") or "vs_main", "buffers": []},
        primitive={"topology": "triangle-list", "cull_mode": "none"},
        depth_stencil=desc["depth"],
        multisample={"count": 1},
        fragment={"module": module, "entry_point": "fs_main", "targets": targets},
    )
    return pipeline, bgl


def build_pipeline(device, name, formats):
    """(pipeline, bind group layout) for ``name`` in :data:`~decalmaps.render.layout.PIPELINES`,
    registered under its key."""
    pipeline, bgl = create_pipeline(device, pipeline_descriptor(name, formats), name)
    _register(pipeline, "pipeline", desc=name)
    return pipeline, bgl


def as_bytes(array) -> np.ndarray:
    """A record or array as contiguous bytes for upload."""
    return (
        np.ascontiguousarray(array).view(np.uint8).reshape(-1)
        if np.ndim(array)
        else np.frombuffer(np.asarray(array).tobytes(), np.uint8)
    )


def _filled(device, data, usage):
    buf = device.create_buffer_with_data(data=data, usage=usage)
    return _register(buf, "buffer", data=_kept(data))


def _kept(data):
    """The bytes the registry keeps of an upload: large arrays by reference (their owners rewrite
    them only through :func:`write`), small records copied (callers edit those in place)."""
    return data.copy() if data.nbytes <= 4096 else data


def storage(device, array) -> "wgpu.GPUBuffer":
    data = as_bytes(array)
    if data.nbytes == 0:
        data = np.zeros(16, np.uint8)
    return _filled(device, data, wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_DST)


def uniform(device, array) -> "wgpu.GPUBuffer":
    """A params record's buffer, bound as a uniform (see layout.UNIFORM_SPACE)."""
    usage = wgpu.BufferUsage.UNIFORM | wgpu.BufferUsage.COPY_DST
    return _filled(device, as_bytes(array), usage)


def write(device, buffer, array, offset: int = 0) -> None:
    """Upload a record (or array) into a buffer at ``offset`` bytes; the registry's copy of the
    buffer's bytes follows."""
    data = as_bytes(array)
    device.queue.write_buffer(buffer, offset, data)
    entry = REGISTRY.get(buffer)
    if entry is None or not entry.kept:
        return
    if offset == 0 and data.nbytes == buffer.size:
        entry.data = _kept(data)
        return
    whole = np.zeros(buffer.size, np.uint8) if entry.data is None else np.array(entry.data, np.uint8)
    whole[offset : offset + data.nbytes] = data
    entry.data = whole


def bind_group(device, layout, name, resources: dict):
    """A bind group of pipeline ``name`` from {binding name: buffer, view or sampler}; every
    binding of the table must be given, and nothing else."""
    expected = PIPELINES[name].names()
    if set(resources) != set(expected):
        missing, extra = set(expected) - set(resources), set(resources) - set(expected)
        raise KeyError(f"bind group {name}: missing {sorted(missing)}, unknown {sorted(extra)}")
    return bind_group_of(device, layout, name, [resources[n] for n in expected])


def bind_group_of(device, layout, name, resources: list):
    """A bind group of pipeline ``name`` from its resources in binding order, registered."""
    entries = []
    for i, r in enumerate(resources):
        if isinstance(r, wgpu.GPUBuffer):
            entries.append({"binding": i, "resource": {"buffer": r, "offset": 0, "size": r.size}})
        else:
            entries.append({"binding": i, "resource": r})
    group = device.create_bind_group(layout=layout, entries=entries)
    return _register(group, "bind_group", desc=(name, list(resources)))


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
    uploaded = []
    tex = device.create_texture(
        size=(s, s, n),
        format="rgba8unorm",
        mip_level_count=len(levels),
        usage=wgpu.TextureUsage.TEXTURE_BINDING | wgpu.TextureUsage.COPY_DST,
    )
    for level, data in enumerate(levels):
        size = data.shape[1]
        texels = rgba8(data)
        uploaded.append(texels.reshape(-1))
        device.queue.write_texture(
            {"texture": tex, "mip_level": level, "origin": (0, 0, 0)},
            texels,
            {"offset": 0, "bytes_per_row": size * 4, "rows_per_image": size},
            (size, size, n),
        )
    return _register(tex, "texture", data=uploaded)


def linear_sampler(device, *, wrap_u: bool = False):
    """Trilinear, clamped at the edges (``wrap_u``: repeating in u, for longitude)."""
    desc = {
        "mag_filter": "linear",
        "min_filter": "linear",
        "mipmap_filter": "linear",
        "address_mode_u": "repeat" if wrap_u else "clamp-to-edge",
        "address_mode_v": "clamp-to-edge",
    }
    return _register(device.create_sampler(**desc), "sampler", desc=desc)


def texture_2d(device, levels):
    """An rgba8unorm 2D texture from uint8 mip levels, each (h, w, 4), level 0 first."""
    h, w = levels[0].shape[:2]
    uploaded = []
    tex = device.create_texture(
        size=(w, h, 1),
        format="rgba8unorm",
        mip_level_count=len(levels),
        usage=wgpu.TextureUsage.TEXTURE_BINDING | wgpu.TextureUsage.COPY_DST,
    )
    for level, data in enumerate(levels):
        lh, lw = data.shape[:2]
        texels = np.ascontiguousarray(data, np.uint8)
        uploaded.append(texels.reshape(-1))
        device.queue.write_texture(
            {"texture": tex, "mip_level": level, "origin": (0, 0, 0)},
            texels,
            {"offset": 0, "bytes_per_row": lw * 4, "rows_per_image": lh},
            (lw, lh, 1),
        )
    return _register(tex, "texture", data=uploaded)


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
