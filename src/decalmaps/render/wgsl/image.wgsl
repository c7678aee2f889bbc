// Image layer: a full-screen pass that drapes one image over the surface. Each pixel's image
// coordinate comes from its G-buffer texel: the mesh's texture coordinates interpolated with
// the barycentrics (u_image.by_uv == 1), or latitude / longitude of its world point about the
// globe's centre (by_uv == 0, computed per pixel, so nothing is interpolated across the date
// line). The mip level comes from explicit gradients: the coordinate at the neighbour pixel on
// the same side of a silhouette (as decal_common's uv_gradient does), with longitude steps
// wrapped into [-1/2, 1/2], so neither silhouettes nor the date line blow up the footprint.
// Image coordinates (s, t): s to the right, t down, (0, 0) the image's top-left corner.
// #include fullscreen.wgsl

const PI: f32 = 3.14159265358979;

// Both coordinates, one picked by select(): a branch on params alone makes lavapipe recompile the
// shader on every draw (layout.UNIFORM_SPACE). The texel cannot join the test: every caller has
// tested it already, so the compiler folds it away (measured: 1.4 MB a frame).
fn image_coord(px: vec2<i32>, texel: vec4<u32>) -> vec2<f32> {
    let face = gbuffer_face(texel);
    let b = gbuffer_bary(texel);
    let uv = b.x * sb_uv[sb_faces[3u * face]] + b.y * sb_uv[sb_faces[3u * face + 1u]]
           + b.z * sb_uv[sb_faces[3u * face + 2u]];
    let d = textureLoad(t_position, px, 0).xyz - u_image.center;  // world
    let lat = asin(clamp(d.z / max(length(d), 1e-30), -1.0, 1.0));
    let lon = atan2(d.y, d.x);
    return select(vec2<f32>((lon + PI) / (2.0 * PI), 0.5 - lat / PI), vec2<f32>(uv.x, 1.0 - uv.y), u_image.by_uv == 1u);
}

fn coord_step(a: vec2<f32>, b: vec2<f32>) -> vec2<f32> {
    let s = a - b;
    return select(vec2<f32>(s.x - round(s.x), s.y), s, u_image.by_uv == 1u);  // longitude wraps
}

fn coord_gradient(px: vec2<i32>, step: vec2<i32>, st: vec2<f32>) -> vec2<f32> {
    let size = vec2<i32>(textureDimensions(t_face));
    let a = px + step;
    let b = px - step;
    var best = vec2<f32>(0.0);
    var found = false;
    if (all(a >= vec2<i32>(0)) && all(a < size)) {
        let ta = textureLoad(t_face, a, 0);
        if (ta.x != 0u) {
            best = coord_step(image_coord(a, ta), st);
            found = true;
        }
    }
    if (all(b >= vec2<i32>(0)) && all(b < size)) {
        let tb = textureLoad(t_face, b, 0);
        if (tb.x != 0u) {
            let g = coord_step(st, image_coord(b, tb));
            if (!found || dot(g, g) < dot(best, best)) {
                best = g;
            }
        }
    }
    return best;
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let px = vec2<i32>(frag.xy);
    let texel = textureLoad(t_face, px, 0);
    if (texel.x == 0u) {
        return vec4<f32>(0.0);  // blends as a no-op
    }
    let st = image_coord(px, texel);
    let gx = coord_gradient(px, vec2<i32>(1, 0), st);
    let gy = coord_gradient(px, vec2<i32>(0, 1), st);
    return textureSampleGrad(t_image, smp_image, st, gx, gy) * u_image.opacity;
}
