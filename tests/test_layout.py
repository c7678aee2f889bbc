"""GPU layouts declared once (render/layout.py): the generated numpy records agree with WGSL's
layout rules, checked by the spec's own table and by a compute shader that reads every field
back; and the per-frame formulas the shaders compute (wgsl/frame.wgsl) agree with their numpy
references on fresh random inputs."""

import numpy as np
import pytest

from decalmaps.render import layout, shaders
from decalmaps.scene.interaction import ZoomLaw
from decalmaps.scene.timeline import event_fade


def _offsets(s):
    return [s.dtype.fields[f][1] for f, _ in s.fields]


def test_layout_follows_the_wgsl_spec_table():
    # the two structs of the WGSL spec's memory-layout example (section "Alignment and Size"),
    # without its array member
    a = layout._layout("A", (("u", "f32"), ("v", "f32"), ("w", "vec2<f32>"), ("x", "f32")), False, {})
    assert (_offsets(a), a.align, a.size, a.dtype.itemsize) == ([0, 4, 8, 16], 8, 24, 24)
    fields = (("a", "vec2<f32>"), ("b", "vec3<f32>"), ("c", "f32"), ("d", "f32"), ("e", "A"))
    fields += (("f", "vec3<f32>"), ("h", "i32"))
    b = layout._layout("B", fields, False, {"A": a})
    assert (_offsets(b), b.align, b.size) == ([0, 16, 28, 32, 40, 64, 76], 16, 80)
    # a uniform struct: the record rounds up to 16 bytes, a nested struct starts at a 16 and
    # spans whole 16s (written as @align / @size, so WGSL lays it out the same)
    u = layout._layout("U", (("x", "f32"), ("e", "A"), ("y", "u32")), True, {"A": a})
    assert (_offsets(u), u.size, u.dtype.itemsize) == ([0, 16, 48], 64, 64)
    assert "@align(16) @size(32) e: A" in layout._wgsl_struct(u)
    with pytest.raises(AssertionError, match="Q.z"):
        layout._layout("Q", (("z", "vec5<f32>"),), True, {})
    with pytest.raises(AssertionError, match="S.e"):  # Events' record is padded for uniforms
        layout._layout("S", (("e", "Events"), ("t", "f32")), False, layout.LAYOUTS)


def _flat_components(s, prefix):
    """WGSL expressions of every scalar of struct ``s`` (field order, matrices column by
    column), each as a u32 bit pattern, and the numpy paths that hold the same scalars."""
    out = []
    for f, t in s.fields:
        if t in layout.LAYOUTS:
            out += [(w, (f, *path)) for w, path in _flat_components(layout.LAYOUTS[t], f"{prefix}.{f}")]
            continue
        base, shape, _, _ = layout._TYPES[t]
        cast = "" if base == "<u4" else "bitcast<u32>"
        if shape == ():
            out.append((f"{cast}({prefix}.{f})", (f,)))
        elif len(shape) == 1:
            out += [(f"{cast}({prefix}.{f}[{i}])", (f, i)) for i in range(shape[0])]
        else:
            out += [(f"{cast}({prefix}.{f}[{i}][{j}])", (f, i, j)) for i in range(4) for j in range(4)]
    return out


def _random_record(s, shape, rng):
    rec = np.zeros(shape, s.dtype)
    for f, t in s.fields:
        if t in layout.LAYOUTS:
            rec[f] = _random_record(layout.LAYOUTS[t], shape, rng)
        elif np.dtype(layout._TYPES[t][0]).kind == "f":
            rec[f] = rng.normal(0, 100, rec[f].shape)
        else:
            rec[f] = rng.integers(0, 2**31, rec[f].shape, dtype=np.int64)
    return rec


def _run(device, code, inputs, n_out):
    """Dispatch ``main`` of ``code`` once with ``inputs`` (buffers at bindings 0.., the output
    array<u32> after them) and read the output back."""
    import wgpu

    out = device.create_buffer(size=4 * n_out, usage=wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_SRC)
    pipe = device.create_compute_pipeline(
        layout="auto", compute={"module": device.create_shader_module(code=code), "entry_point": "main"}
    )
    entries = [{"binding": i, "resource": {"buffer": b}} for i, b in enumerate([*inputs, out])]
    group = device.create_bind_group(layout=pipe.get_bind_group_layout(0), entries=entries)
    enc = device.create_command_encoder()
    cp = enc.begin_compute_pass()
    cp.set_pipeline(pipe)
    cp.set_bind_group(0, group)
    cp.dispatch_workgroups(1)
    cp.end()
    device.queue.submit([enc.finish()])
    data = np.frombuffer(device.queue.read_buffer(out), np.uint32)
    for b in (*inputs, out):
        b.destroy()
    return data


