// Picking on the GPU (the web page's click): the decal whose image shows at a pixel, by the
// rule of render/picking.py - inside the sphere mask and the normal guard, uv in the unit
// square, and the nearest level-0 texel's alpha times the decal's opacity and tint alpha above
// 0.01. Drawn like the direct pass (the same quads, depth test and order) but without
// blending, so the last decal written, the top one, is what the pixel keeps: x = decal id + 1
// (0 = none), y, z = bitcast uv.
// #include decal_common.wgsl

@vertex
fn vs_main(@builtin(vertex_index) vi: u32, @builtin(instance_index) ii: u32) -> DecalVertex {
    return decal_quad(vi, ii);
}

@fragment
fn fs_main(in: DecalVertex) -> @location(0) vec4<u32> {
    let decal = sb_decals[in.id];
    let q = pixel_point(decal, vec2<i32>(in.clip.xy));
    if (!q.inside) {
        discard;
    }
    let uv = decal_uv_at(decal, q.p, q.n_p, q.texel);
    if (any(uv < vec2<f32>(0.0)) || any(uv > vec2<f32>(1.0))) {
        discard;
    }
    // the image's texel as picking.py reads it (the texture rows are v-flipped, so row = v s)
    let size = vec2<i32>(textureDimensions(t_decals, 0));
    let texel = min(vec2<i32>(uv * vec2<f32>(size)), size - 1);
    let alpha = textureLoad(t_decals, texel, i32(decal.image), 0).a;
    if (alpha * decal_opacity(decal) <= 0.01) {
        discard;
    }
    return vec4<u32>(in.id + 1u, bitcast<u32>(uv.x), bitcast<u32>(uv.y), 1u);
}
