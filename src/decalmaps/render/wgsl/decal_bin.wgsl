// The tiled form of the `direct` method, part 1: bin the decals into screen tiles, each tile's
// list in descending id (front-most first in draw order) by construction, without a sort.
//
// The decals are cut into CHUNKS runs of consecutive ids, and every tile's list into CHUNKS
// ranges, the run of the highest ids first. A range is filled by one invocation that walks its
// run from the highest id down, so the whole list comes out in descending order, whatever order
// the GPU runs the invocations in (a bitonic sort of each list, the step this replaces, cost
// 70% of a 200K-decal frame on lavapipe: docs/methods.md).
//
// box_main   - one workgroup per tile: the bounding box of the tile's visible surface points
//              (the G-buffer's positions), the tile's only points a decal can cover;
// count_main - each decal adds 1 to its run's counter in every tile its sphere's screen bounds
//              touch and whose box its sphere meets (rw_cursor: CHUNKS counters per tile);
// scan_main  - one workgroup turns the counters, in place, into each (tile, run)'s start in the
//              entry list, writes each tile's start (rw_offsets), the total after them and,
//              after the total, the raster form's indirect draw (6 vertices, all decals where
//              the total overflows the list's capacity, else none): the frame never waits on the
//              GPU to size the list (tiled_pass.py);
// fill_main  - invocation c walks run c from its highest id down and writes each decal's id
//              into its range of each of its tiles.
// The scan writes the cursors afresh each time, so a layer drawn twice in one frame (inside a
// lens too) fills its lists twice alike. Where the total overflows the capacity, fill drops
// what does not fit, the resolve pass draws nothing and the indirect raster draw draws the layer.
// The screen bounds are decal_bounds(), the same as the raster form's quads, widened by a pixel;
// of the tiles they touch, a decal joins those whose box its sphere meets: a tile's list is a
// superset of the decals whose exact mask can hold at its pixels. The box test drops what the
// screen bounds alone keep: decals on hidden surface (the far side, about half of them) and
// decals whose rectangle's corner only grazes the tile. On the Table 1 bunny it shortens the
// lists threefold, and a pixel's walk to its first covering decal from 9.4 tests to 3.3 (50K
// and 200K decals alike: docs/methods.md).
// #include decal_bounds.wgsl

const WG: u32 = 64u;
// runs of decals, and ranges per tile (tiled_pass.CHUNKS): the fill's parallelism, at the cost
// of 4 * CHUNKS bytes of counters per tile
const CHUNKS: u32 = 128u;

fn flat_id(gid: vec3<u32>, groups: vec3<u32>) -> u32 {
    return gid.x + gid.y * groups.x * WG;
}

fn pixel_of(view: vec3<f32>) -> vec2<f32> {
    let clip = u_camera.proj * vec4<f32>(view, 1.0);
    let ndc = clip.xy / clip.w;
    return vec2<f32>((ndc.x + 1.0) * 0.5 * u_camera.viewport.x, (1.0 - ndc.y) * 0.5 * u_camera.viewport.y);
}

// The tiles decal `id` touches as (x0, y0, x1, y1), inclusive; x0 > x1 where it touches none.
fn tile_rect(id: u32) -> vec4<u32> {
    let none = vec4<u32>(1u, 0u, 0u, 0u);
    let decal = sb_decals[id];
    let R = decal_radius(decal);
    let cv = (u_camera.view * vec4<f32>(decal.center, 1.0)).xyz;
    if (R <= 0.0 || -cv.z + R < u_camera.near) {
        return none;  // no visible surface point (in front of the near plane) can lie in it
    }
    let last = vec2<u32>(u_bins.tiles_x - 1u, u_bins.tiles_y - 1u);
    let b = decal_bounds(decal);
    if (b.full) {
        return vec4<u32>(0u, 0u, last);
    }
    let a = pixel_of(vec3<f32>(b.tan_x.x * b.zq, b.tan_y.y * b.zq, -b.zq));  // top left
    let c = pixel_of(vec3<f32>(b.tan_x.y * b.zq, b.tan_y.x * b.zq, -b.zq));  // bottom right
    let size = u_camera.viewport.xy;
    let lo = min(a, c) - 1.0;
    let hi = max(a, c) + 1.0;
    if (any(hi < vec2<f32>(0.0)) || any(lo >= size)) {
        return none;
    }
    let ts = f32(u_bins.tile_size);
    let t0 = vec2<u32>(clamp(floor(lo / ts), vec2<f32>(0.0), vec2<f32>(last)));
    let t1 = vec2<u32>(clamp(floor(hi / ts), vec2<f32>(0.0), vec2<f32>(last)));
    return vec4<u32>(t0, t1);
}

