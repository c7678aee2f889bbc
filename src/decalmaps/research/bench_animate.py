"""The batch-rendering benchmark: frames per second of the embedded demo's orbit rendered
serially, on one Dask worker and on two, in one run on this machine, and the per-frame cost of
shipping a frame through Dask (a scene reference and a camera out, an RGBA frame back)."""

from __future__ import annotations

import json
import platform
import time

from ..core.output import write_text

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
    for label, workers in (("serial", 1), ("dask, 1 worker", "dask1"), ("dask, 2 workers", 2)):
        kw = {"workers": 1} if workers == 1 else {"workers": 1 if workers == "dask1" else workers}
        if workers == "dask1":
            from dask.distributed import LocalCluster

            with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as cl:
                t0 = time.perf_counter()
                first = None
                for k, _ in enumerate(render_frames("demo", cams, size=size, scheduler=cl.scheduler_address)):
                    if k == 0:
                        first = time.perf_counter()
                end = time.perf_counter()
        else:
            t0 = time.perf_counter()
            first = None
            for k, _ in enumerate(render_frames("demo", cams, size=size, **kw)):
                if k == 0:
                    first = time.perf_counter()
            end = time.perf_counter()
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
    from pathlib import Path

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    write_text(out / "animate.json", json.dumps(result, indent=2) + "\n")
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
    write_text(out / "animate.md", "\n".join(md) + "\n")
    return result
