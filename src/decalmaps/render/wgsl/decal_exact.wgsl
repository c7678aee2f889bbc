// Exact decals (decals/exact.py): each decal's mesh patch drawn as geometry, the classic mesh
// decal. A corner reads the surface vertex it stands on from the surface's own position buffer
// and transforms it exactly as the G-buffer pass does (@invariant), so its depth equals the
// G-buffer's bit for bit and the less-equal test keeps the visible surface only. The geodesic
// polar coordinates (x, y) = r (cos theta, sin theta) / R, stored per patch vertex, are
// interpolated by the rasteriser; the decal map is sampled like the direct pass's decals (the
// same tint, opacity and premultiplied blending; the mip level from the screen derivatives of
// the interpolated uv). Decals are laid out in draw order and WebGPU blends in primitive order.
// #include decal_common.wgsl

struct ExactVertex {
    @builtin(position) @invariant clip: vec4<f32>,
    @location(0) xy: vec2<f32>,
    @location(1) world: vec3<f32>,
    @location(2) @interpolate(flat) id: u32,
};

@vertex
fn vs_main(@builtin(vertex_index) vi: u32) -> ExactVertex {
    // sb_exact[corner]: x, y (over R), the surface vertex, the decal (both bitcast u32)
    let e = sb_exact[vi];
    let p = sb_positions[bitcast<u32>(e.z)].xyz;
    var out: ExactVertex;
    out.clip = u_camera.view_proj * vec4<f32>(p, 1.0);
    out.xy = e.xy;
    out.world = p;
    out.id = bitcast<u32>(e.w);
    return out;
}

@fragment
fn fs_main(in: ExactVertex) -> @location(0) vec4<f32> {
    let decal = sb_decals[in.id];
    // the zoom law scales R: the geodesic coordinates over the radius of this frame
    let uv = 0.5 + 0.5 * in.xy / zoom_factor(u_layer.zoom);
    // sampled before any branch: implicit derivatives need uniform control flow
    let t = textureSample(t_decals, smp_decals, uv, i32(decal.image));
    let inside = all(uv >= vec2<f32>(0.0)) && all(uv <= vec2<f32>(1.0))
        && length(in.world - decal.center) <= decal_radius(decal);
    return select(vec4<f32>(0.0), decal_tinted(decal, t), inside);
}
