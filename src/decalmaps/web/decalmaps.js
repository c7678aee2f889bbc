// decalmaps.js - the page side of `decalmaps export`: draws an exported scene with WebGPU.
//
// Nothing here decides how the scene looks. decalmaps.app.export writes a manifest with the
// composed WGSL of every pipeline (the prelude of decalmaps.render.layout plus the package's
// .wgsl files), the binding tables, the bytes of every buffer and texture the Python renderer
// uploads, and the frame as a list of passes in the renderer's order (G-buffer, layers, shade).
// This module replays that list. What must run per frame in the browser is the camera and the
// zoom law of decal radii (the twins of scene/camera.py, scene/interaction.py and
// Renderer._camera_record, in float64 as numpy does them) and the event fade
// (scene/timeline.event_fade).
//
// Presenting: a desktop browser draws through the WebGPU canvas context (a blit.wgsl pass into
// the swapchain). Headless Chromium cannot present a WebGPU canvas, so the page can also read
// the frame back and put it into a 2D canvas ("offscreen"); `?present=offscreen|canvas` picks
// one, and "auto" checks the first canvas frame against the read-back and falls back.
//
// Test hooks on window.decalmaps: ready (a promise resolved after the first frame), pixels()
// (the frame's RGBA bytes at the exported size), setCamera({position, target, up, fov}),
// pick(x, y), setVisible(layer, on), setStep(k), setTime(t), drag(...), wheel(dy).

const DEG = Math.PI / 180;

// ------------------------------------------------------------------ vectors (float64)
const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const addv = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
const mul = (a, k) => [a[0] * k, a[1] * k, a[2] * k];
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const norm = (a) => Math.sqrt(dot(a, a));
const unit = (a) => {
  const n = norm(a);
  if (!(n > 0) || !Number.isFinite(n)) throw new Error(`cannot normalise vector ${a}`);
  return [a[0] / n, a[1] / n, a[2] / n];
};
const clip = (x, lo, hi) => Math.min(Math.max(x, lo), hi);

// ------------------------------------------------------------------ camera (scene/camera.py)
export function lookAt(eye, target, up) {
  const f = unit(sub(target, eye));
  let s = cross(f, up);
  if (norm(s) < 1e-9) s = cross(f, Math.abs(f[0]) < 0.9 ? [1, 0, 0] : [0, 1, 0]);
  s = unit(s);
  const u = cross(s, f);
  const m = [[...s, 0], [...u, 0], [-f[0], -f[1], -f[2], 0], [0, 0, 0, 1]];
  for (let r = 0; r < 3; r++) m[r][3] = -(m[r][0] * eye[0] + m[r][1] * eye[1] + m[r][2] * eye[2]);
  return m;
}

export function perspective(fovY, aspect, near, far) {
  const f = 1 / Math.tan((fovY * DEG) / 2);
  const m = [[0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0]];
  m[0][0] = f / aspect;
  m[1][1] = f;
  m[2][2] = far / (near - far);
  m[2][3] = (near * far) / (near - far);
  m[3][2] = -1;
  return m;
}

function matmul(a, b) {
  const m = [[0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0]];
  for (let i = 0; i < 4; i++) for (let j = 0; j < 4; j++) {
    let s = 0;
    for (let k = 0; k < 4; k++) s += a[i][k] * b[k][j];
    m[i][j] = s;
  }
  return m;
}

export function fitDistance(radius, fov, aspect, margin = 1.05) {
  const half = (fov * DEG) / 2;
  const halfX = Math.atan(Math.tan(half) * aspect);
  return (margin * radius) / Math.sin(Math.min(half, halfX));
}

