"""The edge AA pass alone, timed apart from the frame: where its cost lies.

Run: python benchmarks/edge_aa_pass.py [[SHADER=]VARIANT.wgsl[,SHADER=FILE...] ...] [--frames N] [--size W H]
    [--scene demo|bunny]

The demo scene (or the antialias benchmark's bunny) is drawn once per renderer; then, round after round, each renderer's edge AA
pass (over the whole frame, with its copy back into the output) is submitted alone and waited
for, and the demo's frame without edge AA is timed in the same round, so that a load that comes
and goes on a shared machine falls on all of them alike. Each VARIANT is another
``edge_aa.wgsl`` (or, as ``edge_mark.wgsl=FILE``, another of the pass's shaders, several
joined by commas; e.g. one cut short by an early ``return``) drawn by a renderer of its own
context; the script prints how far its image is from the current shader's and the medians.
A frame timer cannot see a difference of a few per cent on a loaded lavapipe; the pass alone
can (benchmarks/results/antialias.md).
"""

import argparse
import os
import time

import numpy as np

from decalmaps.app.demo import demo_scene
from decalmaps.render import RenderContext, Renderer, passes, shaders
from decalmaps.research.bench_render import bunny_checkerboards


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "variants",
        nargs="*",
        help="other edge_aa.wgsl files (or SHADER=FILE[,SHADER=FILE]) to time beside the current ones",
    )
    ap.add_argument("--frames", type=int, default=8, help="rounds (median reported)")
    ap.add_argument("--size", type=int, nargs=2, default=(1920, 1080), metavar=("W", "H"))
    ap.add_argument(
        "--scene", choices=("demo", "bunny"), default="demo", help="bunny: 200,000 checkerboards (a data file)"
    )
    args = ap.parse_args()
    w, h = args.size
    scene = demo_scene() if args.scene == "demo" else bunny_checkerboards(200_000, w / h)
    read = shaders._read.__wrapped__  # the uncached reader: each context compiles its own source
    renderers, images = {}, {}
    try:
        for variant in [None, *args.variants]:
            replaced = {}  # shader file -> its variant's source
            for item in (variant or "").split(","):
                shader, _, path = ("edge_aa.wgsl=" + item if item and "=" not in item else item).rpartition("=")
                if path:
                    replaced[shader] = open(path).read()
            shaders._read = lambda n, replaced=replaced: replaced[n] if n in replaced else read(n)
            r = Renderer(width=w, height=h, context=RenderContext())
            key = "current" if variant is None else variant
            images[key] = r.render(scene).astype(int)
            renderers[key] = r
    finally:
        shaders._read = read
    off = Renderer(width=w, height=h, edge_aa=False, context=RenderContext())
    images["off"] = off.render(scene).astype(int)
    for key, img in images.items():
        diff = np.abs(img - images["current"]).max(-1)
        print(f"{key}: max difference to current {diff.max()}, pixels above 2: {(diff > 2).sum()}")

    def pass_ms(r) -> float:
        enc = r.device.create_command_encoder()
        passes.encode_edge_aa(r, enc, (0, 0, w, h))
        t0 = time.perf_counter()
        r.device.queue.submit([enc.finish()])
        r.read_output()  # waits for the pass
        return (time.perf_counter() - t0) * 1e3

    times = {k: [] for k in [*renderers, "frame without edge AA", "read-back alone"]}
    for _ in range(args.frames):
        for key, r in renderers.items():
            times[key].append(pass_ms(r))
        t0 = time.perf_counter()
        off.render(scene)
        times["frame without edge AA"].append((time.perf_counter() - t0) * 1e3)
        t0 = time.perf_counter()
        off.read_output()
        times["read-back alone"].append((time.perf_counter() - t0) * 1e3)
    frame = float(np.median(times["frame without edge AA"]))
    for key, v in times.items():
        med = float(np.median(v))
        print(f"{key}: {med:.1f} ms (min {min(v):.1f}, max {max(v):.1f}), {100 * med / frame:.1f}% of the frame")
    print("load average", [round(x, 2) for x in os.getloadavg()], "cores", os.cpu_count())


if __name__ == "__main__":
    main()
