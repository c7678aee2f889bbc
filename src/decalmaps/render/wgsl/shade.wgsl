// Final pass: Blinn-Phong headlight on the composited colour, background elsewhere.
// With the light at the eye the half vector equals the light vector. Normals are turned
// towards the eye, so open surfaces are lit on both sides.
// #include fullscreen.wgsl

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let px = vec2<i32>(frag.xy);
    // no test of params alone (layout.UNIFORM_SPACE): `over` with the texel, `lighting` by select
    let background = textureLoad(t_face, px, 0).x == 0u;
    if (background && u_shade.over == 1u) {
        discard;  // a later part or a lens: keep what is there
    }
    if (background) {
        return u_shade.background;
    }
    let albedo = textureLoad(t_albedo, px, 0);
    let base = albedo.rgb / max(albedo.a, 1e-6);
    var n = normalize(textureLoad(t_shading, px, 0).xyz);
    let l = normalize(u_camera.eye - textureLoad(t_position, px, 0).xyz);
    n = select(n, -n, dot(n, l) < 0.0);
    let ndl = max(dot(n, l), 0.0);
    let spec = select(0.0, pow(ndl, u_shade.shininess), ndl > 0.0);
    let rgb = base * (u_shade.ambient + u_shade.diffuse * ndl) + vec3<f32>(u_shade.specular * spec);
    return vec4<f32>(select(clamp(rgb, vec3<f32>(0.0), vec3<f32>(1.0)), base, u_shade.lighting == 0u), 1.0);
}
