// What every decal method shares: the decal record, the layer parameters, the bindings that
// feed the parametrization, and decal_color(), which maps and samples one decal at one pixel.
// `direct` and `sublayers` both call decal_color(), so they differ only in which decal reaches
// which pixel, never in how a decal looks.
// #include common.wgsl
// #include param.wgsl
// #include decal_bounds.wgsl

// select(), not if: a branch on params alone makes lavapipe recompile the shader on every
// draw (layout.UNIFORM_SPACE); a per-face field is read at vertex ids too (clamped), unused.
fn field_at(face: u32, bary: vec3<f32>) -> vec3<f32> {
    let per_vertex = bary.x * sb_field[sb_faces[3u * face]].xyz
         + bary.y * sb_field[sb_faces[3u * face + 1u]].xyz
         + bary.z * sb_field[sb_faces[3u * face + 2u]].xyz;
    return select(per_vertex, sb_field[face].xyz, u_layer.deform_per_face == 1u);
}

// uv of `decal` (radius R this frame) at surface point p with normal n_p, G-buffer face texel
// `texel`, and the deformation angle thetaV used (0 without deformation): vec3(u, v, thetaV).
// The helpers named *_r take this frame's radius: the raster pass computes it (and the event
// fade) once per decal in the vertex stage, since lavapipe would evaluate the zoom law's pow for
// every fragment; the others call them with decal_radius().
fn decal_uvt_r(decal: Decal, R: f32, p: vec3<f32>, n_p: vec3<f32>, texel: vec4<u32>) -> vec3<f32> {
    let n_c = decal.normal;
    let u_c = decal.tangent;
    var theta_v = 0.0;
    // the test reads the texel too (a surface wherever the uv is used): a test of params alone
    // makes lavapipe recompile the shader on every draw (layout.UNIFORM_SPACE)
    if (u_layer.deform == 1u && texel.x != 0u) {
        theta_v = deformation_angle(field_at(gbuffer_face(texel), gbuffer_bary(texel)), n_c, u_c);
    }
    let uv = decal_uv(p, n_p, decal.center, n_c, u_c, R, u_layer.estimator, u_layer.isophotic_b, theta_v);
    return vec3<f32>(uv, theta_v);
}

fn decal_uv_at(decal: Decal, p: vec3<f32>, n_p: vec3<f32>, texel: vec4<u32>) -> vec2<f32> {
    return decal_uvt_r(decal, decal_radius(decal), p, n_p, texel).xy;
}

// Screen-space footprint of the decal map along `step`, for mip selection: the world step to
// the neighbour pixel whose surface point is nearer (so silhouettes and creases do not blow
// up the mip level), through the tangent-plane Jacobian of uv, 0.5 / R (u_c, v_c). It is the
// exact derivative of the Euclidean map on a plane and a close one elsewhere, costs two
// texture loads instead of two more parametrizations, and, being explicit, works in
// non-uniform control flow (the sub-layer mapping pass), unlike dpdx.
fn uv_gradient(decal: Decal, R: f32, px: vec2<i32>, step: vec2<i32>, p: vec3<f32>) -> vec2<f32> {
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
    let u_c = decal.tangent;
    return 0.5 / R * vec2<f32>(dot(dp, u_c), dot(dp, cross(decal.normal, u_c)));
}

// The G-buffer at pixel `px` and whether it lies in decal `decal`'s sphere (and passes the
// optional normal guard): the first step of every decal shader.
struct PixelPoint {
    texel: vec4<u32>,
    p: vec3<f32>,    // world
    n_p: vec3<f32>,  // world, unit
    inside: bool,
};

fn pixel_point(decal: Decal, px: vec2<i32>) -> PixelPoint {
    var out: PixelPoint;
    out.texel = textureLoad(t_face, px, 0);
    out.p = textureLoad(t_position, px, 0).xyz;
    out.n_p = textureLoad(t_normal, px, 0).xyz;
    out.inside = out.texel.x != 0u && length(out.p - decal.center) <= decal_radius(decal)
        && normal_guard(decal, out.n_p);
    return out;
}

