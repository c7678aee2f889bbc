// Normal-map decals (paper Sec. 5.2, the porosity grains): the `direct` method's quads, but
// the decal sets the shading normal instead of the colour, so the lighting of the shade pass
// embosses it into whatever colours lie beneath.
// #include decal_common.wgsl

@vertex
fn vs_main(@builtin(vertex_index) vi: u32, @builtin(instance_index) ii: u32) -> DecalVertex {
    return decal_quad(vi, ii);
}

@fragment
fn fs_main(in: DecalVertex) -> @location(0) vec4<f32> {
    return decal_normal(in.id, vec2<i32>(in.clip.xy));
}
