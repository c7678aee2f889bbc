"""The radial-coordinate accuracy study on osculating paraboloids (paper Sec. 3.3, Figs. 3 and 4).

A decal centred at the origin of ``z = (k1 x^2 + k2 y^2) / 2`` (normal +z, u along +x) is
compared with the exact radial coordinate of eq. 4, for a grid of curvatures in [-63, 64] and
several sphere radii, for every estimator, two ways:

* ``analytic``: numpy on exact surface points and exact normals, over a polar grid of the
  tangent plane restricted to the sphere mask;
* ``gpu``: the renderer's float32 debug output of the decal pass (``Renderer.decal_coordinates``)
  on a triangulated paraboloid seen from above, at every covered pixel, against eq. 4 at the
  pixel's surface point.

Errors ``|r_estimate - r_exact|`` are reported as max and mean, absolute and relative to the
sphere radius. ``paraboloid_study`` writes ``paraboloid.csv``, ``paraboloid.md`` and the figures.
"""

from __future__ import annotations

import csv
import time
from pathlib import Path

import numpy as np

from ..core.output import atomic_write, write_text
from ..decals import param

__all__ = ["paraboloid_study", "analytic_errors", "gpu_errors", "KS", "KS_GPU", "RADII"]

KS = (-63, -32, -16, -8, -2, 0, 2, 8, 16, 32, 64)
KS_GPU = (-63, -16, -4, 0, 4, 16, 64)
RADII = (0.02, 0.05, 0.1)
N_Z = np.array([0.0, 0.0, 1.0])


def _surface_points(p1, p2, k1, k2):
    p = np.column_stack([p1, p2, 0.5 * (k1 * p1 * p1 + k2 * p2 * p2)])
    n = np.column_stack([-k1 * p1, -k2 * p2, np.ones_like(p1)])
    return p, n / np.linalg.norm(n, axis=1, keepdims=True)


def _stats(err, radius):
    return {
        "max_abs": float(err.max()),
        "mean_abs": float(err.mean()),
        "max_rel": float(err.max() / radius),
        "mean_rel": float(err.mean() / radius),
    }


def analytic_errors(k1, k2, radius, estimator, *, n_rho=120, n_theta=360, b=5.0):
    """Error statistics of ``estimator`` over the sphere mask, exact geometry."""
    rho = np.linspace(0.0, radius, n_rho + 1)[1:]
    th = np.linspace(0.0, 2 * np.pi, n_theta, endpoint=False)
    P, T = np.meshgrid(rho, th)
    p, n = _surface_points((P * np.cos(T)).ravel(), (P * np.sin(T)).ravel(), k1, k2)
    inside = np.linalg.norm(p, axis=1) <= radius
    p, n = p[inside], n[inside]
    exact = param.paraboloid_exact_r(p[:, 0], p[:, 1], k1, k2)
    r = param.radial_coordinate(p, n, np.zeros(3), N_Z, estimator=estimator, b=b)
    return _stats(np.abs(r - exact), radius)


def _paraboloid_scene(k1, k2, radius, estimator, *, n=257):
    from ..core.shapes import paraboloid
    from ..scene.camera import Camera
    from ..scene.layers import DecalLayer
    from ..scene.scene import Scene

    surf = paraboloid(k1, k2, size=2.2 * radius, n=n)
    layer = DecalLayer("disc", centers=np.zeros((1, 3)), radius=radius, orient=(1.0, 0.0, 0.0), estimator=estimator)
    cam = Camera(
        position=(0.0, 0.0, 5.0 * radius + max(0.0, 0.5 * max(k1, k2, 0) * (1.1 * radius) ** 2)),
        target=(0.0, 0.0, 0.0),
        up=(0.0, 1.0, 0.0),
        fov=30.0,
    )
    return Scene(surf, layers=[layer], camera=cam), layer


def gpu_errors(renderer, k1, k2, radius, estimator, *, return_points=False):
    """Error statistics of the GPU's radial coordinate on a triangulated paraboloid."""
    scene, layer = _paraboloid_scene(k1, k2, radius, estimator)
    g = renderer.decal_coordinates(scene, layer)
    hit = np.isfinite(g["r"])
    p = g["position"][hit]
    exact = param.paraboloid_exact_r(p[:, 0], p[:, 1], k1, k2)
    stats = _stats(np.abs(g["r"][hit] - exact), radius)
    stats["pixels"] = int(hit.sum())
    if return_points:
        return stats, p, g["normal"][hit], g["r"][hit]
    return stats