export class Camera {
  constructor({ position, target, up, fov }) {
    this.position = [...position];
    this.target = [...target];
    this.up = unit(up);
    this.fov = fov;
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
  angles() {
    const [e1, e2, up] = this.basis();
    const d = mul(sub(this.position, this.target), 1 / this.distance);
    return [Math.atan2(dot(d, e2), dot(d, e1)) / DEG, Math.asin(clip(dot(d, up), -1, 1)) / DEG];
  }
  place(azimuth, elevation, distance) {
    const [e1, e2, up] = this.basis();
    const az = azimuth * DEG;
    const el = elevation * DEG;
    const dir = addv(mul(addv(mul(e1, Math.cos(az)), mul(e2, Math.sin(az))), Math.cos(el)), mul(up, Math.sin(el)));
    this.position = addv(this.target, mul(dir, distance));
  }
  orbit(dAz, dEl) {
    const [az, el] = this.angles();
    this.place(az + dAz, clip(el + dEl, -89, 89), this.distance);
  }
  zoom(factor) {
    this.position = addv(this.target, mul(sub(this.position, this.target), 1 / factor));
  }
  nearFar(center, radius) {
    const v = lookAt(this.position, this.target, this.up);
    const viewZ = -(v[2][0] * center[0] + v[2][1] * center[1] + v[2][2] * center[2] + v[2][3]);
    const far = viewZ + radius * 1.01;
    return [Math.max(viewZ - radius * 1.01, far * 1e-4), far];
  }
}

// The OrbitController of scene/interaction.py: a drag across the height turns 180 degrees,
// a pan follows the pointer at the target's depth, a wheel notch (dy = 100) zooms 10%.
export class OrbitController {
  constructor(camera, radius, aspect) {
    this.home = camera.copy();
    this.camera = camera;
    this.radius = radius;
    this.aspect = aspect;
  }
  get fitDistance() {
    return fitDistance(this.radius, this.camera.fov, this.aspect);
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
    const factor = 1.1 ** (-wheelDy / 100);
    const d = this.camera.distance / factor;
    this.camera.zoom(this.camera.distance / clip(d, this.radius * 1e-3, this.fitDistance * 50));
  }
  reset() {
    Object.assign(this.camera, this.home.copy());
  }
}

// ZoomLaw.scale
function zoomScale(law, distance, fit) {
  const ratio = Math.max(distance, 1e-300) / Math.max(fit, 1e-300);
  return clip(ratio ** law.exponent, law.min_scale, law.max_scale);
}

// scene/timeline.event_fade
function eventFade(times, time, window) {
  const out = new Float32Array(times.length);
  for (let i = 0; i < times.length; i++) {
    const age = time - times[i];
    out[i] = time === null ? 1 : age >= 0 && age <= window ? 1 - age / window : 0;
  }
  return out;
}

// ------------------------------------------------------------------ data
function decodeBase64(text) {
  const clean = text.replace(/\s+/g, "");
  if (Uint8Array.fromBase64) return Uint8Array.fromBase64(clean);
  const bin = atob(clean);
  const out = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
  return out;
}

function bytesToBase64(bytes) {
  if (bytes.toBase64) return bytes.toBase64();
  let s = "";
  for (let i = 0; i < bytes.length; i += 0x8000) s += String.fromCharCode.apply(null, bytes.subarray(i, i + 0x8000));
  return btoa(s);
}

// the data are gzip-compressed at export
async function inflate(bytes) {
  const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream("gzip"));
  return new Uint8Array(await new Response(stream).arrayBuffer());
}

async function loadBlob(manifest) {
  if (manifest.data.inline) return inflate(decodeBase64(document.getElementById("decalmaps-data").textContent));
  const resp = await fetch(manifest.data.url);
  if (!resp.ok) throw new Error(`cannot load ${manifest.data.url} (HTTP ${resp.status}); serve this folder over http`);
  return inflate(new Uint8Array(await resp.arrayBuffer()));
}

const TYPED = { f4: Float32Array, u4: Uint32Array, i4: Int32Array, u1: Uint8Array, f8: Float64Array };

// ------------------------------------------------------------------ the renderer
class ScenePage {
  constructor(manifest, blob) {
    this.m = manifest;
    this.blob = blob;
    this.W = manifest.width;
    this.H = manifest.height;
    this.camera = new Camera(manifest.camera);
    this.controller = new OrbitController(this.camera, manifest.surface.radius, this.W / this.H);
    this.visible = manifest.layers.map((l) => l.visible);
    this.step = 0;
    this.time = null; // null: each layer's own clock, as exported
    this.buffers = new Map();
    this.textures = new Map();
    this.groups = new Map();
  }

  array(ref) {
    const T = TYPED[ref.dtype || "u1"];
    const bytes = this.blob.slice(ref.offset, ref.offset + ref.size);
    return new T(bytes.buffer, 0, ref.size / T.BYTES_PER_ELEMENT);
  }

