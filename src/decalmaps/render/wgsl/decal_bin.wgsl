// The tiled form of the `direct` method, part 1: bin the decals into screen tiles, each tile's
// list in descending id (front-most first in draw order) by construction, without a sort.
//
// The decals are cut into CHUNKS runs of consecutive ids, and every tile's list into CHUNKS
// ranges, the run of the highest ids first. A range is filled by one invocation that walks its
// run from the highest id down, so the whole list comes out in descending order, whatever order
// the GPU runs the invocations in (a bitonic sort of each list, the step this replaces, cost
// 70% of a 200K-decal frame on lavapipe: docs/methods.md).
//
// count_main - each decal adds 1 to its run's counter in every tile its sphere's screen bounds
//              touch (rw_cursor: CHUNKS counters per tile);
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
// The screen bounds are decal_bounds(), the same as the raster form's quads, widened by a pixel:
// a tile's list is a superset of the decals whose exact mask can hold at its pixels.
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
    for (var y = t.y; y <= t.w && t.x <= t.z; y = y + 1u) {
        for (var x = t.x; x <= t.z; x = x + 1u) {
            let at = atomicAdd(&rw_cursor[(y * u_bins.tiles_x + x) * CHUNKS + slot], 1u);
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
