"""Where a frame's time goes, pass by pass: each pass of the recorded frame plan submitted alone
and waited for, beside the whole plan in one submission (median of ``--runs``).

The scene is the scale benchmark's (``decalmaps.research.bench_scale``): a mesh file, uniform
discs at a coverage of 4, the same camera. Run, for example on the 10 M-triangle bunny the scale
benchmark writes into out/bench-meshes:

    python benchmarks/pass_times.py out/bench-meshes/bunny-split12.ply --decals 10000 --size 1280 720

A pass timed alone reads what the passes before it left in their targets, so its time is its own
work; the sum of the passes exceeds the whole by the submissions' fixed cost.
"""

import argparse
import time

import numpy as np
import wgpu

import decalmaps as dm
from decalmaps.render import plan
from decalmaps.research.bench_scale import _job


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("mesh")
    ap.add_argument("--decals", type=int, default=10_000)
    ap.add_argument("--size", type=int, nargs=2, default=(1280, 720), metavar=("W", "H"))
    ap.add_argument("--runs", type=int, default=3)
    args = ap.parse_args(argv)
    w, h = args.size
    surf, _, samples, _, radius, colors, _, cam = _job(args.mesh, args.decals, w, h, 0)
    layers = [dm.DecalLayer("disc", centers=samples, radius=radius, tint=colors, seed=0)] if args.decals else []
    scene = dm.Scene(surf, layers=layers, camera=cam)
    r = dm.Renderer(width=w, height=h)
    r.render(scene)
    r.render(scene, read=False)
    tiny = r.device.create_buffer(size=16, usage=wgpu.BufferUsage.COPY_SRC | wgpu.BufferUsage.COPY_DST)

    def run(commands) -> float:
        t0 = time.perf_counter()
        enc = r.device.create_command_encoder()
        plan.encode(enc, commands)
        r.device.queue.submit([enc.finish()])
        r.device.queue.read_buffer(tiny)  # waits for the submission
        return (time.perf_counter() - t0) * 1e3

    commands = r.plan.commands
    names = ["whole plan"]
    for i, cmd in enumerate(commands):
        pipes = [d.get("pipeline") for d in cmd.get("draws", [])] + [cmd.get("pipeline")]
        labels = sorted({getattr(p, "label", "") for p in pipes if p is not None} - {""})
        names.append(f"{i:02d} {cmd['op']} {','.join(labels)}".rstrip())
    times = {n: [] for n in names}
    for _ in range(args.runs):
        times[names[0]].append(run(commands))
        for name, cmd in zip(names[1:], commands):
            times[name].append(run([cmd]))
    print(f"{surf.n_faces:,} triangles, {args.decals:,} decals, {w}x{h}, {r.ctx.device_name}")
    for name, t in times.items():
        print(f"{np.median(t):10.1f} ms  ({min(t):.1f}-{max(t):.1f})  {name}")
    r.release()


if __name__ == "__main__":
    main()
