"""The frame plan: a frame recorded once, played by the Renderer and serialised by export.

The pass functions of ``render/`` draw into a :class:`Recorder`, which has the shape of a wgpu
command encoder (``begin_render_pass`` / ``begin_compute_pass`` return pass recorders with
``set_pipeline``, ``set_bind_group``, ``set_scissor_rect``, ``draw``, ``dispatch_workgroups``
and ``end``; ``copy_texture_to_texture``, ``copy_buffer_to_buffer``, ``clear_buffer``,
``finish``). What it records is the list of commands of docs/frame-plan.md with the live GPU
objects in place of ids: :func:`play` submits it to a device, :class:`Serialiser` turns it into
the JSON and blob of docs/frame-plan.md (every object it names was made by ``render/gpu.py``,
whose registry holds its descriptor and bytes), and :func:`load` builds a plan's objects on a
fresh device from that JSON alone and gives back the same live commands.

The one per-frame formula Python and the page share, ``camera``, is :func:`camera_record`.
"""

from __future__ import annotations

import gzip
import hashlib

import numpy as np
import wgpu

from ..core.errors import DecalmapsError
from ..scene.camera import look_at, perspective
from . import gpu
from .layout import record

__all__ = [
    "Recorder",
    "Plan",
    "play",
    "Serialiser",
    "Blob",
    "load",
    "camera_record",
    "clock_record",
    "FORMULAS",
    "camel",
    "snake",
]


# ---------------------------------------------------------------------- recording
class _RenderPass:
    def __init__(self, command):
        self._cmd, self._pipeline, self._bind, self._scissor = command, None, None, None

    def set_pipeline(self, pipeline):
        self._pipeline = pipeline

    def set_bind_group(self, index, group, *_):
        if index != 0:  # pragma: no cover - every pipeline has one group (layout.PIPELINES)
            raise DecalmapsError(f"plans hold one bind group per draw, got index {index}")
        self._bind = group

    def set_scissor_rect(self, x, y, w, h):
        self._scissor = [int(x), int(y), int(w), int(h)]

    def draw(self, vertex_count, instance_count=1, first_vertex=0, first_instance=0):
        self._cmd["draws"].append(
            {
                "pipeline": self._pipeline,
                "bind": self._bind,
                "scissor": self._scissor,
                "vertices": int(vertex_count),
                "instances": int(instance_count),
                "first_vertex": int(first_vertex),
                "first_instance": int(first_instance),
            }
        )

    def draw_indirect(self, buffer, offset=0):
        """A draw whose vertex and instance counts a GPU pass wrote into ``buffer`` at ``offset``
        (the tiled form's raster fallback): nothing is read back to size it."""
        self._cmd["draws"].append(
            {
                "pipeline": self._pipeline,
                "bind": self._bind,
                "scissor": self._scissor,
                "indirect": [buffer, int(offset)],
            }
        )

    def end(self):
        pass


class _ComputePass:
    def __init__(self, command):
        self._cmd, self._pipeline, self._bind = command, None, None

    def set_pipeline(self, pipeline):
        self._pipeline = pipeline

    def set_bind_group(self, index, group, *_):
        self._bind = group

    def dispatch_workgroups(self, x, y=1, z=1):
        self._cmd["dispatches"].append(
            {"pipeline": self._pipeline, "bind": self._bind, "workgroups": [int(x), int(y), int(z)]}
        )

    def end(self):
        pass


def _color(a) -> dict:
    return {
        "view": a["view"],
        "load": a.get("load_op", "clear"),
        "clear": [float(c) for c in a.get("clear_value", (0, 0, 0, 0))],
        "store": a.get("store_op", "store"),
    }


def _depth(d) -> dict | None:
    if d is None:
        return None
    if d.get("depth_read_only"):
        return {"view": d["view"], "read_only": True}
    return {
        "view": d["view"],
        "read_only": False,
        "load": d.get("depth_load_op", "clear"),
        "clear": float(d.get("depth_clear_value", 1.0)),
        "store": d.get("depth_store_op", "store"),
    }


