// Edge anti-aliasing of the lit frame, at geometric edges only: silhouettes (surface against
// background, or against surface much farther away) and creases (normals turning sharply).
// Decal and colour-map edges are already filtered by their own sampling and stay untouched.
// At an edge pixel, the edge's direction comes from the luma differences to the 4 neighbours;
// a short search along the edge finds its ends, and the pixel's colour is blended with its
// neighbour across the edge by how far the pixel lies from the nearer end (the coverage a
// staircase step implies), as post-process anti-aliasing does (FXAA / MLAA family).
// It runs only at the edge pixels that the mask passes left (edge_mark.wgsl, edge_geometry.wgsl).
// #include edge_common.wgsl

// the pixels searched along the edge each way: close ones one by one, far ones sparser (the
// largest, plus one across, is how far the copy of the frame reaches: passes.EDGE_REACH)
const STEPS: array<i32, 6> = array<i32, 6>(1, 2, 3, 5, 8, 12);

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let px = vec2<i32>(frag.xy);
    let c = lit_at(px);
    let x = luma_cross(px);
    let l = x.l;
    let ln = x.n;
    let ls = x.s;
    let le = x.e;
    let lw = x.w;
    let range = x.range;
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
