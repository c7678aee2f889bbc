// The floor of the raster form, for benchmarks only: the same bounding quads, rasterization,
// early depth test and blending as `decal_direct`, with a fragment shader that returns at once.
// #include decal_common.wgsl

@vertex
fn vs_main(@builtin(vertex_index) vi: u32, @builtin(instance_index) ii: u32) -> DecalVertex {
    return decal_quad(vi, ii);
}

@fragment
fn fs_main(in: DecalVertex) -> @location(0) vec4<f32> {
    return vec4<f32>(0.0);
}
