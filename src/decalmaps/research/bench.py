"""Benchmarks, run side by side in one process: the paper's Table 1, and placement.

``table1``: the paper's Table 1 (Sec. 4.5) - the Stanford bunny in original units at 1280x1024,
uniform Monte Carlo placement, sphere radius 0.003, N = 50K..200K decals - with, per N, the
sub-layer counts for both intersection criteria, placement and split times, milliseconds per
frame for the paper's ``sublayers`` pipeline and both forms of our ``direct`` method (``tiled``,
the default, and ``raster``), the raster form's floor (``floor_ms``: its bounding quads drawn with
a fragment shader that returns at once), the ratios, and the GPU memory each method allocates. A
frame is the G-buffer pass, the decal layer, the shade pass and a synchronous read-back of the
RGBA8 image (so the GPU has finished).

Stability: the methods' frames alternate (one frame of each in turn, ``runs`` x ``frames``
rounds after one warm-up frame each), so that a load that comes and goes on a shared machine
falls on all of them alike; each row reports the median over all frames, the min and max of the
per-run medians, and the ratio direct / floor per run (median, min, max), with the machine's
core count, lavapipe's ``LP_NUM_THREADS`` and the load average before and after.
"""

from __future__ import annotations

import json
import os
import platform
import time
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from ..core.errors import DecalmapsError
from ..core.output import write_text

__all__ = ["table1", "placement_bench", "PAPER_TABLE1"]

#: the methods Table 1 times: the paper's pipeline, both forms of ours, the raster form's floor
METHODS = ("sublayers", "raster", "floor", "tiled")

#: The paper's Table 1 (GeForce GTX 960M, 1280x1024, R = 0.003): decals -> (sub-layers, FPS)
PAPER_TABLE1 = {50_000: (26, 19.0), 100_000: (41, 11.0), 150_000: (58, 7.5), 200_000: (72, 5.9)}


def write_results(out_dir, stem, result: dict, markdown: str) -> None:
    """A benchmark's numbers as DIR/STEM.json and its table as DIR/STEM.md (both atomically)."""
    out = Path(out_dir)
    write_text(out / f"{stem}.json", json.dumps(result, indent=2) + "\n")
    write_text(out / f"{stem}.md", markdown)


def machine_info() -> dict:
    """What a timing on this machine depends on: cores, lavapipe's threads, the load."""
    return {
        "cpu": _cpu_name(),
        "cores": os.cpu_count(),
        "lp_num_threads": os.environ.get("LP_NUM_THREADS", "unset (lavapipe uses one per core)"),
        "load_average": [round(x, 2) for x in os.getloadavg()],
    }


def spread(values) -> dict:
    """Median, min and max of ``values`` (rounded)."""
    v = np.asarray(values, dtype=float)
    return {"median": round(float(np.median(v)), 2), "min": round(float(v.min()), 2), "max": round(float(v.max()), 2)}


def interleaved_ms(render_fns: dict, *, frames: int, runs: int) -> dict:
    """Milliseconds per frame of each callable in ``render_fns`` (name -> fn drawing one frame),
    one frame of each in turn, after one warm-up frame each: name -> (all frames, per-run medians)."""
    for fn in render_fns.values():
        fn()
    times = {k: [[] for _ in range(runs)] for k in render_fns}
    for run in range(runs):
        for _ in range(frames):
            for k, fn in render_fns.items():
                t0 = time.perf_counter()
                fn()
                times[k][run].append((time.perf_counter() - t0) * 1e3)
    return {k: ([t for r in v for t in r], [float(np.median(r)) for r in v]) for k, v in times.items()}


def median_ms(fn, frames: int) -> tuple[float, list]:
    """(median, all) milliseconds of ``frames`` calls of ``fn`` after one warm-up call (resources,
    pipelines, the first submit)."""
    fn()
    times = []
    for _ in range(frames):
        t0 = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t0) * 1e3)
    return float(np.median(times)), times


def _median_ms(renderer, scene, frames):
    return median_ms(lambda: renderer.render(scene), frames)


@contextmanager
def _floor_shader(renderer):
    """Draw the raster form with ``decal_floor`` (same bindings, a fragment shader that returns
    at once) while inside: the floor of any bounding-quad design."""
    pipes = renderer.ctx.pipelines
    renderer.pipeline("decal_direct"), renderer.pipeline("decal_floor")
    saved = pipes["decal_direct"]
    pipes["decal_direct"] = pipes["decal_floor"]
    try:
        yield
    finally:
        pipes["decal_direct"] = saved