struct DecalHit {
    texel: vec4<f32>,    // the decal map sampled at the pixel (premultiplied), zero outside
    theta_v: f32,        // deformation angle at the pixel
    n_p: vec3<f32>,      // surface normal at the pixel
};

// Decal `decal` (radius R this frame) at pixel `px`, whose G-buffer texel, point and normal are
// given and lie in its mask: the parametrization and the filtered texel (zero outside the
// decal's square).
fn decal_sample_r(decal: Decal, R: f32, px: vec2<i32>, texel: vec4<u32>, p: vec3<f32>, n_p: vec3<f32>) -> DecalHit {
    var hit: DecalHit;
    hit.texel = vec4<f32>(0.0);
    hit.theta_v = 0.0;
    hit.n_p = n_p;
    let uvt = decal_uvt_r(decal, R, p, n_p, texel);
    let uv = uvt.xy;
    if (any(uv < vec2<f32>(0.0)) || any(uv > vec2<f32>(1.0))) {
        return hit;
    }
    hit.theta_v = uvt.z;
    let gx = uv_gradient(decal, R, px, vec2<i32>(1, 0), p);
    let gy = uv_gradient(decal, R, px, vec2<i32>(0, 1), p);
    hit.texel = textureSampleLevel(t_decals, smp_decals, uv, i32(decal.image), decal_lod(gx, gy));
    return hit;
}

fn decal_sample(decal: Decal, px: vec2<i32>, texel: vec4<u32>, p: vec3<f32>, n_p: vec3<f32>) -> DecalHit {
    return decal_sample_r(decal, decal_radius(decal), px, texel, p, n_p);
}

// The mip level of a footprint (gx, gy) in uv per pixel: log2 of its longer side in level-0
// texels, the isotropic formula of the Vulkan and WebGPU specs, computed here rather than left
// to textureSampleGrad, whose level the specs let drivers approximate; the page (SwiftShader)
// and the Python renderer (lavapipe) then blend the same two levels with the same weight.
fn decal_lod(gx: vec2<f32>, gy: vec2<f32>) -> f32 {
    let texels = f32(textureDimensions(t_decals, 0).x);
    return log2(max(max(length(gx), length(gy)) * texels, 1e-8));
}

// The optional normal guard: false where the surface turns away from the decal's normal by
// more than max_angle.
fn normal_guard(decal: Decal, n_p: vec3<f32>) -> bool {
    return !(u_layer.normal_guard == 1u && dot(n_p, decal.normal) < u_layer.cos_max_angle);
}

// Decal `id` (radius R this frame) at pixel `px`: the sphere mask, the parametrization and
// the filtered texel.
fn decal_hit_r(id: u32, R: f32, px: vec2<i32>) -> DecalHit {
    let decal = sb_decals[id];
    var hit: DecalHit;
    hit.texel = vec4<f32>(0.0);
    hit.theta_v = 0.0;
    let texel = textureLoad(t_face, px, 0);
    let p = textureLoad(t_position, px, 0).xyz;
    // the sphere mask first: most fragments of a bounding quad fail it, and it is cheap
    if (texel.x == 0u || length(p - decal.center) > R) {
        return hit;
    }
    let n_p = textureLoad(t_normal, px, 0).xyz;
    hit.n_p = n_p;
    if (!normal_guard(decal, n_p)) {
        return hit;
    }
    return decal_sample_r(decal, R, px, texel, p, n_p);
}

fn decal_hit(id: u32, px: vec2<i32>) -> DecalHit {
    return decal_hit_r(id, decal_radius(sb_decals[id]), px);
}

// A decal's opacity this frame: its tint's alpha, its opacity and its event's fade.
fn decal_opacity(decal: Decal) -> f32 {
    return decal.tint.a * decal.opacity * event_fade(u_layer.events, decal.time);
}

