// decalmaps.js - the exported page: a generic player of frame plans (docs/frame-plan.md), the
// camera formula, and the page's UI on top.
//
// The player knows no layer kind and no pass kind. It creates the plan's buffers, textures and
// samplers (bytes from the gzip blob), its pipelines (composed WGSL + state) and bind groups,
// and replays `frame`: render passes with their draws and scissors, compute passes with their
// dispatches (direct or indirect), copies and clears. Per frame it writes only the plan's named
// fields: the Camera record (the "camera" formula below, the one CPU formula left) and the
// clock. Struct field offsets come from the plan (`structs`, generated from render/layout.py),
// so no offset into a record is kept here.
//
// Test hooks on window.decalmaps: ready, pixels(), pixelsBase64(), setCamera(), camera(),
// cameraRecord(), pick(x, y), setVisible(i, on), setStep(k), setTime(t), draw(), timings.

// ================================================================== the player
// WebGPU descriptors are camelCase; a plan written from wgpu-py may spell keys snake_case
const camel = (d) =>
  Array.isArray(d)
    ? d.map(camel)
    : d && typeof d === "object"
      ? Object.fromEntries(Object.entries(d).map(([k, v]) => [k.replace(/_([a-z])/g, (_, c) => c.toUpperCase()), camel(v)]))
      : d;
const flags = (names, table) => (names || []).reduce((f, n) => f | table[n.toUpperCase()], 0);
const TYPED = { f4: Float32Array, u4: Uint32Array, i4: Int32Array, u1: Uint8Array, f8: Float64Array, i8: BigInt64Array };
const BYTES_PER_TEXEL = { r8unorm: 1, rgba8unorm: 4, "rgba8unorm-srgb": 4, bgra8unorm: 4, rgba16float: 8, r32float: 4,
  r32uint: 4, rg32float: 8, rgba32float: 16, rgba32uint: 16, rgba32sint: 16, depth32float: 4, rg32uint: 8 };

function decodeBase64(text) {
  const clean = text.replace(/\s+/g, "");
  if (Uint8Array.fromBase64) return Uint8Array.fromBase64(clean);
  const bin = atob(clean);
  const out = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
  return out;
}

async function inflate(bytes) {
  const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream("gzip"));
  return new Uint8Array(await new Response(stream).arrayBuffer());
}

export async function loadBlob(data, root = document) {
  if (data.inline) return inflate(decodeBase64(root.getElementById("decalmaps-data").textContent));
  const resp = await fetch(data.url);
  if (!resp.ok) throw new Error(`cannot load ${data.url} (HTTP ${resp.status}); serve this folder over http`);
  return inflate(new Uint8Array(await resp.arrayBuffer()));
}

export class NoWebGPU extends Error {}

const arrayType = (wgsl) => (/u32/.test(wgsl) ? Uint32Array : /i32/.test(wgsl) ? Int32Array : Float32Array);

export class Player {
  constructor(plan, blob) {
    if (plan.version !== 1) throw new Error(`frame plan version ${plan.version}: this page plays version 1`);
    this.plan = plan;
    this.blob = blob;
    this.hidden = new Set(); // layer indices whose commands, draws and dispatches are skipped
    this.views = new Map();
  }

  bytes(ref) {
    return this.blob.subarray(ref.offset, ref.offset + ref.size);
  }

  array(ref) {
    const T = TYPED[ref.dtype || "u1"];
    return new T(this.blob.slice(ref.offset, ref.offset + ref.size).buffer);
  }

