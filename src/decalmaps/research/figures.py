"""Every figure of the paper, reproduced from the data in ``$DECALMAPS_DATA`` by one command
(``decalmaps figures [--quick] [--out DIR]``), each with the paper's caption, the command that
made it and what matches and what differs (docs/paper-figures.md).

A figure is a function returning its panels ((label, RGB image) pairs); :func:`make_figures`
renders them all into one PNG per figure, panels side by side and labelled as in the paper.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..core import shapes
from ..core.output import write_text
from ..decals import glyphs
from ..decals.decalmap import DecalMap
from ..scene.camera import Camera
from ..scene.layers import ColormapLayer, DecalLayer, PointLayer
from ..scene.scene import Scene
from . import case_studies as cs

__all__ = ["FIGURES", "make_figures", "Figure"]


@dataclass(frozen=True)
class Figure:
    number: str
    caption: str  # the paper's, shortened
    make: object  # (ctx) -> list of (label, rgb)
    notes: str  # what matches and what differs, and why


class _Ctx:
    """What a figure draws with: one renderer, the panel size, and scenes built once."""

    def __init__(self, renderer, size, quick):
        self.r, self.size, self.quick = renderer, size, quick
        self._cache = {}

    def render(self, scene, camera=None, *, size=None) -> np.ndarray:
        w, h = size or self.size
        if (self.r.width, self.r.height) != (w, h):
            self.r.resize(w, h)
        return self.r.render(scene, camera=camera)[..., :3]

    def cached(self, key, build):
        if key not in self._cache:
            self._cache[key] = build()
        return self._cache[key]


def _only(scene, *keep):
    """The scene with only the layers at the given indices."""
    return Scene(
        scene.surface,
        layers=[scene.layers[i] for i in keep],
        camera=scene.camera,
        lighting=scene.lighting,
        background=scene.background,
        surface_color=scene.surface_color,
    )


def _images(decal_map, tint=(1, 1, 1), size=160, background=(255, 255, 255)) -> np.ndarray:
    """A decal map's images in a row, over a background (a legend of the map)."""
    tiles = []
    for img in decal_map.images:
        from PIL import Image

        im = np.asarray(Image.fromarray((np.clip(img, 0, 1) * 255).astype(np.uint8)).resize((size, size)))
        rgb, a = im[..., :3] / 255.0 * np.asarray(tint), im[..., 3:4] / 255.0
        tiles.append(np.round(rgb * 255 * a + np.asarray(background) * (1 - a)).astype(np.uint8))
    return np.concatenate(tiles, axis=1)


def _text_panel(text, size) -> np.ndarray:
    from PIL import Image, ImageDraw

    im = Image.new("RGB", size, "white")
    ImageDraw.Draw(im).multiline_text((10, 10), text, fill=(60, 60, 60))
    return np.asarray(im)


# ---------------------------------------------------------------------- the figures
def _bunny(ctx):
    return ctx.cached("bunny", cs.bunny_flow_scene)


def fig1(ctx):
    bunny = _bunny(ctx)
    rng = np.random.default_rng(11)
    speckled = bunny.surface.with_data(point_data={"pick": rng.random(bunny.surface.n_vertices)})
    covered = Scene(
        speckled,
        layers=[
            DecalLayer(
                DecalMap(
                    [glyphs.brush(color=c, seed=k) for k, c in enumerate(["#b2182b", "#ef8a62", "#fddbc7", "#67a9cf"])]
                ),
                centers="poisson",
                n_decals=1500 if ctx.quick else 9000,
                orient="random",
                estimator="isophotic",
                radius=float(np.sqrt(4.0 * bunny.surface.area / (np.pi * (1500 if ctx.quick else 9000)))),
                order="sublayers",
                image_by="pick",
                seed=7,
            )
        ],
        camera=bunny.camera,
    )
    earth = ctx.cached("earth", lambda: cs.earth_scene(subdivisions=5 if ctx.quick else 7))
    res_full = ctx.cached("res_full", lambda: cs.reservoir_scene(close=False))
    res_close = ctx.cached("res_close", lambda: cs.reservoir_scene(close=True))
    swat = Scene(
        res_close.surface,
        layers=[ColormapLayer("swat", cmap="Blues", clim=(0.0, 1.0)), *res_close.layers[2:]],
        camera=res_close.camera,
        lighting=res_close.lighting,
    )
    return [
        ("(a)", ctx.render(bunny)),
        ("(b)", ctx.render(covered)),
        ("(c)", ctx.render(_only(earth, 0, 3), cs.look_at_latlon(39.0, -96.0, 1.0))),
        ("(d)", ctx.render(res_full)),
        ("(e)", ctx.render(swat)),
    ]


