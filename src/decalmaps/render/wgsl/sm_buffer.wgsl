// The paper's sphere-masking buffer (Sec. 4.2), one sub-layer per render pass. Each decal of
// the sub-layer is drawn as an instanced coarse sphere mesh that circumscribes its sphere.
// Sphere fragments in front of the surface (depth below the G-buffer's) are discarded; of the
// rest, the depth test keeps the nearest, and it marks the pixel with the decal's id + 1 when
// it is a back face (the surface point lies inside that sphere), 0 when it is a front face.

// #include common.wgsl
// #include decal_bounds.wgsl

struct SphereVertex {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) id: u32,
};

@vertex
fn vs_main(@builtin(vertex_index) vi: u32, @builtin(instance_index) ii: u32) -> SphereVertex {
    let decal = sb_decals[ii];
    let world = decal.center + sb_sphere[vi].xyz * decal_radius(decal);
    var out: SphereVertex;
    out.clip = u_camera.view_proj * vec4<f32>(world, 1.0);
    out.id = ii;
    return out;
}

@fragment
fn fs_main(in: SphereVertex, @builtin(front_facing) front: bool) -> @location(0) vec4<u32> {
    let surface_depth = textureLoad(t_depth, vec2<i32>(in.clip.xy), 0);
    if (in.clip.z < surface_depth) {
        discard;  // this part of the sphere lies in front of the surface
    }
    return vec4<u32>(select(in.id + 1u, 0u, front), 0u, 0u, 0u);
}
