"""The scale benchmark: triangles x decals x pixels, beside the tool a user would pick instead.

Every row draws the Stanford bunny, split to the row's triangle count (each triangle into
k x k on its plane, written once as a binary PLY under ``mesh_dir`` and read
back through :func:`decalmaps.read_mesh`, so *load* is what a user's file costs), with uniform
decals (discs, one random colour each, radius for about 4 decals over a point) at the row's
resolution, and reports load, placement, first frame (renderer, upload, pipelines, one frame),
the median frame of ``frames`` (with min and max) and the peak RSS, each row in its own process.

The peer does the same job in the same run on the same machine: PyVista / VTK offscreen, the
same mesh file, flat discs (``pv.Disc``, 12 segments) glyphed at the same centres, oriented by
the same normals, of the same radius and colours, from the same camera. Without PyVista the
rows say "peer not installed" (``pip install decalmaps[bench]``).

The grid is a star around a centre row, one factor changed at a time (so each factor's
exponent is fitted from its own rows), plus the far corner: ``quick`` for a 2-core CPU with
lavapipe, the full grid (10^5..10^7 triangles, 10^4..10^6 decals, 720p..4K) for a GPU.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from .bench import machine_info, spread, write_results

__all__ = ["scale_bench", "split", "require_gpu", "QUICK_GRID", "FULL_GRID"]

RESOLUTIONS = {"720p": (1280, 720), "1080p": (1920, 1080), "4K": (3840, 2160)}
#: (split of the bunny (69,451 triangles x k^2: k = 1, 4, 12 give 69 K, 1.1 M, 10.0 M), decals,
#: resolution); the quick grid's corner is issue 28's case: 10 M triangles, 10^6 decals, 1080p
QUICK_GRID = {
    "centre": (1, 10_000, "720p"),
    "triangles": (4, 12),
    "decals": (100_000,),
    "resolution": ("1080p",),
    "corner": (12, 1_000_000, "1080p"),
}
FULL_GRID = {
    "centre": (4, 100_000, "1080p"),
    "triangles": (1, 12),
    "decals": (10_000, 1_000_000),
    "resolution": ("720p", "4K"),
    "corner": (12, 1_000_000, "4K"),
}
COVERAGE = 4.0  # decals over an average surface point


def split(vertices: np.ndarray, faces: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Every triangle into ``k * k`` on its own plane (the surface stays the same; the triangle
    count grows k^2, so the bunny's 69,451 give 1.1 M at k = 4 and 10.0 M at k = 12). A point on
    a shared edge is computed from the same two corners with the same weights by both triangles
    (the sums commute exactly), so merging equal coordinates shares it and the mesh stays closed."""
    v, f = np.asarray(vertices, np.float64), np.asarray(faces, np.int64)
    ij = [(i, j) for i in range(k + 1) for j in range(k + 1 - i)]
    at = {p: t for t, p in enumerate(ij)}
    w = np.array([(k - i - j, i, j) for i, j in ij], np.float64)
    local = []
    for i in range(k):
        for j in range(k - i):
            local.append((at[(i, j)], at[(i + 1, j)], at[(i, j + 1)]))
            if i + j < k - 1:
                local.append((at[(i + 1, j)], at[(i + 1, j + 1)], at[(i, j + 1)]))
    local = np.array(local)
    a, b, c = (v[f[:, m]][:, None] for m in range(3))
    pts = ((w[None, :, 0, None] * a + w[None, :, 1, None] * b) + w[None, :, 2, None] * c) / k
    pts = pts.reshape(-1, 3).astype(np.float32)
    tris = (np.arange(len(f))[:, None, None] * len(ij) + local[None]).reshape(-1, 3)
    uniq, inverse = np.unique(pts, axis=0, return_inverse=True)
    return uniq, inverse.ravel()[tris].astype(np.int32)


def _write_ply(path: Path, v: np.ndarray, f: np.ndarray) -> None:
    header = (
        f"ply\nformat binary_little_endian 1.0\nelement vertex {len(v)}\nproperty float x\n"
        f"property float y\nproperty float z\nelement face {len(f)}\nproperty list uchar int vertex_indices\n"
        "end_header\n"
    ).encode()
    rec = np.empty(len(f), dtype=[("n", "u1"), ("i", "<i4", 3)])
    rec["n"], rec["i"] = 3, f
    tmp = path.with_suffix(".tmp")
    with open(tmp, "wb") as out:
        out.write(header)
        out.write(np.ascontiguousarray(v, "<f4").tobytes())
        out.write(rec.tobytes())
    tmp.replace(path)