class Plan:
    """A recorded frame: ``commands`` (live objects), and ``output``: the texture holding the
    frame's image (RGBA8, the output size)."""

    def __init__(self, commands, output=None):
        self.commands, self.output = commands, output

    def __len__(self):
        return len(self.commands)


class Recorder:
    """A command encoder that records (see the module's docstring)."""

    def __init__(self):
        self.commands: list[dict] = []
        self.layer: int | None = None  # the scene layer whose passes are being recorded

    def begin_render_pass(self, *, color_attachments, depth_stencil_attachment=None, **_):
        cmd = {
            "op": "render",
            "color": [_color(a) for a in color_attachments],
            "depth": _depth(depth_stencil_attachment),
            "draws": [],
            "layer": self.layer,
        }
        self.commands.append(cmd)
        return _RenderPass(cmd)

    def begin_compute_pass(self, **_):
        cmd = {"op": "compute", "dispatches": [], "layer": self.layer}
        self.commands.append(cmd)
        return _ComputePass(cmd)

    def copy_texture_to_texture(self, source, destination, size):
        self.commands.append(
            {
                "op": "copy_texture",
                "from": [source["texture"], [int(v) for v in source.get("origin", (0, 0, 0))]],
                "to": [destination["texture"], [int(v) for v in destination.get("origin", (0, 0, 0))]],
                "size": [int(v) for v in size],
            }
        )

    def copy_buffer_to_buffer(self, source, source_offset, destination, destination_offset, size):
        self.commands.append(
            {
                "op": "copy_buffer",
                "from": [source, int(source_offset)],
                "to": [destination, int(destination_offset)],
                "size": int(size),
            }
        )

    def clear_buffer(self, buffer, offset=0, size=None):
        size = buffer.size - offset if size is None else size
        self.commands.append({"op": "clear_buffer", "buffer": buffer, "offset": int(offset), "size": int(size)})

    def finish(self, output=None) -> Plan:
        return Plan(self.commands, output)


# ---------------------------------------------------------------------- playing
def encode(enc, commands) -> None:
    """Encode recorded (live) ``commands`` into a wgpu command encoder."""
    for cmd in commands:
        op = cmd["op"]
        if op == "render":
            color = [
                {
                    "view": c["view"],
                    "resolve_target": None,
                    "clear_value": c["clear"],
                    "load_op": c["load"],
                    "store_op": c["store"],
                }
                for c in cmd["color"]
            ]
            d = cmd["depth"]
            depth = None
            if d is not None:
                depth = (
                    {"view": d["view"], "depth_read_only": True}
                    if d["read_only"]
                    else {
                        "view": d["view"],
                        "depth_clear_value": d["clear"],
                        "depth_load_op": d["load"],
                        "depth_store_op": d["store"],
                    }
                )
            rp = enc.begin_render_pass(color_attachments=color, depth_stencil_attachment=depth)
            scissor = None
            for dr in cmd["draws"]:
                if dr["scissor"] != scissor:
                    w, h = (cmd["color"][0]["view"] if color else d["view"]).size[:2]
                    rp.set_scissor_rect(*(dr["scissor"] or (0, 0, w, h)))
                    scissor = dr["scissor"]
                rp.set_pipeline(dr["pipeline"])
                rp.set_bind_group(0, dr["bind"])
                if "indirect" in dr:
                    rp.draw_indirect(*dr["indirect"])
                else:
                    rp.draw(dr["vertices"], dr["instances"], dr["first_vertex"], dr["first_instance"])
            rp.end()
        elif op == "compute":
            cp = enc.begin_compute_pass()
            for dp in cmd["dispatches"]:
                cp.set_pipeline(dp["pipeline"])
                cp.set_bind_group(0, dp["bind"])
                cp.dispatch_workgroups(*dp["workgroups"])
            cp.end()
        elif op == "copy_texture":
            (src, so), (dst, do) = cmd["from"], cmd["to"]
            enc.copy_texture_to_texture({"texture": src, "origin": so}, {"texture": dst, "origin": do}, cmd["size"])
        elif op == "copy_buffer":
            (src, so), (dst, do) = cmd["from"], cmd["to"]
            enc.copy_buffer_to_buffer(src, so, dst, do, cmd["size"])
        elif op == "clear_buffer":
            enc.clear_buffer(cmd["buffer"], cmd["offset"], cmd["size"])
        else:  # pragma: no cover - the recorder makes only these
            raise DecalmapsError(f"unknown plan command {op!r}")


