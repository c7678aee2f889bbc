// Supersampling's last pass: the frame drawn at `factor` times the size averaged over
// factor x factor blocks in premultiplied alpha (a transparent background adds no colour to
// the edges), as `renderer.downsample` does in numpy.
// #include fullscreen.wgsl

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let s = i32(u_down.factor);
    let base = vec2<i32>(frag.xy) * s;
    var sum = vec4<f32>(0.0);
    // the loops also stop at the source's edge: an exit on the params alone would make lavapipe
    // recompile the shader on every draw (layout.UNIFORM_SPACE)
    let size = vec2<i32>(textureDimensions(t_src));
    for (var y = 0; y < s && base.y + y < size.y; y = y + 1) {
        for (var x = 0; x < s && base.x + x < size.x; x = x + 1) {
            let c = textureLoad(t_src, base + vec2<i32>(x, y), 0);
            sum = sum + vec4<f32>(c.rgb * c.a, c.a);
        }
    }
    let mean = sum / f32(s * s);
    let rgb = select(vec3<f32>(0.0), mean.rgb / max(mean.a, 1e-12), mean.a > 0.0);
    return vec4<f32>(rgb, mean.a);
}