// Floats as u32 keys of the same order (for atomicMin / atomicMax), and back.
fn order_key(v: f32) -> u32 {
    let b = bitcast<u32>(v);
    return select(b | 0x80000000u, ~b, (b & 0x80000000u) != 0u);
}

fn from_key(k: u32) -> f32 {
    return bitcast<f32>(select(~k, k & 0x7fffffffu, (k & 0x80000000u) != 0u));
}

const BOX_WORDS: u32 = 6u;  // per tile in rw_boxes: the box's min x, y, z, then its max x, y, z
var<workgroup> wg_box: array<atomic<u32>, 6>;

// Workgroup t (flat, as _groups() dispatches) bounds tile t, its 64 invocations every 64th pixel.
@compute @workgroup_size(64)
fn box_main(
    @builtin(workgroup_id) wid: vec3<u32>,
    @builtin(num_workgroups) groups: vec3<u32>,
    @builtin(local_invocation_index) l: u32,
) {
    let tile = wid.x + wid.y * groups.x;
    if (l < 3u) {
        atomicStore(&wg_box[l], 0xffffffffu);
        atomicStore(&wg_box[l + 3u], 0u);
    }
    workgroupBarrier();
    let ts = u_bins.tile_size;
    let origin = vec2<u32>(tile % u_bins.tiles_x, tile / u_bins.tiles_x) * ts;
    var lo = vec3<f32>(3.0e38);
    var hi = vec3<f32>(-3.0e38);
    var any_point = false;
    for (var i = l; i < ts * ts && tile < u_bins.n_tiles; i = i + 64u) {
        let x = origin.x + i % ts;
        let y = origin.y + i / ts;
        if (x < u_bins.width && y < u_bins.height) {
            let p = textureLoad(t_position, vec2<i32>(i32(x), i32(y)), 0);
            if (p.w != 0.0) {  // on the surface (gbuffer.wgsl), one load instead of the face's too
                lo = min(lo, p.xyz);
                hi = max(hi, p.xyz);
                any_point = true;
            }
        }
    }
    if (any_point) {
        for (var k = 0u; k < 3u; k = k + 1u) {
            atomicMin(&wg_box[k], order_key(lo[k]));
            atomicMax(&wg_box[k + 3u], order_key(hi[k]));
        }
    }
    workgroupBarrier();
    if (l < BOX_WORDS && tile < u_bins.n_tiles) {
        atomicStore(&rw_boxes[tile * BOX_WORDS + l], atomicLoad(&wg_box[l]));
    }
}

// Whether the sphere (c, R) meets tile t's box; a tile without surface points has an empty box
// (min keys above max keys), which no sphere meets.
fn meets_box(t: u32, c: vec3<f32>, R: f32) -> bool {
    let at = t * BOX_WORDS;
    let klo = vec3<u32>(atomicLoad(&rw_boxes[at]), atomicLoad(&rw_boxes[at + 1u]), atomicLoad(&rw_boxes[at + 2u]));
    let khi = vec3<u32>(atomicLoad(&rw_boxes[at + 3u]), atomicLoad(&rw_boxes[at + 4u]), atomicLoad(&rw_boxes[at + 5u]));
    if (any(klo > khi)) {
        return false;
    }
    let lo = vec3<f32>(from_key(klo.x), from_key(klo.y), from_key(klo.z));
    let hi = vec3<f32>(from_key(khi.x), from_key(khi.y), from_key(khi.z));
    let d = max(max(lo - c, c - hi), vec3<f32>(0.0));
    // widened so that float rounding never drops a decal the resolve's mask test keeps
    let r = R * 1.001 + 1e-6 * (abs(c.x) + abs(c.y) + abs(c.z));
    return dot(d, d) <= r * r;
}