def play(device, plan) -> None:
    """Submit a recorded plan (or its command list) to ``device``."""
    enc = device.create_command_encoder()
    encode(enc, plan.commands if isinstance(plan, Plan) else plan)
    device.queue.submit([enc.finish()])


# ---------------------------------------------------------------------- the camera field
def camera_record(value) -> np.ndarray:
    """The ``Camera`` record of the ``camera`` formula from its field value (docs/frame-plan.md):
    ``eye``, ``target``, ``up`` (the GPU's world frame), ``fov`` (vertical, degrees), the scene's
    bounding sphere ``center`` and ``radius`` (near and far enclose it), ``viewport`` [w, h]."""
    eye, target = np.asarray(value["eye"], np.float64), np.asarray(value["target"], np.float64)
    view = look_at(eye, target, np.asarray(value["up"], np.float64))
    radius = float(value["radius"])
    view_z = -(view @ np.append(np.asarray(value["center"], np.float64), 1.0))[2]
    far = view_z + radius * 1.01
    near = max(view_z - radius * 1.01, far * 1e-4)
    if not far > near > 0:  # the scene wholly behind the camera: any valid planes draw nothing
        near, far = max(radius, 1e-30) * 1e-4, max(radius, 1e-30) * 2.02
    w, h = value["viewport"]
    proj = perspective(float(value["fov"]), w / h, near, far)
    u = record("Camera")
    u["view_proj"], u["view"], u["proj"] = (proj @ view).T, view.T, proj.T  # WGSL matrices are column-major
    u["eye"], u["focus"], u["viewport"], u["near"], u["far"] = eye, target, (w, h), near, far
    return u


def clock_record(value) -> np.ndarray:
    """The ``Events`` record of the ``clock`` formula: ``time`` (None: every event shown) minus
    the layer's time ``origin`` (its records' event times are relative to it), ``window``."""
    u = record("Events")
    if value["time"] is not None:
        u["time"], u["window"], u["on"] = float(value["time"]) - float(value["origin"]), float(value["window"]), 1
    return u


#: formula name -> the record it computes from a field's value (docs/frame-plan.md)
FORMULAS = {"camera": camera_record, "clock": clock_record}


# ---------------------------------------------------------------------- serialising
def camel(d):
    """wgpu-py spelling (snake_case keys) -> WebGPU's JavaScript spelling (camelCase)."""
    if isinstance(d, dict):
        return {k.split("_")[0] + "".join(w.title() for w in k.split("_")[1:]): camel(v) for k, v in d.items()}
    if isinstance(d, list):
        return [camel(v) for v in d]
    return int(d) if isinstance(d, (int, np.integer)) and not isinstance(d, bool) else d


def snake(d):
    """The inverse of :func:`camel`."""
    if isinstance(d, dict):
        return {"".join("_" + c.lower() if c.isupper() else c for c in k): snake(v) for k, v in d.items()}
    if isinstance(d, list):
        return [snake(v) for v in d]
    return d


_BUFFER_USAGE = ("map_read", "map_write", "copy_src", "copy_dst", "index", "vertex", "uniform", "storage", "indirect")
_TEXTURE_USAGE = ("copy_src", "copy_dst", "texture_binding", "storage_binding", "render_attachment")


def _usage_names(flags: int, names) -> list[str]:
    return [n for i, n in enumerate(names) if flags & (1 << i)]


def _usage_flags(names, table) -> int:
    return sum(1 << table.index(n) for n in names)


