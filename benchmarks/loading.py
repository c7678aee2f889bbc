"""Mesh loading at millions of triangles: load time and peak memory per size and format.

The meshes are the Stanford bunny with every triangle split into k x k (shared edge points):
k = 7 gives 3.4 M triangles (the binary PLY is 65 MB, the size of issue 28's 61 MB file),
k = 12 gives 10.0 M. They are written once (binary PLY, ASCII OBJ, binary STL) into --meshes
(default /tmp/decalmaps-loading) and never belong in the repository.

Each load runs ``read_mesh`` in a fresh interpreter, so peak RSS is that of a process that
loads one mesh, and the numba kernels are loaded from their cache (a first run compiles them:
a few seconds, once). ``--src`` times another checkout's ``src`` (e.g. main) in the same run,
the "before" column.

Run: python benchmarks/loading.py [--src /work/main/src] [--sizes 3m,10m] [--formats ply,stl,obj]
                                 [--repeats 3] [--out benchmarks/results]
Writes loading.json and loading.md.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
from pathlib import Path

import numpy as np

SIZES = {"3m": 7, "10m": 12}
HERE = Path(__file__).resolve().parent

CHILD = r"""
import json, resource, sys, time, warnings
warnings.simplefilter("ignore")
sys.path.insert(0, sys.argv[1])
t0 = time.perf_counter()
from decalmaps.core.io import read_mesh
t1, c1 = time.perf_counter(), time.process_time()
s = read_mesh(sys.argv[2])
t2, c2 = time.perf_counter(), time.process_time()
print(json.dumps({"import_s": t1 - t0, "load_s": t2 - t1, "cpu_s": c2 - c1,
                  "rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
                  "vertices": s.n_vertices, "triangles": s.n_faces}))
"""


def make_meshes(folder: Path, sizes, formats) -> dict:
    import meshio

    from decalmaps import read_mesh
    from decalmaps.research.bench_scale import split
    from decalmaps.research.datasets import data_path

    folder.mkdir(parents=True, exist_ok=True)
    paths = {(s, fmt): folder / f"bunny-{s}.{fmt}" for s in sizes for fmt in formats}
    if all(p.exists() for p in paths.values()):
        return paths
    bunny = read_mesh(data_path("meshes/stanford-bunny.obj"))
    for size in sizes:
        todo = [fmt for fmt in formats if not paths[(size, fmt)].exists()]
        if not todo:
            continue
        v, f = split(bunny.vertices, bunny.faces, SIZES[size])
        mesh = meshio.Mesh(v, [("triangle", f)])
        for fmt in todo:
            print(f"writing {paths[(size, fmt)]}", flush=True)
            meshio.write(paths[(size, fmt)], mesh, **({} if fmt == "obj" else {"binary": True}))
    return paths


def load_once(src: str, path: Path) -> dict:
    out = subprocess.run([sys.executable, "-c", CHILD, src, str(path)], capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--src", help="another checkout's src folder, timed as 'before'")
    ap.add_argument("--sizes", default="3m,10m")
    ap.add_argument("--formats", default="ply,stl,obj")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--before-repeats", type=int, default=1, help="runs of --src (meshio is slow: one by default)")
    ap.add_argument("--meshes", default="/tmp/decalmaps-loading")
    ap.add_argument("--out", default=str(HERE / "results"))
    args = ap.parse_args(argv)
    sizes, formats = args.sizes.split(","), args.formats.split(",")
    paths = make_meshes(Path(args.meshes), sizes, formats)
    here_src = str(HERE.parent / "src")
    rows = []
    for size in sizes:
        for fmt in formats:
            p = paths[(size, fmt)]
            row = {"size": size, "format": fmt, "file_mb": p.stat().st_size / 1e6}
            load_once(here_src, p)  # the first run may compile the kernels into numba's cache
            for label, src, n in (("after", here_src, args.repeats), ("before", args.src, args.before_repeats)):
                if src is None:
                    continue
                runs = [load_once(src, p) for _ in range(n)]
                t = [r["load_s"] for r in runs]
                row[label] = {
                    "runs": n,
                    "median_s": float(np.median(t)),
                    "min_s": min(t),
                    "max_s": max(t),
                    "cpu_s": float(np.median([r["cpu_s"] for r in runs])),
                    "rss_mb": max(r["rss_mb"] for r in runs),
                    "triangles": runs[0]["triangles"],
                }
                print(size, fmt, label, row[label], flush=True)
            rows.append(row)
    load = os.getloadavg()
    info = {"machine": platform.processor() or platform.machine(), "cores": os.cpu_count(), "loadavg": load}
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "loading.json").write_text(json.dumps({"machine": info, "rows": rows}, indent=2))
    lines = [
        "# Mesh loading (benchmarks/loading.py)",
        "",
        f"{info['cores']} cores, load average {load[0]:.1f} at the end of the run (the machine is shared: wall "
        "times carry the others' load; CPU seconds are read_mesh's own, without the import).",
        "",
        "| mesh | format | file MB | after: load s median (min-max) | CPU s | peak RSS MB | "
        "before: load s (runs) | CPU s | peak RSS MB | speed-up |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        a, b = r.get("after"), r.get("before")
        tri = f"{a['triangles'] / 1e6:.1f} M" if a else r["size"]
        cells = [tri, r["format"], f"{r['file_mb']:.0f}"]
        cells += [f"{a['median_s']:.2f} ({a['min_s']:.2f}-{a['max_s']:.2f})", f"{a['cpu_s']:.1f}", f"{a['rss_mb']:.0f}"]
        if b:
            cells += [f"{b['median_s']:.2f} ({b['runs']})", f"{b['cpu_s']:.1f}", f"{b['rss_mb']:.0f}"]
            cells.append(f"{b['median_s'] / a['median_s']:.1f}x")
        else:
            cells += ["-", "-", "-", "-"]
        lines.append("| " + " | ".join(cells) + " |")
    (out / "loading.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
