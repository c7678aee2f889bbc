"""Multiscale decals on a scripted zoom-in: 10^6 to 10^7 data points on the Stanford bunny (a
synthetic field of seven octaves, so every zoom has detail to show), the fitted view zoomed to
1/100 of its distance in ``--steps`` steps towards the surface point at the centre of the view.

Per zoom: the median on-screen spacing of the visible decals (each record whose weight is at
least one half, projected, inside the frame and not hidden: its centre within half a radius of
the G-buffer's surface point at its pixel; spacing = the distance to the nearest other such
centre on screen; a record's weight is its level's, one per centre at most above one half)
against the target; the frame time of the multiscale layer against a
single-level decal layer of the same decals the frame shows (the records of alpha > 0 whose
centre is in the frame or within two target spacings of it, as a plain DecalLayer), median of ``--frames`` frames with read-back. Building the layer (hierarchy,
nearest centre of every point at every level, aggregates) is timed with its peak memory.

Run: python benchmarks/multiscale.py [--points N] [--finest F] [--target PX] [--steps K]
     [--width W --height H] [--frames K] [--out DIR] [--images DIR]
"""

import argparse
import platform
import resource
import time

import numpy as np
from scipy.spatial import cKDTree

import decalmaps as dm
from decalmaps.decals import placement
from decalmaps.decals.decalset import DecalSet
from decalmaps.research import bench
from decalmaps.research.bench import write_results
from decalmaps.research.datasets import available


def field(p: np.ndarray, octaves: int = 7, base: float = 30.0) -> np.ndarray:
    """A smooth random-looking field with detail at every scale: octave k has wavenumber
    ``base * 2^k`` (per surface unit) along a fixed direction, amplitude ``0.8^k`` (fine detail
    stays visible against the whole range when zoomed in)."""
    rng = np.random.default_rng(7)
    dirs = rng.normal(size=(octaves, 3))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    out = np.zeros(len(p))
    for k in range(octaves):
        out += 0.8**k * np.sin(base * 2**k * (p @ dirs[k]) + rng.uniform(0, 2 * np.pi))
    return out


def median_ms(fn, frames):
    return bench.median_ms(fn, frames)[0]