def _mesh_file(mesh_dir: Path, k: int, log) -> Path:
    """The bunny split ``k x k`` as a binary PLY (made once; large, never committed)."""
    path = Path(mesh_dir) / f"bunny-split{k}.ply"
    if not path.exists():
        from ..core.io import read_mesh
        from .datasets import data_path

        path.parent.mkdir(parents=True, exist_ok=True)
        base = read_mesh(data_path("meshes/stanford-bunny.obj"))
        log(f"scale: writing {path} ({base.n_faces * k**2:,} triangles) ...")
        _write_ply(path, *split(base.vertices, base.faces, k))
    return path


def require_gpu(what: str = "bench-gpu") -> str:
    """The adapter's name where it is a GPU; one line naming it where it is a CPU rasterizer
    (lavapipe, WARP), unless ``BENCH_ALLOW_CPU=1`` (the GPU benchmarks' grids take hours there)."""
    import os

    from ..core.errors import DecalmapsError
    from ..render import RenderContext

    ctx = RenderContext()
    kind = str(ctx.adapter.info.get("adapter_type", "")).lower()
    if "cpu" in kind and os.environ.get("BENCH_ALLOW_CPU") != "1":
        raise DecalmapsError(
            f"{what}: the adapter is {ctx.device_name}, not a GPU; run on a machine with one "
            "(or set BENCH_ALLOW_CPU=1; `decalmaps bench scale --quick` is the CPU-sized grid)"
        )
    return ctx.device_name


def _rows(grid) -> list[tuple]:
    split, n, res = grid["centre"]
    rows = [grid["centre"]]
    rows += [(lv, n, res) for lv in grid["triangles"]]
    rows += [(split, k, res) for k in grid["decals"]]
    rows += [(split, n, rz) for rz in grid["resolution"]]
    rows.append(grid["corner"])
    return list(dict.fromkeys(rows))


def _peak_rss_mb() -> float:
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # KiB on Linux


def _job(path, n, w, h, seed):
    """The shared inputs of both tools: mesh, centres, normals, radius, colours, camera."""
    from ..core.io import read_mesh
    from ..decals import placement
    from ..decals.decalset import decal_set
    from ..scene.camera import Camera

    t0 = time.perf_counter()
    surf = read_mesh(path)
    load_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    samples = placement.uniform(surf, n, seed=seed)
    place_s = time.perf_counter() - t0
    radius = float(np.sqrt(COVERAGE * surf.area / (np.pi * n)))
    colors = np.random.default_rng(seed).uniform(0.15, 1.0, (n, 3))
    normals = decal_set(surf, samples).normal
    cam = Camera.fit(surf, azimuth=90, elevation=10, up=(0, 1, 0), aspect=w / h, sphere=1.02)
    return surf, load_s, samples, place_s, radius, colors, normals, cam


def _frames(fn, frames):
    times = []
    for _ in range(frames):
        t0 = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t0) * 1e3)
    return spread(times)


def _ours(path, n, w, h, frames, seed, picture):
    from ..render import Renderer
    from ..scene.layers import DecalLayer
    from ..scene.scene import Scene

    surf, load_s, samples, place_s, radius, colors, _, cam = _job(path, n, w, h, seed)
    t0 = time.perf_counter()
    layer = DecalLayer("disc", centers=samples, radius=radius, tint=colors, seed=seed)
    scene = Scene(surf, layers=[layer], camera=cam)
    layer_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    renderer = Renderer(width=w, height=h)
    img = renderer.render(scene)
    first_s = time.perf_counter() - t0
    frame = _frames(lambda: renderer.render(scene), frames)
    res = renderer.layer_resources(layer, surf)[1]
    sres = renderer._resources_of(surf)
    surface_bytes = sum(getattr(b, "size", 0) for b in vars(sres).values() if type(b).__name__ == "GPUBuffer")
    if picture:
        from ..app.image import save_png

        save_png(img, picture)
    return {
        "load_s": round(load_s, 3),
        "placement_s": round(place_s, 3),
        "layer_s": round(layer_s, 3),
        "first_frame_s": round(first_s, 3),
        "frame_ms": frame,
        "form": res.form,
        "gpu_bytes_per_decal": round(renderer.layer_memory(layer) / n, 1),
        "gpu_bytes_per_triangle": round(surface_bytes / surf.n_faces, 1),
        "device": renderer.ctx.device_name,
        "triangles": surf.n_faces,
    }