  async init() {
    if (!navigator.gpu) throw new NoWebGPU("this browser has no WebGPU (navigator.gpu is missing)");
    const adapter = await navigator.gpu.requestAdapter({ powerPreference: "high-performance" });
    if (!adapter) throw new NoWebGPU("no WebGPU adapter is available");
    const need = this.m.limits;
    const limits = {};
    for (const [name, value] of Object.entries(need)) {
      if (adapter.limits[name] < value)
        throw new NoWebGPU(`this GPU allows ${name} = ${adapter.limits[name]}; the scene needs ${value}`);
      limits[name] = Math.max(value, 0);
    }
    this.device = await adapter.requestDevice({ requiredLimits: limits });
    this.device.lost.then((info) => this.onError?.(new Error(`the WebGPU device was lost: ${info.message}`)));
    this.device.addEventListener?.("uncapturederror", (e) => this.onError?.(new Error(e.error.message)));
    const U = GPUTextureUsage;
    this.targets = {};
    for (const name of this.m.target_names) {
      const usage = U.RENDER_ATTACHMENT | U.TEXTURE_BINDING | U.COPY_SRC;
      this.targets[name] = this.device.createTexture({ size: [this.W, this.H, 1], format: this.m.formats[name], usage });
    }
    this.views = Object.fromEntries(Object.entries(this.targets).map(([k, t]) => [k, t.createView()]));
    this.cameraBuffer = this.device.createBuffer({ size: 224, usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST });
    this.sampler = this.device.createSampler({
      magFilter: "linear",
      minFilter: "linear",
      mipmapFilter: "linear",
      addressModeU: "clamp-to-edge",
      addressModeV: "clamp-to-edge",
    });
    this.device.pushErrorScope("validation");
    this.pipelines = {};
    // "blit" draws into the canvas's own format: the canvas presenter builds it
    const offscreen = Object.entries(this.m.pipelines).filter(([name]) => name !== "blit");
    await Promise.all(offscreen.map(([name, p]) => this.buildPipeline(name, p)));
    const err = await this.device.popErrorScope();
    if (err) throw new Error(`a pipeline failed to build: ${err.message}`);
  }

  async buildPipeline(name, p, format) {
    const d = this.device;
    const module = d.createShaderModule({ label: name, code: p.code });
    const info = await module.getCompilationInfo();
    const errors = info.messages.filter((x) => x.type === "error");
    if (errors.length)
      throw new Error(`WGSL of ${name}: ` + errors.map((e) => `line ${e.lineNum}: ${e.message}`).join("; "));
    const bgl = d.createBindGroupLayout({ entries: p.layout });
    const targets = p.targets.map((t) => {
      const target = { format: format || this.m.formats[t] };
      if (p.blend) target.blend = p.blend; // gpu.PREMULTIPLIED_OVER
      return target;
    });
    let depthStencil;
    if (p.depth === "write") depthStencil = { format: "depth32float", depthWriteEnabled: true, depthCompare: "less" };
    else if (p.depth === "test")
      depthStencil = { format: "depth32float", depthWriteEnabled: false, depthCompare: "less-equal" };
    const pipeline = await d.createRenderPipelineAsync({
      label: name,
      layout: d.createPipelineLayout({ bindGroupLayouts: [bgl] }),
      vertex: { module, entryPoint: "vs_main", buffers: [] },
      primitive: { topology: "triangle-list", cullMode: "none" },
      depthStencil,
      multisample: { count: 1 },
      fragment: { module, entryPoint: "fs_main", targets },
    });
    if (!format) this.pipelines[name] = { pipeline, bgl, names: p.bindings };
    return { pipeline, bgl, names: p.bindings };
  }

  buffer(ref, usage, own) {
    // buffers written per frame (own) are never shared with another binding
    const key = own || `${ref.offset}:${ref.size}:${usage}`;
    let b = this.buffers.get(key);
    if (!b) {
      const size = Math.max(16, Math.ceil(ref.size / 4) * 4);
      b = this.device.createBuffer({ size, usage: usage | GPUBufferUsage.COPY_DST, mappedAtCreation: true });
      new Uint8Array(b.getMappedRange()).set(this.blob.subarray(ref.offset, ref.offset + ref.size));
      b.unmap();
      this.buffers.set(key, b);
    }
    return b;
  }

  texture(index) {
    let view = this.textures.get(index);
    if (!view) {
      const t = this.m.textures[index];
      const tex = this.device.createTexture({
        size: [t.size, t.size, t.layers],
        format: "rgba8unorm",
        mipLevelCount: t.levels.length,
        usage: GPUTextureUsage.TEXTURE_BINDING | GPUTextureUsage.COPY_DST,
      });
      t.levels.forEach((ref, level) => {
        const s = Math.max(1, t.size >> level);
        this.device.queue.writeTexture(
          { texture: tex, mipLevel: level },
          this.blob.subarray(ref.offset, ref.offset + ref.size),
          { bytesPerRow: s * 4, rowsPerImage: s },
          [s, s, t.layers],
        );
      });
      view = tex.createView({ dimension: "2d-array" });
      this.textures.set(index, view);
    }
    return view;
  }

