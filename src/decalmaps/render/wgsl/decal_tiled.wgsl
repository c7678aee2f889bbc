// The tiled form of the `direct` method, part 2: one full-screen pass resolves every pixel from
// its tile's list (decal_bin.wgsl), front-most decal first: the exact sphere mask, then the same
// decal_sample() as every other method, composited "under" what is accumulated, until the pixel
// is covered (SATURATED). The pipeline blends the result "over" the albedo, which equals
// blending each decal over it in draw order, as the raster form does, up to 1 - SATURATED.
// Where the lists overflowed their capacity, it draws nothing: the raster form's indirect
// draw, which follows, draws the layer (decal_bin.wgsl, scan_main).
// #include decal_common.wgsl
// #include fullscreen.wgsl

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let px = vec2<i32>(frag.xy);
    let texel = textureLoad(t_face, px, 0);
    var acc = vec4<f32>(0.0);
    if (texel.x == 0u || sb_offsets[u_bins.n_tiles] > u_bins.capacity) {
        return acc;
    }
    let p = textureLoad(t_position, px, 0).xyz;
    let n_p = textureLoad(t_normal, px, 0).xyz;
    let ts = u_bins.tile_size;
    let tile = (u32(px.y) / ts) * u_bins.tiles_x + u32(px.x) / ts;
    let end = sb_offsets[tile + 1u];
    // decal_radius()'s zoom factor, once per pixel instead of once per entry tested
    let zoom = zoom_factor(u_layer.zoom);
    for (var e = sb_offsets[tile]; e < end; e = e + 1u) {
        let id = sb_entries[e];
        // the mask from the two fields it needs: most entries fail it, and a whole record per
        // entry is what a lane loads otherwise
        if (length(p - sb_decals[id].center) > sb_decals[id].radius * zoom) {
            continue;
        }
        let decal = sb_decals[id];
        if (!normal_guard(decal, n_p)) {
            continue;
        }
        acc = acc + (1.0 - acc.a) * decal_tinted(decal, decal_sample(decal, px, texel, p, n_p).texel);
        if (acc.a >= SATURATED) {
            break;
        }
    }
    return acc;
}
