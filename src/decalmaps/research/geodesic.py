"""The radial coordinate on real meshes: each estimator against the exact geodesic distance
(the paper's future work 1).

For decal centres at random vertices of the bunny, the bumpy sphere and the aneurysm, and decal
radii of 2, 5 and 10 mean edge lengths, every estimator's r at the points inside the sphere mask
is compared with the exact polyhedral geodesic distance from the centre (MMP algorithm,
``pygeodesic``). Exact rather than the heat method: the heat method's own error is of the order
of an edge length, as large as the errors being measured at R = 2 edges.

Points are the mesh vertices with ``|p - c| <= R`` (the decal's mask) whose geodesic distance is
at most 2R: farther ones lie on another sheet of the surface (a bunny ear seen through the mask)
and are counted, not measured. Geodesics are computed on the patch of faces within 2.5 R of the
centre, which holds every shortest path of length <= 2R, so they are exact for the measured
points. Two sources, as in the paraboloid study: ``numpy`` (the reference parametrization at
the vertices) and ``gpu`` (the renderer's float32 output at every covered pixel of a view along
the centre's normal, against the geodesic distance interpolated in the pixel's triangle).

The mean curvature at a centre is estimated by a least-squares quadric
``z = d1 x + d2 y + (a x^2 + 2 b x y + c y^2) / 2`` over the vertices within R in the tangent
frame of the vertex normal; ``H = (a + c) / 2``. Rows are binned by ``|H| R``.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from ..core.errors import DecalmapsError
from ..core.output import atomic_write, write_text
from ..decals import exact, param

__all__ = [
    "geodesic_study",
    "MESHES",
    "ESTIMATORS",
    "EXACT",
    "patch_geodesics",
    "mean_curvature",
    "centre_errors",
    "point_errors",
    "sample_points",
    "exact_decals",
]

MESHES = {"bunny": "meshes/stanford-bunny.obj", "bumpy": "meshes/bumpy.off", "aneurysm": "meshes/aneurysm-artery.vtp"}
#: label -> (estimator, b)
ESTIMATORS = {
    "euclidean": ("euclidean", 5.0),
    "cosine": ("cosine", 5.0),
    "isophotic b=4": ("isophotic", 4.0),
    "isophotic b=5": ("isophotic", 5.0),
    "isophotic b=6": ("isophotic", 6.0),
    "parabolic": ("parabolic", 5.0),
    "circular": ("circular", 5.0),
}
#: label -> solver of the exact decals (decals/exact.py)
EXACT = {"exact (DEM)": "dem", "exact (MMP)": "mmp"}
RADII_EDGES = (2, 5, 10)
#: sampled points per decal (one per face in the mask, at most this many)
MAX_POINTS = 300
CURVATURE_BINS = (0.0, 0.05, 0.2, np.inf)  # |H| R


def mean_edge(surface) -> float:
    f, v = surface.faces, surface.vertices
    return float(np.mean([np.linalg.norm(v[f[:, i]] - v[f[:, (i + 1) % 3]], axis=1).mean() for i in range(3)]))


def patch_geodesics(surface, centre: int, reach: float, points=None):
    """Exact geodesic distance from vertex ``centre`` to every vertex (inf outside the patch of
    faces within ``reach`` of it; exact for distances up to ``reach``). With ``points`` = (faces,
    barycentrics), one point per face at most, also the distance to each point: the patch with
    those faces split at them is the same polyhedral surface, so the split changes no distance.
    """
    try:
        import pygeodesic.geodesic as geodesic
    except ImportError:
        raise DecalmapsError("the geodesic study needs pygeodesic: pip install 'decalmaps[study]'") from None

    v, f = surface.vertices, surface.faces
    near = np.linalg.norm(v - v[centre], axis=1) <= reach
    keep = near[f].all(axis=1)
    extra = np.zeros((0, 3))
    if points is not None:
        pf, pb = points
        keep[pf] = False  # replaced by their three parts
        extra = np.einsum("nk,nkd->nd", pb, v[f[pf]])
        k = len(v) + np.arange(len(pf))
        split = np.concatenate([np.column_stack([f[pf, i], f[pf, (i + 1) % 3], k]) for i in range(3)])
        faces = np.vstack([f[keep], split])
    else:
        faces = f[keep]
    allv = np.vstack([v, extra])
    used = np.unique(faces)
    local = np.full(len(allv), -1)
    local[used] = np.arange(len(used))
    if local[centre] < 0:
        raise DecalmapsError(f"vertex {centre} has no face within {reach}")
    algo = geodesic.PyGeodesicAlgorithmExact(allv[used], local[faces])
    d, _ = algo.geodesicDistances(np.array([local[centre]]), np.arange(len(used)))
    out = np.full(len(allv), np.inf)
    d = np.asarray(d, np.float64)
    out[used] = np.where(np.isfinite(d) & (d < 1e300), d, np.inf)
    return out[: len(v)] if points is None else (out[: len(v)], out[len(v) :])


def mean_curvature(surface, centre: int, radius: float) -> float:
    """Mean curvature at a vertex from a least-squares quadric over the vertices within ``radius``."""
    return float(exact.mean_curvature(surface, surface.vertices[centre], surface.normals[centre], radius)[0])


def sample_points(surface, centre: int, radius: float, rng, max_points: int = MAX_POINTS):
    """(faces, barycentrics): one uniformly random point in each of up to ``max_points`` faces
    whose centroid lies in the decal's sphere (what the pixels of a decal see)."""
    v, f = surface.vertices, surface.faces
    centroid = v[f].mean(axis=1)
    cand = np.flatnonzero(np.linalg.norm(centroid - v[centre], axis=1) <= radius)
    if len(cand) > max_points:
        cand = np.sort(rng.choice(cand, max_points, replace=False))
    return cand, rng.dirichlet((1.0, 1.0, 1.0), len(cand))