  resource(spec, kind) {
    if (spec.camera) return { buffer: this.cameraBuffer };
    if (spec.target) return this.views[spec.target];
    if (spec.sampler) return this.sampler;
    if (spec.texture !== undefined) return this.texture(spec.texture);
    const usage = kind === "uniform" ? GPUBufferUsage.UNIFORM : GPUBufferUsage.STORAGE;
    return { buffer: this.buffer(spec.buffer, usage, spec.own) };
  }

  bindGroup(pass, pipelineName) {
    const name = pipelineName || pass.pipeline;
    const key = `${pass.id}:${name}`;
    let g = this.groups.get(key);
    if (!g) {
      const p = this.pipelines[name];
      const kinds = this.m.pipelines[name].kinds;
      g = this.device.createBindGroup({
        layout: p.bgl,
        entries: p.names.map((n, i) => ({ binding: i, resource: this.resource(pass.bindings[n], kinds[i]) })),
      });
      this.groups.set(key, g);
    }
    return g;
  }

  // Renderer._camera_record: the camera in the GPU's world frame (surface - origin) / scale
  cameraRecord() {
    const s = this.m.surface;
    const cam = this.camera;
    const toGpu = (p) => mul(sub(p, s.origin), 1 / s.scale);
    const eye = toGpu(cam.position);
    const view = lookAt(eye, toGpu(cam.target), cam.up);
    const [near, far] = cam.nearFar(s.center, s.radius).map((d) => d / s.scale);
    const proj = perspective(cam.fov, this.W / this.H, near, far);
    const out = new Float32Array(56);
    const put = (m, at) => {
      for (let r = 0; r < 4; r++) for (let c = 0; c < 4; c++) out[at + c * 4 + r] = m[r][c]; // column-major
    };
    put(matmul(proj, view), 0);
    put(view, 16);
    put(proj, 32);
    out.set([eye[0], eye[1], eye[2], 0], 48);
    out.set([this.W, this.H, near, far], 52);
    return out;
  }

  // per-frame state of one pass: the zoom law's factor, the event fade
  updatePass(pass) {
    const d = this.device;
    if (pass.zoom) {
      const fit = fitDistance(this.m.surface.radius, this.camera.fov, this.W / this.H);
      const scale = zoomScale(pass.zoom.law, this.camera.distance, fit);
      const value = pass.zoom.invert ? 1 / scale : scale;
      pass.radiusScale = scale;
      if (pass.zoom.last !== value) {
        pass.zoom.last = value;
        const spec = pass.bindings[pass.zoom.binding];
        d.queue.writeBuffer(this.buffer(spec.buffer, GPUBufferUsage.UNIFORM, spec.own), pass.zoom.index * 4, new Float32Array([value]));
      }
    }
    if (pass.fade) {
      const f = pass.fade;
      const time = this.time === null ? f.time : this.time;
      if (f.last !== time) {
        f.last = time;
        f.base ??= this.array(pass.bindings[f.binding].buffer);
        f.times64 ??= this.array(f.times);
        const fade = eventFade(f.times64, time, f.window);
        const rec = f.base.slice();
        for (let k = 0; k < fade.length; k++) rec[k * f.stride + f.column] *= fade[k];
        const spec = pass.bindings[f.binding];
        d.queue.writeBuffer(this.buffer(spec.buffer, GPUBufferUsage.STORAGE, spec.own), 0, rec);
      }
    }
  }

  encodePass(enc, pass, pipelineName) {
    const clear = pass.clear;
    const rp = enc.beginRenderPass({
      colorAttachments: pass.targets.map((t) => ({
        view: this.views[t],
        loadOp: clear ? "clear" : "load",
        clearValue: [0, 0, 0, 0],
        storeOp: "store",
      })),
      depthStencilAttachment:
        pass.depth === "write"
          ? { view: this.views.depth, depthClearValue: 1, depthLoadOp: "clear", depthStoreOp: "store" }
          : pass.depth === "test"
            ? { view: this.views.depth, depthReadOnly: true }
            : undefined,
    });
    rp.setPipeline(this.pipelines[pipelineName || pass.pipeline].pipeline);
    rp.setBindGroup(0, this.bindGroup(pass, pipelineName));
    rp.draw(pass.vertices, pass.instances);
    rp.end();
  }

  get stepData() {
    return this.m.steps[this.step];
  }

