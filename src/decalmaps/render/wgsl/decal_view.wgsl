// Debug views of a decal layer (paper Figs. 2 and 7): instead of its images, each decal shows,
// over its sphere mask, one number of the parametrization mapped through a lookup table -
//   mode 0 mask:     the decal's index (one palette colour per decal)
//   mode 1 angle:    theta = theta0 - thetaV in (-pi, pi], a cyclic map
//   mode 2 radius:   r / R in [0, 1] (any estimator), clamped
//   mode 3 sublayer: the decal's sub-layer (Algorithm 1), one palette colour per sub-layer
// Opaque; the last decal drawn at a pixel wins, as the decals themselves overlap.
// #include decal_common.wgsl

@vertex
fn vs_main(@builtin(vertex_index) vi: u32, @builtin(instance_index) ii: u32) -> DecalVertex {
    return decal_quad(vi, ii);
}

fn lut_at(t: f32) -> vec4<f32> {
    let n = u_view.lut_size;
    let i = min(u32(clamp(t, 0.0, 1.0) * f32(n - 1u) + 0.5), n - 1u);
    return sb_lut[i];
}

@fragment
fn fs_main(in: DecalVertex) -> @location(0) vec4<f32> {
    let decal = sb_decals[in.id];
    let q = pixel_point(decal, vec2<i32>(in.clip.xy));
    if (!q.inside) {
        discard;
    }
    let p = q.p;
    let n_p = q.n_p;
    let texel = q.texel;
    let R = decal_radius(decal);
    let n_c = decal.normal;
    let u_c = decal.tangent;
    let mode = u_view.mode;
    // every mode's colour, one picked by select(): a branch on params alone makes lavapipe
    // recompile the shader on every draw (layout.UNIFORM_SPACE)
    let k = select(in.id, u32(sb_labels[in.id]), mode == 3u);
    let index = sb_lut[k % u_view.lut_size];
    var theta_v = 0.0;
    if (u_layer.deform == 1u && texel.x != 0u) {  // the texel too: not params alone
        theta_v = deformation_angle(field_at(gbuffer_face(texel), gbuffer_bary(texel)), n_c, u_c);
    }
    var theta = decal_angle(p - decal.center, n_c, u_c) - theta_v;
    theta = theta - 6.283185307179586 * floor((theta + 3.141592653589793) / 6.283185307179586);
    let angle = lut_at((theta + 3.141592653589793) / 6.283185307179586);
    let r = radial_coordinate(p, n_p, decal.center, n_c, u_layer.estimator, u_layer.isophotic_b);
    let radius = lut_at(r / R);
    let color = select(select(radius, angle, mode == 1u), index, mode == 0u || mode == 3u);
    return vec4<f32>(color.rgb, 1.0);
}
