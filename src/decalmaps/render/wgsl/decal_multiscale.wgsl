// Multiscale decals: the direct method's bounding quads over the records of every level of a
// hierarchy, each weighted in the vertex stage by how close its level's spacing, projected at
// the record's depth, is to the target spacing in pixels. The weight is 1 where the projected
// spacing is the target and falls linearly to 0 one level step away in log spacing, so two
// neighbouring levels cross-fade (their weights sum to one); the coarsest level stays where the
// view is farther than it needs, the finest where it is nearer. It depends only on the camera
// and the record, so a record's weight changes continuously with the zoom (nothing pops) and
// differs across the frame with depth (per region). A record of weight 0 gets a quad outside the
// clip volume and costs no fragment. numpy twin: decalmaps.decals.multiscale.level_weights.
//
// u_multiscale.values: x = target spacing (frame pixels), y = number of levels,
//                      z = log2 of the spacing factor between neighbouring levels.
// sb_levels[i]: x = level of record i, y = its level's spacing (world units).
// #include decal_common.wgsl

struct MultiscaleVertex {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) id: u32,
    @location(1) @interpolate(flat) weight: f32,
};

// How much of record `ii` shows in this view, in [0, 1].
fn level_weight(ii: u32) -> f32 {
    let rec = sb_levels[ii];
    let c = sb_decals[ii].center_radius.xyz;  // world
    let depth = max(-(u_camera.view * vec4<f32>(c, 1.0)).z, u_camera.viewport.z);  // view depth, >= near
    let focal = u_camera.proj[1][1] * 0.5 * u_camera.viewport.y;  // pixels per unit of view height at depth 1
    let spacing_px = rec.y * focal / depth;
    let x = log2(max(spacing_px, 1e-30) / u_multiscale.values.x) / u_multiscale.values.z;
    var w = clamp(1.0 - abs(x), 0.0, 1.0);
    if (rec.x == 0.0 && x < 0.0) {
        w = 1.0;  // the coarsest level where even it is denser than the target
    }
    if (rec.x == u_multiscale.values.y - 1.0 && x > 0.0) {
        w = 1.0;  // the finest level where even it is sparser
    }
    return w;
}

@vertex
fn vs_main(@builtin(vertex_index) vi: u32, @builtin(instance_index) ii: u32) -> MultiscaleVertex {
    var out: MultiscaleVertex;
    out.id = ii;
    out.weight = level_weight(ii);
    if (out.weight <= 0.0) {
        out.clip = vec4<f32>(2.0, 2.0, 2.0, 1.0);  // clip: outside the volume, no fragment
        return out;
    }
    out.clip = decal_quad(vi, ii).clip;
    return out;
}

@fragment
fn fs_main(in: MultiscaleVertex) -> @location(0) vec4<f32> {
    // premultiplied: scaling the whole colour by the weight fades the decal
    return decal_color(in.id, vec2<i32>(in.clip.xy)) * in.weight;
}