  render() {
    const d = this.device;
    const st = this.stepData;
    d.queue.writeBuffer(this.cameraBuffer, 0, this.cameraRecord());
    const enc = d.createCommandEncoder();
    this.encodePass(enc, st.gbuffer);
    st.layers.forEach((layer, i) => {
      if (!this.visible[i]) return;
      for (const pass of layer.passes) {
        this.updatePass(pass);
        this.encodePass(enc, pass);
      }
    });
    this.encodePass(enc, st.shade);
    this.encodePass(enc, st.edge);  // edge anti-aliasing: lit -> output, as the renderer does
    d.queue.submit([enc.finish()]);
  }

  // the output texture as tight RGBA rows (copies pad rows to 256 bytes)
  async readOutput() {
    const row = Math.ceil((this.W * 4) / 256) * 256;
    const buf = this.device.createBuffer({ size: row * this.H, usage: GPUBufferUsage.COPY_DST | GPUBufferUsage.MAP_READ });
    const enc = this.device.createCommandEncoder();
    enc.copyTextureToBuffer({ texture: this.targets.output }, { buffer: buf, bytesPerRow: row }, [this.W, this.H, 1]);
    this.device.queue.submit([enc.finish()]);
    await buf.mapAsync(GPUMapMode.READ);
    const src = new Uint8Array(buf.getMappedRange());
    const out = new Uint8Array(this.W * this.H * 4);
    for (let y = 0; y < this.H; y++) out.set(src.subarray(y * row, y * row + this.W * 4), y * this.W * 4);
    buf.unmap();
    buf.destroy();
    return out;
  }

  // render/picking.py: the surface point and its attributes from two G-buffer texels, and per
  // visible decal layer (top first) the decal the decal_pick pass leaves at the pixel
  async pick(x, y) {
    const xi = Math.floor(x);
    const yi = Math.floor(y);
    if (!(xi >= 0 && xi < this.W && yi >= 0 && yi < this.H)) throw new Error(`pixel (${x}, ${y}) outside the image`);
    const st = this.stepData;
    const layers = st.layers.map((l, i) => [l, i]).filter(([l, i]) => this.visible[i] && l.pick);
    const n = 2 + layers.length;
    const buf = this.device.createBuffer({ size: 256 * n, usage: GPUBufferUsage.COPY_DST | GPUBufferUsage.MAP_READ });
    const enc = this.device.createCommandEncoder();
    const texel = (texture, slot) =>
      enc.copyTextureToBuffer({ texture, origin: { x: xi, y: yi } }, { buffer: buf, offset: 256 * slot, bytesPerRow: 256 }, [1, 1, 1]);
    texel(this.targets.face, 0);
    texel(this.targets.position, 1);
    layers.forEach(([layer], j) => {
      const pass = layer.passes[layer.pick.pass];
      const rp = enc.beginRenderPass({
        colorAttachments: [{ view: this.views.pick, loadOp: "clear", clearValue: [0, 0, 0, 0], storeOp: "store" }],
        depthStencilAttachment: { view: this.views.depth, depthReadOnly: true },
      });
      rp.setPipeline(this.pipelines.decal_pick.pipeline);
      rp.setBindGroup(0, this.bindGroup(pass, "decal_pick"));
      rp.setScissorRect(xi, yi, 1, 1);
      rp.draw(6, pass.instances);
      rp.end();
      texel(this.targets.pick, 2 + j);
    });
    this.device.queue.submit([enc.finish()]);
    await buf.mapAsync(GPUMapMode.READ);
    const raw = buf.getMappedRange().slice(0);
    buf.unmap();
    buf.destroy();
    const u32 = (slot) => new Uint32Array(raw, 256 * slot, 4);
    const f32 = (slot) => new Float32Array(raw, 256 * slot, 4);
    const face = u32(0);
    if (face[0] === 0) return null;
    const s = this.m.surface;
    const tri = face[0] - 1;
    const fb = f32(0);
    const bary = [1 - (fb[1] + fb[2]), fb[1], fb[2]];
    const pos = f32(1);
    const point = [0, 1, 2].map((k) => pos[k] * s.scale + s.origin[k]);
    this.faces ??= this.array(s.faces);
    this.faceOrigin ??= this.array(s.face_origin);
    const corners = [0, 1, 2].map((k) => this.faces[3 * tri + k]);
    const values = {};
    for (const att of st.attributes) values[att.name] = this.interpolate(att, tri, corners, bary);
    const decals = [];
    for (let j = layers.length - 1; j >= 0; j--) {
      const [layer, li] = layers[j];
      const hit = u32(2 + j);
      if (hit[0] === 0) continue;
      const pk = layer.pick;
      pk.index64 ??= pk.index ? this.array(pk.index) : null;
      const id = hit[0] - 1;
      const k = pk.index64 ? pk.index64[id] : id;
      const hf = f32(2 + j);
      const data = {};
      for (const [name, ref] of Object.entries(pk.data)) {
        const a = (pk.cache ??= {})[name] ??= this.array(ref);
        data[name] = ref.dims > 1 ? Array.from(a.subarray(k * ref.dims, (k + 1) * ref.dims)) : a[k];
      }
      pk.images ??= this.array(pk.image);
      pk.centers ??= this.array(pk.center);
      decals.push({
        layer: layer.index,
        decal: k,
        image: pk.images[k],
        center: Array.from(pk.centers.subarray(3 * k, 3 * k + 3)),
        uv: [hf[1], hf[2]],
        data,
      });
    }
    // core/coords.DataCoords: the point in the data's own coordinates (a grid's East, North, depth)
    const c = s.coords;
    const coords = {
      values: [0, 1, 2].map((r) => c.matrix[r][0] * point[0] + c.matrix[r][1] * point[1] + c.matrix[r][2] * point[2] + c.matrix[r][3]),
      axes: c.axes,
      units: c.units,
    };
    return { pixel: [xi, yi], point, coords, triangle: tri, face: this.faceOrigin[tri], bary, values, decals };
  }