@pytest.mark.parametrize("name", sorted(n for n in layout.LAYOUTS if n not in ("ZoomLaw", "Events")))
def test_every_field_reads_back_where_numpy_wrote_it(ctx, seed, name):
    """Random bits in every field of two records (uniform structs: one, bound as a uniform);
    the shader copies each field's scalars out by name and they must be numpy's, bit for bit
    (a wrong offset, stride or padding reads a neighbour's bits)."""
    from decalmaps.render import gpu

    s, rng = layout.LAYOUTS[name], np.random.default_rng(seed)
    n = None if s.uniform else 2
    rec = _random_record(s, () if n is None else (n,), rng)
    comps = _flat_components(s, "src" if n is None else "src[k]")
    space = f"var<uniform> src: {name}" if n is None else f"var<storage, read> src: array<{name}, 2>"
    body = "".join(f"        dst[k * {len(comps)}u + {i}u] = {w};\n" for i, (w, _) in enumerate(comps))
    code = (
        layout.wgsl_structs([name])
        + f"@group(0) @binding(0) {space};\n"
        + "@group(0) @binding(1) var<storage, read_write> dst: array<u32>;\n"
        + f"@compute @workgroup_size(1) fn main() {{\n    for (var k = 0u; k < {n or 1}u; k = k + 1u) {{\n"
        + body
        + "    }\n}\n"
    )
    buf = (gpu.uniform if n is None else gpu.storage)(ctx.device, rec)
    got = _run(ctx.device, code, [buf], len(comps) * (n or 1)).reshape(n or 1, len(comps))
    for k in range(n or 1):
        r = rec if n is None else rec[k]
        for i, (_, path) in enumerate(comps):
            v = r
            for p in path:
                v = v[p]
            assert np.asarray(v).view(np.uint32) == got[k, i], (name, k, path)


def _formula_shader(n):
    return (
        layout.wgsl_structs(["ZoomLaw", "Events", "Camera"])
        + "struct Case { law: ZoomLaw, events: Events, t: f32, eye: vec3<f32>, focus: vec3<f32>, };\n"
        + f"@group(0) @binding(0) var<storage, read> cases: array<Case, {n}>;\n"
        + "@group(0) @binding(1) var<storage, read_write> dst: array<f32>;\n"
        + "var<private> u_camera: Camera;  // zoom_factor's camera; the cases carry their own\n"
        + shaders.load_wgsl("frame.wgsl")
        + f"@compute @workgroup_size(1) fn main() {{\n    for (var k = 0u; k < {n}u; k = k + 1u) {{\n"
        + "        let c = cases[k];\n"
        + "        dst[2u * k] = zoom_law(c.law, c.eye, c.focus);\n"
        + "        dst[2u * k + 1u] = event_fade(c.events, c.t);\n"
        + "    }\n}\n"
    )


