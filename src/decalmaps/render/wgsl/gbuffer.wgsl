// G-buffer pass: the surface drawn once, de-indexed (3 vertices per triangle, read from storage
// buffers by vertex_index), so the fragment knows its triangle id and barycentrics without a
// primitive-id feature. Everything later passes need per pixel comes from here.
// #include common.wgsl

struct VertexOut {
    @builtin(position) @invariant clip: vec4<f32>,  // the same depth in "gbuffer" and "gbuffer_front"
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) bary: vec2<f32>,  // weights of corners 1 and 2
    @location(3) @interpolate(flat) face: u32,
};

@vertex
fn vs_main(@builtin(vertex_index) vi: u32) -> VertexOut {
    let corner = vi % 3u;
    let index = sb_faces[vi];
    let p = sb_positions[index].xyz;
    var out: VertexOut;
    out.clip = u_camera.view_proj * vec4<f32>(p, 1.0);
    out.world = p;
    out.normal = sb_normals[index].xyz;
    out.bary = vec2<f32>(select(0.0, 1.0, corner == 1u), select(0.0, 1.0, corner == 2u));
    out.face = vi / 3u;
    return out;
}

struct GBufferOut {
    @location(0) position: vec4<f32>,  // world xyz, w = 1 on the surface
    @location(1) normal: vec4<f32>,    // world unit normal (not flipped towards the eye)
    @location(2) face: vec4<u32>,      // see gbuffer_bary()
    @location(3) albedo: vec4<f32>,    // premultiplied colour, layers blend onto it
    @location(4) shading: vec4<f32>,   // the normal lighting uses; normal-map decals blend onto it
};

@fragment
fn fs_main(in: VertexOut) -> GBufferOut {
    var out: GBufferOut;
    out.position = vec4<f32>(in.world, 1.0);
    let len_n = length(in.normal);
    out.normal = vec4<f32>(select(vec3<f32>(0.0, 0.0, 1.0), in.normal / len_n, len_n > 1e-20), 0.0);
    out.face = vec4<u32>(in.face + 1u, bitcast<u32>(in.bary.x), bitcast<u32>(in.bary.y), 0u);
    out.albedo = vec4<f32>(u_surface.color.rgb * u_surface.color.a, u_surface.color.a);
    out.shading = vec4<f32>(out.normal.xyz, 1.0);
    return out;
}
