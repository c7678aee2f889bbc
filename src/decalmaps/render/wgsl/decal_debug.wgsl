// Debug output of the direct decal pass for studies and tests: per pixel inside a decal's
// sphere, (r, u, v, 1) in float32 - the radial coordinate and texture coordinates before any
// texture or 8-bit quantisation. The last decal drawn at a pixel wins (no blending).
// #include decal_common.wgsl

@vertex
fn vs_main(@builtin(vertex_index) vi: u32, @builtin(instance_index) ii: u32) -> DecalVertex {
    return decal_quad(vi, ii);
}

@fragment
fn fs_main(in: DecalVertex) -> @location(0) vec4<f32> {
    let decal = sb_decals[in.id];
    let q = pixel_point(decal, vec2<i32>(in.clip.xy));
    if (!q.inside) {
        discard;
    }
    let r = radial_coordinate(q.p, q.n_p, decal.center, decal.normal,
                              u_layer.estimator, u_layer.isophotic_b);
    return vec4<f32>(r, decal_uv_at(decal, q.p, q.n_p, q.texel), 1.0);
}