// A decal's texel as the colour it adds: tinted and weighted by opacity k, premultiplied.
fn decal_tinted_by(decal: Decal, t: vec4<f32>, k: f32) -> vec4<f32> {
    return vec4<f32>(t.rgb * decal.tint.rgb * k, t.a * k);
}

fn decal_tinted(decal: Decal, t: vec4<f32>) -> vec4<f32> {
    return decal_tinted_by(decal, t, decal_opacity(decal));
}

// Premultiplied colour of decal `id` at pixel `px`; zero outside its mask.
fn decal_color(id: u32, px: vec2<i32>) -> vec4<f32> {
    return decal_tinted(sb_decals[id], decal_hit(id, px).texel);
}

// A normal-map decal at pixel `px`: the world-space normal it sets (premultiplied by its
// opacity, for blending into the shading normal). The map's RGB encode the normal in the
// decal's image frame (x along +u, y along +v, z along the surface normal) as 0.5 + 0.5 n;
// the frame is the decal's, carried to the tangent plane at the pixel and turned with the
// deformation, so the bumps follow the decal as its colours would.
fn decal_normal(id: u32, px: vec2<i32>) -> vec4<f32> {
    let decal = sb_decals[id];
    let hit = decal_hit(id, px);
    let a = hit.texel.a * decal_opacity(decal);
    if (hit.texel.a <= 0.0) {
        return vec4<f32>(0.0);
    }
    let n_map = hit.texel.rgb / hit.texel.a * 2.0 - 1.0;
    let n_p = hit.n_p;
    let u_c = decal.tangent;
    var u_p = u_c - dot(u_c, n_p) * n_p;
    u_p = select(normalize(cross(n_p, vec3<f32>(0.0, 0.0, 1.0)) + vec3<f32>(1e-6, 0.0, 0.0)), normalize(u_p),
                 dot(u_p, u_p) > 1e-12);
    let v_p = cross(n_p, u_p);
    let u_img = cos(hit.theta_v) * u_p + sin(hit.theta_v) * v_p;
    let v_img = cross(n_p, u_img);
    let n = normalize(n_map.x * u_img + n_map.y * v_img + n_map.z * n_p);
    return vec4<f32>(n * a, a);
}

// Corner `vi` (0..5, two triangles) of a unit square, in [0, 1]^2.
fn quad_corner(vi: u32) -> vec2<f32> {
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(0.0, 0.0), vec2<f32>(1.0, 0.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(0.0, 0.0), vec2<f32>(1.0, 1.0), vec2<f32>(0.0, 1.0));
    return corners[vi];
}

struct DecalVertex {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) id: u32,
    @location(1) @interpolate(flat) radius: f32,   // this frame's (the zoom law applied), world
    @location(2) @interpolate(flat) opacity: f32,  // decal_opacity(): tint alpha, opacity, fade
};

// The bounding quad of decal `ii`, corner `vi` (two triangles): the exact screen rectangle of
// its sphere on the view plane through the sphere's nearest depth.
fn decal_quad(vi: u32, ii: u32) -> DecalVertex {
    let k = quad_corner(vi);
    let decal = sb_decals[ii];
    let b = decal_bounds(decal);
    var out: DecalVertex;
    out.id = ii;
    out.radius = decal_radius(decal);
    out.opacity = decal_opacity(decal);
    if (b.full) {
        // the exact mask in the fragment shader still decides
        out.clip = vec4<f32>(k * 2.0 - 1.0, 0.0, 1.0);
        return out;
    }
    let corner = vec3<f32>(mix(b.tan_x.x, b.tan_x.y, k.x) * b.zq, mix(b.tan_y.x, b.tan_y.y, k.y) * b.zq, -b.zq);  // view
    out.clip = u_camera.proj * vec4<f32>(corner, 1.0);
    return out;
}
