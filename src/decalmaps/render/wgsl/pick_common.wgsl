// The rule of render/picking.py on the GPU, shared by the page's picking passes (decal_pick,
// decal_multiscale_pick): a decal is picked at a pixel where the pixel lies inside its sphere
// mask and normal guard, its uv inside the unit square, and the nearest level-0 texel's alpha
// times its opacity, tint alpha and `weight` (a multiscale record's alpha this frame) is above
// 0.01. The pick texel: x = decal id + 1 (0 = none), y, z = bitcast uv.
// #include decal_common.wgsl

struct Pick {
    hit: bool,
    texel: vec4<u32>,
};

fn pick_at(decal: Decal, id: u32, px: vec2<i32>, weight: f32) -> Pick {
    var out: Pick;
    let q = pixel_point(decal, px);
    let uv = decal_uv_at(decal, q.p, q.n_p, q.texel);
    // the image's texel as picking.py reads it (the texture rows are v-flipped, so row = v s)
    let size = vec2<i32>(textureDimensions(t_decals, 0));
    let texel = clamp(vec2<i32>(uv * vec2<f32>(size)), vec2<i32>(0), size - 1);
    let alpha = textureLoad(t_decals, texel, i32(decal.image), 0).a;
    let in_square = all(uv >= vec2<f32>(0.0)) && all(uv <= vec2<f32>(1.0));
    out.hit = q.inside && in_square && alpha * decal_opacity(decal) * weight > 0.01;
    out.texel = vec4<u32>(id + 1u, bitcast<u32>(uv.x), bitcast<u32>(uv.y), 1u);
    return out;
}