  async init() {
    if (!navigator.gpu) throw new NoWebGPU("this browser has no WebGPU (navigator.gpu is missing)");
    const adapter = await navigator.gpu.requestAdapter({ powerPreference: "high-performance" });
    if (!adapter) throw new NoWebGPU("no WebGPU adapter is available");
    const requiredLimits = {};
    for (const [name, value] of Object.entries(camel(this.plan.limits || {}))) {
      if (!(name in adapter.limits)) continue;
      if (adapter.limits[name] < value)
        throw new NoWebGPU(`this GPU allows ${name} = ${adapter.limits[name]}; the scene needs ${value}`);
      requiredLimits[name] = value;
    }
    const d = (this.device = await adapter.requestDevice({ requiredLimits }));
    d.lost.then((info) => this.onError?.(new Error(`the WebGPU device was lost: ${info.message}`)));
    d.addEventListener?.("uncapturederror", (e) => this.onError?.(new Error(e.error.message)));
    const p = this.plan;
    d.pushErrorScope("validation");
    this.buffers = {};
    for (const b of p.buffers) {
      // every buffer may take writes: fields, steps, a pick's copies
      const usage = flags(b.usage, GPUBufferUsage) | GPUBufferUsage.COPY_DST;
      const buf = d.createBuffer({ label: b.id, size: Math.ceil(b.size / 4) * 4, usage, mappedAtCreation: !!b.data });
      if (b.data) {
        new Uint8Array(buf.getMappedRange()).set(this.bytes(b.data));
        buf.unmap();
      }
      this.buffers[b.id] = buf;
    }
    this.textures = {};
    this.formats = {};
    for (const t of p.textures) {
      const usage = flags(t.usage, GPUTextureUsage) | GPUTextureUsage.COPY_SRC | GPUTextureUsage.COPY_DST;
      const [w, h, layers] = t.size;
      const size = [w, h, layers || 1];
      const tex = d.createTexture({ label: t.id, size, format: t.format, dimension: t.dimension || "2d",
        mipLevelCount: t.mip_levels || 1, usage });
      (t.data || []).forEach((ref, level) => {
        const lw = Math.max(1, w >> level);
        const lh = Math.max(1, h >> level);
        d.queue.writeTexture({ texture: tex, mipLevel: level }, this.bytes(ref),
          { bytesPerRow: lw * BYTES_PER_TEXEL[t.format], rowsPerImage: lh }, [lw, lh, size[2]]);
      });
      this.textures[t.id] = tex;
      this.formats[t.id] = t.format;
    }
    this.samplers = Object.fromEntries(p.samplers.map((s) => [s.id, d.createSampler(camel(s.descriptor))]));
    this.pipelines = {};
    await Promise.all(Object.entries(p.pipelines).map(([key, desc]) => this.pipeline(key, desc)));
    this.groups = {};
    for (const g of p.bind_groups) {
      const entries = g.entries.map((e) => ({ binding: e.binding, resource: this.resource(e) }));
      this.groups[g.id] = d.createBindGroup({ label: g.id, layout: this.pipelines[g.pipeline].layout, entries });
    }
    const err = await d.popErrorScope();
    if (err) throw new Error(`the plan failed to build: ${err.message}`);
    this.setStep(0);
  }

  async pipeline(key, desc) {
    const d = this.device;
    const module = d.createShaderModule({ label: key, code: desc.code });
    const info = await module.getCompilationInfo();
    const errors = info.messages.filter((x) => x.type === "error");
    if (errors.length) throw new Error(`WGSL of ${key}: ` + errors.map((e) => `line ${e.lineNum}: ${e.message}`).join("; "));
    const bgl = d.createBindGroupLayout({ label: key, entries: camel(desc.layout) });
    const layout = d.createPipelineLayout({ bindGroupLayouts: [bgl] });
    let pipeline;
    if (desc.compute) pipeline = await d.createComputePipelineAsync({ label: key, layout, compute: { module, entryPoint: desc.compute } });
    else {
      const depth = desc.depth;
      pipeline = await d.createRenderPipelineAsync({
        label: key,
        layout,
        vertex: { module, entryPoint: desc.vertex || "vs_main", buffers: [] },
        primitive: camel(desc.primitive || { topology: "triangle-list", cullMode: "none" }),
        depthStencil: depth ? { format: depth.format, depthWriteEnabled: depth.write, depthCompare: depth.compare } : undefined,
        fragment: { module, entryPoint: desc.fragment || "fs_main",
          targets: desc.targets.map((t) => (t.blend ? { format: t.format, blend: camel(t.blend) } : { format: t.format })) },
      });
    }
    this.pipelines[key] = { pipeline, layout: bgl };
  }

  // a view: a texture id, or {texture, ...view descriptor}; made once per spelling
  view(v) {
    const key = JSON.stringify(v);
    if (!this.views.has(key)) {
      const { texture, ...desc } = typeof v === "string" ? { texture: v } : v;
      this.views.set(key, this.textures[texture].createView(camel(desc)));
    }
    return this.views.get(key);
  }

  resource(e) {
    if (e.buffer) return { buffer: this.buffers[e.buffer], offset: e.offset || 0, size: e.size };
    if (e.sampler) return this.samplers[e.sampler];
    return this.view({ texture: e.texture, ...(e.view || {}) });
  }

  // a struct's record from named values (zero elsewhere), laid out by the plan's struct table
  pack(structName, values) {
    const struct = this.plan.structs[structName];
    const out = new ArrayBuffer(struct.size);
    for (const [name, value] of Object.entries(values)) {
      const at = struct.fields[name];
      if (at) new (arrayType(at.type))(out, at.offset, [value].flat(2).length).set([value].flat(2));
    }
    return out;
  }

  // the named fields: each field's value (what the UI sets, over the value exported), through
  // its formula into its struct's record, written at the field's place in its buffer
  writeFields(valueOf) {
    for (const f of this.plan.fields) {
      const record = FORMULAS[f.formula](valueOf(f));
      this.device.queue.writeBuffer(this.buffers[f.buffer], f.offset || 0, this.pack(f.struct, record));
    }
  }

  setStep(k) {
    const steps = this.plan.steps || [];
    if (!steps.length) return;
    this.step = Math.max(0, Math.min(steps.length - 1, k | 0));
    this.frame = steps[this.step].frame || this.plan.frame; // a step unlike the first has its own
    for (const w of steps[this.step].writes || []) this.device.queue.writeBuffer(this.buffers[w.buffer], w.offset || 0, this.bytes(w.data));
  }