def _bumpy(ctx):
    def build():
        surf, u = shapes.bumpy_sphere(subdivisions=4 if ctx.quick else 6)
        flow = np.cross([0.2, 0.3, 1.0], surf.vertices)
        return surf.with_data(point_data={"flow": flow - np.sum(flow * surf.normals, 1, keepdims=True) * surf.normals})

    return ctx.cached("bumpy", build)


def fig2(ctx):
    surf = _bumpy(ctx)
    c = surf.vertices[int(np.argmax(surf.vertices @ np.array([0.3, -0.5, 0.8])))][None]
    cam = Camera(position=c[0] * 3.2, target=c[0], up=(0, 0, 1), fov=30)
    panels = []
    for label, view in (
        ("(a) patch D_c", "mask"),
        ("(b) angular coordinate", "angle"),
        ("(b) radial coordinate", "radius"),
    ):
        layer = DecalLayer("disc", centers=c, radius=0.45, orient=(1.0, 0.0, 0.0), debug=view, estimator="cosine")
        panels.append((label, ctx.render(Scene(surf, layers=[layer], camera=cam, lighting=True))))
    return panels


def _study_figures(ctx):
    def build():
        import tempfile

        from .study import make_figures as paraboloid_figures

        with tempfile.TemporaryDirectory() as tmp:
            paths = paraboloid_figures(tmp, size=(320, 256) if ctx.quick else (640, 512))
            from PIL import Image

            return {Path(p).name: np.asarray(Image.open(p).convert("RGB")) for p in paths}

    return ctx.cached("study", build)


def fig3(ctx):
    return [("(a)-(c)", _study_figures(ctx)["fig3_exact.png"])]


def fig4(ctx):
    return [("(a)-(c), and ours", _study_figures(ctx)["fig4_errors.png"])]


def fig6(ctx):
    plane = shapes.plane(size=2.0, n=41)
    pts = np.array([[-0.18, 0.0, 0.0], [0.18, 0.0, 0.0]])
    m = DecalMap([glyphs.glyph("disc", size=128)])
    layer = DecalLayer(m, centers=pts, radius=0.35, tint=np.array([[0.85, 0.1, 0.1, 1.0], [0.1, 0.2, 0.85, 1.0]]))
    scene = Scene(plane, layers=[layer])
    views = [
        Camera(position=(-1.6, -1.2, 1.2), target=(0, 0, 0), up=(0, 0, 1)),
        Camera(position=(1.6, 1.2, 1.2), target=(0, 0, 0), up=(0, 0, 1)),
    ]
    return [(f"(b) view {k + 1}", ctx.render(scene, v)) for k, v in enumerate(views)]


def fig7(ctx):
    surf = _bumpy(ctx)
    n = 600 if ctx.quick else 2500
    R = float(np.sqrt(2.5 * surf.area / (np.pi * n)))
    arrows = DecalMap([glyphs.arrow(color="#c51b7d", edge_color="#3b0a25")])
    cam = Camera.fit(surf, azimuth=35, elevation=25, aspect=ctx.size[0] / ctx.size[1], sphere=1.05)
    kw = dict(orient="flow", deform=True, estimator="isophotic", seed=3)
    sparse = dict(centers="poisson", spacing=2.05 * 0.12, radius=0.12)
    panels = []
    for label, view in (
        ("(a) sphere masking", "mask"),
        ("(b) angular coordinate", "angle"),
        ("(c) radial coordinate", "radius"),
    ):
        panels.append(
            (label, ctx.render(Scene(surf, layers=[DecalLayer(arrows, debug=view, **sparse, **kw)], camera=cam)))
        )
    panels.append(
        ("(d) decal mapping", ctx.render(Scene(surf, layers=[DecalLayer(arrows, **sparse, **kw)], camera=cam)))
    )
    panels.append(
        (
            "(e) decal overlapping",
            ctx.render(
                Scene(surf, layers=[DecalLayer(arrows, centers="uniform", n_decals=n, radius=R, **kw)], camera=cam)
            ),
        )
    )
    return panels


