// Present the renderer's RGBA8 output in a window: copy it to the swapchain texture, with an
// optional overlay (help text, picking report) blended over it. Our colours are sRGB-encoded
// values; on an sRGB swapchain the hardware encodes again, so they are decoded first.
// #include fullscreen.wgsl

fn srgb_to_linear(c: vec3<f32>) -> vec3<f32> {
    return select(pow((c + 0.055) / 1.055, vec3<f32>(2.4)), c / 12.92, c <= vec3<f32>(0.04045));
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let px = vec2<i32>(frag.xy);
    var color = textureLoad(t_frame, px, 0);
    // no test of params alone (layout.UNIFORM_SPACE): `overlay` with the pixel, `srgb` by select
    if (u_blit.overlay == 1u && all(px < vec2<i32>(textureDimensions(t_overlay)))) {
        let o = textureLoad(t_overlay, px, 0);
        color = vec4<f32>(mix(color.rgb, o.rgb, o.a), 1.0);
    }
    return select(color, vec4<f32>(srgb_to_linear(color.rgb), color.a), u_blit.srgb == 1u);
}
