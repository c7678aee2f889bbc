// Colour-map layer: a full-screen pass that reads each pixel's triangle and barycentrics from
// the G-buffer and colours it by an attribute. Scalars are interpolated before the lookup
// (never colours); categories are never interpolated (nearest corner or the face's value).
// #include fullscreen.wgsl

// NaN cannot be tested reliably in WGSL (compilers may assume no NaN), so the CPU writes
// values above this for NaN.

fn lut_linear(t: f32) -> vec4<f32> {
    let n = u_cmap.lut_size;
    let x = clamp(t, 0.0, 1.0) * f32(n - 1u);
    let i0 = min(u32(floor(x)), n - 2u);
    let f = x - f32(i0);
    return mix(sb_lut[i0], sb_lut[i0 + 1u], f);
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let texel = textureLoad(t_face, vec2<i32>(frag.xy), 0);
    if (texel.x == 0u) {
        discard;
    }
    let face = gbuffer_face(texel);
    let bary = gbuffer_bary(texel);
    var s: f32;
    var is_nan = false;
    if (u_cmap.per_face == 1u) {
        s = sb_values[face];
        is_nan = s >= NAN_SENTINEL;
    } else {
        let s0 = sb_values[sb_faces[3u * face]];
        let s1 = sb_values[sb_faces[3u * face + 1u]];
        let s2 = sb_values[sb_faces[3u * face + 2u]];
        if (u_cmap.categorical == 1u) {
            // nearest corner; ties go to the lower corner, as numpy's argmax does. Only that
            // corner's category (undefined included) shows, so only it can be undefined.
            s = select(select(s2, s1, bary.y >= bary.z), s0, bary.x >= bary.y && bary.x >= bary.z);
            is_nan = s >= NAN_SENTINEL;
        } else {
            is_nan = max(s0, max(s1, s2)) >= NAN_SENTINEL;
            s = bary.x * s0 + bary.y * s1 + bary.z * s2;
        }
    }
    var color: vec4<f32>;
    if (is_nan) {
        color = u_cmap.nan_color;
    } else if (u_cmap.categorical == 1u) {
        let k = u32(max(round(s), 0.0)) % u_cmap.lut_size;
        color = sb_lut[k];
    } else {
        let lo = u_cmap.lo;
        let hi = u_cmap.hi;
        var t = select(0.5, (s - lo) / (hi - lo), hi > lo);
        let bands = u_cmap.bands;
        if (bands > 0.0) {
            t = (min(floor(clamp(t, 0.0, 1.0) * bands), bands - 1.0) + 0.5) / bands;
        }
        color = lut_linear(t);
    }
    let a = color.a * u_cmap.opacity;
    return vec4<f32>(color.rgb * a, a);
}
