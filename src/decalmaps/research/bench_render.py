"""Renderer benchmarks beyond Table 1: the run for a machine with a GPU, and edge anti-aliasing.

``gpu_bench``: Table 1 (50K..200K decals, 1280x1024) plus a million decals at 1920x1080 (radius
scaled so a point is covered about as often as at 200K), every method timed in one run, written
as ``table1-gpu.json`` / ``.md`` beside the lavapipe table (``make bench-gpu``; under 5 minutes on
a current GPU). ``quick``: a small form for the tests.

``antialias_bench``: the cost and the quality of the edge anti-aliasing and of supersampling on
the demo and the Table 1 bunny: milliseconds per frame (medians, one run) with each off and on,
and the mean error at silhouette pixels against a 4x4-supersampled reference; writes
``antialias.json`` / ``.md`` and before / after crops for docs/methods.md.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from .bench import _median_ms, table1, write_results

__all__ = ["gpu_bench", "antialias_bench"]

MILLION = (1_000_000, 0.003 * np.sqrt(200_000 / 1_000_000), 1920, 1080)


def gpu_bench(*, out_dir="benchmarks/results", quick: bool = False, frames: int = 5, runs: int = 1, log=print) -> dict:
    """Table 1 and the million-decal case on this machine's GPU; ``table1-gpu.{json,md}``."""
    if quick:
        return table1(
            out_dir=out_dir, quick=True, frames=1, runs=1, log=log, stem="table1-gpu", extra=[(20_000, 0.003, 384, 216)]
        )
    return table1(out_dir=out_dir, frames=frames, runs=runs, log=log, stem="table1-gpu", extra=[MILLION])


def _edge_error(img, ref, mask) -> float:
    return float(np.abs(img[mask].astype(np.float64) - ref[mask].astype(np.float64))[:, :3].mean())


def bunny_checkerboards(n: int, aspect: float):
    """The antialias benchmark's heavy scene: ``n`` small checkerboard decals on the Stanford
    bunny (its data file), seen from the side: contrast at nearly every pixel of the surface."""
    from ..core.io import read_mesh
    from ..scene.camera import Camera
    from ..scene.layers import DecalLayer
    from ..scene.scene import Scene
    from .datasets import data_path

    surf = read_mesh(data_path("meshes/stanford-bunny.obj"))
    cam = Camera.fit(surf, azimuth=90, elevation=10, up=(0, 1, 0), aspect=aspect, sphere=1.02)
    layer = DecalLayer("checkerboard", centers="uniform", n_decals=n, radius=0.003, orient="random", seed=0)
    return Scene(surf, layers=[layer], camera=cam)


def antialias_bench(*, out_dir="benchmarks/results", quick: bool = False, frames: int = 5, crops=None, log=print):
    """Time and score edge AA and SSAA; writes ``antialias.{json,md}`` (and crops when
    ``crops`` names a folder)."""
    from ..app.demo import demo_scene
    from ..app.image import save_png
    from ..render import RenderContext, Renderer

    w, h = (320, 256) if quick else (1280, 1024)
    scenes = {"demo": demo_scene()}
    try:
        n = 20_000 if quick else 200_000
        scenes[f"bunny, {n:,} decals"] = bunny_checkerboards(n, w / h)
    except Exception as exc:  # the bunny is optional: the demo needs no data
        log(f"antialias: bunny skipped ({exc})")
    ctx = RenderContext()  # one device for every renderer of the run (and the same pipelines)
    rows = []
    for name, scene in scenes.items():
        # edge AA off and on alternate frame by frame on one renderer, so both see the same load
        r = Renderer(width=w, height=h, context=ctx)
        times, img = {"off": [], "edge_aa": []}, {}
        r.render(scene)
        for _ in range(frames):
            for mode in times:
                r.edge_aa = mode == "edge_aa"
                t0 = time.perf_counter()
                img[mode] = r.render(scene)
                times[mode].append((time.perf_counter() - t0) * 1e3)
        r.release()
        ms = {m: float(np.median(v)) for m, v in times.items()}
        r = Renderer(width=w, height=h, ssaa=2, edge_aa=False, context=ctx)
        ms["ssaa2"], _ = _median_ms(r, scene, frames)
        img["ssaa2"] = r.read_output()
        r.release()
        log(f"antialias: {name}: " + ", ".join(f"{m} {v:.1f} ms/frame" for m, v in ms.items()))
        ref_r = Renderer(width=w, height=h, ssaa=4, edge_aa=False, context=ctx)
        ref_r.render(scene)
        ref = ref_r.read_output()
        face = ref_r.read_gbuffer()["face"] >= 0
        ref_r.release()
        # silhouette pixels: where the 4x4 reference's coverage is partial
        coverage = face.reshape(h, 4, w, 4).mean(axis=(1, 3))
        edge = (coverage > 0) & (coverage < 1)
        rows.append(
            {
                "scene": name,
                "ms_off": round(ms["off"], 2),
                "ms_edge_aa": round(ms["edge_aa"], 2),
                "ms_ssaa2": round(ms["ssaa2"], 2),
                "edge_aa_cost": round(ms["edge_aa"] / ms["off"] - 1, 3),
                "edge_pixels": int(edge.sum()),
                "error_off": round(_edge_error(img["off"], ref, edge), 2),
                "error_edge_aa": round(_edge_error(img["edge_aa"], ref, edge), 2),
                "error_ssaa2": round(_edge_error(img["ssaa2"], ref, edge), 2),
            }
        )
        if crops is not None:
            ys, xs = np.nonzero(edge)
            y0 = int(np.clip(ys[len(ys) // 3] - 30, 0, h - 60))
            x0 = int(np.clip(xs[len(xs) // 3] - 40, 0, w - 80))
            tiles = [img[m][y0 : y0 + 60, x0 : x0 + 80] for m in ("off", "edge_aa", "ssaa2")]
            strip = np.concatenate([np.kron(t, np.ones((4, 4, 1), np.uint8)) for t in tiles], axis=1)
            stem = name.split(",")[0]
            save_png(strip, Path(crops) / f"antialias-{stem}.png")
    result = {
        "device": ctx.device_name,
        "resolution": [w, h],
        "frame": f"G-buffer + layers + shade (+ edge AA) + RGBA8 read-back; median of {frames} frames",
        "rows": rows,
    }
    lines = [
        f"# Edge anti-aliasing and supersampling, {w}x{h}",
        "",
        f"Device: {result['device']}. Frame: {result['frame']}. Error: mean absolute RGB difference "
        "(0-255) at silhouette pixels against a 4x4-supersampled frame.",
        "",
        "| scene | off ms | edge AA ms | cost | ssaa=2 ms | edge pixels | error off | error edge AA | error ssaa=2 |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['scene']} | {r['ms_off']:.1f} | {r['ms_edge_aa']:.1f} | {100 * r['edge_aa_cost']:+.1f}% | "
            f"{r['ms_ssaa2']:.1f} | {r['edge_pixels']:,} | {r['error_off']:.1f} | {r['error_edge_aa']:.1f} | "
            f"{r['error_ssaa2']:.1f} |"
        )
    write_results(out_dir, "antialias", result, "\n".join(lines) + "\n")
    return result
