// The vertex stage of every full-screen pass: one triangle covering the screen, at depth 0, and
// the same triangle at depth 0.5 (the edge AA's later passes, drawn behind its first mask). The
// position is invariant: those passes test the depth for equality with what a pass wrote.
// #include common.wgsl

@vertex
fn vs_main(@builtin(vertex_index) vi: u32) -> @invariant @builtin(position) vec4<f32> {
    return fullscreen_position(vi);
}

@vertex
fn vs_behind(@builtin(vertex_index) vi: u32) -> @invariant @builtin(position) vec4<f32> {
    return fullscreen_position(vi) + vec4<f32>(0.0, 0.0, 0.5, 0.0);
}
