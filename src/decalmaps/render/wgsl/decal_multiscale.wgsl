// Multiscale decals drawn: each record's quad from the shared vertex stage (its level's alpha
// and radius this frame, multiscale_vertex.wgsl), its pixels sampled and faded by that alpha.
// #include multiscale_vertex.wgsl

@fragment
fn fs_main(in: MultiscaleVertex) -> @location(0) vec4<f32> {
    var decal = sb_decals[in.id];
    decal.radius = in.radius;
    let px = vec2<i32>(in.clip.xy);
    let pp = pixel_point(decal, px);
    if (!pp.inside) {
        return vec4<f32>(0.0);  // no discard: keeps the early depth test
    }
    // premultiplied: scaling the whole colour by alpha fades the decal
    return decal_tinted(decal, decal_sample(decal, px, pp.texel, pp.p, pp.n_p).texel) * in.alpha;
}
