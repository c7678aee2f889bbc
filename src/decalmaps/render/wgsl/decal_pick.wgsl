// Picking on the GPU (the web page's click): the decal whose image shows at a pixel, by the
// rule of render/picking.py (pick_common.wgsl). Drawn like the direct pass (the same quads,
// depth test and order) but without blending, so the last decal written, the top one, is what
// the pixel keeps.
// #include pick_common.wgsl

@vertex
fn vs_main(@builtin(vertex_index) vi: u32, @builtin(instance_index) ii: u32) -> DecalVertex {
    return decal_quad(vi, ii);
}

@fragment
fn fs_main(in: DecalVertex) -> @location(0) vec4<u32> {
    let pick = pick_at(sb_decals[in.id], in.id, vec2<i32>(in.clip.xy), 1.0);
    if (!pick.hit) {
        discard;
    }
    return pick.texel;
}
