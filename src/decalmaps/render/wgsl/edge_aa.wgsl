// Edge anti-aliasing of the lit frame, at geometric edges only: silhouettes (surface against
// background, or against surface much farther away) and creases (normals turning sharply).
// Decal and colour-map edges are already filtered by their own sampling and stay untouched.
// At an edge pixel, the edge's direction comes from the luma differences to the 4 neighbours;
// a short search along the edge finds its ends, and the pixel's colour is blended with its
// neighbour across the edge by how far the pixel lies from the nearer end (the coverage a
// staircase step implies), as post-process anti-aliasing does (FXAA / MLAA family).
// #include fullscreen.wgsl

// the pixels searched along the edge each way: close ones one by one, far ones sparser (the
// search runs for every lane of a SIMD group that holds an edge pixel; its cost is the pass's)
const STEPS: array<i32, 6> = array<i32, 6>(1, 2, 3, 5, 8, 12);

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

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let px = vec2<i32>(frag.xy);
    let c = lit_at(px);
    let l = luma(c);
    let ln = luma(lit_at(px + vec2<i32>(0, -1)));
    let ls = luma(lit_at(px + vec2<i32>(0, 1)));
    let le = luma(lit_at(px + vec2<i32>(1, 0)));
    let lw = luma(lit_at(px + vec2<i32>(-1, 0)));
    let range = max(max(max(ln, ls), max(le, lw)), l) - min(min(min(ln, ls), min(le, lw)), l);
    // the cheap test first: most pixels show no visible contrast to smooth; the off switch is
    // tested with it, since lavapipe inlines a uniform tested alone and recompiles per draw
    if (u_aa.on == 0u || range < 1.0 / 32.0 || !geometric_edge(px)) {
        return c;
    }
    // luma changing vertically: the edge runs horizontally, and the pixel blends up or down
    let horizontal = abs(ln - l) + abs(ls - l) >= abs(le - l) + abs(lw - l);
    let along = select(vec2<i32>(0, 1), vec2<i32>(1, 0), horizontal);
    let l_neg = select(lw, ln, horizontal);
    let l_pos = select(le, ls, horizontal);
    let toward_pos = abs(l_pos - l) >= abs(l_neg - l);
    let across = select(-1, 1, toward_pos) * vec2<i32>(along.y, along.x);
    let l_side = select(l_neg, l_pos, toward_pos);
    let edge = 0.5 * (l + l_side);
    let threshold = 0.25 * abs(l_side - l);
    // walk both ways along the edge, on the line between the pixel's row and its neighbour's
    var ends = vec2<f32>(f32(STEPS[5]) + 1.0);
    var end_luma = vec2<f32>(edge);
    for (var k = 0; k < 2; k = k + 1) {
        let dir = select(-along, along, k == 1);
        for (var j = 0; j < 6; j = j + 1) {
            let i = STEPS[j];
            let q = px + i * dir;
            let m = 0.5 * (luma(lit_at(q)) + luma(lit_at(q + across)));
            if (abs(m - edge) >= threshold) {
                ends[k] = f32(i);
                end_luma[k] = m;
                break;
            }
        }
    }
    // the pixel lies in a run of ends.x + ends.y - 1 pixels along the edge; its distance to the
    // nearer end of the run sets the coverage of the step
    let near_end = select(1, 0, ends.x <= ends.y);
    var blend = 0.0;
    // blend only on the side of the step that the edge's end shows as covered
    if ((end_luma[near_end] - edge < 0.0) != (l - edge < 0.0)) {
        blend = 0.5 - (min(ends.x, ends.y) - 0.5) / (ends.x + ends.y - 1.0);
    }
    // steps of a pixel or two (edges near 45 degrees, thin features): blend by how much the
    // pixel differs from its 3x3 neighbourhood
    let corners = luma(lit_at(px + vec2<i32>(-1, -1))) + luma(lit_at(px + vec2<i32>(1, -1)))
        + luma(lit_at(px + vec2<i32>(-1, 1))) + luma(lit_at(px + vec2<i32>(1, 1)));
    let average = (2.0 * (ln + ls + le + lw) + corners) / 12.0;
    let sub = clamp(abs(average - l) / range, 0.0, 1.0);
    let sub_blend = 0.75 * pow((3.0 - 2.0 * sub) * sub * sub, 2.0);
    return mix(c, lit_at(px + across), max(max(blend, sub_blend), 0.0));
}