  shown(x) {
    return x.layer === undefined || x.layer === null || !this.hidden.has(x.layer);
  }

  // replay commands into an encoder; a scissor "pixel" is the pick's texel
  encode(enc, commands, pixel) {
    for (const c of commands) {
      if (!this.shown(c)) continue;
      if (c.op === "render") {
        const rp = enc.beginRenderPass({
          colorAttachments: c.color.map((a) => ({ view: this.view(a.view), loadOp: a.load || "load",
            clearValue: a.clear || [0, 0, 0, 0], storeOp: a.store || "store" })),
          depthStencilAttachment: c.depth
            ? c.depth.read_only
              ? { view: this.view(c.depth.view), depthReadOnly: true }
              : { view: this.view(c.depth.view), depthLoadOp: c.depth.load || "load", depthClearValue: c.depth.clear ?? 1,
                depthStoreOp: c.depth.store || "store" }
            : undefined,
        });
        const [tw, th] = this.plan.textures.find((t) => t.id === (c.color[0] ? this.idOf(c.color[0].view) : this.idOf(c.depth.view))).size;
        for (const dr of c.draws) {
          if (!this.shown(dr)) continue;
          rp.setPipeline(this.pipelines[dr.pipeline].pipeline);
          rp.setBindGroup(0, this.groups[dr.bind]);
          const s = dr.scissor === "pixel" ? [...pixel, 1, 1] : dr.scissor || [0, 0, tw, th];
          rp.setScissorRect(...s);
          if (dr.indirect) rp.drawIndirect(this.buffers[dr.indirect[0]], dr.indirect[1]);
          else rp.draw(dr.vertices, dr.instances ?? 1, dr.first_vertex || 0, dr.first_instance || 0);
        }
        rp.end();
      } else if (c.op === "compute") {
        const cp = enc.beginComputePass();
        for (const ds of c.dispatches) {
          if (!this.shown(ds)) continue;
          cp.setPipeline(this.pipelines[ds.pipeline].pipeline);
          cp.setBindGroup(0, this.groups[ds.bind]);
          if (ds.indirect) cp.dispatchWorkgroupsIndirect(this.buffers[ds.indirect[0]], ds.indirect[1]);
          else cp.dispatchWorkgroups(...ds.workgroups);
        }
        cp.end();
      } else if (c.op === "copy_texture") {
        const at = ([id, origin]) => ({ texture: this.textures[id], origin: origin || [0, 0, 0] });
        enc.copyTextureToTexture(at(c.from), at(c.to), c.size);
      } else if (c.op === "copy_buffer") {
        enc.copyBufferToBuffer(this.buffers[c.from[0]], c.from[1], this.buffers[c.to[0]], c.to[1], c.size);
      } else if (c.op === "clear_buffer") enc.clearBuffer(this.buffers[c.buffer], c.offset || 0, c.size);
      else throw new Error(`the frame plan has a command this page does not know: ${c.op}`);
    }
  }

  idOf(v) {
    return typeof v === "string" ? v : v.texture;
  }

  render() {
    const enc = this.device.createCommandEncoder();
    this.encode(enc, this.frame || this.plan.frame);
    this.device.queue.submit([enc.finish()]);
  }

  // texels of textures, one read-back: [id, x, y, w, h] each -> tight rows of bytes
  async read(regions, before) {
    const enc = this.device.createCommandEncoder();
    if (before) before(enc);
    let size = 0;
    const plans = regions.map(([id, x, y, w, h]) => {
      const bpp = BYTES_PER_TEXEL[this.formats[id]];
      const row = Math.ceil((w * bpp) / 256) * 256;
      const r = { id, x, y, w, h, bpp, row, offset: size };
      size += row * h;
      return r;
    });
    const buf = this.device.createBuffer({ size, usage: GPUBufferUsage.COPY_DST | GPUBufferUsage.MAP_READ });
    for (const r of plans)
      enc.copyTextureToBuffer({ texture: this.textures[r.id], origin: [r.x, r.y, 0] }, { buffer: buf, offset: r.offset, bytesPerRow: r.row }, [r.w, r.h, 1]);
    this.device.queue.submit([enc.finish()]);
    await buf.mapAsync(GPUMapMode.READ);
    const src = new Uint8Array(buf.getMappedRange());
    const out = plans.map((r) => {
      const o = new Uint8Array(r.w * r.h * r.bpp);
      for (let y = 0; y < r.h; y++) o.set(src.subarray(r.offset + y * r.row, r.offset + y * r.row + r.w * r.bpp), y * r.w * r.bpp);
      return o;
    });
    buf.unmap();
    buf.destroy();
    return out;
  }

  async readOutput() {
    const [w, h] = this.plan.size;
    return (await this.read([[this.plan.output, 0, 0, w, h]]))[0];
  }
}