  // decals/decalset.interpolate
  interpolate(att, tri, corners, bary) {
    att.cache ??= this.array(att.values);
    const v = att.cache;
    const dims = att.dims;
    const at = (i) => (dims > 1 ? Array.from(v.subarray(i * dims, (i + 1) * dims)) : v[i]);
    if (att.association === "cell") return at(this.faceOrigin[tri]);
    if (att.kind === "categorical") {
      const best = bary[0] >= bary[1] && bary[0] >= bary[2] ? 0 : bary[1] >= bary[2] ? 1 : 2;
      return at(corners[best]);
    }
    if (dims > 1) {
      const out = new Array(dims).fill(0);
      for (let c = 0; c < 3; c++) for (let q = 0; q < dims; q++) out[q] += bary[c] * v[corners[c] * dims + q];
      return out;
    }
    return bary[0] * v[corners[0]] + bary[1] * v[corners[1]] + bary[2] * v[corners[2]];
  }
}

class NoWebGPU extends Error {}

// ------------------------------------------------------------------ presenting
class CanvasPresenter {
  constructor(page, canvas) {
    this.page = page;
    this.canvas = canvas;
  }
  async init() {
    const page = this.page;
    this.context = this.canvas.getContext("webgpu");
    if (!this.context) throw new Error("no WebGPU canvas context");
    this.format = navigator.gpu.getPreferredCanvasFormat();
    this.context.configure({ device: page.device, format: this.format, alphaMode: "opaque" });
    const p = await page.buildPipeline("blit", page.m.pipelines.blit, this.format);
    const d = page.device;
    const overlay = d.createTexture({ size: [1, 1, 1], format: "rgba8unorm", usage: GPUTextureUsage.TEXTURE_BINDING });
    const flags = d.createBuffer({ size: 16, usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST });
    d.queue.writeBuffer(flags, 0, new Uint32Array([this.format.endsWith("srgb") ? 1 : 0, 0, 0, 0]));
    this.pipeline = p.pipeline;
    this.group = d.createBindGroup({
      layout: p.bgl,
      entries: [
        { binding: 0, resource: page.views.output },
        { binding: 1, resource: overlay.createView() },
        { binding: 2, resource: { buffer: flags } },
      ],
    });
  }
  async present() {
    const d = this.page.device;
    const enc = d.createCommandEncoder();
    const rp = enc.beginRenderPass({
      colorAttachments: [{ view: this.context.getCurrentTexture().createView(), loadOp: "clear", clearValue: [0, 0, 0, 1], storeOp: "store" }],
    });
    rp.setPipeline(this.pipeline);
    rp.setBindGroup(0, this.group);
    rp.draw(3, 1);
    rp.end();
    d.queue.submit([enc.finish()]);
    await d.queue.onSubmittedWorkDone();
  }
  // does the canvas show the frame? (headless Chromium configures the context but never presents)
  async works() {
    const probe = document.createElement("canvas");
    probe.width = this.page.W;
    probe.height = this.page.H;
    const ctx = probe.getContext("2d", { willReadFrequently: true });
    await new Promise((r) => requestAnimationFrame(r));
    await this.present();
    ctx.drawImage(this.canvas, 0, 0);
    const shown = ctx.getImageData(0, 0, probe.width, probe.height).data;
    const frame = await this.page.readOutput();
    let bad = 0;
    const stepPx = Math.max(1, Math.floor(shown.length / 4 / 997));
    for (let i = 0; i < shown.length / 4; i += stepPx)
      for (let c = 0; c < 3; c++) if (Math.abs(shown[4 * i + c] - frame[4 * i + c]) > 3) bad++;
    return bad === 0;
  }
}

