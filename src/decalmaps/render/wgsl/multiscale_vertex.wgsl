// Multiscale decals: the direct method's bounding quads over the records of every level of a
// hierarchy. The vertex stage gives each record a weight from how close its level's spacing,
// projected at the record's depth, is to the target spacing in pixels: 1 at the target, falling
// linearly to 0 one level step away in log spacing, so neighbouring levels cross-fade (their
// weights sum to one); the coarsest level stays where the view is farther than it needs, the
// finest where it is nearer. Every centre of a level is also in the next one (the levels nest),
// and the finer record is drawn over the coarser: the coarser is drawn at w_l / (1 - w_next), so
// the two composite to w_l of the coarse aggregate plus w_next of the fine one with no dip in
// coverage, while the centres new to the finer level fade in between. In the cross-fade band
// every record is drawn `size * target` pixels across (its radius scaled by target / its
// projected spacing, at most one step), so a shared centre's two records coincide and only the
// colour changes. Weights and radii depend only on the camera and the record: they change
// continuously with the zoom (nothing pops) and differ across the frame with depth (per
// region). A record of weight 0 gets a quad outside the clip volume and costs no fragment.
// numpy twin: decalmaps.decals.multiscale.level_view. This file is the vertex stage, shared by the
// drawing pass (decal_multiscale.wgsl) and the page's picking (decal_multiscale_pick.wgsl).
//
// u_multiscale: target spacing (frame pixels), number of levels,
//              log2 of the spacing factor between neighbouring levels.
// sb_levels[i]: x = level of record i, y = its level's spacing, z = the next level's spacing
//               (0 at the finest), both in world units.
// #include decal_common.wgsl

struct MultiscaleVertex {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) id: u32,
    @location(1) @interpolate(flat) alpha: f32,
    @location(2) @interpolate(flat) radius: f32,  // the record's sphere radius this frame, world
};

// The weight of a level whose spacing projects to `spacing_px`, given whether it is the
// coarsest or the finest.
fn level_tent(spacing_px: f32, level: f32) -> f32 {
    let x = log2(max(spacing_px, 1e-30) / u_multiscale.target_px) / u_multiscale.log2_step;
    var w = clamp(1.0 - abs(x), 0.0, 1.0);
    if (level == 0.0 && x < 0.0) {
        w = 1.0;  // the coarsest level where even it is denser than the target
    }
    if (level == u_multiscale.levels - 1.0 && x > 0.0) {
        w = 1.0;  // the finest level where even it is sparser
    }
    return w;
}

// (alpha, radius factor) of record `ii` in this view.
fn level_view(ii: u32) -> vec2<f32> {
    let rec = sb_levels[ii];
    let c = sb_decals[ii].center;  // world
    let depth = -(u_camera.view * vec4<f32>(c, 1.0)).z;  // view depth of the centre
    let focal = u_camera.proj[1][1] * 0.5 * u_camera.viewport.y;  // frame pixels per unit at depth 1
    let px = rec.y * focal / max(depth, u_camera.near);
    let w = level_tent(px, rec.x);
    // a centre nearer than the near plane (or behind the eye) is not shown: its sphere's bounds
    // would be the whole screen, and the finest level's weight there is 1
    var alpha = select(0.0, w, depth >= u_camera.near);
    if (rec.z > 0.0) {
        let w_next = level_tent(rec.z * focal / depth, rec.x + 1.0);
        alpha = select(0.0, clamp(w / max(1.0 - w_next, 1e-6), 0.0, 1.0), depth >= u_camera.near);
    }
    let step = exp2(u_multiscale.log2_step);
    return vec2<f32>(alpha, min(u_multiscale.target_px / max(px, 1e-30), step));
}

@vertex
fn vs_main(@builtin(vertex_index) vi: u32, @builtin(instance_index) ii: u32) -> MultiscaleVertex {
    var out: MultiscaleVertex;
    out.id = ii;
    let v = level_view(ii);
    out.alpha = v.x;
    var decal = sb_decals[ii];
    decal.radius = decal.radius * v.y;
    out.radius = decal.radius;
    if (out.alpha <= 0.0) {
        out.clip = vec4<f32>(2.0, 2.0, 2.0, 1.0);  // clip: outside the volume, no fragment
        return out;
    }
    let k = quad_corner(vi);
    let b = decal_bounds(decal);
    if (b.full) {
        out.clip = vec4<f32>(k * 2.0 - 1.0, 0.0, 1.0);  // the exact mask in the fragment stage decides
        return out;
    }
    let corner = vec3<f32>(mix(b.tan_x.x, b.tan_x.y, k.x) * b.zq, mix(b.tan_y.x, b.tan_y.y, k.y) * b.zq, -b.zq);  // view
    out.clip = u_camera.proj * vec4<f32>(corner, 1.0);
    return out;
}

