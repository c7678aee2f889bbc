// The `direct` decal method: one instanced draw of camera-facing quads, each the exact
// screen-space bounding rectangle of its decal's sphere, laid on the view plane through the
// sphere's nearest depth (so every sphere point lies behind it). The depth test (less-equal)
// against the G-buffer depth culls quads where the surface is in front of the sphere before
// the fragment shader runs; decal_color() applies the exact sphere mask and the
// parametrization and samples the decal map; blending is premultiplied "over". Instances are
// drawn in buffer order, which the CPU sorts by the decals' `order`, and WebGPU blends in
// primitive order: the result is deterministic and independent of the view.
// #include decal_common.wgsl

struct DecalVertex {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) id: u32,
};

@vertex
fn vs_main(@builtin(vertex_index) vi: u32, @builtin(instance_index) ii: u32) -> DecalVertex {
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(0.0, 0.0), vec2<f32>(1.0, 0.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(0.0, 0.0), vec2<f32>(1.0, 1.0), vec2<f32>(0.0, 1.0));
    let k = corners[vi];
    let decal = sb_decals[ii];
    let R = decal_radius(decal);
    let cv = (u_camera.view * vec4<f32>(decal.center_radius.xyz, 1.0)).xyz;  // view
    let z = -cv.z;  // depth of the centre in front of the eye
    let near = u_camera.viewport.z;
    var out: DecalVertex;
    out.id = ii;
    let lx = cv.x * cv.x + z * z - R * R;
    let ly = cv.y * cv.y + z * z - R * R;
    if (z <= R * 1.0001 || lx <= 0.0 || ly <= 0.0) {
        // The sphere reaches behind the eye plane: cover the screen at the near plane; the
        // exact mask in the fragment shader still decides.
        out.clip = vec4<f32>(k * 2.0 - 1.0, 0.0, 1.0);
        return out;
    }
    // Exact x/z and y/z bounds of the sphere's silhouette (tangent lines from the eye in the
    // xz and yz planes of view space), laid on the plane z = zq in front of the sphere.
    let den = z * z - R * R;
    let mx = (cv.x * z + vec2<f32>(-1.0, 1.0) * R * sqrt(lx)) / den;
    let my = (cv.y * z + vec2<f32>(-1.0, 1.0) * R * sqrt(ly)) / den;
    let zq = max((z - R) * 0.9999, near * 1.0001);
    let corner = vec3<f32>(mix(mx.x, mx.y, k.x) * zq, mix(my.x, my.y, k.y) * zq, -zq);  // view
    out.clip = u_camera.proj * vec4<f32>(corner, 1.0);
    return out;
}

@fragment
fn fs_main(in: DecalVertex) -> @location(0) vec4<f32> {
    // no discard: a zero premultiplied colour blends as a no-op, and a shader without discard
    // keeps the early depth test on every implementation
    return decal_color(in.id, vec2<i32>(in.clip.xy));
}
