// Copy a premultiplied colour texture onto the target; the pipeline blends it "over".
// #include fullscreen.wgsl

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    return textureLoad(t_src, vec2<i32>(frag.xy), 0);
}
