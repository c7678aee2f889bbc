// The decal record and the per-layer parameters, shared by every decal pass.

struct Decal {
    center_radius: vec4<f32>,    // world centre, radius
    normal_image: vec4<f32>,     // unit normal n_c, image index (exact as f32 below 2^24)
    tangent_opacity: vec4<f32>,  // unit tangent u_c, opacity
    tint: vec4<f32>,             // straight-alpha multiplier
};

struct DecalParams {
    flags: vec4<u32>,   // estimator, deform (1/0), field per face (1/0), normal guard (1/0)
    values: vec4<f32>,  // isophotic b, cos(max_angle), radius scale, quad lift (quads baseline, in radii)
};