// ================================================================== the formulas
// render/plan.py's FORMULAS (docs/frame-plan.md), in float64 as numpy does them: "camera" is
// the Camera record from eye, target, up (the GPU's world frame), vertical field of view, the
// near/far policy (the planes that enclose the bounding sphere center, radius) and viewport;
// "clock" is the Events record from the time, the layer's time origin and the fade window.
const DEG = Math.PI / 180;
const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const addv = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
const mul = (a, k) => [a[0] * k, a[1] * k, a[2] * k];
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const norm = (a) => Math.sqrt(dot(a, a));
const unit = (a) => {
  const n = norm(a);
  if (!(n > 0) || !Number.isFinite(n)) throw new Error(`cannot normalise vector ${a}`);
  return mul(a, 1 / n);
};
const clip = (x, lo, hi) => Math.min(Math.max(x, lo), hi);

export function lookAt(eye, target, up) {
  const f = unit(sub(target, eye));
  let s = cross(f, up);
  if (norm(s) < 1e-9) s = cross(f, Math.abs(f[0]) < 0.9 ? [1, 0, 0] : [0, 1, 0]);
  s = unit(s);
  const u = cross(s, f);
  const m = [[...s, 0], [...u, 0], [-f[0], -f[1], -f[2], 0], [0, 0, 0, 1]];
  for (let r = 0; r < 3; r++) m[r][3] = -dot(m[r], eye);
  return m;
}

export function perspective(fovY, aspect, near, far) {
  const f = 1 / Math.tan((fovY * DEG) / 2);
  return [[f / aspect, 0, 0, 0], [0, f, 0, 0], [0, 0, far / (near - far), (near * far) / (near - far)], [0, 0, -1, 0]];
}

const matmul = (a, b) => a.map((row) => b[0].map((_, j) => row.reduce((s, x, k) => s + x * b[k][j], 0)));
const columns = (m) => [0, 1, 2, 3].flatMap((c) => m.map((row) => row[c])); // WGSL matrices are column-major

export const FORMULAS = {
  camera(v) {
    const view = lookAt(v.eye, v.target, v.up);
    const viewZ = -(dot(view[2], v.center) + view[2][3]);
    let far = viewZ + v.radius * 1.01;
    let near = Math.max(viewZ - v.radius * 1.01, far * 1e-4);
    if (!(far > near && near > 0)) [near, far] = [Math.max(v.radius, 1e-30) * 1e-4, Math.max(v.radius, 1e-30) * 2.02];
    const proj = perspective(v.fov, v.viewport[0] / v.viewport[1], near, far);
    return { view_proj: columns(matmul(proj, view)), view: columns(view), proj: columns(proj), eye: v.eye,
      focus: v.target, near, far, viewport: v.viewport };
  },
  clock: (v) => (v.time === null || v.time === undefined ? {} : { time: v.time - v.origin, window: v.window, on: 1 }),
};

// ================================================================== the UI
// The camera and its OrbitController (scene/camera.py, scene/interaction.py): a drag across
// the height turns 180 degrees, a pan follows the pointer at the target's depth, a wheel
// notch (dy = 100) zooms 10%, so a drag of the same pixels gives the same camera as the viewer.
export class Camera {
  constructor({ position, target, up, fov }) {
    Object.assign(this, { position: [...position], target: [...target], up: unit(up), fov });
  }
  copy() {
    return new Camera(this);
  }
  get distance() {
    return norm(sub(this.position, this.target));
  }
  basis() {
    const up = this.up;
    const ref = Math.abs(up[0]) < 0.9 ? [1, 0, 0] : [0, 1, 0];
    const e1 = unit(sub(ref, mul(up, dot(ref, up))));
    return [e1, cross(up, e1), up];
  }
  orbit(dAz, dEl) {
    const [e1, e2, up] = this.basis();
    const d = mul(sub(this.position, this.target), 1 / this.distance);
    const az = Math.atan2(dot(d, e2), dot(d, e1)) + dAz * DEG;
    const el = clip(Math.asin(clip(dot(d, up), -1, 1)) / DEG + dEl, -89, 89) * DEG;
    const dir = addv(mul(addv(mul(e1, Math.cos(az)), mul(e2, Math.sin(az))), Math.cos(el)), mul(up, Math.sin(el)));
    this.position = addv(this.target, mul(dir, this.distance));
  }
}

