// The tiled form of the `direct` method, part 1: bin the decals into screen tiles.
//
// count_main - each decal adds 1 to the counter of every tile its sphere's screen bounds touch;
// scan_main  - one workgroup turns the counts into each tile's offset in the entry list (and
//              the total, read back by the CPU to size that list);
// reset_main - each tile's write cursor to its offset, in the frame's own command buffer (so a
//              layer drawn twice in one frame, e.g. inside a lens too, fills its lists twice alike);
// fill_main  - each decal writes its id into each of its tiles' ranges (in no fixed order);
// sort_main  - one workgroup per tile sorts its range into descending id, i.e. front-most first
//              in draw order, so the resolve pass can stop once a pixel is covered.
// The screen bounds are decal_bounds(), the same as the raster form's quads, widened by a pixel:
// a tile's list is a superset of the decals whose exact mask can hold at its pixels.
// #include decal_bounds.wgsl

const WG: u32 = 64u;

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
    let cv = (u_camera.view * vec4<f32>(decal.center_radius.xyz, 1.0)).xyz;
    if (R <= 0.0 || -cv.z + R < u_camera.viewport.z) {
        return none;  // no visible surface point (in front of the near plane) can lie in it
    }
    let last = vec2<u32>(u_bins.grid.x - 1u, u_bins.grid.y - 1u);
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
    let ts = f32(u_bins.grid.z);
    let t0 = vec2<u32>(clamp(floor(lo / ts), vec2<f32>(0.0), vec2<f32>(last)));
    let t1 = vec2<u32>(clamp(floor(hi / ts), vec2<f32>(0.0), vec2<f32>(last)));
    return vec4<u32>(t0, t1);
}

// Decal `id` into the counter (count) or the list (fill) of every tile its bounds touch.
fn bin_decal(id: u32, fill: bool) {
    let t = tile_rect(id);
    for (var y = t.y; y <= t.w && t.x <= t.z; y = y + 1u) {
        for (var x = t.x; x <= t.z; x = x + 1u) {
            let tile = y * u_bins.grid.x + x;
            if (!fill) {
                atomicAdd(&rw_counts[tile], 1u);
                continue;
            }
            let at = atomicAdd(&rw_cursor[tile], 1u);
            if (at < u_bins.size.z) {
                rw_entries[at] = id;
            }
        }
    }
}

@compute @workgroup_size(64)
fn count_main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let id = flat_id(gid, groups);
    if (id < u_bins.grid.w) {
        bin_decal(id, false);
    }
}

var<workgroup> wg_sums: array<u32, 256>;

@compute @workgroup_size(256)
fn scan_main(@builtin(local_invocation_index) l: u32) {
    let n_tiles = u_bins.size.w;
    let chunk = (n_tiles + 255u) / 256u;
    let first = min(l * chunk, n_tiles);
    let end = min(first + chunk, n_tiles);
    var sum = 0u;
    for (var t = first; t < end; t = t + 1u) {
        sum = sum + atomicLoad(&rw_counts[t]);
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
    }
    workgroupBarrier();
    var run = wg_sums[l];
    for (var t = first; t < end; t = t + 1u) {
        rw_offsets[t] = run;
        run = run + atomicLoad(&rw_counts[t]);
    }
}

@compute @workgroup_size(64)
fn reset_main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let t = flat_id(gid, groups);
    if (t < u_bins.size.w) {
        atomicStore(&rw_cursor[t], rw_offsets[t]);
    }
}

@compute @workgroup_size(64)
fn fill_main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let id = flat_id(gid, groups);
    if (id < u_bins.grid.w) {
        bin_decal(id, true);
    }
}

var<workgroup> wg_range: vec2<u32>;

fn order_pair(lo: u32, hi: u32) {
    let a = rw_entries[lo];
    let b = rw_entries[hi];
    if (a < b) {
        rw_entries[lo] = b;
        rw_entries[hi] = a;
    }
}

// A bitonic network whose comparators all put the larger id first ("flip" then half-cleaners):
// with the range padded to a power of two by virtual smallest ids at its end, no comparator
// that touches the padding ever swaps, so those comparators are simply skipped.
@compute @workgroup_size(64)
fn sort_main(@builtin(workgroup_id) wid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>,
             @builtin(local_invocation_index) l: u32) {
    let tile = wid.x + wid.y * groups.x;
    if (l == 0u) {
        wg_range = select(vec2<u32>(0u), vec2<u32>(rw_offsets[tile], rw_offsets[tile + 1u]), tile < u_bins.size.w);
    }
    let range = workgroupUniformLoad(&wg_range);
    let off = range.x;
    let n = range.y - range.x;
    var m = 1u;
    while (m < n) {
        m = m << 1u;
    }
    let pairs = m / 2u;
    for (var k = 2u; k <= m; k = k << 1u) {
        let h = k / 2u;
        for (var p = l; p < pairs; p = p + WG) {
            let lo = (p / h) * k + p % h;
            let hi = (p / h) * k + k - 1u - p % h;
            if (hi < n) {
                order_pair(off + lo, off + hi);
            }
        }
        storageBarrier();
        for (var j = k / 4u; j >= 1u; j = j / 2u) {
            for (var p = l; p < pairs; p = p + WG) {
                let lo = (p / j) * 2u * j + p % j;
                if (lo + j < n) {
                    order_pair(off + lo, off + lo + j);
                }
            }
            storageBarrier();
        }
    }
}