def zoom_cameras(renderer, scene, steps, depth=100.0):
    """The fitted camera and ``steps`` cameras to 1/``depth`` of its distance, towards the
    surface point under the frame's centre (the view direction kept)."""
    fit = scene.camera
    renderer.render(scene)
    g = renderer.read_gbuffer()
    h, w = g["face"].shape
    hit = g["position"][h // 2, w // 2]
    if g["face"][h // 2, w // 2] < 0:
        raise SystemExit("no surface at the centre of the fitted view")
    cams = []
    for s in np.geomspace(1.0, 1.0 / depth, steps):
        cams.append(dm.Camera(position=hit + (fit.position - hit) * s, target=hit, up=fit.up, fov=fit.fov))
    return cams


def project(scene, camera, points, width, height):
    """(pixel positions (n, 2), in front of the eye (n,)) of world points."""
    near, far = camera.near_far(scene.extent.center, scene.extent.radius)
    m = camera.projection_matrix(width / height, near, far) @ camera.view_matrix()
    clip = np.c_[points, np.ones(len(points))] @ m.T
    front = clip[:, 3] > 0
    ndc = clip[:, :2] / np.where(front, clip[:, 3], 1.0)[:, None]
    return np.c_[(ndc[:, 0] + 1) * 0.5 * width, (1 - ndc[:, 1]) * 0.5 * height], front


def visible_spacing(layer, scene, renderer, camera):
    """(median on-screen spacing in pixels, decals counted, records of alpha > 0) of a rendered
    frame: see the module's docstring."""
    h, w = renderer.height, renderer.width
    alpha, radius, weight = layer.frame(scene, camera, height=h)
    desc = layer.describe(scene.surface)
    rows = np.flatnonzero(weight >= 0.5)
    c = desc.decals.center[rows]
    px, front = project(scene, camera, c, w, h)
    inside = front & (px[:, 0] >= 0) & (px[:, 0] < w) & (px[:, 1] >= 0) & (px[:, 1] < h)
    g = renderer.read_gbuffer()
    ix = np.clip(px[:, 0].astype(int), 0, w - 1)
    iy = np.clip(px[:, 1].astype(int), 0, h - 1)
    seen = inside & (g["face"][iy, ix] >= 0)
    seen &= np.linalg.norm(g["position"][iy, ix] - c, axis=1) < 0.5 * radius[rows]
    q = px[seen]
    if len(q) < 3:
        return float("nan"), int(len(q)), int(np.count_nonzero(alpha > 0))
    d, _ = cKDTree(q).query(q, k=2)
    return float(np.median(d[:, 1])), int(len(q)), int(np.count_nonzero(alpha > 0))


def single_level(layer, scene, camera, width, height):
    """A plain DecalLayer of the records this frame shows (alpha > 0, centre in front of the
    eye and within the frame widened by a margin of its target spacing) at their radii of the frame."""
    alpha, radius, _ = layer.frame(scene, camera, height=height)
    px, front = project(scene, camera, layer.describe(scene.surface).decals.center, width, height)
    m = 2 * layer.target
    on = front & (px[:, 0] > -m) & (px[:, 0] < width + m) & (px[:, 1] > -m) & (px[:, 1] < height + m)
    keep = np.flatnonzero((alpha > 0) & on)
    ds = layer.describe(scene.surface).decals.take(keep)
    ds = DecalSet(**{**ds.__dict__, "opacity": ds.opacity * alpha[keep], "radius": radius[keep]})
    return dm.DecalLayer(layer.decal_map, centers=ds, radius=ds.radius, tint=ds.tint, opacity=ds.opacity)


def earthquake_figures(out, *, width=900, height=720):
    """The case study's globe: USGS earthquakes (M >= 5.5, 1965-2016) as a multiscale layer,
    colour = the largest magnitude a decal stands for, size = how many over its level's mean
    (log), over the Blue
    Marble; the overview and two zooms on Japan, each with its legend."""
    from decalmaps.research import earth
    from decalmaps.research.datasets import data_path

    q = earth.earthquakes()
    globe = earth.globe(subdivisions=6)
    pts = placement.latlon_to_xyz(q["lat"], q["lon"])
    layer = dm.MultiscaleDecalLayer(
        "disc",
        points=pts,
        data={"magnitude": q["magnitude"]},
        aggregate={"magnitude": "max"},
        tint="magnitude",
        tint_cmap="YlOrRd",
        tint_clim=(5.5, 8.0),
        scale="density",
        scale_norm="log",
        factor=(0.5, 1.0),
        target=30.0,
        coarsest=32,
        finest=200_000,  # the events crowd on the plate boundaries: finer than one centre per event
        members="earthquakes",
    )
    marble = dm.ImageLayer(data_path("earth/blue-marble-bmng.jpg"))
    scene = dm.Scene(globe, layers=[marble, layer])
    japan = placement.latlon_to_xyz(np.array([37.0]), np.array([140.0]))[0]
    # straight down on Japan from 3.4, 0.9 and 0.25 Earth radii above the surface
    views = {"overview": 3.4, "zoom1": 0.9, "zoom2": 0.25}
    paths = []
    for name, d in views.items():
        cam = dm.Camera(position=japan * (1.0 + d), target=(0.0, 0.0, 0.0), up=(0.0, 0.0, 1.0))
        scene.camera = cam
        path = f"{out}/multiscale-earthquakes-{name}.png"
        scene.save(path, width=width, height=height, legend=True)
        paths.append(path)
        print(path, layer.legend_note(globe, cam, height), flush=True)
    return paths


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0], allow_abbrev=False)
    p.add_argument("--points", type=float, default=1e6)
    p.add_argument("--finest", type=float, default=None)
    p.add_argument("--target", type=float, default=32.0)
    p.add_argument("--steps", type=int, default=7)
    p.add_argument("--width", type=int, default=512)
    p.add_argument("--height", type=int, default=512)
    p.add_argument("--frames", type=int, default=5)
    p.add_argument("--out", default="benchmarks/results")
    p.add_argument("--images", default=None, help="save each zoom's frame here as multiscale-bunny-zoomK.png")
    p.add_argument("--earthquakes", default=None, help="only write the earthquake case study's images here")
    p.add_argument("--build-only", action="store_true", help="only build the layer: time and peak memory")
    a = p.parse_args(argv)
    if a.earthquakes:
        earthquake_figures(a.earthquakes)
        return
    path = available("meshes/stanford-bunny.obj")
    if path is None:
        raise SystemExit("meshes/stanford-bunny.obj: not in $DECALMAPS_DATA and not downloadable")
    surf = dm.read_mesh(path)
    n = int(a.points)
    rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    t0 = time.perf_counter()
    pts = placement.uniform(surf, n, seed=3).points
    values = field(pts)
    make_s = time.perf_counter() - t0
    layer = dm.MultiscaleDecalLayer(
        "disc",
        points=pts,
        data={"field": values},
        tint="field",
        tint_cmap="viridis",
        target=a.target,
        finest=None if a.finest is None else int(a.finest),
    )
    del pts, values  # the layer holds its own copies
    t0 = time.perf_counter()
    desc = layer.describe(surf)
    build_s = time.perf_counter() - t0
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    if a.build_only:
        result = {
            "points": n,
            "levels": [int(x) for x in np.bincount(desc.level)],
            "make_points_s": round(make_s, 1),
            "build_s": round(build_s, 1),
            "peak_rss_mib": round(rss / 1024, 0),
            "rss_before_mib": round(rss0 / 1024, 0),
        }
        md = (
            f"# Building a multiscale layer from {n:,} points\n\n{len(desc.spacing)} levels "
            f"({', '.join(f'{x:,}' for x in result['levels'])} decals) on the bunny: {build_s:.1f} s "
            f"(hierarchy, nearest centre of every point at every level, aggregates); peak resident memory "
            f"{result['peak_rss_mib']:.0f} MiB ({result['rss_before_mib']:.0f} MiB before the points were "
            f"made; making them and the field: {make_s:.1f} s). {platform.processor() or platform.machine()}.\n"
        )
        write_results(a.out, f"multiscale-build-{n:.0e}".replace("+0", "").replace("+", ""), result, md)
        print(md)
        return
    scene = dm.Scene(surf, layers=[layer], camera=dm.Camera.fit(surf, aspect=a.width / a.height))
    r = dm.Renderer(width=a.width, height=a.height)
    rows = []
    ratios = np.geomspace(1.0, 0.01, a.steps)
    for k, cam in enumerate(zoom_cameras(r, scene, a.steps)):
        scene.camera = cam
        ms_ms = median_ms(lambda: r.render(scene), a.frames)
        img = r.render(scene)
        spacing, counted, _ = visible_spacing(layer, scene, r, cam)
        drawn = r.layer_resources(layer, surf)[1].drawn  # records after the culling
        if a.images:
            from decalmaps.app.image import save_png

            save_png(img, f"{a.images}/multiscale-bunny-zoom{k}.png")
        one = single_level(layer, scene, cam, a.width, a.height)
        plain = dm.Scene(surf, layers=[one], camera=cam)
        one_ms = median_ms(lambda plain=plain: r.render(plain), a.frames)
        level = layer.level_at(surf, cam, a.height)
        rows.append(
            {
                "zoom": k,
                "distance_ratio": round(float(ratios[k]), 4),
                "level": round(level, 2),
                "decals_counted": counted,
                "records_drawn": drawn,
                "single_level_decals": len(one.centers),
                "median_spacing_px": round(spacing, 1),
                "spacing_over_target": round(spacing / a.target, 2),
                "multiscale_ms": round(ms_ms, 1),
                "single_level_ms": round(one_ms, 1),
                "ratio": round(ms_ms / one_ms, 2),
            }
        )
        print(rows[-1], flush=True)
    result = {
        "device": r.ctx.adapter.info.get("device", "?"),
        "cpu": platform.processor() or platform.machine(),
        "size": [a.width, a.height],
        "points": n,
        "levels": [int(x) for x in np.bincount(desc.level)],
        "spacing": [float(x) for x in desc.spacing],
        "records": int(len(desc.level)),
        "target_px": a.target,
        "make_points_s": round(make_s, 1),
        "build_s": round(build_s, 1),
        "peak_rss_mib": round(rss / 1024, 0),
        "rss_before_mib": round(rss0 / 1024, 0),
        "zooms": rows,
    }
    md = [
        f"# Multiscale decals: a scripted zoom-in\n\n{n:,} data points on the Stanford bunny, "
        f"{len(desc.spacing)} levels ({', '.join(f'{x:,}' for x in result['levels'])} decals; "
        f"{result['records']:,} records), target {a.target:g} px, {a.width}x{a.height}, {result['device']} "
        f"({result['cpu']}); median of {a.frames} frames with read-back.\n\n"
        f"Building the layer (hierarchy, nearest centre of every point at every level, aggregates): "
        f"{build_s:.1f} s; peak resident memory {result['peak_rss_mib']:.0f} MiB "
        f"({result['rss_before_mib']:.0f} MiB before the points were made).\n\n"
        "| zoom step | camera distance / fitted | level shown | decals counted | records drawn (culled) | "
        "median spacing (px) | / target | multiscale ms | single-level decals | single-level ms | ratio |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|\n"
    ]
    for row in rows:
        md.append(
            f"| {row['zoom']} | {row['distance_ratio']:.3g} | {row['level']:.2f} | {row['decals_counted']:,} | {row['records_drawn']:,} | "
            f"{row['median_spacing_px']:.1f} | {row['spacing_over_target']:.2f} | {row['multiscale_ms']:.0f} | "
            f"{row['single_level_decals']:,} | {row['single_level_ms']:.0f} | {row['ratio']:.2f} |\n"
        )
    md = "".join(md)
    write_results(a.out, f"multiscale-{n:.0e}".replace("+0", "").replace("+", ""), result, md)
    print(md)


if __name__ == "__main__":
    main()