def table1(
    *,
    out_dir="benchmarks/results",
    quick: bool = False,
    counts=None,
    width=None,
    height=None,
    frames: int = 5,
    runs: int = 3,
    radius: float = 0.003,
    seed: int = 0,
    log=print,
    stem: str = "table1",
    extra=(),
    methods=METHODS,
) -> dict:
    """Run the Table 1 benchmark; writes ``STEM.json`` and ``STEM.md`` in ``out_dir``.

    ``extra``: more (decals, radius, width, height) cases timed the same way, in the same run
    (the GPU benchmark's million decals). ``methods``: those of :data:`METHODS` to time
    (``floor`` and ``tiled`` always; the others' cells are left empty where not timed: on a
    loaded lavapipe a round of all four takes minutes at 200K, the direct / floor ratio
    seconds)."""
    from ..core.io import read_mesh
    from ..decals import placement
    from ..decals.decalmap import DecalMap
    from ..decals.sublayers import split
    from ..render import Renderer
    from ..scene.camera import Camera
    from ..scene.layers import DecalLayer
    from ..scene.scene import Scene
    from .datasets import data_path

    unknown = set(methods) - set(METHODS)
    if unknown:
        raise DecalmapsError(f"table1: unknown method(s) {sorted(unknown)}; choose from {list(METHODS)}")
    methods = tuple(m for m in METHODS if m in set(methods) | {"floor", "tiled"})
    counts = counts or ([50_000] if quick else sorted(PAPER_TABLE1))
    width = width or (320 if quick else 1280)
    height = height or (256 if quick else 1024)
    machine = machine_info()
    surf = read_mesh(data_path("meshes/stanford-bunny.obj"), progress=True)
    renderer = Renderer(width=width, height=height)
    device = renderer.ctx.device_name
    decal_map = DecalMap(["checkerboard"], size=64)
    split(np.zeros((2, 3)), 1.0)  # compile (or load) the numba kernel outside the timings
    rows = []
    for n, case_radius, w, h in [(n, radius, width, height) for n in counts] + list(extra):
        radius = case_radius
        renderer.resize(w, h)
        cam = Camera.fit(surf, azimuth=90, elevation=10, up=(0, 1, 0), aspect=w / h, sphere=1.02)
        log(f"table1: N = {n}, R = {radius}, {w}x{h}: placement ...")
        t0 = time.perf_counter()
        samples = placement.uniform(surf, n, seed=seed)
        place_s = time.perf_counter() - t0
        t0 = time.perf_counter()
        overlap = int(split(samples.points, radius, criterion="overlap").max()) + 1
        split_s = time.perf_counter() - t0
        paper = int(split(samples.points, radius, criterion="paper").max()) + 1
        log(f"table1: N = {n}: {overlap} sub-layers (overlap), {paper} (paper) in {split_s:.2f} s; rendering ...")
        scenes = {}
        for method in methods:
            layer = DecalLayer(
                decal_map,
                centers=samples,
                radius=radius,
                method="raster" if method == "floor" else method,
                orient="random",
                seed=seed,
                order=None if method == "sublayers" else "sublayers",
            )
            scenes[method] = Scene(surf, layers=[layer], camera=cam)

        def frame_of(method, scenes=scenes):
            if method != "floor":
                return lambda: renderer.render(scenes[method])

            def floor_frame():
                with _floor_shader(renderer):
                    renderer.render(scenes["floor"])

            return floor_frame

        timed = interleaved_ms({m: frame_of(m) for m in methods}, frames=frames, runs=runs)
        ms = {m: float(np.median(timed[m][0])) for m in methods}
        runs_ms = {m: timed[m][1] for m in methods}
        mem = {}
        for method in methods:
            layer = scenes[method].layers[0]
            mem[method] = renderer.layer_memory(layer) / 2**20
            log(
                f"table1: N = {n}: {method}: {ms[method]:.1f} ms/frame (median of {frames * runs}; runs "
                f"{min(runs_ms[method]):.0f}-{max(runs_ms[method]):.0f}), {mem[method]:.1f} MiB"
            )
            renderer.release_layer(layer)  # free the layer's GPU resources before the next
        over_floor = [t / f for t, f in zip(runs_ms["tiled"], runs_ms["floor"])]
        rows.append(
            {
                "decals": n,
                "radius": radius,
                "resolution": [w, h],
                "sublayers_overlap": overlap,
                "sublayers_paper": paper,
                "placement_s": round(place_s, 4),
                "split_s": round(split_s, 4),
                "ms_sublayers": _rounded(ms.get("sublayers")),
                "ms_direct": round(ms["tiled"], 2),  # the default form
                "ms_raster": _rounded(ms.get("raster")),
                "floor_ms": round(ms["floor"], 2),
                "speedup": _rounded(ms.get("sublayers", np.nan) / ms["tiled"]),
                "speedup_raster": _rounded(ms.get("sublayers", np.nan) / ms.get("raster", np.nan)),
                "direct_over_floor": round(ms["tiled"] / ms["floor"], 2),
                "direct_over_floor_runs": spread(over_floor),
                "runs_ms": {m: spread(v) for m, v in runs_ms.items()},
                "mem_sublayers_mb": _rounded(mem.get("sublayers")),
                "mem_direct_mb": round(mem["tiled"], 2),
                "mem_raster_mb": _rounded(mem.get("raster")),
            }
        )
    machine["load_average_after"] = [round(x, 2) for x in os.getloadavg()]
    result = {
        "device": device,
        "resolution": [width, height],
        "machine": machine,
        "frame": "G-buffer + decal layer + shade + synchronous RGBA8 read-back; the methods' frames "
        f"alternate; median of {runs} runs x {frames} frames after 1 warm-up each",
        "runs": runs,
        "methods": list(methods),
        "radius": radius,
        "rows": rows,
    }
    out = Path(out_dir)
    write_results(out, stem, result, _table1_markdown(result))
    log(f"table1: wrote {out / (stem + '.json')} and {out / (stem + '.md')}")
    return result