class Blob:
    """The plan's binary data: arrays appended once each (identical bytes are stored once, so
    steps of a timeline share what they do not change), 16-byte aligned."""

    def __init__(self):
        self.parts: list[bytes] = []
        self.size = 0
        self._seen: dict[bytes, int] = {}

    def add(self, array, dtype: str = "u1") -> dict:
        data = gpu.as_bytes(array).tobytes()
        key = hashlib.blake2b(data, digest_size=16).digest()
        offset = self._seen.get(key)
        if offset is None:
            offset = self._seen[key] = self.size
            pad = (-len(data)) % 16
            self.parts.append(data + b"\0" * pad)
            self.size += len(data) + pad
        return {"offset": offset, "size": len(data), "dtype": dtype}

    def bytes(self) -> bytes:
        """The data gzip-compressed (a page inflates it with the browser's DecompressionStream)."""
        return gzip.compress(b"".join(self.parts), compresslevel=6, mtime=0)


class Serialiser:
    """Recorded frames -> docs/frame-plan.md. Objects get ids by identity, in the order the
    frames first name them, so a buffer several frames share (the camera's) keeps one id."""

    def __init__(self, formats, blob: Blob | None = None):
        self.formats = formats
        self.blob = blob or Blob()
        self.ids: dict = {}  # object -> id (holding the object keeps its identity unique)
        self.objects: dict = {}  # id -> object
        self.tables = {"buffers": {}, "textures": {}, "samplers": {}, "bind_groups": {}, "pipelines": {}}
        self._snapshot: dict = {}  # buffer id -> its blob ref in the frame being serialised

    def _id(self, obj, prefix, table, make):
        key = self.ids.get(obj)
        if key is None:
            key = self.ids[obj] = f"{prefix}{len(self.tables[table])}"
            self.objects[key] = obj
            self.tables[table][key] = None  # reserved first: the order of ids is the order seen
            self.tables[table][key] = make(key)
        return key

    def _entry(self, obj) -> gpu.Entry:
        entry = gpu.REGISTRY.get(obj)
        if entry is None:
            raise DecalmapsError(f"a {type(obj).__name__} in the frame was not made by render/gpu.py")
        if entry.kind in ("buffer", "texture") and not entry.kept:
            raise DecalmapsError(f"a {entry.kind} of the frame was made outside gpu.keeping(): its bytes are unknown")
        return entry

    def buffer(self, buf) -> str:
        key = self._id(
            buf,
            "b",
            "buffers",
            lambda k: {"id": k, "size": int(buf.size), "usage": _usage_names(buf.usage, _BUFFER_USAGE), "data": None},
        )
        data = self._entry(buf).data
        ref = None if data is None else self.blob.add(data)
        self._snapshot[key] = ref
        if self.tables["buffers"][key]["data"] is None and ref is not None:
            self.tables["buffers"][key]["data"] = ref
        return key

    def texture(self, tex) -> str:
        def make(k):
            data = self._entry(tex).data
            return {
                "id": k,
                "size": [int(v) for v in tex.size],
                "format": tex.format,
                "dimension": tex.dimension,
                "mip_levels": int(tex.mip_level_count),
                "usage": _usage_names(tex.usage, _TEXTURE_USAGE),
                "data": None if data is None else [self.blob.add(level) for level in data],
            }

        return self._id(tex, "t", "textures", make)

    def view(self, v):
        """A view: its texture's id, or {"texture": id, ...view descriptor}."""
        entry = self._entry(v)
        tid = self.texture(entry.source)
        return {"texture": tid, **camel(entry.desc)} if entry.desc else tid

    def sampler(self, s) -> str:
        return self._id(s, "s", "samplers", lambda k: {"id": k, "descriptor": camel(self._entry(s).desc)})

    def pipeline(self, p) -> str:
        name = self._entry(p).desc
        self.pipeline_by_name(name)
        return name

    def bind_group(self, g) -> str:
        def make(k):
            name, resources = self._entry(g).desc
            self.pipeline_by_name(name)
            return {"id": k, "pipeline": name, "entries": [self._binding(i, r) for i, r in enumerate(resources)]}

        return self._id(g, "g", "bind_groups", make)

    def pipeline_by_name(self, name) -> None:
        if name not in self.tables["pipelines"]:
            desc = gpu.pipeline_descriptor(name, self.formats)
            d = desc["depth"]
            if d is not None:  # the plan's spelling of the depth state
                desc["depth"] = {
                    "format": d["format"],
                    "write": d["depth_write_enabled"],
                    "compare": d["depth_compare"],
                }
            self.tables["pipelines"][name] = camel(desc)

    def _binding(self, i, r) -> dict:
        if isinstance(r, wgpu.GPUBuffer):
            return {"binding": i, "buffer": self.buffer(r)}
        if isinstance(r, wgpu.GPUSampler):
            return {"binding": i, "sampler": self.sampler(r)}
        v = self.view(r)
        if isinstance(v, str):
            return {"binding": i, "texture": v}
        return {"binding": i, "texture": v.pop("texture"), "view": v}

    def frame(self, plan) -> tuple[list, dict]:
        """(commands in the JSON spelling, {buffer id: blob ref of its bytes now}) of a plan;
        a buffer bound by a bind group seen in an earlier frame is snapshotted again here."""
        self._snapshot = {}
        out = []
        for cmd in plan.commands:
            out.append(self._command(cmd))
        # bind groups named before keep their buffers: their bytes now belong to this frame too
        for g in self._groups_in(out):
            for e in self.tables["bind_groups"][g]["entries"]:
                if "buffer" in e and e["buffer"] not in self._snapshot:
                    self.buffer(self.objects[e["buffer"]])
        return out, dict(self._snapshot)

    @staticmethod
    def _groups_in(commands) -> set:
        groups = set()
        for cmd in commands:
            for d in cmd.get("draws", []) + cmd.get("dispatches", []):
                groups.add(d["bind"])
        return groups

    def _command(self, cmd) -> dict:
        op = cmd["op"]
        if op == "render":
            color = [{**c, "view": self.view(c["view"])} for c in cmd["color"]]
            depth = None if cmd["depth"] is None else {**cmd["depth"], "view": self.view(cmd["depth"]["view"])}
            draws = [
                {**d, "pipeline": self.pipeline(d["pipeline"]), "bind": self.bind_group(d["bind"])}
                | ({"indirect": [self.buffer(d["indirect"][0]), d["indirect"][1]]} if "indirect" in d else {})
                for d in cmd["draws"]
            ]
            return {"op": op, "color": color, "depth": depth, "draws": draws, "layer": cmd["layer"]}
        if op == "compute":
            return {
                "op": op,
                "dispatches": [
                    {**d, "pipeline": self.pipeline(d["pipeline"]), "bind": self.bind_group(d["bind"])}
                    for d in cmd["dispatches"]
                ],
            }
        if op == "copy_texture":
            return {
                **cmd,
                "from": [self.texture(cmd["from"][0]), cmd["from"][1]],
                "to": [self.texture(cmd["to"][0]), cmd["to"][1]],
            }
        if op == "copy_buffer":
            return {
                **cmd,
                "from": [self.buffer(cmd["from"][0]), cmd["from"][1]],
                "to": [self.buffer(cmd["to"][0]), cmd["to"][1]],
            }
        return {**cmd, "buffer": self.buffer(cmd["buffer"])}

    def steps(self, frames, labels) -> list:
        """The ``steps`` of docs/frame-plan.md from the :meth:`frame` of each step, in order: a
        step whose commands pair with the first step's, resource for resource (the same shapes,
        other bytes), is writes into the first step's buffers; any other carries its own frame.
        Every step writes every buffer any step writes, so a player can go to any step from any
        other."""
        tables = self.tables
        everything = {**tables["buffers"], **tables["textures"], **tables["samplers"], **tables["bind_groups"]}
        base, base_bytes = frames[0]
        for b, ref in base_bytes.items():  # the tables hold the bytes the plan's own frame plays
            if ref is not None:
                tables["buffers"][b]["data"] = ref
        steps, written = [], set()
        for commands, snapshot in frames:
            pairs: dict = {}
            same = _pair(base, commands, everything, pairs, set())
            into = {b: a for b, a in pairs.items() if b[0] == "b"} if same else {k: k for k in snapshot}
            snap = {into[b]: ref for b, ref in snapshot.items() if b in into}
            written |= {b for b, ref in snap.items() if base_bytes.get(b) != ref}
            steps.append((None if same else commands, snap))
        out = []
        for (frame, snap), label in zip(steps, labels):
            writes = [{"buffer": b, "data": snap.get(b, base_bytes.get(b))} for b in sorted(written)]
            out.append({"time": None, "label": label, "writes": [w for w in writes if w["data"]], "frame": frame})
        return out

    def reachable(self, frames) -> dict:
        """The resource tables, only what ``frames`` (JSON command lists) name."""
        used: set = set()

        def walk(x):
            if isinstance(x, dict):
                for v in x.values():
                    walk(v)
            elif isinstance(x, list):
                for v in x:
                    walk(v)
            elif isinstance(x, str) and x not in used:
                for table in self.tables.values():
                    if x in table and table[x] is not None:
                        used.add(x)
                        walk(table[x])

        walk(frames)
        return {
            name: [v for k, v in table.items() if k in used]
            if name != "pipelines"
            else {k: v for k, v in table.items() if k in used}
            for name, table in self.tables.items()
        }


