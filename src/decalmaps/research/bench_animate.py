"""The batch-rendering benchmark: frames per second of the embedded demo's orbit rendered
serially, on one Dask worker and on two, in one run on this machine, and the per-frame cost of
shipping a frame through Dask (a scene reference and a camera out, an RGBA frame back)."""

from __future__ import annotations

import platform
import time

from .bench import write_results

__all__ = ["animate_bench"]


def animate_bench(
    *, out_dir="benchmarks/results", frames: int = 24, size=(640, 512), quick: bool = False, log=print
) -> dict:
    from ..app.batch import render_frames, scene_from_ref
    from ..render import RenderContext
    from ..scene.camera_path import orbit

    if quick:
        frames, size = 4, (160, 128)
    cams = orbit(scene_from_ref("demo").camera, frames)
    runs = {}

    def timed(label, frames_iter):
        t0, first = time.perf_counter(), None
        for _ in frames_iter:
            first = first or time.perf_counter()
        return label, t0, first, time.perf_counter()

    from dask.distributed import LocalCluster

    timings = [timed("serial", render_frames("demo", cams, size=size))]
    for n in (1, 2):  # the cluster starts outside the timing, the same for both rows
        with LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None) as cl:
            label = f"dask, {n} worker{'s' if n > 1 else ''}"
            timings.append(timed(label, render_frames("demo", cams, size=size, scheduler=cl.scheduler_address)))
    for label, t0, first, end in timings:
        steady = (end - first) / max(frames - 1, 1)
        runs[label] = {
            "total_s": round(end - t0, 3),
            "first_frame_s": round(first - t0, 3),
            "steady_ms_per_frame": round(steady * 1e3, 1),
            "fps": round(1.0 / steady, 2),
        }
        log(f"animate bench: {label}: {runs[label]}")
    ship = runs["dask, 1 worker"]["steady_ms_per_frame"] - runs["serial"]["steady_ms_per_frame"]
    result = {
        "device": RenderContext().device_name,
        "cpu": platform.processor() or platform.machine(),
        "cores": __import__("os").cpu_count(),
        "frames": frames,
        "size": list(size),
        "runs": runs,
        "shipping_ms_per_frame": round(ship, 1),
        "speedup_2_workers": round(
            runs["serial"]["steady_ms_per_frame"] / runs["dask, 2 workers"]["steady_ms_per_frame"], 2
        ),
    }
    md = [
        "# Batch rendering (`decalmaps bench animate`)",
        "",
        f"The demo's orbit, {frames} frames at {size[0]}x{size[1]}, on {result['device']}, {result['cores']} "
        "cores, one run. Steady = after the first frame (which includes building the scene and the renderer "
        "on each worker).",
        "",
        "| run | total s | first frame s | steady ms / frame | frames / s |",
        "|---|---|---|---|---|",
    ]
    for label, r in runs.items():
        md.append(f"| {label} | {r['total_s']} | {r['first_frame_s']} | {r['steady_ms_per_frame']} | {r['fps']} |")
    md += [
        "",
        f"Shipping a frame through Dask (reference + camera out, RGBA back): "
        f"{result['shipping_ms_per_frame']} ms / frame; 2 workers vs serial: {result['speedup_2_workers']}x.",
    ]
    write_results(out_dir, "animate", result, "\n".join(md) + "\n")
    return result
