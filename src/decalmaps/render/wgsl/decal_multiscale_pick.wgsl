// Picking a multiscale layer on the GPU (the web page's click): the records as the frame draws
// them (the shared vertex stage: each at its level's alpha and radius for the page's camera),
// picked by the rule of render/picking.py (pick_common.wgsl) with that alpha as the weight, so
// a record of a level the view hides is never picked. No blending: the top record wins.
// #include multiscale_vertex.wgsl
// #include pick_common.wgsl

@fragment
fn fs_main(in: MultiscaleVertex) -> @location(0) vec4<u32> {
    var decal = sb_decals[in.id];
    decal.radius = in.radius;
    let pick = pick_at(decal, in.id, vec2<i32>(in.clip.xy), in.alpha);
    if (!pick.hit) {
        discard;
    }
    return pick.texel;
}