def _pair(a, b, ids, pairs, seen) -> bool:
    """Whether JSON ``b`` is ``a`` with other resource ids (``ids``: id -> its table entry),
    collecting ``pairs`` (b's id -> a's); a buffer pairs with one of the same size and usage
    whatever its bytes (a step's write), anything else only with one of the same content."""
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_pair(a[k], b[k], ids, pairs, seen) for k in a if k != "id")
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_pair(x, y, ids, pairs, seen) for x, y in zip(a, b))
    if isinstance(a, str) and isinstance(b, str) and a in ids and b in ids:
        if pairs.setdefault(b, a) != a:
            return False
        if b == a or (b, a) in seen:
            return True
        seen.add((b, a))
        ra, rb = ids[a], ids[b]
        if a[0] == "b":
            return ra["size"] == rb["size"] and ra["usage"] == rb["usage"]
        return _pair(ra, rb, ids, pairs, seen)
    return a == b


# ---------------------------------------------------------------------- loading
class LoadedPlan:
    """A plan built on a device from its JSON and blob alone: ``objects`` by id, ``frame`` the
    live commands, ``output`` the image texture."""

    def __init__(self, device, doc, data: bytes):
        self.device, self.doc = device, doc
        raw = gzip.decompress(data) if data[:2] == b"\x1f\x8b" else data
        self.data = memoryview(raw)
        self.objects: dict = {}
        self.layouts: dict = {}
        self._views: dict = {}
        for key, desc in doc["pipelines"].items():
            desc = snake(desc)
            d = desc["depth"]
            if d is not None:
                desc["depth"] = {
                    "format": d["format"],
                    "depth_write_enabled": d["write"],
                    "depth_compare": d["compare"],
                }
            self.objects[key], self.layouts[key] = gpu.create_pipeline(device, desc, key)
        for b in doc["buffers"]:
            usage = _usage_flags(b["usage"], _BUFFER_USAGE) | wgpu.BufferUsage.COPY_DST
            self.objects[b["id"]] = device.create_buffer(size=b["size"], usage=usage)
            if b["data"] is not None:
                self.write(b["id"], b["data"])
        for t in doc["textures"]:
            usage = _usage_flags(t["usage"], _TEXTURE_USAGE)
            tex = device.create_texture(
                size=t["size"], format=t["format"], usage=usage, mip_level_count=t["mip_levels"]
            )
            self.objects[t["id"]] = tex
            for level, ref in enumerate(t["data"] or []):
                w, h, n = max(t["size"][0] >> level, 1), max(t["size"][1] >> level, 1), t["size"][2]
                device.queue.write_texture(
                    {"texture": tex, "mip_level": level, "origin": (0, 0, 0)},
                    self.bytes(ref),
                    {"offset": 0, "bytes_per_row": w * 4, "rows_per_image": h},
                    (w, h, n),
                )
        for s in doc["samplers"]:
            self.objects[s["id"]] = device.create_sampler(**snake(s["descriptor"]))
        for g in doc["bind_groups"]:
            res = []
            for e in g["entries"]:
                if "buffer" in e:
                    res.append(self.objects[e["buffer"]])
                elif "sampler" in e:
                    res.append(self.objects[e["sampler"]])
                else:
                    res.append(self.view({"texture": e["texture"], **e.get("view", {})}))
            self.objects[g["id"]] = gpu.bind_group_of(device, self.layouts[g["pipeline"]], g["pipeline"], res)
        self.frame = self.live(doc["frame"])
        self.output = self.objects[doc["output"]]

    def bytes(self, ref) -> memoryview:
        return self.data[ref["offset"] : ref["offset"] + ref["size"]]

    def write(self, buffer_id, ref) -> None:
        self.device.queue.write_buffer(self.objects[buffer_id], 0, self.bytes(ref))

    def view(self, v):
        v = {"texture": v} if isinstance(v, str) else v
        key = repr(sorted(v.items()))
        if key not in self._views:
            desc = snake({k: x for k, x in v.items() if k != "texture"})
            self._views[key] = self.objects[v["texture"]].create_view(**desc)
        return self._views[key]

    def live(self, commands) -> list:
        """JSON commands with the objects in place of their ids (what :func:`encode` plays)."""
        out = []
        for cmd in commands:
            c = dict(cmd)
            if cmd["op"] == "render":
                c["color"] = [{**a, "view": self.view(a["view"])} for a in cmd["color"]]
                if cmd["depth"] is not None:
                    c["depth"] = {**cmd["depth"], "view": self.view(cmd["depth"]["view"])}
                c["draws"] = [
                    {**d, "pipeline": self.objects[d["pipeline"]], "bind": self.objects[d["bind"]]}
                    | ({"indirect": [self.objects[d["indirect"][0]], d["indirect"][1]]} if "indirect" in d else {})
                    for d in cmd["draws"]
                ]
            elif cmd["op"] == "compute":
                c["dispatches"] = [
                    {**d, "pipeline": self.objects[d["pipeline"]], "bind": self.objects[d["bind"]]}
                    for d in cmd["dispatches"]
                ]
            elif cmd["op"] in ("copy_texture", "copy_buffer"):
                c["from"] = [self.objects[cmd["from"][0]], cmd["from"][1]]
                c["to"] = [self.objects[cmd["to"][0]], cmd["to"][1]]
            else:
                c["buffer"] = self.objects[cmd["buffer"]]
            out.append(c)
        return out

    def set_field(self, name, value) -> None:
        """Write every field ``name`` with ``value`` (a dict: the field's value updated by it;
        else the value of its one free input, a clock's time) by the field's formula."""
        for field in self.doc["fields"]:
            if field["name"] != name:
                continue
            v = {**field["value"], **value} if isinstance(value, dict) else {**field["value"], "time": value}
            rec = FORMULAS[field["formula"]](v)
            self.device.queue.write_buffer(self.objects[field["buffer"]], field["offset"], gpu.as_bytes(rec))

    def step(self, k) -> list:
        """Apply step ``k``'s writes; its commands (its own frame or the plan's)."""
        step = self.doc["steps"][k]
        for w in step["writes"]:
            self.write(w["buffer"], w["data"])
        return self.live(step["frame"]) if step.get("frame") is not None else self.frame

    def render(self, *, camera=None, step=None, time=False) -> np.ndarray:
        """Play the frame (at ``step``, from ``camera``: a ``camera`` field value, at clock
        ``time``) and read the image."""
        commands = self.frame if step is None else self.step(step)
        if camera is not None:
            self.set_field("camera", camera)
        if time is not False:
            self.set_field("clock", time)
        play(self.device, commands)
        w, h = self.doc["size"]
        raw = gpu.read_texture(self.device, self.output, w, h, 4)
        return np.frombuffer(raw, np.uint8).reshape(h, w, 4).copy()


def load(device, doc, data: bytes) -> LoadedPlan:
    """A plan's objects built on ``device`` from its JSON ``doc`` and blob ``data``, nothing else."""
    return LoadedPlan(device, doc, data)
