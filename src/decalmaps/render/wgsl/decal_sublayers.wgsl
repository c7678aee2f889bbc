// The paper's decal-mapping pass (Sec. 4.3-4.4) over a chunk of SM-buffer sub-layers: a
// full-screen pass that walks the sub-layers front to back (sub-layer 0 on top), maps each
// marked decal with decal_color() (the same code as `direct`), composites "under" what is
// already accumulated, and stops once the accumulated opacity reaches 0.99. Chunks follow
// each other front to back through a ping-pong pair of accumulation textures.
// #include decal_common.wgsl
// #include fullscreen.wgsl

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let px = vec2<i32>(frag.xy);
    var acc = textureLoad(t_prev, px, 0);
    if (textureLoad(t_face, px, 0).x == 0u) {
        return acc;
    }
    // the exit tests the accumulated opacity with the count: a loop bound by params alone makes
    // lavapipe recompile the shader on every draw (layout.UNIFORM_SPACE)
    for (var k = 0u; k < u_chunk.count && acc.a < 0.99; k = k + 1u) {
        let id = textureLoad(t_sm, px, i32(k), 0).x;
        if (id == 0u) {
            continue;
        }
        acc = acc + (1.0 - acc.a) * decal_color(id - 1u, px);
    }
    return acc;
}