def _rounded(x, digits: int = 2):
    """``x`` rounded, or None where it was not measured (None or NaN)."""
    return None if x is None or not np.isfinite(x) else round(float(x), digits)


def _table1_markdown(result) -> str:
    w, h = result["resolution"]
    lines = [
        f"# Table 1: Stanford bunny, {w}x{h}, R = {result['radius']}, uniform placement (other cases as marked)",
        "",
        f"Device: {result['device']}. Frame: {result['frame']}.",
        "",
        _machine_line(result.get("machine")),
        "",
        "`direct` is the default (tiled) form of our method; `raster` its bounding-quad form; `floor` "
        "that form's quads with a fragment shader that returns at once (the least any bounding-quad "
        "design costs). Speed-ups are over `sublayers`.",
        "",
        "| decals | R | size | sub-layers (overlap) | sub-layers (paper criterion) | paper's sub-layers | split s | "
        "sublayers ms | raster ms | floor ms | direct ms | direct / floor (runs: min-max) | speedup (direct) | "
        "speedup (raster) | sublayers MiB | direct MiB | paper's FPS (GTX 960M) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]

    def cell(r, key, method):
        if r[key] is None:
            return "-"
        runs = r.get("runs_ms", {}).get(method)
        return f"{r[key]:.1f}" + (f" ({runs['min']:.0f}-{runs['max']:.0f})" if runs else "")

    def num(x, fmt, unit=""):
        return "-" if x is None else format(x, fmt) + unit

    for r in result["rows"]:
        paper_sub, paper_fps = PAPER_TABLE1.get(r["decals"], ("-", "-"))
        ratio = r.get("direct_over_floor_runs")
        ratio_cell = f"{r['direct_over_floor']:.2f}" + (f" ({ratio['min']:.2f}-{ratio['max']:.2f})" if ratio else "")
        lines.append(
            f"| {r['decals']:,} | {r['radius']} | {r['resolution'][0]}x{r['resolution'][1]} | {r['sublayers_overlap']} | {r['sublayers_paper']} | {paper_sub} | {r['split_s']:.2f} | "
            f"{cell(r, 'ms_sublayers', 'sublayers')} | {cell(r, 'ms_raster', 'raster')} | "
            f"{cell(r, 'floor_ms', 'floor')} | {cell(r, 'ms_direct', 'tiled')} | "
            f"{ratio_cell} | {num(r['speedup'], '.1f', 'x')} | {num(r['speedup_raster'], '.1f', 'x')} | "
            f"{num(r['mem_sublayers_mb'], '.1f')} | {r['mem_direct_mb']:.1f} | {paper_fps} |"
        )
    return "\n".join(lines) + "\n"


def _machine_line(m) -> str:
    if not m:
        return ""
    after = m.get("load_average_after")
    return (
        f"Machine: {m['cpu']}; LP_NUM_THREADS {m['lp_num_threads']}; load average (1, 5, 15 min) "
        f"{m['load_average']} before, {after} after. Times: median over all frames, in brackets "
        "the min and max of the runs' medians."
    )


def _cpu_name() -> str:
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip() + f" ({os.cpu_count()} cores)"
    except OSError:
        pass
    return platform.processor() or platform.machine()


def placement_bench(*, out_dir="benchmarks/results", quick: bool = False, seed: int = 0, log=print) -> dict:
    """Time the placement strategies on the Stanford bunny; writes ``placement.json`` / ``.md``."""
    import tracemalloc

    from scipy.spatial import cKDTree

    from ..core.io import read_mesh
    from ..decals import placement
    from ..decals.poisson import r_max_2d
    from .datasets import data_path

    surf = read_mesh(data_path("meshes/stanford-bunny.obj"), progress=True)
    height = surf.vertices[:, 1]
    scale = 0.1 if quick else 1.0
    n_u, n_p, n_i = int(1_000_000 * scale), int(200_000 * scale), int(100_000 * scale)
    # a radius that gives about n_p samples by dart throwing (measured: ~0.45 r_max packing)
    r_dart = 1.25 * r_max_2d(surf.area, n_p)
    cases = [
        ("uniform", n_u, lambda n: placement.uniform(surf, n, seed=seed)),
        ("poisson", n_p, lambda n: placement.poisson(surf, count=n, seed=seed)),
        ("poisson_radius", n_p, lambda n: placement.poisson(surf, radius=r_dart * np.sqrt(n_p / n), seed=seed)),
        ("importance", n_i, lambda n: placement.importance(surf, height, radius_range=(3.0, 1.0), count=n, seed=seed)),
        ("face_centers", surf.n_faces, lambda n: placement.face_centers(surf)),
    ]
    # compile (or load) the numba kernels outside the timings
    placement.poisson(surf, count=100, seed=seed)
    placement.importance(surf, height, radius_range=(3.0, 1.0), count=100, seed=seed)

    def peak_mb(fn, n):
        tracemalloc.start()
        fn(n)
        peak = tracemalloc.get_traced_memory()[1] / 2**20
        tracemalloc.stop()
        return round(peak, 1)

    rows = []
    for name, n, fn in cases:
        t0 = time.perf_counter()
        s = fn(n)
        sec = time.perf_counter() - t0
        ratio = gap = None
        if name in ("uniform", "poisson", "poisson_radius"):
            tree = cKDTree(s.points)
            d, _ = tree.query(s.points, k=2)
            # by radius: min distance over that radius (>= 1 by construction); else over the
            # densest packing's minimum distance for this count
            ref = r_dart if name == "poisson_radius" else 2 * r_max_2d(surf.area, len(s))
            ratio = float(d[:, 1].min() / ref)
            probe = placement.uniform(surf, 200_000, seed=seed + 1).points
            gap = float(tree.query(probe)[0].max() / (2 * r_max_2d(surf.area, len(s))))
        # memory at the count and at a tenth of it, to show it grows linearly (numpy allocations)
        mem, mem_tenth = peak_mb(fn, n), peak_mb(fn, max(n // 10, 1))
        rows.append(
            {
                "strategy": name,
                "mesh": "stanford-bunny",
                "count": len(s),
                "seconds": round(sec, 3),
                "peak_numpy_mb": mem,
                "peak_numpy_mb_tenth_count": mem_tenth,
                "min_distance_ratio": None if ratio is None else round(ratio, 4),
                "largest_gap_ratio": None if gap is None else round(gap, 4),
            }
        )
        log(
            f"placement: {name}: {len(s)} decals in {sec:.2f} s (numpy peak {mem:.0f} MiB; {mem_tenth:.0f} MiB at a tenth)"
        )
    result = {
        "device_cpu": _cpu_name(),
        "min_distance_ratio": "minimum pairwise distance / the densest packing's (2 r_max = 2 sqrt(A / (2 sqrt(3) n))); "
        "for poisson_radius, / the radius (>= 1 by construction)",
        "largest_gap_ratio": "largest distance from a surface point to its nearest sample / 2 r_max",
        "rows": rows,
    }
    out = Path(out_dir)

    md = [
        "# Placement on the Stanford bunny",
        "",
        f"CPU: {result['device_cpu']}.",
        "",
        "| strategy | decals | seconds | numpy peak MiB | at a tenth of the count | min distance ratio | largest gap / 2 r_max |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        ratio = "-" if r["min_distance_ratio"] is None else f"{r['min_distance_ratio']:.3f}"
        gap = "-" if r["largest_gap_ratio"] is None else f"{r['largest_gap_ratio']:.2f}"
        md.append(
            f"| {r['strategy']} | {r['count']:,} | {r['seconds']:.2f} | {r['peak_numpy_mb']:.0f} | "
            f"{r['peak_numpy_mb_tenth_count']:.0f} | {ratio} | {gap} |"
        )
    write_results(out, "placement", result, "\n".join(md) + "\n")
    log(f"placement: wrote {out / 'placement.json'}")
    return result
