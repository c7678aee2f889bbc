// The `direct` decal method: one instanced draw of camera-facing quads, each the exact
// screen-space bounding rectangle of its decal's sphere, laid on the view plane through the
// sphere's nearest depth (so every sphere point lies behind it). The depth test (less-equal) against the
// G-buffer depth culls quads where the surface is in front of the sphere before the fragment
// shader runs; the shader applies the exact sphere mask and the parametrization, samples the
// decal map and blends premultiplied "over". Instances are drawn in buffer order, which the
// CPU sorts by the decals' `order`, and WebGPU blends in primitive order: the result is
// deterministic and independent of the view.
// #include common.wgsl
// #include param.wgsl

struct Decal {
    center_radius: vec4<f32>,    // world centre, radius
    normal_image: vec4<f32>,     // unit normal n_c, image index (exact as f32 below 2^24)
    tangent_opacity: vec4<f32>,  // unit tangent u_c, opacity
    tint: vec4<f32>,             // straight-alpha multiplier
};

struct DecalParams {
    flags: vec4<u32>,   // estimator, deform (1/0), field per face (1/0), normal guard (1/0)
    values: vec4<f32>,  // isophotic b, cos(max_angle), radius scale, unused
};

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

struct DecalVertex {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) id: u32,
};

@vertex
fn vs_main(@builtin(vertex_index) vi: u32, @builtin(instance_index) ii: u32) -> DecalVertex {
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(0.0, 0.0), vec2<f32>(1.0, 0.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(0.0, 0.0), vec2<f32>(1.0, 1.0), vec2<f32>(0.0, 1.0));
    let k = corners[vi];
    let decal = sb_decals[ii];
    let R = decal.center_radius.w * u_layer.values.z;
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

fn field_at(face: u32, bary: vec3<f32>) -> vec3<f32> {
    if (u_layer.flags.z == 1u) {
        return sb_field[face].xyz;
    }
    return bary.x * sb_field[sb_faces[3u * face]].xyz
         + bary.y * sb_field[sb_faces[3u * face + 1u]].xyz
         + bary.z * sb_field[sb_faces[3u * face + 2u]].xyz;
}

@fragment
fn fs_main(in: DecalVertex) -> @location(0) vec4<f32> {
    let px = vec2<i32>(in.clip.xy);  // pixel
    let decal = sb_decals[in.id];
    let texel = textureLoad(t_face, px, 0);
    let p = textureLoad(t_position, px, 0).xyz;
    let n_p = textureLoad(t_normal, px, 0).xyz;
    let c = decal.center_radius.xyz;
    let R = decal.center_radius.w * u_layer.values.z;
    let n_c = decal.normal_image.xyz;
    let u_c = decal.tangent_opacity.xyz;
    var theta_v = 0.0;
    if (u_layer.flags.y == 1u) {
        theta_v = deformation_angle(field_at(gbuffer_face(texel), gbuffer_bary(texel)), n_c, u_c);
    }
    // uv and its screen derivatives are computed before any discard (uniform control flow)
    let uv = decal_uv(p, n_p, c, n_c, u_c, R, u_layer.flags.x, u_layer.values.x, theta_v);
    let duv_dx = dpdx(uv);
    let duv_dy = dpdy(uv);
    var inside = texel.x != 0u && length(p - c) <= R
        && all(uv >= vec2<f32>(0.0)) && all(uv <= vec2<f32>(1.0));
    if (u_layer.flags.w == 1u) {
        inside = inside && dot(n_p, n_c) >= u_layer.values.y;
    }
    if (!inside) {
        discard;
    }
    let color = textureSampleGrad(t_decals, smp_decals, uv, i32(decal.normal_image.w), duv_dx, duv_dy);
    let k = decal.tint.a * decal.tangent_opacity.w;
    return vec4<f32>(color.rgb * decal.tint.rgb * k, color.a * k);
}