def test_zoom_law_and_event_fade_on_the_gpu_agree_with_numpy(ctx, seed):
    """Many laws, camera distances and clocks: the shaders' zoom factor and fade against
    ZoomLaw.scale and event_fade (float64) on fresh random inputs."""
    from decalmaps.render import gpu

    rng, n = np.random.default_rng(seed), 512
    case = np.dtype(
        {
            "names": ["law", "events", "t", "eye", "focus"],
            "formats": [layout.STRUCTS["ZoomLaw"], ("<f4", 3), "<f4", ("<f4", 3), ("<f4", 3)],
            "offsets": [0, 16, 28, 32, 48],
            "itemsize": 64,
        }
    )
    cases = np.zeros(n, case)
    laws = [
        ZoomLaw(float(e), float(lo), float(hi))
        for e, lo, hi in zip(
            np.where(rng.random(n) < 0.1, 0.0, rng.uniform(0, 2, n)), rng.uniform(0.01, 1, n), rng.uniform(1, 8, n)
        )
    ]
    fit = rng.uniform(0.5, 5, n)
    direction = rng.normal(size=(n, 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    dist = fit * np.exp(rng.uniform(-3, 3, n))  # far inside and beyond the clip bounds
    focus = rng.uniform(-2, 2, (n, 3))
    cases["eye"], cases["focus"] = focus + direction * dist[:, None], focus
    for k, law in enumerate(laws):
        cases["law"][k] = (law.exponent, law.min_scale, law.max_scale, fit[k])
    # events: the clock on or off, ages before, inside and after the window (away from the
    # jump at age 0 by more than float32 can blur)
    window, t = rng.uniform(0.1, 5, n), rng.uniform(-100, 100, n)
    age = window * rng.uniform(-0.5, 1.5, n)
    age = np.where(np.abs(age) < 1e-3 * window, 1e-3 * window, age)
    on = rng.random(n) < 0.8
    clock = (t + age).astype(np.float32)
    cases["t"] = t
    cases["events"][:, 0], cases["events"][:, 1] = clock, window
    cases["events"][:, 2] = on.astype(np.uint32).view(np.float32)
    got = _run(ctx.device, _formula_shader(n), [gpu.storage(ctx.device, cases)], 2 * n).view(np.float32)
    # the references from the float32 values the GPU was given
    eye, foc = cases["eye"].astype(np.float64), cases["focus"].astype(np.float64)
    want_zoom = [
        ZoomLaw(*(float(x) for x in cases["law"][k].tolist()[:3])).scale(
            np.linalg.norm(eye[k] - foc[k]), float(cases["law"][k]["fit_distance"])
        )
        for k in range(n)
    ]
    np.testing.assert_allclose(got[0::2], want_zoom, rtol=2e-5)
    want_fade = np.array(
        [
            event_fade([float(cases["t"][k])], float(clock[k]) if on[k] else None, float(cases["events"][k, 1]))[0]
            for k in range(n)
        ]
    )
    np.testing.assert_allclose(got[1::2], want_fade, atol=2e-5)
    assert 0.2 < np.mean((want_fade > 0) & (want_fade < 1)) < 0.9  # the cases cover the window


def test_layer_params_name_the_fields_the_shaders_read():
    """A zoom law and a clock written by the resources' helpers land in the named fields."""
    from decalmaps.render.resources import event_times, events_record, zoom_record

    z = zoom_record(ZoomLaw(0.5, 0.2, 3.0), 2.5)
    assert z.tolist() == pytest.approx((0.5, 0.2, 3.0, 2.5))
    assert zoom_record(None, 2.5)["exponent"] == 0  # no law: the factor is 1
    times, origin = event_times([1.7e9 + 3, 1.7e9, 1.7e9 + 10], 3)
    assert origin == 1.7e9 and times.tolist() == [3, 0, 10]  # float32 keeps seconds near an epoch

    class L:
        times, time, window = [0.0], 1.7e9 + 4.0, 2.0

    e = events_record(L, origin)
    assert (float(e["time"]), float(e["window"]), int(e["on"])) == (4.0, 2.0, 1)
    L.time = None
    assert events_record(L, origin)["on"] == 0


def test_the_clock_and_the_zoom_change_no_record(ctx, monkeypatch):
    """Events fade and the zoom law scales on the GPU: frames at other clocks and distances
    upload no decal or point record after the first, only the layers' params (their clock)."""
    import decalmaps as dm
    from decalmaps.core import shapes
    from decalmaps.render import gpu

    plane = shapes.plane(size=2.0, n=9)
    centers = np.array([[0.0, 0.0, 0.0], [0.5, 0.5, 0.0]])
    decals = dm.DecalLayer("disc", centers=centers, radius=0.3, times=[0.0, 1.0], window=2.0, zoom=dm.ZoomLaw())
    points = dm.PointLayer(centers, times=[0.0, 1.0], window=2.0, zoom=dm.ZoomLaw(0.5))
    scene = dm.Scene(plane, layers=[decals, points])
    r = dm.Renderer(width=64, height=48, context=ctx)
    written, write = [], gpu.write
    monkeypatch.setattr(
        gpu, "write", lambda device, buffer, array: (written.append(buffer), write(device, buffer, array))
    )
    for t, z in ((0.5, 3.0), (1.5, 5.0), (1.5, 4.0)):
        scene.set_time(t)
        written.clear()
        r.render(scene, camera=dm.Camera(position=(0, 0, z), target=(0, 0, 0)))
        res = [r.layer_resources(layer, plane)[1] for layer in (decals, points)]
        assert not {id(res[0].decals), id(res[1].points)} & {id(b) for b in written}
        assert (id(res[0].uniform) in map(id, written)) == (t != 1.5 or z == 5.0)  # the clock moved
        assert float(res[0].params["events"]["time"]) == t and res[0].params["events"]["on"] == 1
        want = dm.ZoomLaw().scale(z, dm.Camera.fit_distance(plane.radius, 30.0, 64 / 48))
        assert r.radius_scale(decals) == pytest.approx(want)  # picking's factor, from numpy
