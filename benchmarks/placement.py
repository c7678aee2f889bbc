"""Placement strategies on the Stanford bunny: uniform 10^6, Poisson 2x10^5, importance 10^5.

Run: python benchmarks/placement.py [--out DIR]   (same as `decalmaps bench placement`)

``--million [--src DIR]``: the first million-decal frame's CPU side instead (uniform placement,
the DecalSet, a whole decal layer's description at 10^6, Poisson by count at 2x10^5 and, with
``--poisson-million``, 10^6), CPU and wall seconds as JSON on stdout; ``--src`` imports another
checkout's ``src`` (e.g. main) to compare in the same session (issue 28, docs/performance.md).

``--poisson [--out DIR] [--runs N] [--quick]``: Poisson by count at 10^5 and 10^6 (and uniform at 10^6
beside it) on the bunny and on the bunny midpoint-subdivided to 278 K and 4.4 M triangles:
median of N runs (3) with min-max, CPU and wall seconds, the numba compile of a first run apart
(a fresh process with an empty kernel cache, then one that loads the cache); writes
``placement-poisson.json`` / ``.md`` under DIR (benchmarks/results); ``--quick``: a hundredth of
the counts.
"""

import json
import os
import resource
import subprocess
import sys
import tempfile
import time
import warnings


def million(argv) -> int:
    if "--src" in argv:
        sys.path.insert(0, argv[argv.index("--src") + 1])
    import decalmaps as dm
    from decalmaps.decals import placement as P
    from decalmaps.research.datasets import data_path

    warnings.simplefilter("ignore")
    s = dm.read_mesh(data_path("meshes/stanford-bunny.obj"))
    # compile (or load) the numba kernels outside the timings
    P.poisson(s, count=100, seed=1, progress=False)
    P.decal_set(s, P.uniform(s, 10))
    dm.DecalLayer("disc", n_decals=10).describe(s)

    def timed(label, f):
        c, w = time.process_time(), time.perf_counter()
        out = f()
        res[label] = {"cpu_s": round(time.process_time() - c, 3), "wall_s": round(time.perf_counter() - w, 3)}
        return out

    res = {"module": dm.__file__}
    u = timed("uniform 1M", lambda: P.uniform(s, 1_000_000, seed=1))
    timed("decal_set 1M", lambda: P.decal_set(s, u, radius=0.001))
    timed("layer describe 1M", lambda: dm.DecalLayer("disc", n_decals=1_000_000, seed=1).describe(s))
    timed("poisson 200K", lambda: P.poisson(s, count=200_000, seed=1, progress=False))
    if "--poisson-million" in argv:
        timed("poisson 1M", lambda: P.poisson(s, count=1_000_000, seed=1, progress=False))
    res["peak_rss_mb"] = round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)
    print(json.dumps(res, indent=1))
    return 0


FIRST_CALL = (
    "import time, decalmaps as dm; from decalmaps.decals import placement as P; "
    "s = dm.core.shapes.icosphere(subdivisions=3); t = time.perf_counter(); "
    "P.poisson(s, count=100, seed=1, progress=False); print(time.perf_counter() - t)"
)


def first_call_seconds(cache_dir) -> float:
    """Seconds of a fresh process's first Poisson call (the kernels compiled, or loaded from the
    cache in ``cache_dir``), the import excluded."""
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache_dir))
    out = subprocess.run([sys.executable, "-c", FIRST_CALL], env=env, capture_output=True, text=True, check=True)
    return round(float(out.stdout.split()[-1]), 2)