def _peer(path, n, w, h, frames, seed, picture):
    try:
        import pyvista as pv
    except ImportError:
        return {"status": "peer not installed (pip install decalmaps[bench])"}
    surf, _, samples, _, radius, colors, normals, cam = _job(path, n, w, h, seed)
    pv.OFF_SCREEN = True
    t0 = time.perf_counter()
    mesh = pv.read(str(path))
    load_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    cloud = pv.PolyData(samples.points)
    cloud["normals"] = normals
    cloud["rgb"] = np.round(colors * 255).astype(np.uint8)
    # vtkGlyph3D turns a glyph's x axis onto the orienting vector: the disc faces along x
    disc = pv.Disc(inner=0.0, outer=radius, normal=(1.0, 0.0, 0.0), r_res=1, c_res=12)
    glyphs = cloud.glyph(orient="normals", scale=False, geom=disc)
    place_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    pl = pv.Plotter(off_screen=True, window_size=(w, h))
    pl.add_mesh(mesh, color="white")
    pl.add_mesh(glyphs, scalars="rgb", rgb=True)
    pl.camera.position, pl.camera.focal_point, pl.camera.up = tuple(cam.position), tuple(cam.target), tuple(cam.up)
    pl.camera.view_angle = cam.fov
    pl.camera.clipping_range = (
        0.01 * np.linalg.norm(cam.position - cam.target),
        10 * np.linalg.norm(cam.position - cam.target),
    )

    def frame():
        pl.render()
        return pl.screenshot(return_img=True)

    img = frame()
    first_s = time.perf_counter() - t0
    timed = _frames(frame, frames)
    if picture:
        from ..app.image import save_png

        save_png(np.ascontiguousarray(img[..., :3]), picture)
    pl.close()
    return {
        "status": "ok",
        "version": f"pyvista {pv.__version__}, vtk {pv.vtk_version_info}",
        "load_s": round(load_s, 3),
        "placement_s": round(place_s, 3),  # the glyph build: the peer's "decal set"
        "first_frame_s": round(first_s, 3),
        "frame_ms": timed,
        "glyph_triangles": int(glyphs.n_cells * 1),
    }


def _warm(path, n, w, h, frames, seed, picture):
    """Compile (or load from numba's cache) the loading and placement kernels, untimed."""
    _job(path, min(n, 100), w, h, seed)
    return {}


def run_row(tool, path, n, w, h, frames, seed, picture=None) -> dict:
    """One row of one tool, in this process (the benchmark runs each in a child process)."""
    out = {"ours": _ours, "peer": _peer, "warm": _warm}[tool](path, n, w, h, frames, seed, picture)
    out["peak_rss_mb"] = round(_peak_rss_mb(), 1)
    return out


def _child(tool, path, n, w, h, frames, seed, picture, timeout, log) -> dict:
    code = (
        "import json, sys; from decalmaps.research.bench_scale import run_row; "
        "print('@@' + json.dumps(run_row(*json.loads(sys.argv[1]))))"
    )
    args = json.dumps([tool, str(path), n, w, h, frames, seed, picture])
    try:
        done = subprocess.run(
            [sys.executable, "-c", code, args], capture_output=True, text=True, timeout=timeout, check=False
        )
    except subprocess.TimeoutExpired:
        return {"status": f"timed out after {timeout} s"}
    for line in done.stdout.splitlines():
        if line.startswith("@@"):
            return json.loads(line[2:])
    tail = (done.stderr.strip().splitlines() or ["no output"])[-1]
    log(f"scale: {tool} failed: {tail}")
    return {"status": f"failed: {tail[:200]}"}