def centre_decals(surface, centres, radius: float):
    """A ``DecalSet`` of decals at vertices ``centres`` (their normals, the default tangent)."""
    from ..decals.decalset import DecalSet

    centres = np.atleast_1d(np.asarray(centres, np.int64))
    n = surface.normals[centres].astype(np.float64)
    # a face of each centre: the first that holds it
    first = np.full(surface.n_vertices, -1)
    fl = surface.faces.ravel()
    first[fl[::-1]] = (np.arange(len(fl)) // 3)[::-1]
    return DecalSet(
        center=surface.vertices[centres].astype(np.float64),
        normal=n,
        tangent_u=param.default_tangent(n),
        radius=np.full(len(centres), float(radius)),
        decal_index=np.zeros(len(centres), int),
        tint=np.ones((len(centres), 4)),
        opacity=np.ones(len(centres)),
        order=np.zeros(len(centres)),
        face=first[centres],
    )


def centre_decal(surface, centre: int, radius: float):
    """A one-decal ``DecalSet`` at vertex ``centre``."""
    return centre_decals(surface, [centre], radius)


def exact_decals(surface, centres, radius: float) -> tuple[dict, dict]:
    """{label: [Patch per centre]} of the exact decals at vertices ``centres`` by each solver,
    and {label: CPU seconds per decal}, all decals of a layer computed in one call (as the
    renderer does)."""
    ds = centre_decals(surface, centres, radius)
    exact.exact_patches(surface, ds.take([0]), solver="dem")  # compile (or load) the kernel first
    patches, cost = {}, {}
    for label, solver in EXACT.items():
        t = time.perf_counter()
        patches[label] = exact.exact_patches(surface, ds, solver=solver)
        cost[label] = (time.perf_counter() - t) / len(ds)
    return patches, cost


def point_errors(surface, centre: int, radius: float, points, geo_points, patches) -> tuple[dict, int, dict]:
    """{label: |r - g| / R} at the sampled points inside the mask whose geodesic distance is at
    most 2R (estimators: the point and the interpolated normal, as a pixel sees them; exact
    decals: (x, y) interpolated in the point's triangle, as the exact pass does), how many were
    excluded, and {exact label: (points the patch misses, those of them nearer than REACH R)}."""
    v, nrm, f = surface.vertices, surface.normals, surface.faces
    pf, pb = points
    p = np.einsum("nk,nkd->nd", pb, v[f[pf]])
    n_p = np.einsum("nk,nkd->nd", pb, nrm[f[pf]].astype(np.float64))
    n_p /= np.linalg.norm(n_p, axis=1, keepdims=True)
    inside = np.linalg.norm(p - v[centre], axis=1) <= radius
    ok = inside & (geo_points <= 2 * radius)
    p, n_p, g, pf, pb = p[ok], n_p[ok], geo_points[ok], pf[ok], pb[ok]
    c, n_c = v[centre], nrm[centre]
    errs = {}
    for label, (est, b) in ESTIMATORS.items():
        errs[label] = np.abs(param.radial_coordinate(p, n_p, c, n_c, estimator=est, b=b) - g) / radius
    missing = {}
    for label, patch in patches.items():
        where = np.full(surface.n_faces, -1)
        where[patch.face_ids] = np.arange(len(patch.face_ids))
        lf = where[pf]
        hit = lf >= 0
        # a point the patch misses is farther than REACH R along the mesh (any path leaving the
        # patch's ball is that long), where the decal shows nothing: right where g is too, and
        # off by at least REACH R - g where it is not (a face dropped at the cut locus)
        e = np.maximum(exact.REACH - g / radius, 0.0)
        xy = exact.pixel_uv(patch, lf[hit], pb[hit], scale=1.0) * 2.0 - 1.0
        e[hit] = np.abs(np.linalg.norm(xy, axis=1) * radius - g[hit]) / radius
        errs[label] = e
        missing[label] = (int((~hit).sum()), int((~hit & (g < exact.REACH * radius)).sum()))
    return errs, int(inside.sum() - ok.sum()), missing


def centre_errors(surface, centre: int, radius: float, geo: np.ndarray, patches=None) -> tuple[dict, np.ndarray, int]:
    """{label: |r - g| / R} at the measured vertices, their indices, and how many were excluded.
    ``patches``: {label: Patch} of exact decals measured at the same vertices (a vertex the
    patch misses counts as error 1)."""
    v, nrm = surface.vertices, surface.normals
    d = np.linalg.norm(v - v[centre], axis=1)
    inside = (d <= radius) & (np.arange(len(v)) != centre)
    same_sheet = inside & (geo <= 2 * radius)
    idx = np.flatnonzero(same_sheet)
    c, n_c = v[centre], nrm[centre]
    errs = {}
    for label, (est, b) in ESTIMATORS.items():
        r = param.radial_coordinate(v[idx], nrm[idx], c, n_c, estimator=est, b=b)
        errs[label] = np.abs(r - geo[idx]) / radius
    for label, patch in (patches or {}).items():
        r = np.full(len(v), np.nan)
        r[patch.vertices] = patch.r
        errs[label] = np.where(np.isfinite(r[idx]), np.abs(r[idx] - geo[idx]) / radius, 1.0)
    return errs, idx, int(inside.sum() - same_sheet.sum())


def _stats(e: np.ndarray) -> dict:
    if e.size == 0:
        return {"points": 0, "max": np.nan, "mean": np.nan, "p95": np.nan}
    return {"points": int(e.size), "max": float(e.max()), "mean": float(e.mean()), "p95": float(np.percentile(e, 95))}


def _gpu_errors(renderer, surface, centre, radius, geo, label):
    """GPU r at covered pixels against the geodesic distance interpolated in each pixel's triangle."""
    from ..scene.camera import Camera
    from ..scene.layers import DecalLayer
    from ..scene.scene import Scene

    est, b = ESTIMATORS[label]
    c, n = surface.vertices[centre], surface.normals[centre]
    layer = DecalLayer("disc", centers=c[None], radius=radius, estimator=est, b=b)
    up = np.cross(n, param.default_tangent(n[None])[0])
    cam = Camera(position=c + n * radius * 4.0, target=c, up=up, fov=40.0)
    g = renderer.decal_coordinates(Scene(surface, layers=[layer], camera=cam, lighting=False), layer, camera=cam)
    hit = np.isfinite(g["r"]) & (g["face"] >= 0)
    tri = surface.faces[g["face"][hit]]
    gd = np.einsum("nk,nk->n", g["bary"][hit], geo[tri])
    ok = np.isfinite(gd) & (gd <= 2 * radius)
    p, n_p = g["position"][hit][ok], g["normal"][hit][ok]
    r_gpu = g["r"][hit][ok]
    r_np = param.radial_coordinate(p, n_p, c, n, estimator=est, b=b)
    return np.abs(r_gpu - gd[ok]) / radius, float(np.max(np.abs(r_gpu - r_np)) / radius) if ok.any() else np.nan


def _load(name):
    from ..core.io import read_mesh
    from .datasets import data_path

    return read_mesh(data_path(MESHES[name]))


def geodesic_study(*, out_dir="out/geodesic", quick: bool = False, gpu: bool = True, meshes=None, log=print) -> dict:
    """Run the study; writes DIR/geodesic.csv, DIR/geodesic.md, DIR/errors_<mesh>.png and (GPU,
    not quick) DIR/exact_vs_estimator.png."""
    from ..core.output import check_output

    out = check_output(out_dir, folder=True, what="--out")
    out.mkdir(parents=True, exist_ok=True)
    names = list(meshes or (("bumpy",) if quick else MESHES))
    n_centres, radii = (3, (5,)) if quick else (100, RADII_EDGES)
    rng = np.random.default_rng(20161023)
    rows, maps = [], {}
    renderer = None
    if gpu:
        from ..render import Renderer

        renderer = Renderer(width=128, height=128)
    t0 = time.perf_counter()
    all_labels = list(ESTIMATORS) + list(EXACT)
    vertex_labels = list(ESTIMATORS) + ["exact (DEM)"]  # MMP at vertices is the reference itself
    nbins = len(CURVATURE_BINS) - 1
    for name in names:
        surf = _load(name)
        h = mean_edge(surf)
        centres = rng.choice(np.unique(surf.faces), n_centres, replace=False)  # scans hold unused vertices
        point_rng = np.random.default_rng([20161023, len(name)])  # apart from the centres' stream
        for m in radii:
            R = m * h
            pooled = {label: [] for label in vertex_labels}
            binned = {(label, k): [] for label in vertex_labels for k in range(nbins)}
            p_pooled = {label: [] for label in all_labels}
            p_binned = {(label, k): [] for label in all_labels for k in range(nbins)}
            patch_size = {label: [] for label in EXACT}
            missing = {label: np.zeros(2, int) for label in EXACT}
            error_map = {label: np.full(surf.n_vertices, np.nan) for label in vertex_labels}
            excluded = p_excluded = 0
            gpu_pool = {label: [] for label in ESTIMATORS}
            gpu_dev = {label: 0.0 for label in ESTIMATORS}
            skipped_centres = 0
            all_patches, seconds = exact_decals(surf, centres, R)
            for j, c in enumerate(centres):
                patches = {label: all_patches[label][j] for label in EXACT}
                points = sample_points(surf, int(c), R, point_rng)
                try:
                    geo, geo_points = patch_geodesics(surf, int(c), 2.5 * R, points)
                except OverflowError:  # pygeodesic's MMP overflows an int32 on a few scanned patches
                    skipped_centres += 1
                    continue
                errs, idx, skipped = centre_errors(surf, int(c), R, geo, {"exact (DEM)": patches["exact (DEM)"]})
                p_errs, p_skipped, p_missing = point_errors(surf, int(c), R, points, geo_points, patches)
                excluded += skipped
                p_excluded += p_skipped
                for label in EXACT:
                    patch_size[label].append(len(patches[label].vertices))
                    missing[label] += np.array(p_missing[label])
                hr = abs(mean_curvature(surf, int(c), R)) * R
                k = int(np.searchsorted(CURVATURE_BINS, hr, side="right") - 1) if np.isfinite(hr) else 0
                for label, e in errs.items():
                    pooled[label].append(e)
                    binned[label, k].append(e)
                    error_map[label][idx] = e
                for label, e in p_errs.items():
                    p_pooled[label].append(e)
                    p_binned[label, k].append(e)
                if renderer is not None and j < (1 if quick else 4):
                    for label in ESTIMATORS:
                        e, dev = _gpu_errors(renderer, surf, int(c), R, geo, label)
                        gpu_pool[label].append(e)
                        gpu_dev[label] = max(gpu_dev[label], dev)
            for label in all_labels:
                base = {
                    "mesh": name,
                    "radius_edges": m,
                    "radius": R,
                    "estimator": label,
                    "centres": n_centres - skipped_centres,
                }
                if label in EXACT:
                    base["seconds_per_decal"] = seconds[label]
                    base["patch_vertices"] = float(np.mean(patch_size[label]))
                if label in vertex_labels:
                    rows += _binned_rows(
                        {**base, "source": "numpy", "excluded": excluded}, pooled[label], binned, label
                    )
                rows += _binned_rows(
                    {**base, "source": "points", "excluded": p_excluded}, p_pooled[label], p_binned, label
                )
                if label in EXACT:
                    rows[-nbins - 1]["missed"], rows[-nbins - 1]["holes"] = (int(x) for x in missing[label])
                if label in gpu_pool and gpu_pool[label]:
                    rows.append(
                        {
                            **base,
                            "excluded": excluded,
                            "source": "gpu",
                            "curvature_bin": "all",
                            **_stats(np.concatenate(gpu_pool[label])),
                            "gpu_vs_numpy": gpu_dev[label],
                        }
                    )
            if m == (5 if 5 in radii else radii[0]):
                maps[name] = (surf, error_map, R)
            log(
                f"geodesic: {name} R = {m} edges: {n_centres - skipped_centres} centres"
                f"{f' ({skipped_centres} skipped: pygeodesic overflow)' if skipped_centres else ''} "
                f"({time.perf_counter() - t0:.1f} s)"
            )
    _write(out, rows, maps, renderer, quick)
    if renderer is not None and not quick:
        exact_figure(out / "exact_vs_estimator.png", meshes=[m for m in FIGURE_DECALS if m in names], renderer=renderer)
    return {"rows": rows, "device": None if renderer is None else renderer.ctx.device_name}


def _binned_rows(base, pooled, binned, label) -> list:
    """The row over all centres, then one per curvature bin."""
    rows = [{**base, "curvature_bin": "all", **_stats(np.concatenate(pooled))}]
    for k in range(len(CURVATURE_BINS) - 1):
        part = binned[label, k]
        rows.append(
            {
                **base,
                "curvature_bin": f"{CURVATURE_BINS[k]:g}-{CURVATURE_BINS[k + 1]:g}",
                **_stats(np.concatenate(part) if part else np.zeros(0)),
            }
        )
    return rows


FIELDS = (
    "mesh",
    "radius_edges",
    "radius",
    "estimator",
    "source",
    "curvature_bin",
    "centres",
    "points",
    "excluded",
    "max",
    "mean",
    "p95",
    "gpu_vs_numpy",
    "missed",
    "holes",
    "seconds_per_decal",
    "patch_vertices",
)


def _write(out: Path, rows, maps, renderer, quick):
    import csv

    with atomic_write(out / "geodesic.csv", "w") as fh:
        w = csv.DictWriter(fh, fieldnames=FIELDS, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
    write_text(out / "geodesic.md", markdown(rows, None if renderer is None else renderer.ctx.device_name))
    if renderer is not None:
        for name, (surf, error_map, _radius) in maps.items():
            _figure(renderer, surf, error_map, out / f"errors_{name}.png")


def _binned_table(rows, source) -> list[str]:
    lines = [
        "| mesh | R (edges) | method | "
        + " | ".join(f"{CURVATURE_BINS[k]:g}-{CURVATURE_BINS[k + 1]:g}" for k in range(len(CURVATURE_BINS) - 1))
        + " |",
        "|---|---|---|" + "---|" * (len(CURVATURE_BINS) - 1),
    ]
    keyed = {}
    for r in rows:
        if r["source"] == source and r["curvature_bin"] != "all":
            keyed.setdefault((r["mesh"], r["radius_edges"], r["estimator"]), []).append(r)
    for (mesh, m, est), rs in keyed.items():
        cells = [f"{x['mean']:.2e} ({x['points']})" if x["points"] else "-" for x in rs]
        lines.append(f"| {mesh} | {m} | {est} | " + " | ".join(cells) + " |")
    return lines


def verdict(rows, radius_edges: int = 5) -> list[dict]:
    """Per mesh at ``radius_edges``: the best estimator by mean error at the sampled points and
    each exact solver's mean and p95 against it (issue 26's acceptance: exact mean <= half,
    p95 no worse)."""
    out = []
    sel = [
        r for r in rows if r["source"] == "points" and r["curvature_bin"] == "all" and r["radius_edges"] == radius_edges
    ]
    for mesh in dict.fromkeys(r["mesh"] for r in sel):
        here = {r["estimator"]: r for r in sel if r["mesh"] == mesh}
        best = min((here[lb] for lb in ESTIMATORS if lb in here), key=lambda r: r["mean"])
        for lb in EXACT:
            if lb in here:
                e = here[lb]
                out.append(
                    {
                        "mesh": mesh,
                        "best": best["estimator"],
                        "best_mean": best["mean"],
                        "best_p95": best["p95"],
                        "exact": lb,
                        "mean": e["mean"],
                        "p95": e["p95"],
                        "passes": bool(e["mean"] <= 0.5 * best["mean"] and e["p95"] <= best["p95"]),
                    }
                )
    return out


def markdown(rows, device) -> str:
    """The summary tables: vertices (numpy), sampled points with the exact decals and their
    cost, the acceptance check, curvature bins, and the GPU rows."""
    lines = [
        "# Radial-coordinate error against the exact geodesic distance",
        "",
        "Errors |r - g| / R; g is the exact polyhedral geodesic distance (MMP, pygeodesic). "
        + (f"GPU rows: {device}." if device else ""),
        "",
        "## At the mesh vertices inside each decal's mask (numpy reference)",
        "",
        "exact (DEM): the discrete exponential map's own distance (decals/exact.py). The exact "
        "decals with MMP distance are not listed here: at the vertices they are the reference "
        "itself, up to the patch (1.5 R) being smaller than the reference's (2.5 R).",
        "",
        "| mesh | R (edges) | method | centres | points | mean | p95 | max |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        if r["source"] == "numpy" and r["curvature_bin"] == "all":
            lines.append(
                f"| {r['mesh']} | {r['radius_edges']} | {r['estimator']} | {r['centres']} | {r['points']} | "
                f"{r['mean']:.2e} | {r['p95']:.2e} | {r['max']:.2e} |"
            )
    lines += [
        "",
        "## At random points inside the triangles (what a pixel sees)",
        "",
        f"One uniformly random point in each face whose centroid lies in the mask (at most {MAX_POINTS} "
        "per decal); g there from MMP on the patch with those faces split at the points (the same "
        "polyhedral surface). Estimators: the point and its interpolated normal, as the G-buffer "
        "holds them; exact decals: (x, y) interpolated linearly in the point's triangle, as the "
        "exact pass does, r = |(x, y)| R. *cost*: CPU milliseconds per decal (numba DEM, pygeodesic "
        "MMP on the 1.5 R patch), *patch*: its mean vertex count; *missed*: points no patch face "
        "covers: farther than 1.5 R along the mesh, where the exact decal shows nothing, counted "
        "with error max(0, 1.5 - g / R); *holes*: those of them with g < 1.5 R (a face dropped at "
        "the cut locus).",
        "",
        "| mesh | R (edges) | method | points | mean | p95 | max | cost (ms) | patch | missed | holes |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        if r["source"] == "points" and r["curvature_bin"] == "all":
            extra = (
                f"{1e3 * r['seconds_per_decal']:.1f} | {r['patch_vertices']:.0f} | {r['missed']} | {r['holes']}"
                if "seconds_per_decal" in r
                else "- | - | - | -"
            )
            lines.append(
                f"| {r['mesh']} | {r['radius_edges']} | {r['estimator']} | {r['points']} | "
                f"{r['mean']:.2e} | {r['p95']:.2e} | {r['max']:.2e} | {extra} |"
            )
    checks = verdict(rows)
    if checks:
        lines += [
            "",
            "## Exact decals against the best estimator at R = 5 edges (sampled points)",
            "",
            "Acceptance (issue 26): exact mean at most half the best estimator's, p95 no worse.",
            "",
            "| mesh | best estimator | its mean | its p95 | exact | mean | p95 | mean ratio | passes |",
            "|---|---|---|---|---|---|---|---|---|",
        ]
        for c in checks:
            lines.append(
                f"| {c['mesh']} | {c['best']} | {c['best_mean']:.2e} | {c['best_p95']:.2e} | {c['exact']} | "
                f"{c['mean']:.2e} | {c['p95']:.2e} | {c['mean'] / c['best_mean']:.2f} | {'yes' if c['passes'] else 'no'} |"
            )
    lines += ["", "## By mean curvature at the centre (|H| R bins), mean error", "", "At the vertices:", ""]
    lines += _binned_table(rows, "numpy")
    lines += ["", "At the sampled points:", ""]
    lines += _binned_table(rows, "points")
    gpu_rows = [r for r in rows if r["source"] == "gpu"]
    if gpu_rows:
        lines += [
            "",
            "## GPU",
            "",
            "GPU float32 output at every covered pixel (geodesic interpolated in the pixel's triangle); "
            "last column: max |r_gpu - r_numpy| / R at the same points:",
            "",
            "| mesh | R (edges) | estimator | pixels | mean | p95 | max | GPU vs numpy |",
            "|---|---|---|---|---|---|---|---|",
        ]
        for r in gpu_rows:
            lines.append(
                f"| {r['mesh']} | {r['radius_edges']} | {r['estimator']} | {r['points']} | {r['mean']:.2e} | "
                f"{r['p95']:.2e} | {r['max']:.2e} | {r['gpu_vs_numpy']:.1e} |"
            )
    return "\n".join(lines) + "\n"


def _figure(renderer, surf, error_map, path):
    """Error maps on the mesh at the vertices, one panel per estimator (isophotic at b = 5) and
    the exact decals by the exponential map alone, like the paper's Fig. 4."""
    from PIL import Image, ImageDraw

    from ..app.image import save_image
    from ..scene.camera import Camera
    from ..scene.layers import ColormapLayer
    from ..scene.scene import Scene

    labels = ["euclidean", "cosine", "isophotic b=5", "parabolic", "circular", "exact (DEM)"]
    # the colour range of the good estimators (isophotic's outliers would wash the others out)
    top = max(
        float(np.nanpercentile(error_map[lb], 95))
        for lb in ("cosine", "circular", "parabolic")
        if np.isfinite(error_map[lb]).any()
    )
    panels = []
    r = renderer
    r.resize(320, 320)
    for lb in labels:
        s = surf.with_data(point_data={"error": error_map[lb]})
        layer = ColormapLayer("error", cmap="magma_r", clim=(0.0, top or 1.0), nan_color="lightgray")
        img = r.render(
            Scene(s, layers=[layer], camera=Camera.fit(s, aspect=1.0, azimuth=30, elevation=20, sphere=1.05))
        )
        im = Image.fromarray(img[..., :3])
        ImageDraw.Draw(im).text((8, 8), f"{lb}  (|r - g| / R, 0 .. {top:.2g})", fill=(0, 0, 0))
        panels.append(np.asarray(im))
    canvas = np.full((320, 320 * len(panels), 3), 255, np.uint8)
    for i, p in enumerate(panels):
        canvas[:, 320 * i : 320 * (i + 1)] = p
    r.resize(128, 128)
    save_image(canvas, path, metadata={"Source": f"decalmaps geodesic study; colour: |r - g| / R, 0..{top:.3g}"})


#: the figure's decals: mesh -> (a point the centre is the nearest vertex to, radius in edges):
#: a rounded corner of the bumpy cube, the middle of the bunny's left ear
FIGURE_DECALS = {"bumpy": ((3.0, 3.0, 3.0), 6), "bunny": ((-0.0175, 0.165, -0.0185), 12)}


def exact_figure(path, *, meshes=("bumpy", "bunny"), size: int = 360, renderer=None):
    """Estimator against exact decals, side by side: per mesh, one large checkerboard decal on
    a strongly curved part (:data:`FIGURE_DECALS`), drawn with the study's best estimator
    (cosine), then with ``exact=True``, then the difference of their r, seen along the centre's
    normal, a little from the side."""
    from PIL import Image, ImageDraw

    from ..app.image import save_image
    from ..decals.decalmap import DecalMap
    from ..decals.glyphs import checkerboard
    from ..render import Renderer
    from ..scene.camera import Camera
    from ..scene.layers import ColormapLayer, DecalLayer
    from ..scene.scene import Scene

    r = renderer or Renderer(width=size, height=size)
    r.resize(size, size)
    board = DecalMap([checkerboard(size=512, n=8, colors=("black", "orange"))], size=512)
    rows = []
    for name in meshes:
        surf = _load(name)
        target, m = FIGURE_DECALS[name]
        R = m * mean_edge(surf)
        used = np.unique(surf.faces)
        c = int(used[np.argmin(np.linalg.norm(surf.vertices[used] - np.asarray(target), axis=1))])
        hr = abs(mean_curvature(surf, c, R)) * R
        ds = centre_decal(surf, c, R)
        n, u = ds.normal[0], ds.tangent_u[0]
        cam = Camera(position=ds.center[0] + (n + 0.3 * np.cross(n, u)) * 3.0 * R, target=ds.center[0], up=u, fov=45)
        panels = []
        for label, ex in (("cosine estimator", False), ("exact decal", True)):
            layer = DecalLayer(board, centers=ds, estimator="cosine", exact=ex)
            img = r.render(Scene(surf, layers=[layer], camera=cam, background="white"))
            im = Image.fromarray(img[..., :3])
            draw = ImageDraw.Draw(im)
            draw.rectangle((0, 0, size, 20), fill=(255, 255, 255))
            draw.text((6, 5), f"{name}, R = {m} edges, |H| R = {hr:.2f}: {label}", fill=(0, 0, 0))
            panels.append(np.asarray(im))
        # third: where they differ, |r_cosine - r_exact| / R at the patch's vertices in the mask
        patch = exact.exact_patches(surf, ds)[0]
        q = surf.vertices[patch.vertices]
        r_est = param.radial_coordinate(q, surf.normals[patch.vertices], ds.center[0], n, estimator="cosine")
        diff = np.full(surf.n_vertices, np.nan)
        inside = np.linalg.norm(q - ds.center[0], axis=1) <= R
        diff[patch.vertices[inside]] = np.abs(r_est - patch.r)[inside] / R
        # the colour range of the sheet facing the camera: the mask also holds the back of a
        # thin ear, where the estimator is far off and which would wash the front out
        facing = inside & (surf.normals[patch.vertices] @ n > 0.0)
        top = float(np.percentile(np.abs(r_est - patch.r)[facing] / R, 98))
        layer = ColormapLayer("diff", cmap="magma_r", clim=(0.0, top), nan_color="lightgray")
        img = r.render(Scene(surf.with_data(point_data={"diff": diff}), layers=[layer], camera=cam, background="white"))
        im = Image.fromarray(img[..., :3])
        draw = ImageDraw.Draw(im)
        draw.rectangle((0, 0, size, 20), fill=(255, 255, 255))
        draw.text((6, 5), f"|r_cosine - r_exact| / R, white 0 .. black {top:.2g} (98th pct., facing)", fill=(0, 0, 0))
        panels.append(np.asarray(im))
        rows.append(np.concatenate(panels, axis=1))
    meta = {"Source": "decalmaps geodesic study: the cosine estimator, exact decals, and where their r differ"}
    save_image(np.concatenate(rows, axis=0), path, metadata=meta)
    return path