export class OrbitController {
  constructor(camera, radius, aspect) {
    Object.assign(this, { home: camera.copy(), camera, radius, aspect });
  }
  orbit(dx, dy, height) {
    const k = 180 / Math.max(height, 1);
    this.camera.orbit(-dx * k, dy * k);
  }
  pan(dx, dy, height) {
    const cam = this.camera;
    const wpp = (2 * cam.distance * Math.tan((cam.fov * DEG) / 2)) / Math.max(height, 1);
    const v = lookAt(cam.position, cam.target, cam.up);
    const shift = mul(addv(mul(v[0].slice(0, 3), -dx), mul(v[1].slice(0, 3), dy)), wpp);
    cam.position = addv(cam.position, shift);
    cam.target = addv(cam.target, shift);
  }
  zoom(wheelDy) {
    const cam = this.camera;
    const half = (cam.fov * DEG) / 2; // Camera.fit_distance with its 5% margin
    const fit = (1.05 * this.radius) / Math.sin(Math.min(half, Math.atan(Math.tan(half) * this.aspect)));
    const d = clip(cam.distance / 1.1 ** (-wheelDy / 100), this.radius * 1e-3, fit * 50);
    cam.position = addv(cam.target, mul(sub(cam.position, cam.target), d / cam.distance));
  }
  reset() {
    Object.assign(this.camera, this.home.copy());
  }
}

// scene/interaction.format_number: at most 7 significant digits, thousands grouped, no trailing
// zeros; rounded half away from zero on the exact value (toFixed), as the Python side does
export function formatNumber(v, digits = 7) {
  v = Number(v);
  if (!Number.isFinite(v)) return Number.isNaN(v) ? "NaN" : v > 0 ? "inf" : "-inf";
  if (v === 0) return "0";
  const a = Math.abs(v);
  if (a >= 1e15 || a < 1e-4) {
    let [mant, exp] = v.toExponential(digits - 1).split("e");
    if (mant.includes(".")) mant = mant.replace(/0+$/, "").replace(/\.$/, "");
    const e = Number(exp); // Python writes a sign and at least two digits
    return `${mant}e${e < 0 ? "-" : "+"}${String(Math.abs(e)).padStart(2, "0")}`;
  }
  const decimals = Math.max(0, digits - (Math.floor(Math.log10(a)) + 1));
  let [whole, frac] = a.toFixed(decimals).split(".");
  whole = whole.replace(/\B(?=(\d{3})+(?!\d))/g, ",");
  frac = (frac || "").replace(/0+$/, "");
  const text = (v < 0 ? "-" : "") + whole + (frac ? `.${frac}` : "");
  return text === "-0" ? "0" : text;
}

const UNIT_ABBREV = { metres: "m", meters: "m", feet: "ft", cm: "cm", km: "km" };

// scene/interaction.format_value
function formatValue(v, att) {
  if (Array.isArray(v)) return `(${v.map((x) => formatNumber(x)).join(", ")})`;
  if (att && att.kind === "categorical" && Number.isFinite(v)) {
    const code = Math.round(v);
    if (code === -1) return "undefined"; // core/surface.UNDEFINED
    const name = (att.categories || [])[code] || "";
    return name ? `${name} (${code})` : String(code);
  }
  if (att && att.whole && Number.isFinite(v)) return String(Math.round(v));
  return formatNumber(v);
}

// scene/interaction.format_pick (the same words; a test holds the two to the same text)
export function formatPick(info, attributes = []) {
  if (info === null) return "pick: background";
  const atts = Object.fromEntries(attributes.map((a) => [a.name, a]));
  const c = info.coords || { values: info.point, axes: ["x", "y", "z"], units: "" };
  const unitName = UNIT_ABBREV[c.units] ?? c.units;
  const where = c.axes.map((axis, k) => `${axis} ${formatNumber(c.values[k])}${unitName ? " " + unitName : ""}`).join(", ");
  const lines = [`pick: point ${where}; face ${info.face}`];
  const values = { ...info.values };
  if (["I", "J", "K"].every((k) => k in values && Number.isFinite(values[k]))) {
    const ijk = ["I", "J", "K"].map((k) => `${k} ${Math.round(values[k])}`).join("  ");
    for (const k of ["I", "J", "K"]) delete values[k];
    lines.push(`  cell ${ijk} (1-based)`);
  }
  for (const [k, v] of Object.entries(values)) lines.push(`  ${k} = ${formatValue(v, atts[k])}`);
  for (const d of info.decals) {
    const data = Object.entries(d.data).map(([k, v]) => `${k} = ${formatValue(v, atts[k])}`).join(", ");
    lines.push(`  layer ${d.layer + 1}: decal ${d.decal} (image ${d.image})${data ? " " + data : ""}`);
  }
  return lines.join("\n");
}

