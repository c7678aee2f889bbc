"""Frame time of the Renderer: the demo scene (colour map, 570 decals in two layers, deformed
arrows) and a busier one (two parts, a lens, labels, events), orbiting 2 degrees a frame, each
frame recorded as a plan, played and read back. Median, min and max of ``--frames`` frames after
a warm-up, at two sizes. Run it once per checkout to compare (``--label`` names the run; the
results file keeps every label's numbers side by side):

    PYTHONPATH=/path/to/main/src python benchmarks/frame_time.py --label main
    PYTHONPATH=src python benchmarks/frame_time.py --label branch
"""

import argparse
import json
import os
import platform
import time
from pathlib import Path

import numpy as np

import decalmaps as dm
from decalmaps.app.demo import demo_scene
from decalmaps.research.bench import write_results

SIZES = ((640, 512), (1280, 1024))


def busy_scene():
    s = dm.shapes.icosphere(subdivisions=4)
    s = s.with_data(point_data={"t": np.sin(3 * s.vertices[:, 0]), "z": s.vertices[:, 2]})
    tube = dm.shapes.tube([[-1.6, 0, 0], [1.6, 0.3, 0.2]], radius=0.25)
    rng = np.random.default_rng(0)
    at = s.vertices[rng.choice(s.n_vertices, 200, replace=False)]
    layers = [
        dm.ColormapLayer("t"),
        dm.DecalLayer(dm.DecalMap(["disc", "rings"]), image_by="z", n_decals=400, radius=0.08, seed=1, halo=True),
        dm.PointLayer(at, size=5, color="gold", times=np.linspace(0, 10, 200), window=3.0),
        dm.LabelLayer(["north", "equator", "south"], at={"lat": [50.0, 5.0, -40.0], "lon": [10.0, -20.0, 60.0]}),
    ]
    layers[2].time = 6.0
    lens = dm.Lens((200, 200), 80, layers=[dm.ColormapLayer("z", cmap="gray")])
    return dm.Scene(s, layers=layers, parts=[dm.Part(tube, surface_color="orange")], lenses=[lens])


def frame_times(scene, width, height, frames):
    r = dm.Renderer(width=width, height=height)
    cam = scene.camera.for_aspect(width / height).copy()
    r.render(scene, camera=cam)  # warm-up: resources, pipelines
    times, cpu = [], []
    for _ in range(frames):
        cam.orbit(2.0, 0.0)
        t0, c0 = time.perf_counter(), time.process_time()
        r.render(scene, camera=cam)
        times.append((time.perf_counter() - t0) * 1e3)
        cpu.append((time.process_time() - c0) * 1e3)
    r.release()
    out = {"median": round(float(np.median(times)), 1), "min": round(min(times), 1), "max": round(max(times), 1)}
    # the process's CPU time (lavapipe's threads draw in it): what a frame costs, whatever else
    # runs on the machine, where the wall time also counts the waits for a core
    out.update(cpu_median=round(float(np.median(cpu)), 1), cpu_min=round(min(cpu), 1), cpu_max=round(max(cpu), 1))
    return out


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    p.add_argument("--frames", type=int, default=7)
    p.add_argument("--label", default="this checkout")
    p.add_argument("--out", default="benchmarks/results")
    a = p.parse_args(argv)
    if a.frames < 5:
        p.error("--frames: at least 5")
    scenes = {"demo": demo_scene(), "busy": busy_scene()}
    load = [round(x, 2) for x in os.getloadavg()]
    run = {}
    for name, scene in scenes.items():
        for w, h in SIZES:
            run[f"{name} {w}x{h}"] = frame_times(scene, w, h, a.frames)
    path = Path(a.out) / "frame_time.json"
    result = json.loads(path.read_text()) if path.exists() else {"runs": {}}
    result["device"] = dm.RenderContext().device_name
    result["cpu"] = platform.processor() or platform.machine()
    result["frames"] = a.frames
    result["runs"][a.label] = run
    # the machine may be shared: its 1-minute load average before and after this label's run
    result.setdefault("load", {})[a.label] = [load[0], round(os.getloadavg()[0], 2)]
    result["cores"] = os.cpu_count()
    labels = list(result["runs"])
    md = (
        f"# Frame time\n\nThe Renderer orbiting 2 degrees a frame (recorded, played, read back), "
        f"{result['device']}; ms per frame over {a.frames} frames after a warm-up, median (min-max).\n"
    )
    for title, k in (("Wall time", ""), ("CPU time of the process (lavapipe draws in its threads)", "cpu_")):
        md += f"\n{title}:\n\n| scene | {' | '.join(labels)} |\n|---|{'---|' * len(labels)}\n"
        for key in run:
            cells = []
            for label in labels:
                t = result["runs"][label].get(key)
                have = t is not None and f"{k}median" in t
                cells.append(f"{t[k + 'median']:.1f} ({t[k + 'min']:.1f}-{t[k + 'max']:.1f})" if have else "")
            md += f"| {key} | {' | '.join(cells)} |\n"
    loads = ", ".join(f"{label} {v[0]}-{v[1]}" for label, v in result["load"].items())
    md += (
        f"\nMachine: {result['cores']} cores ({result['cpu']}); 1-minute load average before-after each run: {loads}.\n"
    )
    write_results(a.out, "frame_time", result, md)
    print(md)


if __name__ == "__main__":
    main()
