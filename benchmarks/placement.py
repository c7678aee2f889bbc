"""Placement strategies on the Stanford bunny: uniform 10^6, Poisson 2x10^5, importance 10^5.

Run: python benchmarks/placement.py [--out DIR]   (same as `decalmaps bench placement`)

``--million [--src DIR]``: the first million-decal frame's CPU side instead (uniform placement,
the DecalSet, a whole decal layer's description at 10^6, Poisson by count at 2x10^5 and, with
``--poisson-million``, 10^6), CPU and wall seconds as JSON on stdout; ``--src`` imports another
checkout's ``src`` (e.g. main) to compare in the same session (issue 28, docs/performance.md).
"""

import json
import resource
import sys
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


if __name__ == "__main__":
    if "--million" in sys.argv:
        sys.exit(million(sys.argv[1:]))
    from decalmaps.app.cli import main

    sys.exit(main(["bench", "placement", *sys.argv[1:]]))
