// The standard quad-glyph baseline of the paper's Sec. 4.6 (after Pelt et al.): each glyph a
// flat square in the tangent plane at its centre (half side R, optionally lifted by `offset`
// along the normal), textured by planar mapping and depth-tested against the surface like any
// geometry. Where the surface curves away the quad floats above it ("flying" glyphs); where it
// curves up the surface cuts the quad (clipping) - the artifacts decals avoid.
// #include decal_common.wgsl

struct QuadVertex {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
    @location(1) @interpolate(flat) id: u32,
};

@vertex
fn vs_main(@builtin(vertex_index) vi: u32, @builtin(instance_index) ii: u32) -> QuadVertex {
    let k = quad_corner(vi);
    let decal = sb_decals[ii];
    let R = decal_radius(decal);
    let n_c = decal.normal;
    let u_c = decal.tangent;
    let v_c = cross(n_c, u_c);
    let p = decal.center + n_c * (u_layer.quad_offset * R) + R * ((2.0 * k.x - 1.0) * u_c + (2.0 * k.y - 1.0) * v_c);
    var out: QuadVertex;
    out.clip = u_camera.view_proj * vec4<f32>(p, 1.0);
    out.uv = k;
    out.id = ii;
    return out;
}

@fragment
fn fs_main(in: QuadVertex) -> @location(0) vec4<f32> {
    let decal = sb_decals[in.id];
    let color = textureSample(t_decals, smp_decals, in.uv, i32(decal.image));
    let k = decal_opacity(decal);
    return vec4<f32>(color.rgb * decal.tint.rgb * k, color.a * k);
}
