// The decal parametrization (paper Sec. 3), the WGSL twin of decalmaps/param.py.
// All vectors are in world space; n_c, u_c, n_p are unit vectors.
// Change one file, change the other: the tests compare them pixel by pixel.

// Below this |q_c - q_p| the cosine estimator uses its Taylor series about the midpoint;
// the difference quotient cancels catastrophically in float32.

// (asin qc - asin qp) / (qc - qp), continuous through qc = qp. Written with select(), not
// if/else, so callers stay in uniform control flow (dpdx follows).
fn asin_quotient(qc_in: f32, qp_in: f32) -> f32 {
    let qc = clamp(qc_in, -1.0, 1.0);
    let qp = clamp(qp_in, -1.0, 1.0);
    let delta = qc - qp;
    let m = 0.5 * (qc + qp);
    let one_m2 = max(1.0 - m * m, 1e-12);
    let series = inverseSqrt(one_m2) + (1.0 + 2.0 * m * m) / pow(one_m2, 2.5) * delta * delta / 24.0;
    let small = abs(delta) < COSINE_SERIES_THRESHOLD;
    let quotient = (asin(qc) - asin(qp)) / select(delta, 1.0, small);
    return select(quotient, series, small);
}

// Ours: arc length of the parabola tangent to T_c at c through p (exact on the paper's
// osculating paraboloid; the Euclidean distance on a plane). See param.parabolic_arc.
fn parabolic_arc(d: vec3<f32>, n_c: vec3<f32>) -> f32 {
    let h = dot(d, n_c);
    let a = length(d - h * n_c);
    let s = 2.0 * abs(h) / max(a, 1e-30);
    // asinh(s) / s by its series below 0.05 (error < 2e-12): float32 asinh loses digits there
    let s2 = s * s;
    let series = 1.0 + s2 * (-1.0 / 6.0 + s2 * (3.0 / 40.0 - s2 * 5.0 / 112.0));
    let ratio = select(series, asinh(s) / max(s, 1e-30), s > PARABOLIC_SERIES_THRESHOLD);
    return select(abs(h), 0.5 * (sqrt(a * a + 4.0 * h * h) + a * ratio), a > 0.0);
}

// Ours: arc length of the circle tangent to T_c at c through p (exact on spheres; no normal at
// p needed). See param.circular_arc.
fn circular_arc(d: vec3<f32>, n_c: vec3<f32>) -> f32 {
    let L = length(d);
    let s = clamp(abs(dot(d, n_c)) / max(L, 1e-30), 0.0, 1.0);
    let s2 = s * s;
    let series = 1.0 + s2 * (1.0 / 6.0 + s2 * (3.0 / 40.0 + s2 * 5.0 / 112.0));
    return L * select(series, asin(s) / max(s, 1e-30), s > CIRCULAR_SERIES_THRESHOLD);
}

fn radial_coordinate(p: vec3<f32>, n_p: vec3<f32>, c: vec3<f32>, n_c: vec3<f32>,
                     estimator: u32, b: f32) -> f32 {
    let d = p - c;
    let L = length(d);
    let w = clamp(1.0 - dot(n_p, n_c), 0.0, 2.0);
    let isophotic = L * (1.0 + select(0.0, pow(w, b), w > 0.0));
    let safe_L = max(L, 1e-30);
    let cosine = select(0.0, L * asin_quotient(dot(n_c, d) / safe_L, dot(n_p, d) / safe_L), L > 0.0);
    let parabolic = parabolic_arc(d, n_c);
    let circular = circular_arc(d, n_c);
    return select(select(select(select(L, cosine, estimator == ESTIMATOR_COSINE), isophotic,
                                estimator == ESTIMATOR_ISOPHOTIC), parabolic, estimator == ESTIMATOR_PARABOLIC),
                  circular, estimator == ESTIMATOR_CIRCULAR);
}

// theta0: angle of d = p - c projected on the tangent plane, from u_c towards v_c = n_c x u_c.
fn decal_angle(d: vec3<f32>, n_c: vec3<f32>, u_c: vec3<f32>) -> f32 {
    return atan2(dot(d, cross(n_c, u_c)), dot(d, u_c));
}

// thetaV: signed angle in T_c from u_c to V(p) projected on T_c; 0 where the projection vanishes.
fn deformation_angle(V: vec3<f32>, n_c: vec3<f32>, u_c: vec3<f32>) -> f32 {
    let x = dot(V, u_c);
    let y = dot(V, cross(n_c, u_c));
    return select(0.0, atan2(y, x), x * x + y * y > 1e-12 * max(dot(V, V), 1e-30));
}

// uv = 0.5 + 0.5 r (cos theta, sin theta) / R with theta = theta0 - thetaV (docs/conventions.md).
fn decal_uv(p: vec3<f32>, n_p: vec3<f32>, c: vec3<f32>, n_c: vec3<f32>, u_c: vec3<f32>, R: f32,
            estimator: u32, b: f32, theta_v: f32) -> vec2<f32> {
    let r = radial_coordinate(p, n_p, c, n_c, estimator, b);
    let theta = decal_angle(p - c, n_c, u_c) - theta_v;
    return vec2<f32>(0.5) + 0.5 * r * vec2<f32>(cos(theta), sin(theta)) / R;
}