def paraboloid_study(*, out_dir="out/paraboloid", quick: bool = False, gpu: bool = True, log=print) -> dict:
    """Run the study; writes DIR/paraboloid.csv, DIR/paraboloid.md and the figures."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    ks = KS[::2] if quick else KS
    ks_gpu = (-16, 0, 16) if quick else KS_GPU
    radii = RADII[1:2] if quick else RADII
    rows = []
    t0 = time.perf_counter()
    for radius in radii:
        for k1 in ks:
            for k2 in ks:
                for est in param.ESTIMATORS:
                    rows.append(
                        {
                            "k1": k1,
                            "k2": k2,
                            "radius": radius,
                            "estimator": est,
                            "source": "analytic",
                            **analytic_errors(k1, k2, radius, est),
                        }
                    )
    log(f"paraboloid: {len(rows)} analytic cases in {time.perf_counter() - t0:.1f} s")
    device = None
    if gpu:
        from ..render import Renderer

        renderer = Renderer(width=192, height=192)
        device = renderer.ctx.device_name
        total = len(radii) * len(ks_gpu) ** 2 * len(param.ESTIMATORS)
        done = 0
        for radius in radii:
            for k1 in ks_gpu:
                for k2 in ks_gpu:
                    for est in param.ESTIMATORS:
                        s = gpu_errors(renderer, k1, k2, radius, est)
                        s.pop("pixels")
                        rows.append({"k1": k1, "k2": k2, "radius": radius, "estimator": est, "source": "gpu", **s})
                        done += 1
                        if done % 50 == 0 or done == total:
                            log(f"paraboloid: GPU {done}/{total} ({time.perf_counter() - t0:.0f} s)")
    fields = ["k1", "k2", "radius", "estimator", "source", "max_abs", "mean_abs", "max_rel", "mean_rel"]
    with atomic_write(out / "paraboloid.csv", "w") as fh:
        w = csv.DictWriter(fh, fieldnames=fields)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{r[k]:.6g}" if isinstance(r[k], float) else r[k]) for k in fields})
    fig4 = fig4_errors()
    summary = _summary(rows, radii, fig4, device)
    write_text(out / "paraboloid.md", summary["markdown"])
    figures = make_figures(out) if gpu else []
    log(f"paraboloid: wrote {out / 'paraboloid.csv'}, {out / 'paraboloid.md'} and {len(figures)} figures")
    return {"rows": rows, "fig4": fig4, "summary": summary, "figures": figures}


def fig4_errors(k1=-8.0, k2=16.0, half=0.5, n=401):
    """Max error of each estimator over the tangent-plane square [-half, half]^2 of the
    hyperbolic paraboloid of the paper's Fig. 4 (the setting that reproduces its 0.06 / 0.7)."""
    g = np.linspace(-half, half, n)
    P1, P2 = np.meshgrid(g, g)
    p, nrm = _surface_points(P1.ravel(), P2.ravel(), k1, k2)
    exact = param.paraboloid_exact_r(p[:, 0], p[:, 1], k1, k2)
    return {
        est: float(np.abs(param.radial_coordinate(p, nrm, np.zeros(3), N_Z, estimator=est) - exact).max())
        for est in param.ESTIMATORS
    }


def _summary(rows, radii, fig4, device):
    def agg(source, est, radius, pick=lambda r: True):
        sel = [r for r in rows if r["source"] == source and r["estimator"] == est and r["radius"] == radius and pick(r)]
        if not sel:
            return None
        return (float(np.max([r["max_rel"] for r in sel])), float(np.mean([r["mean_rel"] for r in sel])))

    small = lambda r: max(abs(r["k1"]), abs(r["k2"])) <= 2
    high = lambda r: max(abs(r["k1"]), abs(r["k2"])) >= 32
    gpu_grid = {(r["k1"], r["k2"]) for r in rows if r["source"] == "gpu"}
    on_gpu_grid = lambda r: (r["k1"], r["k2"]) in gpu_grid
    fmt = lambda v: "-" if v is None else f"{v:.2e}"
    lines = [
        "# Radial-coordinate error on osculating paraboloids",
        "",
        "Errors relative to the sphere radius R: *max* is the largest error over the decal and over the "
        "curvature grid, *mean* the error averaged over the decal, then over the grid; k1, k2 in [-63, 64]. "
        "*GPU* columns come from the renderer's float32 debug output on a 257x257-vertex mesh, on a coarser "
        "curvature grid; *analytic on GPU grid* is the numpy reference on that same grid."
        + (f" GPU: {device}." if device else ""),
        "",
    ]
    table = {}
    for radius in radii:
        lines += [
            f"## R = {radius}",
            "",
            "| estimator | analytic max | analytic mean | analytic mean, GPU grid | GPU mean | GPU max | "
            "mean, max(abs k) <= 2 | mean, max(abs k) >= 32 |",
            "|---|---|---|---|---|---|---|---|",
        ]
        for est in param.ESTIMATORS:
            a, gp = agg("analytic", est, radius), agg("gpu", est, radius)
            ag = agg("analytic", est, radius, on_gpu_grid)
            sm, hi = agg("analytic", est, radius, small), agg("analytic", est, radius, high)
            table[radius, est] = {"analytic": a, "gpu": gp, "analytic_gpu_grid": ag, "small": sm, "high": hi}
            name = f"{est} (ours)" if est in ("parabolic", "circular") else est
            lines.append(
                f"| {name} | {fmt(a[0])} | {fmt(a[1])} | {fmt(ag and ag[1])} | {fmt(gp and gp[1])} | "
                f"{fmt(gp and gp[0])} | {fmt(sm and sm[1])} | {fmt(hi and hi[1])} |"
            )
        best_paper = min(
            table[radius, e]["analytic"][1] for e in param.ESTIMATORS if e not in ("parabolic", "circular")
        )
        ours = table[radius, "parabolic"]["analytic"][1]
        ours_gpu = table[radius, "parabolic"]["gpu"]
        lines += [
            "",
            f"Mean error, ours against the paper's best estimator: analytic {ours:.2e} vs {best_paper:.2e}"
            + (f"; GPU {ours_gpu[1]:.2e} (mesh discretisation)" if ours_gpu else "")
            + ".",
            "",
        ]
    lines += [
        "## The paper's Fig. 4 setting",
        "",
        "Hyperbolic paraboloid k1 = -8, k2 = 16 over the tangent-plane square [-0.5, 0.5]^2 (the "
        "checkerboard's domain), max |error| in the paraboloid's units:",
        "",
        "| estimator | ours | paper |",
        "|---|---|---|",
    ]
    paper = {"euclidean": "0.06", "cosine": "0.7", "isophotic": "0.06", "parabolic": "-", "circular": "-"}
    for est in param.ESTIMATORS:
        lines.append(f"| {est} | {fig4[est]:.3f} | {paper[est]} |")
    return {"markdown": "\n".join(lines) + "\n", "table": table}


