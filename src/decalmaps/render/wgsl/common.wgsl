// Shared definitions for every pass.
//
// Coordinate spaces, named in every shader by these words:
//   world  - the surface's coordinates minus the scene origin (the surface centre), so that
//            float32 keeps its precision far from (0, 0, 0); the CPU adds the origin back.
//   view   - camera space, the camera looks down -z, +y up.
//   clip   - view_proj * world.
//   NDC    - WebGPU: x, y in [-1, 1] (y up), z in [0, 1].
//   pixel  - framebuffer coordinates, origin top-left, +y down, pixel centres at .5.
// Depth convention: 0 at the near plane, 1 at the far plane, the depth test is `less`
// (`less-equal` for decal quads tested against the surface).

// One triangle that covers the whole screen (vertex_index 0, 1, 2), in clip space.
fn fullscreen_position(vi: u32) -> vec4<f32> {
    let x = f32((vi << 1u) & 2u) * 2.0 - 1.0;
    let y = f32(vi & 2u) * 2.0 - 1.0;
    return vec4<f32>(x, y, 0.0, 1.0);
}

// The G-buffer face texel: x = triangle id + 1 (0 = background), y, z = bitcast barycentrics
// of corners 1 and 2.
fn gbuffer_bary(texel: vec4<u32>) -> vec3<f32> {
    let b1 = bitcast<f32>(texel.y);
    let b2 = bitcast<f32>(texel.z);
    return vec3<f32>(1.0 - b1 - b2, b1, b2);
}

fn gbuffer_face(texel: vec4<u32>) -> u32 {
    return select(0u, texel.x - 1u, texel.x > 0u);
}
