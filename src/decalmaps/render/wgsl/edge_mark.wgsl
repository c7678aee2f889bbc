// The edge AA's first pass: the pixels that show visible contrast to a neighbour keep the
// full-screen triangle's depth (0) in the mask; every other one is discarded. The later passes
// test the mask before their fragment shader, so lavapipe runs their tests only in the blocks of
// pixels that hold a marked one: it predicates branches, so a test in one shader would spare the
// rest of it in no pixel.
// #include edge_common.wgsl

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) {
    // the off switch is tested with the pixel's data, since lavapipe inlines a uniform tested
    // alone and recompiles per draw
    if (u_aa.on == 0u || luma_cross(vec2<i32>(frag.xy)).range < 1.0 / 32.0) {
        discard;
    }
}