// render/picking.py: the surface point and its attributes from the G-buffer's face and position
// texels, and per visible decal layer (top first) the decal its pick commands leave at the texel
async function pick(player, info, x, y) {
  const [W, H] = player.plan.size;
  const xi = Math.floor(x);
  const yi = Math.floor(y);
  if (!(xi >= 0 && xi < W && yi >= 0 && yi < H)) throw new Error(`pixel (${x}, ${y}) outside the image`);
  const s = player.plan.ssaa || 1; // the supersampled texel at the output pixel's centre
  const px = [xi * s + (s >> 1), yi * s + (s >> 1)];
  const layers = (info.decals || []).filter((l) => !player.hidden.has(l.layer));
  const regions = [info.face, info.position, ...layers.map((l) => l.texture)].map((id) => [id, ...px, 1, 1]);
  const texels = await player.read(regions, (enc) => layers.forEach((l) => player.encode(enc, l.commands, px)));
  const u32 = (k) => new Uint32Array(texels[k].buffer);
  const f32 = (k) => new Float32Array(texels[k].buffer);
  const face = u32(0);
  if (face[0] === 0) return null;
  const cache = (info.cache ??= new Map());
  const arr = (ref) => cache.get(ref) ?? cache.set(ref, player.array(ref)).get(ref);
  const tri = face[0] - 1;
  const bary = [1 - (f32(0)[1] + f32(0)[2]), f32(0)[1], f32(0)[2]];
  const w = info.world;
  const point = [0, 1, 2].map((k) => f32(1)[k] * w.scale + w.origin[k]);
  const faceOrigin = arr(info.face_origin);
  const corners = [0, 1, 2].map((k) => arr(info.faces)[3 * tri + k]);
  const values = {};
  for (const att of attributes(player, info)) {
    const v = arr(att.values);
    const n = att.dims;
    const at = (i) => (n > 1 ? Array.from(v.subarray(i * n, (i + 1) * n)) : v[i]);
    // decals/decalset.interpolate: cell data per face, categories from the nearest corner
    if (att.association === "cell") values[att.name] = at(faceOrigin[tri]);
    else if (att.kind === "categorical") values[att.name] = at(corners[bary.indexOf(Math.max(...bary))]);
    else {
      const mix = [0, 1, 2].map((c) => at(corners[c]));
      values[att.name] = n > 1 ? mix[0].map((_, q) => mix.reduce((t, m, c) => t + bary[c] * m[q], 0)) : mix.reduce((t, m, c) => t + bary[c] * m, 0);
    }
  }
  const decals = [];
  for (let j = layers.length - 1; j >= 0; j--) {
    const l = layers[j];
    const hit = u32(2 + j);
    if (hit[0] === 0) continue;
    const k = l.index ? arr(l.index)[hit[0] - 1] : hit[0] - 1;
    const data = {};
    for (const [name, ref] of Object.entries(l.data)) data[name] = ref.dims > 1 ? Array.from(arr(ref).subarray(k * ref.dims, (k + 1) * ref.dims)) : arr(ref)[k];
    decals.push({ layer: l.layer, decal: k, image: arr(l.image)[k], center: Array.from(arr(l.center).subarray(3 * k, 3 * k + 3)),
      uv: [f32(2 + j)[1], f32(2 + j)[2]], data });
  }
  const m = info.coords.matrix; // core/coords.DataCoords: the point in the data's own coordinates
  const coords = { values: m.slice(0, 3).map((r) => dot(r, point) + r[3]), axes: info.coords.axes, units: info.coords.units };
  return { pixel: [xi, yi], point, coords, triangle: tri, face: faceOrigin[tri], bary, values, decals };
}

const attributes = (player, info) => (info.steps ? info.steps[player.step || 0] : info.attributes) || [];

// ------------------------------------------------------------------ presenting
// A desktop browser copies the frame into the WebGPU canvas; headless Chromium configures a
// WebGPU canvas but cannot present it, so there the frame is read back into a 2D canvas.
class CanvasPresenter {
  constructor(player, canvas) {
    Object.assign(this, { player, canvas });
    this.context = canvas.getContext("webgpu");
    if (!this.context) throw new Error("no WebGPU canvas context");
    const usage = GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.COPY_DST;
    this.context.configure({ device: player.device, format: player.formats[player.plan.output], usage, alphaMode: "opaque" });
  }
  async present() {
    const p = this.player;
    const enc = p.device.createCommandEncoder();
    enc.copyTextureToTexture({ texture: p.textures[p.plan.output] }, { texture: this.context.getCurrentTexture() }, [...p.plan.size, 1]);
    p.device.queue.submit([enc.finish()]);
    await p.device.queue.onSubmittedWorkDone();
  }
  // does the canvas show the frame? (a browser may configure the context and never present)
  async works() {
    const [W, H] = this.player.plan.size;
    const ctx = Object.assign(document.createElement("canvas"), { width: W, height: H }).getContext("2d", { willReadFrequently: true });
    await new Promise((r) => requestAnimationFrame(r));
    await this.present();
    ctx.drawImage(this.canvas, 0, 0);
    const shown = ctx.getImageData(0, 0, W, H).data;
    const frame = await this.player.readOutput();
    for (let i = 0; i < W * H; i += Math.max(1, Math.floor((W * H) / 997)))
      for (let c = 0; c < 3; c++) if (Math.abs(shown[4 * i + c] - frame[4 * i + c]) > 3) return false;
    return true;
  }
}

class OffscreenPresenter {
  constructor(player, canvas) {
    Object.assign(this, { player, ctx: canvas.getContext("2d") });
  }
  async present() {
    const px = await this.player.readOutput();
    this.ctx.putImageData(new ImageData(new Uint8ClampedArray(px.buffer), ...this.player.plan.size), 0, 0);
  }
}

