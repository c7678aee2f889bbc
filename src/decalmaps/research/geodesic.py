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
from ..decals import param

__all__ = ["geodesic_study", "MESHES", "ESTIMATORS", "patch_geodesics", "mean_curvature", "centre_errors"]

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
RADII_EDGES = (2, 5, 10)
CURVATURE_BINS = (0.0, 0.05, 0.2, np.inf)  # |H| R


def mean_edge(surface) -> float:
    f, v = surface.faces, surface.vertices
    return float(np.mean([np.linalg.norm(v[f[:, i]] - v[f[:, (i + 1) % 3]], axis=1).mean() for i in range(3)]))


def patch_geodesics(surface, centre: int, reach: float) -> np.ndarray:
    """Exact geodesic distance from vertex ``centre`` to every vertex (inf outside the patch of
    faces within ``reach`` of it; exact for distances up to ``reach``)."""
    try:
        import pygeodesic.geodesic as geodesic
    except ImportError:
        raise DecalmapsError("the geodesic study needs pygeodesic: pip install 'decalmaps[study]'") from None

    v, f = surface.vertices, surface.faces
    near = np.linalg.norm(v - v[centre], axis=1) <= reach
    faces = f[near[f].all(axis=1)]
    used = np.unique(faces)
    local = np.full(len(v), -1)
    local[used] = np.arange(len(used))
    if local[centre] < 0:
        raise DecalmapsError(f"vertex {centre} has no face within {reach}")
    algo = geodesic.PyGeodesicAlgorithmExact(v[used], local[faces])
    d, _ = algo.geodesicDistances(np.array([local[centre]]), np.arange(len(used)))
    out = np.full(len(v), np.inf)
    d = np.asarray(d, np.float64)
    out[used] = np.where(np.isfinite(d) & (d < 1e300), d, np.inf)
    return out


def mean_curvature(surface, centre: int, radius: float) -> float:
    """Mean curvature at a vertex from a least-squares quadric over the vertices within ``radius``."""
    v, n = surface.vertices, surface.normals[centre]
    u = param.default_tangent(n[None])[0]
    w = np.cross(n, u)
    d = v - v[centre]
    sel = np.linalg.norm(d, axis=1) <= radius
    x, y, z = d[sel] @ u, d[sel] @ w, d[sel] @ n
    if sel.sum() < 6:
        return float("nan")
    A = np.column_stack([x, y, 0.5 * x * x, x * y, 0.5 * y * y])
    coef, *_ = np.linalg.lstsq(A, z, rcond=None)
    return float(0.5 * (coef[2] + coef[4]))


def centre_errors(surface, centre: int, radius: float, geo: np.ndarray) -> tuple[dict, np.ndarray, int]:
    """{label: |r - g| / R} at the measured vertices, their indices, and how many were excluded."""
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
    """Run the study; writes DIR/geodesic.csv, DIR/geodesic.md and DIR/errors_<mesh>.png."""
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
    for name in names:
        surf = _load(name)
        h = mean_edge(surf)
        centres = rng.choice(np.unique(surf.faces), n_centres, replace=False)  # scans hold unused vertices
        for m in radii:
            R = m * h
            pooled = {label: [] for label in ESTIMATORS}
            binned = {(label, k): [] for label in ESTIMATORS for k in range(len(CURVATURE_BINS) - 1)}
            error_map = {label: np.full(surf.n_vertices, np.nan) for label in ESTIMATORS}
            excluded = 0
            gpu_pool = {label: [] for label in ESTIMATORS}
            gpu_dev = {label: 0.0 for label in ESTIMATORS}
            skipped_centres = 0
            for j, c in enumerate(centres):
                try:
                    geo = patch_geodesics(surf, int(c), 2.5 * R)
                except OverflowError:  # pygeodesic's MMP overflows an int32 on a few scanned patches
                    skipped_centres += 1
                    continue
                errs, idx, skipped = centre_errors(surf, int(c), R, geo)
                excluded += skipped
                hr = abs(mean_curvature(surf, int(c), R)) * R
                k = int(np.searchsorted(CURVATURE_BINS, hr, side="right") - 1) if np.isfinite(hr) else 0
                for label, e in errs.items():
                    pooled[label].append(e)
                    binned[label, k].append(e)
                    error_map[label][idx] = e
                if renderer is not None and j < (1 if quick else 4):
                    for label in ESTIMATORS:
                        e, dev = _gpu_errors(renderer, surf, int(c), R, geo, label)
                        gpu_pool[label].append(e)
                        gpu_dev[label] = max(gpu_dev[label], dev)
            for label in ESTIMATORS:
                est, b = ESTIMATORS[label]
                base = {
                    "mesh": name,
                    "radius_edges": m,
                    "radius": R,
                    "estimator": label,
                    "excluded": excluded,
                    "centres": n_centres - skipped_centres,
                }
                rows.append(
                    {**base, "source": "numpy", "curvature_bin": "all", **_stats(np.concatenate(pooled[label]))}
                )
                for k in range(len(CURVATURE_BINS) - 1):
                    lo, hi = CURVATURE_BINS[k], CURVATURE_BINS[k + 1]
                    part = binned[label, k]
                    rows.append(
                        {
                            **base,
                            "source": "numpy",
                            "curvature_bin": f"{lo:g}-{hi:g}",
                            **_stats(np.concatenate(part) if part else np.zeros(0)),
                        }
                    )
                if gpu_pool[label]:
                    rows.append(
                        {
                            **base,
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
    return {"rows": rows, "device": None if renderer is None else renderer.ctx.device_name}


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


def markdown(rows, device) -> str:
    """The summary tables: all points per mesh, radius and estimator (numpy), and the GPU rows."""
    lines = [
        "# Radial-coordinate error against the exact geodesic distance",
        "",
        "Errors |r - g| / R at the mesh vertices inside each decal's mask (numpy reference); "
        "g is the exact polyhedral geodesic distance (MMP, pygeodesic). " + (f"GPU rows: {device}." if device else ""),
        "",
    ]
    lines += [
        "| mesh | R (edges) | estimator | centres | points | mean | p95 | max |",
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
        "By mean curvature at the centre (|H| R bins), mean error:",
        "",
        "| mesh | R (edges) | estimator | "
        + " | ".join(f"{CURVATURE_BINS[k]:g}-{CURVATURE_BINS[k + 1]:g}" for k in range(len(CURVATURE_BINS) - 1))
        + " |",
        "|---|---|---|" + "---|" * (len(CURVATURE_BINS) - 1),
    ]
    keyed = {}
    for r in rows:
        if r["source"] == "numpy" and r["curvature_bin"] != "all":
            keyed.setdefault((r["mesh"], r["radius_edges"], r["estimator"]), []).append(r)
    for (mesh, m, est), rs in keyed.items():
        cells = [f"{x['mean']:.2e} ({x['points']})" if x["points"] else "-" for x in rs]
        lines.append(f"| {mesh} | {m} | {est} | " + " | ".join(cells) + " |")
    gpu_rows = [r for r in rows if r["source"] == "gpu"]
    if gpu_rows:
        lines += [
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
    """Error maps on the mesh, one panel per estimator (isophotic at b = 5), like the paper's Fig. 4."""
    from PIL import Image, ImageDraw

    from ..app.image import save_image
    from ..scene.camera import Camera
    from ..scene.layers import ColormapLayer
    from ..scene.scene import Scene

    labels = ["euclidean", "cosine", "isophotic b=5", "parabolic", "circular"]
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
