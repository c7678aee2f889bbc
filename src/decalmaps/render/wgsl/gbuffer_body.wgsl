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
    // the triangle's plane (a corner and the unnormalised normal) for surface_point(), found per
    // vertex where fragments outnumber vertices (PLANE_PER_VERTEX; see passes.encode_gbuffer)
    @location(4) @interpolate(flat) corner_a: vec3<f32>,
    @location(5) @interpolate(flat) plane_n: vec3<f32>,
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
    if (PLANE_PER_VERTEX) {
        let plane = triangle_plane(vi - corner);
        out.corner_a = plane[0];
        out.plane_n = plane[1];
    }
    return out;
}

// Corner 0 of the triangle whose first vertex is `first`, and its unnormalised normal.
fn triangle_plane(first: u32) -> array<vec3<f32>, 2> {
    let a = sb_positions[sb_faces[first]].xyz;
    let n = cross(sb_positions[sb_faces[first + 1u]].xyz - a, sb_positions[sb_faces[first + 2u]].xyz - a);
    return array<vec3<f32>, 2>(a, n);
}

struct GBufferOut {
    @location(0) position: vec4<f32>,  // world xyz, w = 1 on the surface
    @location(1) normal: vec4<f32>,    // world unit normal (not flipped towards the eye)
    @location(2) face: vec4<u32>,      // see gbuffer_bary()
    @location(3) albedo: vec4<f32>,    // premultiplied colour, layers blend onto it
    @location(4) shading: vec4<f32>,   // the normal lighting uses; normal-map decals blend onto it
};

// The world point where the ray through pixel centre `frag` (pixel coordinates, y down) meets
// the plane through corner `a` with normal `n` (the fragment's triangle). Interpolating the
// corners' positions would give the point of a nearby sample, as far off as the rasteriser's
// sub-pixel precision (lavapipe and SwiftShader differ), which moves sharp decal edges by a
// fraction of a pixel between the Python renderer and the exported page; from the ray it
// depends only on the camera and the triangle.
// `fallback` (the interpolated point) where the ray grazes the plane.
fn surface_point(frag: vec2<f32>, a: vec3<f32>, n: vec3<f32>, fallback: vec3<f32>) -> vec3<f32> {
    let ndc = vec2<f32>(2.0 * frag.x / u_camera.viewport.x - 1.0, 1.0 - 2.0 * frag.y / u_camera.viewport.y);
    let pr = u_camera.proj;
    // view space: clip = proj * (x, y, -1, 1) has w = 1, so x = (ndc.x + proj[2][0]) / proj[0][0]
    let dir_view = vec3<f32>((ndc.x + pr[2][0]) / pr[0][0], (ndc.y + pr[2][1]) / pr[1][1], -1.0);
    let v = u_camera.view;
    let dir = transpose(mat3x3<f32>(v[0].xyz, v[1].xyz, v[2].xyz)) * dir_view;  // world
    let den = dot(n, dir);
    if (abs(den) <= 1e-6 * length(n) * length(dir)) {
        return fallback;
    }
    return u_camera.eye + dir * (dot(n, a - u_camera.eye) / den);
}

@fragment
fn fs_main(in: VertexOut) -> GBufferOut {
    var out: GBufferOut;
    var plane = array<vec3<f32>, 2>(in.corner_a, in.plane_n);
    if (!PLANE_PER_VERTEX) {
        plane = triangle_plane(3u * in.face);
    }
    out.position = vec4<f32>(surface_point(in.clip.xy, plane[0], plane[1], in.world), 1.0);
    let len_n = length(in.normal);
    out.normal = vec4<f32>(select(vec3<f32>(0.0, 0.0, 1.0), in.normal / len_n, len_n > 1e-20), 0.0);
    out.face = vec4<u32>(in.face + 1u, bitcast<u32>(in.bary.x), bitcast<u32>(in.bary.y), 0u);
    out.albedo = vec4<f32>(u_surface.color.rgb * u_surface.color.a, u_surface.color.a);
    out.shading = vec4<f32>(out.normal.xyz, 1.0);
    return out;
}