function bytesToBase64(bytes) {
  if (bytes.toBase64) return bytes.toBase64();
  let s = "";
  for (let i = 0; i < bytes.length; i += 0x8000) s += String.fromCharCode.apply(null, bytes.subarray(i, i + 0x8000));
  return btoa(s);
}

function showFallback(root, reason) {
  const box = root.querySelector(".dm-message");
  box.textContent = `The interactive view needs WebGPU: ${reason}. Shown instead: the image rendered at export.`;
  box.hidden = false;
  const img = root.querySelector(".dm-static");
  if (img) img.hidden = false;
  root.querySelector(".dm-canvas-box").hidden = true;
}

export async function boot(root = document) {
  const api = (window.decalmaps = {});
  let resolveReady, rejectReady;
  api.ready = new Promise((res, rej) => ((resolveReady = res), (rejectReady = rej)));
  api.ready.catch(() => {});
  const status = root.querySelector(".dm-status");
  window.addEventListener("unhandledrejection", (e) => {
    api.error ??= String(e.reason && e.reason.message ? e.reason.message : e.reason);
    status.textContent = `error: ${api.error}`;
  });
  const page = JSON.parse(root.getElementById("decalmaps-manifest").textContent);
  const plan = page.plan;
  const box = root.querySelector(".dm-canvas-box");
  try {
    const timings = (api.timings = { start: performance.now() });
    const player = new Player(plan, await loadBlob(page.data, root));
    timings.data = performance.now();
    player.onError = (e) => (status.textContent = `error: ${e.message}`);
    await player.init();
    timings.init = performance.now();
    page.layers.forEach((l, i) => !l.visible && player.hidden.add(i));
    const [W, H] = plan.size;
    const s = plan.ssaa || 1;
    const view = page.view; // the camera formula's inputs: home camera, GPU world frame, bounds
    const camera = new Camera(view.camera);
    const controller = new OrbitController(camera, view.world.radius, W / H);
    // the time slider spans every clock's events; null: each layer's own time, as exported
    const clocks = plan.fields.filter((f) => f.formula === "clock" && f.range);
    const clock = clocks.length ? { range: [Math.min(...clocks.map((f) => f.range[0])), Math.max(...clocks.map((f) => f.range[1]))] } : null;
    let time = null;
    // the camera field's value: the orbit state in the GPU's world frame ((p - origin) / scale)
    const w = view.world;
    const toGpu = (p) => mul(sub(p, w.origin), 1 / w.scale);
    const cameraValue = () => ({ eye: toGpu(camera.position), target: toGpu(camera.target), up: camera.up, fov: camera.fov,
      center: toGpu(w.center), radius: w.radius / w.scale, viewport: [W * s, H * s] });
    const valueOf = (f) =>
      f.formula === "camera" ? cameraValue() : f.formula === "clock" && time !== null ? { ...f.value, time } : f.value;
    const render = () => {
      player.writeFields(valueOf);
      player.render();
    };
    let wanted = new URLSearchParams(location.search).get("present") || "auto";
    // headless Chromium configures a WebGPU canvas but cannot present it, and the failure takes
    // the device with it: there the page reads frames back from the start
    if (wanted === "auto" && /HeadlessChrome/.test(navigator.userAgent)) wanted = "offscreen";
    const canvas = document.createElement("canvas");
    Object.assign(canvas, { className: "dm-canvas", width: W, height: H });
    box.prepend(canvas);
    let presenter = null;
    if (wanted !== "offscreen") {
      try {
        presenter = new CanvasPresenter(player, canvas);
        render();
        if (wanted === "auto" && !(await presenter.works())) presenter = null;
      } catch (e) {
        if (wanted === "canvas") throw e;
        presenter = null;
      }
      if (!presenter) {
        // the failed canvas may have lost the device: start again, reading frames back
        const url = new URL(location.href);
        url.searchParams.set("present", "offscreen");
        location.replace(url.href);
        return;
      }
    } else presenter = new OffscreenPresenter(player, canvas);
    api.present = presenter instanceof CanvasPresenter ? "canvas" : "offscreen";
    // frames on demand: input marks the frame dirty; one frame per animation frame while it
    // stays dirty, so an event that arrives while a frame is in flight is drawn after it
    let inflight = null;
    let dirty = false;
    const loop = async () => {
      while (dirty) {
        dirty = false;
        await new Promise((res) => requestAnimationFrame(res));
        const t0 = performance.now();
        render();
        await presenter.present();
        api.frameMs = performance.now() - t0;
        api.frames = (api.frames || 0) + 1;
      }
      inflight = null;
    };
    const draw = () => {
      dirty = true;
      inflight ??= loop();
      return inflight;
    };
    const timeLabel = root.querySelector(".dm-time-label");
    const updateTimeLabel = () => {
      if (!timeLabel) return;
      const steps = plan.steps || [];
      if (steps.length > 1) timeLabel.textContent = `step ${player.step + 1}/${steps.length}: ${steps[player.step].label}`;
      else timeLabel.textContent = time === null ? "all events" : `time ${Number(time).toPrecision(4)}`;
    };
    const pickInfo = { ...page.pick, world: view.world };
    Object.assign(api, {
      player,
      controller,
      stats: page.stats,
      draw,
      pixels: () => player.readOutput(),
      pixelsBase64: async () => bytesToBase64(await player.readOutput()),
      camera: () => ({ position: camera.position, target: camera.target, up: camera.up, fov: camera.fov }),
      cameraRecord: () => Array.from(new Float32Array(player.pack("Camera", FORMULAS.camera(cameraValue())))),
      pick: (x, y) => pick(player, pickInfo, x, y),
      formatPick: (info) => formatPick(info, attributes(player, page.pick)),
      formatNumber,
      setCamera: (c) => {
        Object.assign(camera, c.position && { position: [...c.position] }, c.target && { target: [...c.target] });
        Object.assign(camera, c.up && { up: unit(c.up) }, c.fov && { fov: c.fov });
        return draw();
      },
      setVisible: (i, on) => {
        player.hidden[on ? "delete" : "add"](i);
        const cb = root.querySelector(`.dm-layer[data-index="${i}"]`);
        if (cb) cb.checked = !!on;
        return draw();
      },
      setStep: (k) => {
        player.setStep(k);
        updateTimeLabel();
        return draw();
      },
      setTime: (t) => {
        time = t;
        updateTimeLabel();
        return draw();
      },
    });
    wireControls(root, api, controller, clock);
    updateTimeLabel();
    const t0 = performance.now();
    await draw();
    api.firstFrameMs = performance.now() - t0;
    timings.frame = performance.now();
    status.textContent = `${W}x${H}, ${(page.stats?.decals ?? 0).toLocaleString()} decals, WebGPU (${api.present})`;
    resolveReady();
  } catch (e) {
    console.error(e);
    api.error = String(e && e.message ? e.message : e);
    showFallback(root, e instanceof NoWebGPU ? e.message : `it failed here (${api.error})`);
    rejectReady(e);
  }
}

