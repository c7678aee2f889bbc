// The `direct` decal method: one instanced draw of camera-facing quads, each the exact
// screen-space bounding rectangle of its decal's sphere, laid on the view plane through the
// sphere's nearest depth (so every sphere point lies behind it). The depth test (less-equal)
// against the G-buffer depth culls quads where the surface is in front of the sphere before
// the fragment shader runs; decal_color() applies the exact sphere mask and the
// parametrization and samples the decal map; blending is premultiplied "over". Instances are
// drawn in buffer order, which the CPU sorts by the decals' `order`, and WebGPU blends in
// primitive order: the result is deterministic and independent of the view.
// #include decal_common.wgsl

@vertex
fn vs_main(@builtin(vertex_index) vi: u32, @builtin(instance_index) ii: u32) -> DecalVertex {
    return decal_quad(vi, ii);
}

@fragment
fn fs_main(in: DecalVertex) -> @location(0) vec4<f32> {
    // no discard: a zero premultiplied colour blends as a no-op, and a shader without discard
    // keeps the early depth test on every implementation
    let hit = decal_hit_r(in.id, in.radius, vec2<i32>(in.clip.xy));
    return decal_tinted_by(sb_decals[in.id], hit.texel, in.opacity);
}
