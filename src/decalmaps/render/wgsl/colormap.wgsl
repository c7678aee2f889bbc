// Colour-map layer: a full-screen pass that reads each pixel's triangle and barycentrics from
// the G-buffer and colours it by an attribute. Scalars are interpolated before the lookup
// (never colours); categories are never interpolated (nearest corner or the face's value).
// #include fullscreen.wgsl

// NaN cannot be tested reliably in WGSL (compilers may assume no NaN), so the CPU writes
// values above this for NaN.

// The LUT's colour at t in [0, 1] (linear between entries), or, for categories, entry k: one
// mix of two reads either way (mix(c, c, 0) is c exactly), picked by select() (see below).
fn lut_color(t: f32, k: u32, categorical: bool) -> vec4<f32> {
    let n = u_cmap.lut_size;
    let x = clamp(t, 0.0, 1.0) * f32(n - 1u);
    let i0 = min(u32(floor(x)), n - 2u);
    let f = x - f32(i0);
    return mix(sb_lut[select(i0, k, categorical)], sb_lut[select(i0 + 1u, k, categorical)],
               select(f, 0.0, categorical));
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let texel = textureLoad(t_face, vec2<i32>(frag.xy), 0);
    if (texel.x == 0u) {
        discard;
    }
    let face = gbuffer_face(texel);
    let bary = gbuffer_bary(texel);
    // the kinds of values by select(), not if: a branch on params alone makes lavapipe recompile
    // the shader on every draw (layout.UNIFORM_SPACE). The indices are picked, not the values
    // read, so a per-vertex layer reads what it uses and no more (a per-face layer reads its
    // face's value three times).
    let categorical = u_cmap.categorical == 1u;
    let per_face = u_cmap.per_face == 1u;
    let s0 = sb_values[select(sb_faces[3u * face], face, per_face)];
    let s1 = sb_values[select(sb_faces[3u * face + 1u], face, per_face)];
    let s2 = sb_values[select(sb_faces[3u * face + 2u], face, per_face)];
    // categories: the nearest corner; ties go to the lower corner, as numpy's argmax does. Only
    // that corner's category (undefined included) shows, so only it can be undefined.
    let nearest = select(select(s2, s1, bary.y >= bary.z), s0, bary.x >= bary.y && bary.x >= bary.z);
    let mixed = bary.x * s0 + bary.y * s1 + bary.z * s2;
    let per_vertex_nan = select(max(s0, max(s1, s2)), nearest, categorical) >= NAN_SENTINEL;
    let s = select(select(mixed, nearest, categorical), s0, per_face);
    let is_nan = select(per_vertex_nan, s >= NAN_SENTINEL, per_face);
    let lo = u_cmap.lo;
    let hi = u_cmap.hi;
    let bands = u_cmap.bands;
    let t = select(0.5, (s - lo) / (hi - lo), hi > lo);
    let banded = (min(floor(clamp(t, 0.0, 1.0) * bands), bands - 1.0) + 0.5) / bands;
    let k = u32(max(round(s), 0.0)) % u_cmap.lut_size;
    let color = select(lut_color(select(t, banded, bands > 0.0), k, categorical), u_cmap.nan_color, is_nan);
    let a = color.a * u_cmap.opacity;
    return vec4<f32>(color.rgb * a, a);
}