def scale_bench(
    *,
    out_dir="benchmarks/results",
    quick: bool = False,
    frames: int = 5,
    seed: int = 0,
    mesh_dir="out/bench-meshes",
    images_dir=None,
    peer: bool = True,
    stem=None,
    timeout: float | None = None,
    log=print,
) -> dict:
    """Run the scale grid (``QUICK_GRID`` or ``FULL_GRID``), ours and the peer per row, each in
    its own process; writes ``STEM.json`` / ``.md`` (``scale`` or ``scale-quick``) and, with
    ``images_dir``, the side-by-side picture of the centre row."""
    grid = QUICK_GRID if quick else FULL_GRID
    # a row that runs past it is marked so (a GPU run must end in minutes; lavapipe's rows are slow)
    timeout = timeout or (900 if quick else 150)
    stem = stem or ("scale-quick" if quick else "scale")
    machine = machine_info()
    rows = []
    # the first process to load a mesh compiles the loading kernels (cached on disk after it)
    _child("warm", _mesh_file(mesh_dir, grid["centre"][0], log), 100, 64, 64, 1, seed, None, timeout, log)
    for row_no, (k, n, res_name) in enumerate(_rows(grid)):
        w, h = RESOLUTIONS[res_name]
        path = _mesh_file(mesh_dir, k, log)
        row = {"split": k, "decals": n, "resolution": res_name, "size": [w, h]}
        for tool in ("ours", "peer") if peer else ("ours",):
            pic = str(Path(images_dir) / f"scale-{tool}.png") if images_dir and row_no == 0 else None
            log(f"scale: {tool}: bunny split {k}x{k}, {n:,} decals, {res_name} ...")
            row[tool] = _child(tool, path, n, w, h, frames, seed, pic, timeout, log)
            r = row[tool]
            if "frame_ms" in r:
                log(
                    f"scale: {tool}: load {r['load_s']:.2f} s, placement {r['placement_s']:.2f} s, first "
                    f"{r['first_frame_s']:.2f} s, frame {r['frame_ms']['median']:.0f} ms, RSS {r['peak_rss_mb']:.0f} MB"
                )
        if "triangles" in row["ours"]:
            row["triangles"] = row["ours"]["triangles"]
        if "frame_ms" in row["ours"] and "frame_ms" in row.get("peer", {}):
            row["peer_over_ours"] = round(row["peer"]["frame_ms"]["median"] / row["ours"]["frame_ms"]["median"], 2)
        rows.append(row)
    if images_dir and all(Path(images_dir, f"scale-{t}.png").exists() for t in ("ours", "peer")):
        _side_by_side(images_dir)
    machine["load_average_after"] = [round(x, 2) for x in __import__("os").getloadavg()]
    result = {
        "device": next((r["ours"]["device"] for r in rows if "device" in r["ours"]), "unknown"),
        "machine": machine,
        "grid": "quick" if quick else "full",
        "frames": frames,
        "coverage": COVERAGE,
        "rows": rows,
        "exponents": exponents(rows, grid),
    }
    write_results(out_dir, stem, result, _markdown(result))
    log(f"scale: wrote {Path(out_dir) / (stem + '.json')} and .md")
    return result


def _side_by_side(images_dir) -> None:
    """Ours and the peer's frames cropped to the surface, side by side, and below them a 2x
    detail of the same spot (where the peer's flat discs cut into the curved surface)."""
    from PIL import Image

    from ..app.image import save_png

    a, b = (np.asarray(Image.open(Path(images_dir) / f"scale-{t}.png").convert("RGB")) for t in ("ours", "peer"))
    ys, xs = np.nonzero((a < 250).any(-1) | (b < 250).any(-1))
    y0, y1, x0, x1 = ys.min(), ys.max() + 1, xs.min(), xs.max() + 1
    cy, cx, s = (y0 + y1) // 2, (x0 + x1) // 2, max((y1 - y0) // 8, 8)
    white = np.full((y1 - y0, 8, 3), 255, np.uint8)
    top = np.concatenate([a[y0:y1, x0:x1], white, b[y0:y1, x0:x1]], axis=1)
    detail = [np.kron(im[cy - s : cy + s, cx - s : cx + s], np.ones((2, 2, 1), np.uint8)) for im in (a, b)]
    bottom = np.concatenate([detail[0], np.full((4 * s, 8, 3), 255, np.uint8), detail[1]], axis=1)
    width = max(top.shape[1], bottom.shape[1])

    def pad(im):
        return np.concatenate([im, np.full((im.shape[0], width - im.shape[1], 3), 255, np.uint8)], axis=1)

    gap = np.full((8, width, 3), 255, np.uint8)
    save_png(np.concatenate([pad(top), gap, pad(bottom)]), Path(images_dir) / "scale-side-by-side.png")


def _fit(xs, ys):
    if len(xs) < 2:
        return None
    return round(float(np.polyfit(np.log(xs), np.log(ys), 1)[0]), 2)