def make_figures(out_dir, *, size=(640, 512)) -> list[str]:
    """Figs. 3 and 4 of the paper, rendered by decalmaps on the hyperbolic paraboloid."""
    from PIL import Image, ImageDraw

    from ..app.image import save_png
    from ..core.shapes import paraboloid
    from ..decals.decalmap import DecalMap
    from ..decals.glyphs import checkerboard
    from ..render import Renderer
    from ..scene.camera import Camera
    from ..scene.layers import ColormapLayer, DecalLayer
    from ..scene.scene import Scene

    k1, k2, half = -8.0, 16.0, 0.5
    base = paraboloid(k1, k2, size=2 * half, n=201)
    v, nrm = base.vertices, base.normals
    exact = param.paraboloid_exact_r(v[:, 0], v[:, 1], k1, k2)
    R = 1.05 * float(np.linalg.norm(v, axis=1).max())  # one decal covering the whole patch
    errors = {
        e: np.abs(param.radial_coordinate(v, nrm, np.zeros(3), N_Z, estimator=e) - exact) for e in param.ESTIMATORS
    }
    surf = base.with_data(point_data={"exact_r": exact, **{f"err_{e}": errors[e] for e in errors}})
    board = DecalMap([checkerboard(size=512, n=24, colors=("black", "white"))], size=512)
    w, h = size
    r = Renderer(width=w, height=h)
    views = {
        "side": Camera(position=(3.6, -3.0, 3.2), target=(0, 0, 0.4), up=(0, 0, 1), fov=35),
        "top": Camera(position=(0, 0, 7.0), target=(0, 0, 0.0), up=(0, 1, 0), fov=17),
    }
    out = Path(out_dir)
    paths = []

    def panel(est, color_by, clim, cmap, view):
        layers = [
            ColormapLayer(color_by, cmap=cmap, clim=clim),
            DecalLayer(board, centers=np.zeros((1, 3)), radius=R, orient=(1.0, 0.0, 0.0), estimator=est, opacity=0.45),
        ]
        return r.render(Scene(surf, layers=layers, camera=views[view], background="white"))

    def label(img, text):
        im = Image.fromarray(img)
        ImageDraw.Draw(im).text((10, 8), text, fill=(0, 0, 0, 255))
        return im

    # Fig. 3: exact radial coordinate (the parabolic estimator is eq. 4 on this surface)
    fig3 = [
        label(
            panel("parabolic", "exact_r", (0, float(exact.max())), "viridis", view),
            f"exact r (eq. 4), {view} view; k1=-8, k2=16",
        )
        for view in ("side", "top")
    ]
    paths.append(_montage(fig3, out / "fig3_exact.png", save_png))
    # Fig. 4: each estimator, error from blue (0) to red (the Euclidean maximum)
    emax = float(errors["euclidean"].max())
    fig4 = [
        label(
            panel(est, f"err_{est}", (0, emax), "coolwarm", "top"),
            f"{est}{' (ours)' if est in ('parabolic', 'circular') else ''}: max |error| {errors[est].max():.3f}",
        )
        for est in param.ESTIMATORS
    ]
    paths.append(_montage(fig4, out / "fig4_errors.png", save_png))
    return paths


def _montage(images, path, save_png):
    from PIL import Image

    w, h = images[0].size
    canvas = Image.new("RGBA", (w * len(images), h), (255, 255, 255, 255))
    for i, im in enumerate(images):
        canvas.paste(im, (i * w, 0))
    return save_png(np.asarray(canvas), path, metadata={"Source": "decalmaps paraboloid study"})