def poisson_scaling(argv) -> int:
    import numpy as np
    from scipy.spatial import cKDTree

    import decalmaps as dm
    from decalmaps.decals import placement as P
    from decalmaps.decals.poisson import r_max_2d
    from decalmaps.research.bench import machine_info, write_results
    from decalmaps.research.bench_scale import subdivide
    from decalmaps.research.datasets import data_path

    out_dir = argv[argv.index("--out") + 1] if "--out" in argv else "benchmarks/results"
    runs = int(argv[argv.index("--runs") + 1]) if "--runs" in argv else 3
    scale = 100 if "--quick" in argv else 1  # a smoke run: a hundredth of the counts
    warnings.simplefilter("ignore")
    before = machine_info()
    with tempfile.TemporaryDirectory() as cache:
        compile_s, cached_s = first_call_seconds(cache), first_call_seconds(cache)
    bunny = dm.read_mesh(data_path("meshes/stanford-bunny.obj"))
    P.poisson(bunny, count=100, seed=1, progress=False)  # load the kernels outside the timings
    rows = []
    for levels in (0, 1, 3):
        v, f = subdivide(bunny.vertices, bunny.faces, levels)
        s = dm.Surface(v, f, trusted_winding=True)
        for name, n in (
            ("uniform", 1_000_000 // scale),
            ("poisson", 100_000 // scale),
            ("poisson", 1_000_000 // scale),
        ):
            cpu, wall = [], []
            for _ in range(runs):
                c, w = time.process_time(), time.perf_counter()
                if name == "uniform":
                    got = P.uniform(s, n, seed=1)
                else:
                    got = P.poisson(s, count=n, seed=1, progress=False)
                cpu.append(time.process_time() - c)
                wall.append(time.perf_counter() - w)
            spacing = cKDTree(got.points).query(got.points, k=2)[0][:, 1].min() / (2 * r_max_2d(s.area, n))
            row = {"triangles": s.n_faces, "strategy": name, "count": len(got), "min_distance_ratio": round(spacing, 3)}
            for key, xs in (("cpu_s", cpu), ("wall_s", wall)):
                row[key] = {
                    "median": round(float(np.median(xs)), 2),
                    "min": round(min(xs), 2),
                    "max": round(max(xs), 2),
                }
            rows.append(row)
            print(
                f"placement: {s.n_faces:,} triangles, {name} {n:,}: cpu {row['cpu_s']} wall {row['wall_s']}", flush=True
            )
    result = {
        "machine_before": before,
        "machine_after": machine_info(),
        "runs": runs,
        "first_call_compile_s": compile_s,
        "first_call_cached_s": cached_s,
        "rows": rows,
    }

    def fmt(t):
        return f"{t['median']:.2f} ({t['min']:.2f}-{t['max']:.2f})"

    md = [
        "# Poisson-disk placement at 10^5 and 10^6",
        "",
        f"Machine: {before['cpu']}; load average {before['load_average']} before, "
        f"{result['machine_after']['load_average']} after (a shared machine: wall above CPU is others' load).",
        "",
        "The Stanford bunny and the bunny midpoint-subdivided (the same surface, 4x and 64x the "
        "triangles). Poisson by count: sample elimination from 4n uniform candidates; the minimum "
        "distance is over the densest packing's (2 r_max = 2 sqrt(A / (2 sqrt(3) n))). Median of "
        f"{runs} runs (min-max), seconds, the kernels loaded from numba's cache.",
        "",
        "| triangles | strategy | decals | CPU s | wall s | min distance / 2 r_max |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        md.append(
            f"| {r['triangles']:,} | {r['strategy']} | {r['count']:,} | {fmt(r['cpu_s'])} | {fmt(r['wall_s'])} | "
            f"{r['min_distance_ratio']:.3f} |"
        )
    md += [
        "",
        f"First call in a fresh process (import excluded): {compile_s:.1f} s compiling the kernels "
        f"(empty cache), {cached_s:.2f} s loading them from the cache.",
    ]
    write_results(out_dir, "placement-poisson", result, "\n".join(md) + "\n")
    print(f"placement: wrote {out_dir}/placement-poisson.md")
    return 0


if __name__ == "__main__":
    if "--million" in sys.argv:
        sys.exit(million(sys.argv[1:]))
    if "--poisson" in sys.argv:
        sys.exit(poisson_scaling(sys.argv[1:]))
    from decalmaps.app.cli import main

    sys.exit(main(["bench", "placement", *sys.argv[1:]]))