// The counter slot of decal `id` in a tile: runs of the highest ids first.
fn run_slot(id: u32) -> u32 {
    let run_len = (u_bins.n_decals + CHUNKS - 1u) / CHUNKS;
    return CHUNKS - 1u - id / run_len;
}

// Decal `id` into its run's counter (count) or its range of the list (fill) of every tile its
// bounds touch.
fn bin_decal(id: u32, fill: bool) {
    let t = tile_rect(id);
    let slot = run_slot(id);
    let c = sb_decals[id].center;
    let R = decal_radius(sb_decals[id]);
    for (var y = t.y; y <= t.w && t.x <= t.z; y = y + 1u) {
        for (var x = t.x; x <= t.z; x = x + 1u) {
            let tile = y * u_bins.tiles_x + x;
            if (!meets_box(tile, c, R)) {
                continue;
            }
            let at = atomicAdd(&rw_cursor[tile * CHUNKS + slot], 1u);
            if (fill && at < u_bins.capacity) {
                rw_entries[at] = id;
            }
        }
    }
}

@compute @workgroup_size(64)
fn count_main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let id = flat_id(gid, groups);
    if (id < u_bins.n_decals) {
        bin_decal(id, false);
    }
}

var<workgroup> wg_sums: array<u32, 256>;

// An exclusive prefix sum over the CHUNKS counters of every tile, tile by tile, in place.
@compute @workgroup_size(256)
fn scan_main(@builtin(local_invocation_index) l: u32) {
    let n_tiles = u_bins.n_tiles;
    let n_slots = n_tiles * CHUNKS;
    let chunk = (n_slots + 255u) / 256u;
    let first = min(l * chunk, n_slots);
    let end = min(first + chunk, n_slots);
    var sum = 0u;
    for (var i = first; i < end; i = i + 1u) {
        sum = sum + atomicLoad(&rw_cursor[i]);
    }
    wg_sums[l] = sum;
    workgroupBarrier();
    if (l == 0u) {
        var run = 0u;
        for (var k = 0u; k < 256u; k = k + 1u) {
            let s = wg_sums[k];
            wg_sums[k] = run;
            run = run + s;
        }
        rw_offsets[n_tiles] = run;
        // the raster form's draw_indirect arguments: vertices, instances, first vertex, first instance
        rw_offsets[n_tiles + 1u] = 6u;
        rw_offsets[n_tiles + 2u] = select(0u, u_bins.n_decals, run > u_bins.capacity);
        rw_offsets[n_tiles + 3u] = 0u;
        rw_offsets[n_tiles + 4u] = 0u;
    }
    workgroupBarrier();
    var run = wg_sums[l];
    for (var i = first; i < end; i = i + 1u) {
        let c = atomicLoad(&rw_cursor[i]);
        atomicStore(&rw_cursor[i], run);
        if (i % CHUNKS == 0u) {
            rw_offsets[i / CHUNKS] = run;
        }
        run = run + c;
    }
}

// Run c, from its highest id down: every range it writes comes out in descending id.
@compute @workgroup_size(64)
fn fill_main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let c = gid.x;
    let n = u_bins.n_decals;
    let run_len = (n + CHUNKS - 1u) / CHUNKS;
    let lo = c * run_len;
    if (c >= CHUNKS || lo >= n) {
        return;
    }
    for (var id = min(lo + run_len, n); id > lo; id = id - 1u) {
        bin_decal(id - 1u, true);
    }
}
