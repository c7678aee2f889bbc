// Point layer: screen-space discs of a fixed size in pixels at surface points (fire detections,
// sample sites). Each point is lifted towards the eye by its own footprint so nearby surface
// relief does not cut it, then depth-tested (less-equal) against the surface: points behind
// the surface stay hidden. Premultiplied "over" into the albedo, so lighting shades them too.
// #include common.wgsl
// #include frame.wgsl

struct PointVertex {
    @builtin(position) clip: vec4<f32>,
    @location(0) local: vec2<f32>,                       // [-1, 1]^2 over the quad
    @location(1) @interpolate(flat) color: vec4<f32>,
    @location(2) @interpolate(flat) size: f32,           // diameter in pixels
};

@vertex
fn vs_main(@builtin(vertex_index) vi: u32, @builtin(instance_index) ii: u32) -> PointVertex {
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, -1.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, 1.0), vec2<f32>(-1.0, 1.0));
    let k = corners[vi];
    let pt = sb_points[ii];
    // +1 pixel for the anti-aliased rim
    let size = pt.size * u_points.size_scale / zoom_factor(u_points.zoom) + 1.0;
    let p = pt.position;
    let to_eye = u_camera.eye - p;
    let dist = length(to_eye);
    // world size of one pixel at this distance (vertical field of view from the projection)
    let px_world = 2.0 * dist / (u_camera.proj[1][1] * u_camera.viewport.y);
    // never lift past the near plane: at most half way from the point's depth to it
    let depth = -(u_camera.view * vec4<f32>(p, 1.0)).z;
    let lift = min(px_world * size, 0.5 * max(depth - u_camera.near, 0.0));
    let lifted = p + to_eye / dist * lift;
    var clip = u_camera.view_proj * vec4<f32>(lifted, 1.0);
    let ndc_offset = k * size / u_camera.viewport;  // half-size in NDC = size / 2 px * 2 / viewport
    clip = vec4<f32>(clip.xy + ndc_offset * clip.w, clip.zw);
    var out: PointVertex;
    out.clip = clip;
    out.local = k;
    out.color = vec4<f32>(pt.color.rgb, pt.color.a * event_fade(u_points.events, pt.time));
    out.size = size;
    return out;
}

@fragment
fn fs_main(in: PointVertex) -> @location(0) vec4<f32> {
    let r = length(in.local) * 0.5 * in.size;          // pixels from the centre
    let coverage = clamp(0.5 * (in.size - 1.0) - r + 0.5, 0.0, 1.0);
    let a = in.color.a * coverage;
    return vec4<f32>(in.color.rgb * a, a);
}
