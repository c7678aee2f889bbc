"""Labels at scale: 10,000 labels on a globe (icosphere of 10,242 vertices) over a draped image,
frame time with and without them, still and while orbiting (each orbit step re-lays out and
declutters every label and uploads the shown glyphs). Median of ``--frames`` frames after a
warm-up, each frame including the synchronous read-back of the RGBA8 image.

Run: python benchmarks/labels.py [--labels N] [--width W --height H] [--frames K] [--out DIR]
"""

import argparse
import platform
import time

import numpy as np

import decalmaps as dm
from decalmaps.core import shapes
from decalmaps.research import bench
from decalmaps.research.bench import write_results


def median_ms(fn, frames):
    return bench.median_ms(fn, frames)[0]


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    p.add_argument("--labels", type=int, default=10_000)
    p.add_argument("--width", type=int, default=1280)
    p.add_argument("--height", type=int, default=1024)
    p.add_argument("--frames", type=int, default=5)
    p.add_argument("--out", default="benchmarks/results")
    a = p.parse_args(argv)
    rng = np.random.default_rng(0)
    n = a.labels
    lat, lon = np.degrees(np.arcsin(rng.uniform(-1, 1, n))), rng.uniform(-180, 180, n)
    words = ["Alpha", "Bravo", "Charlie", "Delta", "Echo", "Foxtrot", "Golf", "Hotel", "India", "Juliett"]
    texts = [f"{words[i % 10]} {i}" for i in range(n)]
    globe = shapes.icosphere(subdivisions=5)
    t0 = time.perf_counter()
    labels = dm.LabelLayer(texts, at={"lat": lat, "lon": lon}, size=0.03, priority=rng.random(n))
    desc = labels.describe(globe)
    describe_s = time.perf_counter() - t0
    image = dm.ImageLayer(rng.integers(0, 256, (64, 128, 3), dtype=np.uint8))
    scene = dm.Scene(globe, layers=[image, labels], camera=dm.Camera.fit(globe, aspect=a.width / a.height))
    r = dm.Renderer(width=a.width, height=a.height)
    labels.visible = False
    base = median_ms(lambda: r.render(scene), a.frames)
    labels.visible = True
    still = median_ms(lambda: r.render(scene), a.frames)
    orbit = median_ms(lambda: (scene.camera.orbit(3.0, 0.0), r.render(scene)), a.frames)
    t0 = time.perf_counter()
    shown = desc.frame(scene.camera, a.width, a.height)["shown"]
    layout_ms = (time.perf_counter() - t0) * 1e3
    result = {
        "device": r.ctx.adapter.info.get("device", "?"),
        "cpu": platform.processor() or platform.machine(),
        "size": [a.width, a.height],
        "labels": n,
        "glyphs": int(len(desc.glyph_label)),
        "shown": int(shown.sum()),
        "describe_s": round(describe_s, 2),
        "layout_ms": round(layout_ms, 1),
        "frame_ms_without_labels": round(base, 1),
        "frame_ms_still": round(still, 1),
        "frame_ms_orbiting": round(orbit, 1),
    }
    md = (
        f"# Labels at scale\n\n{n:,} labels ({result['glyphs']:,} glyphs) on a globe, {a.width}x{a.height}, "
        f"{result['device']}; median of {a.frames} frames with read-back.\n\n"
        "| | ms/frame |\n|---|---|\n"
        f"| image layer only | {base:.1f} |\n| with the labels, still | {still:.1f} |\n"
        f"| with the labels, orbiting (layout + declutter + upload each frame) | {orbit:.1f} |\n\n"
        f"Labels shown after the declutter: {result['shown']:,}; layout and declutter on the CPU: "
        f"{layout_ms:.1f} ms; describing the layer once (snapping, atlas, curvature): {describe_s:.2f} s.\n"
    )
    write_results(a.out, "labels", result, md)
    print(md)


if __name__ == "__main__":
    main()
