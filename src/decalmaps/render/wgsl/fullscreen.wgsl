// The vertex stage of every full-screen pass: one triangle covering the screen.
// #include common.wgsl

@vertex
fn vs_main(@builtin(vertex_index) vi: u32) -> @builtin(position) vec4<f32> {
    return fullscreen_position(vi);
}