function wireControls(root, api, controller, clock) {
  const box = root.querySelector(".dm-canvas-box");
  const tip = root.querySelector(".dm-tooltip");
  const [W, H] = api.player.plan.size;
  let drag = null;
  // pixel coordinates of the frame from a pointer event (the canvas may be scaled by CSS)
  const frameXY = (e) => {
    const r = box.querySelector(".dm-canvas").getBoundingClientRect();
    return [((e.clientX - r.left) * W) / r.width, ((e.clientY - r.top) * H) / r.height, r.height];
  };
  box.addEventListener("contextmenu", (e) => e.preventDefault());
  box.addEventListener("pointerdown", (e) => {
    drag = { x: e.clientX, y: e.clientY, sx: e.clientX, sy: e.clientY, button: e.button };
    box.setPointerCapture?.(e.pointerId);
  });
  box.addEventListener("pointermove", (e) => {
    if (!drag) return;
    const h = frameXY(e)[2];
    if (drag.button === 0) controller.orbit(e.clientX - drag.x, e.clientY - drag.y, h);
    else controller.pan(e.clientX - drag.x, e.clientY - drag.y, h);
    Object.assign(drag, { x: e.clientX, y: e.clientY });
    api.draw();
  });
  box.addEventListener("pointerup", async (e) => {
    const d = drag;
    drag = null;
    if (!d || d.button !== 0 || Math.abs(e.clientX - d.sx) + Math.abs(e.clientY - d.sy) >= 3) return;
    const [x, y] = frameXY(e);
    api.lastPick = await api.pick(x, y);
    tip.textContent = api.formatPick(api.lastPick);
    const r = box.getBoundingClientRect();
    Object.assign(tip.style, { left: `${e.clientX - r.left + 12}px`, top: `${e.clientY - r.top + 12}px` });
    tip.hidden = false;
  });
  const wheel = (e) => {
    e.preventDefault();
    controller.zoom(e.deltaY * (e.deltaMode === 1 ? 33 : 1));
    api.draw();
  };
  box.addEventListener("wheel", wheel, { passive: false });
  window.addEventListener("keydown", (e) => {
    if (e.target && e.target.tagName === "INPUT") return;
    if (e.key === "r" || e.key === "R") {
      controller.reset();
      api.draw();
    } else if (e.key === "Escape") tip.hidden = true;
  });
  for (const cb of root.querySelectorAll(".dm-layer")) cb.addEventListener("change", () => api.setVisible(Number(cb.dataset.index), cb.checked));
  const slider = root.querySelector(".dm-time");
  slider?.addEventListener("input", () => {
    const v = Number(slider.value);
    if ((api.player.plan.steps || []).length > 1) api.setStep(v);
    else if (clock?.range) api.setTime(clock.range[0] + ((clock.range[1] - clock.range[0]) * v) / 99);
  });
}

if (document.getElementById("decalmaps-manifest")) boot();