class OffscreenPresenter {
  constructor(page, canvas) {
    this.page = page;
    this.canvas = canvas;
  }
  async init() {
    this.ctx = this.canvas.getContext("2d");
    if (!this.ctx) throw new Error("no 2D canvas context");
  }
  async present() {
    const px = await this.page.readOutput();
    this.ctx.putImageData(new ImageData(new Uint8ClampedArray(px.buffer), this.page.W, this.page.H), 0, 0);
  }
}

// ------------------------------------------------------------------ the page
function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === "class") e.className = v;
    else if (k.startsWith("on")) e.addEventListener(k.slice(2), v);
    else e.setAttribute(k, v);
  }
  for (const c of children) e.append(c);
  return e;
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
  const unit = UNIT_ABBREV[c.units] ?? c.units;
  const where = c.axes.map((axis, k) => `${axis} ${formatNumber(c.values[k])}${unit ? " " + unit : ""}`).join(", ");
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

function showFallback(root, reason) {
  const box = root.querySelector(".dm-message");
  box.textContent = `The interactive view needs WebGPU: ${reason}. Shown instead: the image rendered at export.`;
  box.hidden = false;
  const img = root.querySelector(".dm-static");
  if (img) img.hidden = false;
  root.querySelector(".dm-canvas-box").hidden = true;
}

