// What the edge AA's passes read of a pixel: its colour and luma in the frame (a copy of the
// output) and its triangle, point and normal in the G-buffer; and their tests of a pixel that
// may lie on a geometric edge (passes.encode_edge_aa).
// #include fullscreen.wgsl

fn lit_at(px: vec2<i32>) -> vec4<f32> {
    let size = vec2<i32>(textureDimensions(t_lit));
    return textureLoad(t_lit, clamp(px, vec2<i32>(0), size - 1), 0);
}

fn luma(c: vec4<f32>) -> f32 {
    return dot(c.rgb, vec3<f32>(0.299, 0.587, 0.114));
}

fn face_at(px: vec2<i32>) -> u32 {
    let size = vec2<i32>(textureDimensions(t_face));
    return textureLoad(t_face, clamp(px, vec2<i32>(0), size - 1), 0).x;
}

// The lumas of the pixel (l) and of its 4 neighbours (north, south, east, west), and the
// largest difference among those 5 (range).
struct Cross {
    l: f32,
    n: f32,
    s: f32,
    e: f32,
    w: f32,
    range: f32,
}

fn luma_cross(px: vec2<i32>) -> Cross {
    var x: Cross;
    x.l = luma(lit_at(px));
    x.n = luma(lit_at(px + vec2<i32>(0, -1)));
    x.s = luma(lit_at(px + vec2<i32>(0, 1)));
    x.e = luma(lit_at(px + vec2<i32>(1, 0)));
    x.w = luma(lit_at(px + vec2<i32>(-1, 0)));
    x.range = max(max(max(x.n, x.s), max(x.e, x.w)), x.l) - min(min(min(x.n, x.s), min(x.e, x.w)), x.l);
    return x;
}

// Whether the pixel (triangle `f`, point at distance `d`, normal `n`) and its neighbour at `o`
// lie across a geometric edge: surface against background, or two triangles with a depth jump
// or a crease between them (pixels of one triangle never are).
fn across_edge(px: vec2<i32>, o: vec2<i32>, f: u32, n: vec3<f32>, d: f32) -> bool {
    let q = clamp(px + o, vec2<i32>(0), vec2<i32>(textureDimensions(t_face)) - 1);
    let fq = textureLoad(t_face, q, 0).x;
    if ((f == 0u) != (fq == 0u)) {
        return true;
    }
    if (f == 0u || fq == f) {
        return false;
    }
    let dq = distance(textureLoad(t_position, q, 0).xyz, u_camera.eye);
    let nq = textureLoad(t_normal, q, 0).xyz;
    return abs(dq - d) > 0.02 * d || dot(n, nq) < 0.7;
}

// Whether the pixel lies on a geometric edge: across from one of its four neighbours.
fn geometric_edge(px: vec2<i32>) -> bool {
    let f = face_at(px);
    var n = vec3<f32>(0.0);
    var d = 0.0;
    if (f != 0u) {
        n = textureLoad(t_normal, px, 0).xyz;
        d = distance(textureLoad(t_position, px, 0).xyz, u_camera.eye);
    }
    return across_edge(px, vec2<i32>(1, 0), f, n, d) || across_edge(px, vec2<i32>(-1, 0), f, n, d)
        || across_edge(px, vec2<i32>(0, 1), f, n, d) || across_edge(px, vec2<i32>(0, -1), f, n, d);
}
