// Lens composite: the frame a lens shows (its layers, lit, transparent where its surface is not)
// blended over the output inside the lens's circle. The weight is 1 inside radius - border,
// 0 from the radius on, a smoothstep between (decalmaps.scene.lens.lens_mask is the numpy
// twin); an optional outline ring lies just inside the radius. Beyond the radius the shader
// returns zero, which premultiplied "over" leaves exactly as it was.
// Pixel space: frag.xy, origin top-left, pixel centres at .5; u_lens.center, radius, border.
// #include fullscreen.wgsl

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let d = distance(frag.xy, u_lens.center);
    if (d > u_lens.radius) {
        return vec4<f32>(0.0);
    }
    let t = clamp((u_lens.radius - d) / u_lens.border, 0.0, 1.0);
    let w = select(1.0, t * t * (3.0 - 2.0 * t), u_lens.border > 0.0);  // select: layout.UNIFORM_SPACE
    let inside = textureLoad(t_lens, vec2<i32>(frag.xy), 0);  // straight colour, alpha 0 off the surface
    let a = w * inside.a;
    var color = vec4<f32>(inside.rgb * a, a);
    let width = u_lens.outline_width;
    let ring = select(0.0, clamp(0.5 * width + 0.5 - abs(d - (u_lens.radius - 0.5 * width)), 0.0, 1.0), width > 0.0)
        * u_lens.outline.a;
    return vec4<f32>(u_lens.outline.rgb * ring, ring) + color * (1.0 - ring);
}
