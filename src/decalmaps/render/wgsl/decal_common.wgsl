// What every decal method shares: the decal record, the layer parameters, the bindings that
// feed the parametrization, and decal_color(), which maps and samples one decal at one pixel.
// `direct` and `sublayers` both call decal_color(), so they differ only in which decal reaches
// which pixel, never in how a decal looks.
// #include common.wgsl
// #include param.wgsl

// #include decal_types.wgsl

@group(0) @binding(0) var<uniform> u_camera: Camera;
@group(0) @binding(1) var<uniform> u_layer: DecalParams;
@group(0) @binding(2) var<storage, read> sb_decals: array<Decal>;
@group(0) @binding(3) var t_position: texture_2d<f32>;
@group(0) @binding(4) var t_normal: texture_2d<f32>;
@group(0) @binding(5) var t_face: texture_2d<u32>;
@group(0) @binding(6) var<storage, read> sb_faces: array<u32>;
@group(0) @binding(7) var<storage, read> sb_field: array<vec4<f32>>;  // deformation field, world
@group(0) @binding(8) var t_decals: texture_2d_array<f32>;             // premultiplied, v up
@group(0) @binding(9) var smp_decals: sampler;

fn decal_radius(decal: Decal) -> f32 {
    return decal.center_radius.w * u_layer.values.z;
}

fn field_at(face: u32, bary: vec3<f32>) -> vec3<f32> {
    if (u_layer.flags.z == 1u) {
        return sb_field[face].xyz;
    }
    return bary.x * sb_field[sb_faces[3u * face]].xyz
         + bary.y * sb_field[sb_faces[3u * face + 1u]].xyz
         + bary.z * sb_field[sb_faces[3u * face + 2u]].xyz;
}

// uv of `decal` at surface point p with normal n_p, G-buffer face texel `texel`.
fn decal_uv_at(decal: Decal, p: vec3<f32>, n_p: vec3<f32>, texel: vec4<u32>) -> vec2<f32> {
    let n_c = decal.normal_image.xyz;
    let u_c = decal.tangent_opacity.xyz;
    var theta_v = 0.0;
    if (u_layer.flags.y == 1u) {
        theta_v = deformation_angle(field_at(gbuffer_face(texel), gbuffer_bary(texel)), n_c, u_c);
    }
    return decal_uv(p, n_p, decal.center_radius.xyz, n_c, u_c, decal_radius(decal),
                    u_layer.flags.x, u_layer.values.x, theta_v);
}

// Screen-space footprint of the decal map along `step`, for mip selection: the world step to
// the neighbour pixel whose surface point is nearer (so silhouettes and creases do not blow
// up the mip level), through the tangent-plane Jacobian of uv, 0.5 / R (u_c, v_c). It is the
// exact derivative of the Euclidean map on a plane and a close one elsewhere, costs two
// texture loads instead of two more parametrizations, and, being explicit, works in
// non-uniform control flow (the sub-layer mapping pass), unlike dpdx.
fn uv_gradient(decal: Decal, px: vec2<i32>, step: vec2<i32>, p: vec3<f32>) -> vec2<f32> {
    let size = vec2<i32>(textureDimensions(t_face));
    let a = clamp(px + step, vec2<i32>(0), size - 1);
    let b = clamp(px - step, vec2<i32>(0), size - 1);
    let a_ok = all(a == px + step) && textureLoad(t_face, a, 0).x != 0u;
    let b_ok = all(b == px - step) && textureLoad(t_face, b, 0).x != 0u;
    let da = textureLoad(t_position, a, 0).xyz - p;
    let db = p - textureLoad(t_position, b, 0).xyz;
    var dp = vec3<f32>(0.0);
    if (a_ok && (!b_ok || dot(da, da) <= dot(db, db))) {
        dp = da;
    } else if (b_ok) {
        dp = db;
    }
    let u_c = decal.tangent_opacity.xyz;
    return 0.5 / decal_radius(decal) * vec2<f32>(dot(dp, u_c), dot(dp, cross(decal.normal_image.xyz, u_c)));
}

// Premultiplied colour of decal `id` at pixel `px`; zero outside its mask.
fn decal_color(id: u32, px: vec2<i32>) -> vec4<f32> {
    let decal = sb_decals[id];
    let texel = textureLoad(t_face, px, 0);
    let p = textureLoad(t_position, px, 0).xyz;
    let R = decal_radius(decal);
    // the sphere mask first: most fragments of a bounding quad fail it, and it is cheap
    if (texel.x == 0u || length(p - decal.center_radius.xyz) > R) {
        return vec4<f32>(0.0);
    }
    let n_p = textureLoad(t_normal, px, 0).xyz;
    if (u_layer.flags.w == 1u && dot(n_p, decal.normal_image.xyz) < u_layer.values.y) {
        return vec4<f32>(0.0);
    }
    let uv = decal_uv_at(decal, p, n_p, texel);
    if (any(uv < vec2<f32>(0.0)) || any(uv > vec2<f32>(1.0))) {
        return vec4<f32>(0.0);
    }
    let gx = uv_gradient(decal, px, vec2<i32>(1, 0), p);
    let gy = uv_gradient(decal, px, vec2<i32>(0, 1), p);
    let color = textureSampleGrad(t_decals, smp_decals, uv, i32(decal.normal_image.w), gx, gy);
    let k = decal.tint.a * decal.tangent_opacity.w;
    return vec4<f32>(color.rgb * decal.tint.rgb * k, color.a * k);
}

struct DecalVertex {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) id: u32,
};

// The bounding quad of decal `ii`, corner `vi` (two triangles): the exact screen rectangle of
// its sphere on the view plane through the sphere's nearest depth.
fn decal_quad(vi: u32, ii: u32) -> DecalVertex {
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(0.0, 0.0), vec2<f32>(1.0, 0.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(0.0, 0.0), vec2<f32>(1.0, 1.0), vec2<f32>(0.0, 1.0));
    let k = corners[vi];
    let decal = sb_decals[ii];
    let R = decal_radius(decal);
    let cv = (u_camera.view * vec4<f32>(decal.center_radius.xyz, 1.0)).xyz;  // view
    let z = -cv.z;  // depth of the centre in front of the eye
    let near = u_camera.viewport.z;
    var out: DecalVertex;
    out.id = ii;
    let lx = cv.x * cv.x + z * z - R * R;
    let ly = cv.y * cv.y + z * z - R * R;
    if (z <= R * 1.0001 || lx <= 0.0 || ly <= 0.0) {
        // The sphere reaches behind the eye plane: cover the screen at the near plane; the
        // exact mask in the fragment shader still decides.
        out.clip = vec4<f32>(k * 2.0 - 1.0, 0.0, 1.0);
        return out;
    }
    // Exact x/z and y/z bounds of the sphere's silhouette (tangent lines from the eye in the
    // xz and yz planes of view space), laid on the plane z = zq in front of the sphere.
    let den = z * z - R * R;
    let mx = (cv.x * z + vec2<f32>(-1.0, 1.0) * R * sqrt(lx)) / den;
    let my = (cv.y * z + vec2<f32>(-1.0, 1.0) * R * sqrt(ly)) / den;
    let zq = max((z - R) * 0.9999, near * 1.0001);
    let corner = vec3<f32>(mix(mx.x, mx.y, k.x) * zq, mix(my.x, my.y, k.y) * zq, -zq);  // view
    out.clip = u_camera.proj * vec4<f32>(corner, 1.0);
    return out;
}