def exponents(rows, grid) -> dict:
    """The exponent of each factor, from the centre row and the rows that change only it:
    ours and the peer's median frame, and our first frame's load + placement."""
    split, n, res = grid["centre"]
    pick = {
        "triangles": lambda r: r["resolution"] == res and r["decals"] == n,
        "decals": lambda r: r["split"] == split and r["resolution"] == res,
        "pixels": lambda r: r["split"] == split and r["decals"] == n,
    }
    x_of = {
        "triangles": lambda r: r.get("triangles", 69_451 * r["split"] ** 2),
        "decals": lambda r: r["decals"],
        "pixels": lambda r: r["size"][0] * r["size"][1],
    }
    out = {}
    for factor, ok in pick.items():
        sel = [r for r in rows if ok(r)]
        out[factor] = {}
        for tool in ("ours", "peer"):
            good = [r for r in sel if "frame_ms" in r.get(tool, {})]
            out[factor][tool] = _fit([x_of[factor](r) for r in good], [r[tool]["frame_ms"]["median"] for r in good])
        good = [r for r in sel if "load_s" in r["ours"]]
        out[factor]["ours_load_place"] = _fit(
            [x_of[factor](r) for r in good], [r["ours"]["load_s"] + r["ours"]["placement_s"] for r in good]
        )
    return out


def _markdown(result) -> str:
    m = result["machine"]
    lines = [
        f"# Scale: triangles x decals x pixels, ours beside PyVista ({result['grid']} grid)",
        "",
        f"Device: {result['device']}. Machine: {m['cpu']}; LP_NUM_THREADS {m['lp_num_threads']}; load average "
        f"{m['load_average']} before, {m.get('load_average_after')} after.",
        "",
        "Each row: the Stanford bunny, each triangle split k x k to the row's triangles (binary PLY), uniform "
        f"decals of one random colour each (discs, radius for {result['coverage']:g} decals over a point), "
        "each tool in its own process. Ours: `read_mesh`, `placement.uniform`, a `DecalLayer` of the "
        "direct method; the peer: `pyvista.read`, `glyph()` of 12-segment discs at the same centres, "
        "normals, radius and colours, offscreen `render()` + `screenshot()` from the same camera. "
        f"Frame: median of {result['frames']} after the first (min-max); first frame: renderer, upload, "
        "one frame; peak RSS of the row's process.",
        "",
        "| triangles | decals | size | ours load s | placement s | first frame s | frame ms (min-max) | form | "
        "RSS MB | peer load s | glyphs s | first frame s | frame ms (min-max) | RSS MB | peer / ours (frame) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in result["rows"]:
        o, p = r["ours"], r.get("peer", {"status": "not run"})
        tri = f"{r.get('triangles', 69_451 * r['split'] ** 2):,}"
        cells = [tri, f"{r['decals']:,}", f"{r['size'][0]}x{r['size'][1]}"]
        if "frame_ms" in o:
            cells += _timing_cells(o)
            cells.insert(-1, o["form"])
        else:
            cells += [o.get("status", "-")] + ["-"] * 5
        if "frame_ms" in p:
            cells += [
                *_timing_cells(p),
                f"{r['peer_over_ours']:.2f}x" if "peer_over_ours" in r else "-",
            ]
        else:
            cells += [p.get("status", "-")] + ["-"] * 5
        lines.append("| " + " | ".join(cells) + " |")
    bpd = [r["ours"]["gpu_bytes_per_decal"] for r in result["rows"] if "gpu_bytes_per_decal" in r["ours"]]
    bpt = [r["ours"]["gpu_bytes_per_triangle"] for r in result["rows"] if "gpu_bytes_per_triangle" in r["ours"]]
    if bpd:
        lines += [
            "",
            f"GPU memory (ours): {min(bpd):.0f}-{max(bpd):.0f} bytes per decal (the layer: records, decal map, "
            f"tile lists), {min(bpt):.0f}-{max(bpt):.0f} bytes per triangle (positions, normals, faces).",
        ]
    lines += ["", "Fitted exponents (cost ~ factor^e, least squares in log-log over the rows that change only it):", ""]
    lines += ["| factor | ours frame | peer frame | ours load + placement |", "|---|---|---|---|"]
    for factor, e in result["exponents"].items():
        cells = [("-" if e[k] is None else f"{e[k]:.2f}") for k in ("ours", "peer", "ours_load_place")]
        lines.append(f"| {factor} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _timing_cells(o) -> list:
    """Load, placement, first frame, median frame (min-max) and peak RSS of one side of a row."""
    f = o["frame_ms"]
    return [
        f"{o['load_s']:.2f}",
        f"{o['placement_s']:.2f}",
        f"{o['first_frame_s']:.2f}",
        f"{f['median']:.0f} ({f['min']:.0f}-{f['max']:.0f})",
        f"{o['peak_rss_mb']:.0f}",
    ]