export async function boot(root = document) {
  const api = {};
  window.decalmaps = api;
  let resolveReady;
  let rejectReady;
  api.ready = new Promise((res, rej) => ((resolveReady = res), (rejectReady = rej)));
  api.ready.catch(() => {});
  window.addEventListener("unhandledrejection", (e) => {
    api.error ??= String(e.reason && e.reason.message ? e.reason.message : e.reason);
    const status = root.querySelector(".dm-status");
    if (status) status.textContent = `error: ${api.error}`;
  });
  const manifest = JSON.parse(root.getElementById("decalmaps-manifest").textContent);
  const box = root.querySelector(".dm-canvas-box");
  const status = root.querySelector(".dm-status");
  try {
    const timings = (api.timings = { start: performance.now() });
    const blob = await loadBlob(manifest);
    timings.data = performance.now();
    const page = new ScenePage(manifest, blob);
    page.onError = (e) => (status.textContent = `error: ${e.message}`);
    await page.init();
    timings.init = performance.now();
    let wanted = new URLSearchParams(location.search).get("present") || "auto";
    // headless Chromium configures a WebGPU canvas but cannot present it, and the failure takes
    // the device with it: there the page reads frames back from the start
    if (wanted === "auto" && /HeadlessChrome/.test(navigator.userAgent)) wanted = "offscreen";
    const makeCanvas = () => {
      const c = el("canvas", { class: "dm-canvas", width: manifest.width, height: manifest.height });
      box.querySelector(".dm-canvas")?.remove();
      box.prepend(c);
      return c;
    };
    let presenter;
    if (wanted !== "offscreen") {
      try {
        presenter = new CanvasPresenter(page, makeCanvas());
        await presenter.init();
        page.render();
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
    }
    if (!presenter) {
      presenter = new OffscreenPresenter(page, makeCanvas());
      await presenter.init();
    }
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
        page.render();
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
    api.page = page;
    api.stats = manifest.stats;
    api.draw = draw;
    api.pixels = () => page.readOutput();
    api.pixelsBase64 = async () => bytesToBase64(await page.readOutput());
    api.setCamera = (c) => {
      const cam = page.camera;
      if (c.position) cam.position = [...c.position];
      if (c.target) cam.target = [...c.target];
      if (c.up) cam.up = unit(c.up);
      if (c.fov) cam.fov = c.fov;
      return draw();
    };
    api.camera = () => ({ position: page.camera.position, target: page.camera.target, up: page.camera.up, fov: page.camera.fov });
    api.cameraRecord = () => Array.from(page.cameraRecord());
    api.pick = (x, y) => page.pick(x, y);
    api.formatPick = (info, attributes = page.stepData.attributes) => formatPick(info, attributes);
    api.formatNumber = formatNumber;
    api.setVisible = (i, on) => {
      page.visible[i] = !!on;
      const cb = root.querySelector(`.dm-layer[data-index="${i}"]`);
      if (cb) cb.checked = !!on;
      return draw();
    };
    api.setStep = (k) => {
      page.step = Math.max(0, Math.min(manifest.steps.length - 1, k | 0));
      updateTimeLabel();
      return draw();
    };
    api.setTime = (t) => {
      page.time = t;
      updateTimeLabel();
      return draw();
    };
    wireControls(root, page, draw, api);
    const updateTimeLabel = () => {
      const label = root.querySelector(".dm-time-label");
      if (!label) return;
      if (manifest.steps.length > 1) label.textContent = `step ${page.step + 1}/${manifest.steps.length}: ${page.stepData.label}`;
      else label.textContent = page.time === null ? "all events" : `time ${Number(page.time).toPrecision(4)}`;
    };
    updateTimeLabel();
    const t0 = performance.now();
    await draw();
    api.firstFrameMs = performance.now() - t0;
    timings.frame = performance.now();
    status.textContent = `${manifest.width}x${manifest.height}, ${manifest.stats.decals.toLocaleString()} decals, WebGPU (${api.present})`;
    resolveReady();
  } catch (e) {
    console.error(e);
    api.error = String(e && e.message ? e.message : e);
    if (e instanceof NoWebGPU) showFallback(root, e.message);
    else showFallback(root, `it failed here (${api.error})`);
    rejectReady(e);
  }
}

function wireControls(root, page, draw, api) {
  const canvasBox = root.querySelector(".dm-canvas-box");
  const tip = root.querySelector(".dm-tooltip");
  let drag = null;
  // pixel coordinates of the frame from a pointer event (the canvas may be scaled by CSS)
  const frameXY = (e) => {
    const c = canvasBox.querySelector(".dm-canvas");
    const r = c.getBoundingClientRect();
    return [((e.clientX - r.left) * page.W) / r.width, ((e.clientY - r.top) * page.H) / r.height, r.height];
  };
  canvasBox.addEventListener("contextmenu", (e) => e.preventDefault());
  canvasBox.addEventListener("pointerdown", (e) => {
    drag = { x: e.clientX, y: e.clientY, sx: e.clientX, sy: e.clientY, button: e.button };
    canvasBox.setPointerCapture?.(e.pointerId);
  });
  canvasBox.addEventListener("pointermove", (e) => {
    if (!drag) return;
    const [, , h] = frameXY(e);
    const dx = e.clientX - drag.x;
    const dy = e.clientY - drag.y;
    if (drag.button === 0) page.controller.orbit(dx, dy, h);
    else page.controller.pan(dx, dy, h);
    drag.x = e.clientX;
    drag.y = e.clientY;
    draw();
  });
  canvasBox.addEventListener("pointerup", async (e) => {
    if (!drag) return;
    const d = drag;
    drag = null;
    if (d.button === 0 && Math.abs(e.clientX - d.sx) + Math.abs(e.clientY - d.sy) < 3) {
      const [x, y] = frameXY(e);
      const info = await page.pick(x, y);
      api.lastPick = info;
      tip.textContent = formatPick(info, page.stepData.attributes);
      const r = canvasBox.getBoundingClientRect();
      tip.style.left = `${e.clientX - r.left + 12}px`;
      tip.style.top = `${e.clientY - r.top + 12}px`;
      tip.hidden = false;
    }
  });
  canvasBox.addEventListener(
    "wheel",
    (e) => {
      e.preventDefault();
      page.controller.zoom(e.deltaY * (e.deltaMode === 1 ? 33 : 1));
      draw();
    },
    { passive: false },
  );
  window.addEventListener("keydown", (e) => {
    if (e.target && e.target.tagName === "INPUT") return;
    if (e.key === "r" || e.key === "R") {
      page.controller.reset();
      draw();
    } else if (e.key === "Escape") tip.hidden = true;
  });
  for (const cb of root.querySelectorAll(".dm-layer")) {
    cb.addEventListener("change", () => {
      page.visible[Number(cb.dataset.index)] = cb.checked;
      draw();
    });
  }
  const slider = root.querySelector(".dm-time");
  if (slider) {
    slider.addEventListener("input", () => {
      const v = Number(slider.value);
      if (page.m.steps.length > 1) api.setStep(v);
      else {
        const [lo, hi] = page.m.events;
        api.setTime(lo + ((hi - lo) * v) / 99);
      }
    });
  }
}

if (document.getElementById("decalmaps-manifest")) boot();
