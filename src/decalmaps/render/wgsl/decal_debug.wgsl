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
    let px = vec2<i32>(in.clip.xy);
    let decal = sb_decals[in.id];
    let texel = textureLoad(t_face, px, 0);
    let p = textureLoad(t_position, px, 0).xyz;
    let n_p = textureLoad(t_normal, px, 0).xyz;
    if (texel.x == 0u || length(p - decal.center_radius.xyz) > decal_radius(decal)) {
        discard;
    }
    let r = radial_coordinate(p, n_p, decal.center_radius.xyz, decal.normal_image.xyz,
                              u_layer.flags.x, u_layer.values.x);
    let uv = decal_uv_at(decal, p, n_p, texel);
    return vec4<f32>(r, uv, 1.0);
}