def fig8(ctx):
    quads = ctx.cached("an_quads", lambda: cs.aneurysm_scene("quads"))
    ours = ctx.cached("an_ours", lambda: cs.aneurysm_scene("direct"))
    w, h = ctx.size
    size = (int(h * 0.8), h)
    data = Scene(ours.surface, layers=[ColormapLayer("pressure", cmap="viridis")], camera=ours.camera)
    legend = _images(cs.aneurysm_map(), size=max(32, size[0] // 5))
    pad = np.full((size[1], size[0], 3), 255, np.uint8)
    y = (size[1] - legend.shape[0]) // 2
    pad[y : y + legend.shape[0], : min(size[0], legend.shape[1])] = legend[:, : size[0]]
    return [
        ("(a) data", ctx.render(data, size=size)),
        ("(b) pressure decal-map", pad),
        ("(c) quad glyphs", ctx.render(quads, size=size)),
        ("(d) ours", ctx.render(ours, size=size)),
    ]


def _earth(ctx):
    return ctx.cached("earth", lambda: cs.earth_scene(subdivisions=5 if ctx.quick else 7))


def fig9(ctx):
    e = _earth(ctx)
    return [
        ("(a) population, India", ctx.render(_only(e, 0), cs.look_at_latlon(22.0, 80.0, 0.9))),
        ("(b) fires, Africa", ctx.render(_only(e, 0, 1), cs.look_at_latlon(-3.0, 22.0, 1.0))),
    ]


def fig10(ctx):
    e = _earth(ctx)
    layers = _only(e, 0, 2, 3)
    return [
        ("(a) overview", ctx.render(layers, cs.look_at_latlon(30.0, 60.0, 2.2))),
        ("(b) closer", ctx.render(layers, cs.look_at_latlon(35.0, 110.0, 0.9))),
        ("(c) Indonesia", ctx.render(_only(e, 0, 2), cs.look_at_latlon(-2.0, 120.0, 0.55))),
        ("(d) closer view", ctx.render(_only(e, 0, 2), cs.look_at_latlon(-4.0, 128.0, 0.18))),
    ]


def fig11(ctx):
    quake, plant = cs.earth_maps()
    s = max(48, ctx.size[1] // 3)
    return [
        ("(a) earthquake decal-map", _images(quake, size=s)),
        ("(b) nuclear plant decal-map", _images(plant, size=s)),
    ]


def _reservoir(ctx, close):
    return ctx.cached("res_close" if close else "res_full", lambda: cs.reservoir_scene(close=close))


def fig12(ctx):
    close = _reservoir(ctx, True)
    return [
        ("(a) rock type + porosity", ctx.render(_only(close, 0, 1))),
        ("(b) + water flow", ctx.render(_only(close, 0, 1, 3))),
        ("(c) all layers", ctx.render(close)),
    ]


def fig13(ctx):
    close = _reservoir(ctx, True)
    return [
        ("(a) porosity mapping", ctx.render(_only(close, 0, 1))),
        (
            "(b) geological illustration",
            _text_panel("not reproduced:\na drawing of rock grains\nin the paper", ctx.size),
        ),
    ]


def fig14(ctx):
    close = _reservoir(ctx, True)
    arrow, oil, water = cs.reservoir_maps()
    from ..core.colors import to_rgba

    s = max(48, ctx.size[1] // 3)
    maps = np.concatenate(
        [_images(arrow, tint=to_rgba(oil)[:3], size=s), _images(arrow, tint=to_rgba(water)[:3], size=s)], axis=1
    )
    oil_layer, water_layer = close.layers[2], close.layers[3]
    placed = Scene(
        close.surface,
        layers=[
            close.layers[0],
            DecalLayer(
                oil_layer.decal_map,
                centers=oil_layer.centers,
                radius=0.45 * oil_layer.radius,
                debug="mask",
                estimator="euclidean",
            ),
            PointLayer(water_layer.centers, size=3, color="#1565c0"),
        ],
        camera=close.camera,
        lighting=close.lighting,
    )
    return [("(a) oil and water decal-maps", maps), ("(b) decal placement", ctx.render(placed))]


FIGURES = [
    Figure(
        "1",
        "(a) vector field visualization using decal-maps (brush strokes deformed by the vectors); (b) the "
        "bunny covered with decals; (c) nuclear power plants in the United States; (d) six attributes on a "
        "petroleum reservoir model; (e) a water-oil simulation time-step on a reservoir model",
        fig1,
        "(a) a synthetic swirl on the Stanford bunny, as in the paper (its field is not published); (b) 9,000 "
        "brush strokes by Poisson sampling, drawn in descending sub-layer order (equal to the paper's sub-layer "
        "pipeline); (c) the GeoNuclearData plants, operational units only; (d, e) the public Brugge model instead "
        "of the paper's private Zmap model; (e) shows the water saturation of restart step 10 (1997-10) with "
        "the flow arrows, from the static grid (per-step properties come with the reservoir issue).",
    ),
    Figure(
        "2",
        "sphere masking: (a) patch D_c = B_c intersected with M; (b) polar coordinates on the patch, "
        "angular coordinate theta_c(p) and radial coordinate r_c(p)",
        fig2,
        "The paper's (a) and (b) are drawings; ours are the debug views of one decal on the bumpy sphere: its "
        "sphere mask, its angle (cyclic colours) and its radial coordinate r / R (cosine estimator).",
    ),
    Figure(
        "3",
        "(a) elliptic and hyperbolic paraboloids; (b) checkerboard texture mapped to a hyperbolic "
        "paraboloid; (c) top view of (b)",
        fig3,
        "Same surface (k1 = -8, k2 = 16) and checkerboard; the colour is the exact radial coordinate (eq. 4), "
        "as in the paper. The paraboloid study's figure, rendered by decalmaps.",
    ),
    Figure(
        "4",
        "checkerboard decal on the hyperbolic paraboloid, error against the geodesic: (a) Euclidean, max "
        "0.06; (b) cosine, max 0.7; (c) isophotic, max 0.06",
        fig4,
        "Euclidean 0.058 and cosine 0.632 match; isophotic is 1.02 with unit normals: the paper's 0.06 is "
        "reproduced by unnormalised paraboloid normals (docs/paraboloid-study.md). Our parabolic and circular "
        "estimators are added panels.",
    ),
    Figure(
        "6",
        "(a) visible front faces cut the visible back faces; (b) decals (red and blue) seen from different "
        "points of view: the overlap order changes with the view",
        fig6,
        "Not reproduced as an artefact: our direct method has no front / back face mask, and the draw order is "
        "the decals' order, so the red and blue decals overlap the same way from both views (the problem the "
        "paper's Fig. 6b shows is gone). (a) is a drawing of the SM-buffer and is not reproduced.",
    ),
    Figure(
        "7",
        "steps of the implementation: (a) sphere masking; (b) angular coordinate; (c) radial coordinate; "
        "(d) decal mapping; (e) decal overlapping",
        fig7,
        "The same steps on a bumpy sphere, as debug views of one arrow layer oriented and deformed by a flow; "
        "(a)-(d) non-overlapping decals (Poisson disks of 2.05 R), (e) 2,500 overlapping decals.",
    ),
    Figure(
        "8",
        "(a) aneurysm data; (b) pressure decal-map; (c) quad-based 2D glyphs; (d) our approach",
        fig8,
        "A public aneurysm (AneuRisk C0015) with a synthetic pressure (the paper's CFD data is not public); "
        "five ring glyphs by pressure. The quads lose 15% of the glyph pixels to the wall (clipping) and fly "
        "off curved parts, the decals follow the wall: the paper's observation holds.",
    ),
    Figure(
        "9",
        "(a) areas of high population density in India (sequential orange colour map); (b) fire detections "
        "(red dots) in Africa",
        fig9,
        "GPWv4 2020 at 1 degree and one week of MODIS detections (May-June 2022) instead of the paper's January "
        "2016 week: the fires fall on the Southern savanna rather than the Sahel.",
    ),
    Figure(
        "10",
        "(a, b) nuclear plants (green), population (orange) and earthquakes at two zoom levels, reactors "
        "by saturation; (c) earthquake decals clustered in Indonesia; (d) a closer view",
        fig10,
        "USGS M >= 5.5, 1965-2016 (23,412 events) instead of the paper's monthly frequency data; decal radii "
        "follow the zoom law, so the closer views separate the clustered decals, as in the paper.",
    ),
    Figure(
        "11",
        "(a) earthquake decal-map; (b) nuclear plant decal-map",
        fig11,
        "Ours after NSHM's symbols: 1-4 rings yellow to purple by magnitude bin; a lightning bolt on five greens "
        "by reactor count (the paper's own images are not public).",
    ),
    Figure(
        "12",
        "layering on the surface of a reservoir model combining rock type, porosity, and oil and water flow",
        fig12,
        "Brugge (public) instead of Zmap; rock type from SATNUM, porosity grains as sphere normal maps placed by "
        "importance-driven Poisson sampling, Darcy phase velocities from the pressure gradient (docs). The "
        "see-through crack along a fault is the skin issue the reservoir issue fixes.",
    ),
    Figure(
        "13",
        "(a) porosity visual mapping; (b) geological illustration of porosity",
        fig13,
        "(a) as in the paper (grains packed densely where porosity is low); (b) is a drawing and is not reproduced.",
    ),
    Figure(
        "14",
        "(a) water and oil decal-maps; (b) decal placement",
        fig14,
        "(a) one arrow image tinted red and blue (size and opacity by speed); (b) oil decals at the first "
        "triangle of each cell face (their sphere masks) and water decal centres at the second (blue dots).",
    ),
]


def make_figures(*, out_dir="docs/figures", quick: bool = False, only=None, log=print) -> list[dict]:
    """Render every figure (or those in ``only``) into DIR/fig<N>.png; returns their entries."""
    from ..app.image import save_image
    from ..core.output import check_output
    from ..render import Renderer

    out = check_output(out_dir, folder=True, what="--out")
    out.mkdir(parents=True, exist_ok=True)
    size = (200, 160) if quick else (640, 512)
    ctx = _Ctx(Renderer(width=size[0], height=size[1]), size, quick)
    entries = []
    t0 = time.perf_counter()
    for fig in FIGURES:
        if only and fig.number not in only:
            continue
        panels = fig.make(ctx)
        path = out / f"fig{fig.number}.png"
        save_image(_montage(panels), path, metadata={"Source": f"decalmaps figures: paper Fig. {fig.number}"})
        entries.append({"number": fig.number, "path": path, "panels": [p[0] for p in panels]})
        log(f"figures: Fig. {fig.number} ({len(panels)} panels, {time.perf_counter() - t0:.0f} s)")
    if only:  # the page describes every figure: a partial run refreshes only its images
        log("figures: images only (a run without --only rewrites paper-figures.md)")
        return entries
    md = (
        out.parent / "paper-figures.md" if out.resolve().parts[-2:] == ("docs", "figures") else out / "paper-figures.md"
    )
    write_text(md, markdown(entries, md.parent, quick, ctx.r.ctx.device_name))
    log(f"figures: wrote {md}")
    return entries


def markdown(entries, root: Path, quick: bool, device: str) -> str:
    """docs/paper-figures.md: for each figure the paper's caption, ours, the command, the differences."""
    import os

    by_number = {f.number: f for f in FIGURES}
    lines = [
        "# The paper's figures, reproduced",
        "",
        "Every figure of *Decal-maps* (Rocha et al., IEEE VIS 2016), rendered by decalmaps from the public data "
        "in docs/data.md with `decalmaps figures` (all of them, "
        + ("quick sizes" if quick else "640x512 panels")
        + f", {device}). Captions are the paper's, shortened: the project has the paper's text, not its "
        "images, so each caption stands beside our rendering of it. Fig. 5 is a diagram of the pipeline and has "
        "no data to render (docs/architecture.md describes ours).",
        "",
    ]
    for e in entries:
        f = by_number[e["number"]]
        rel = os.path.relpath(e["path"], root)
        lines += [
            f"## Fig. {f.number}",
            "",
            f"> *{f.caption}.*",
            "",
            f"![Fig. {f.number}]({rel})",
            "",
            f"Command: `decalmaps figures --only {f.number}`.",
            "",
            f.notes,
            "",
        ]
    return "\n".join(lines)


def _montage(panels) -> np.ndarray:
    from PIL import Image, ImageDraw

    h = max(p[1].shape[0] for p in panels) + 22
    w = sum(p[1].shape[1] for p in panels) + 8 * (len(panels) - 1)
    im = Image.new("RGB", (w, h), "white")
    x = 0
    for label, img in panels:
        im.paste(Image.fromarray(np.ascontiguousarray(img[..., :3])), (x, 22))
        ImageDraw.Draw(im).text((x + 4, 5), label, fill=(0, 0, 0))
        x += img.shape[1] + 8
    return np.asarray(im)
