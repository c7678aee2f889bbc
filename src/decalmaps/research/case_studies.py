"""The paper's case studies as scenes built from the real data (Sec. 5): the examples render
them, ``decalmaps figures`` frames them as the paper's figures. Each function returns the scene
(and what a figure needs to frame it); the data files come through :mod:`.datasets`.
"""

from __future__ import annotations

import numpy as np

from ..core.colors import to_rgba
from ..core.io import read_mesh
from ..decals import glyphs, placement
from ..decals.decalmap import DecalMap
from ..decals.decalset import Samples
from ..scene.camera import Camera
from ..scene.interaction import ZoomLaw
from ..scene.layers import ColormapLayer, DecalLayer, Halo, ImageLayer, LabelLayer, PointLayer
from ..scene.lens import Lens
from ..scene.scene import Lighting, Scene
from .datasets import data_path

__all__ = [
    "earth_scene",
    "earth_maps",
    "reservoir_scene",
    "reservoir_maps",
    "reservoir_wells",
    "bunny_flow_scene",
    "aneurysm_scene",
    "aneurysm_map",
    "look_at_latlon",
    "CREDITS",
]

CREDITS = {
    "earth": "GPWv4 (CIESIN/SEDAC, CC BY 4.0); USGS earthquakes; GeoNuclearData (ODbL); NASA FIRMS MODIS; "
    "NASA Blue Marble",
    "reservoir": "Brugge benchmark (TNO), OPM/ResInsight test model",
    "bunny": "Stanford bunny: Stanford Computer Graphics Laboratory",
    "aneurysm": "AneuRisk project (case C0015), via KVSlab/VaMPy",
}


# ---------------------------------------------------------------------- Earth (Sec. 5.1)
def earth_maps():
    """(earthquake map, nuclear plant map): 1-4 rings yellow to purple by magnitude bin; a
    lightning bolt whose green saturates with the number of reactors (5 bins), as in Fig. 11."""
    quake = DecalMap(
        [glyphs.rings(color=c, n=k + 1, width=0.1) for k, c in enumerate(["#fdd835", "#fb8c00", "#e53935", "#6a1b9a"])]
    )
    greens = [(0.62 - 0.12 * k, 0.78 - 0.06 * k, 0.62 - 0.14 * k) for k in range(5)]
    plant = DecalMap([glyphs.lightning(color="white", edge_color="#0d260d", fill=g) for g in greens])
    return quake, plant


def _fading(name: str):
    """A matplotlib colour map whose opacity grows from 0 over its lower half: sparse values
    leave the image beneath visible."""
    from matplotlib import colormaps
    from matplotlib.colors import ListedColormap

    rgba = colormaps[name](np.linspace(0, 1, 256))
    rgba[:, 3] = 0.8 * np.clip(np.linspace(0, 2, 256), 0, 1)
    return ListedColormap(rgba, name=f"{name}_fading")


def plant_labels(plants) -> LabelLayer:
    """Nuclear plant names (the unit number dropped), the plants with most reactors first where
    labels would overlap; white with a dark halo, to read on the Blue Marble."""
    import re

    names = [re.sub(r"[\s-]*(\d+|[IVX]+|[A-D])$", "", re.sub(r"\s*\(.*\)", "", n)).strip() or n for n in plants["name"]]
    return LabelLayer(
        names,
        at={"lat": np.maximum(plants["lat"] - 1.7, -90.0), "lon": plants["lon"]},  # under the plant's decal
        size=0.024,
        color="white",
        priority=plants["reactors"] + 1e-3 * np.arange(len(names))[::-1],
        halo=Halo(color="#101010", opacity=0.9, width=0.3, blur=0.06),
    )


def earth_scene(
    *, subdivisions: int = 7, fires: bool = True, drape: bool = False, labels: bool = False, lens=None
) -> Scene:
    """Population density, fires as dots, earthquakes by magnitude, nuclear plants by reactors,
    radii tied to the zoom (details on demand). ``drape``: the Blue Marble under a translucent
    population map; ``labels``: the plants' names; ``lens``: ((x, y), radius) in pixels of a
    1280 x 1024 view, a lens that shows only the fires (on the Blue Marble when draped)."""
    from . import earth

    surf = earth.globe(subdivisions=subdivisions)
    quakes, plants = earth.earthquakes(), earth.nuclear_plants()
    quake_map, plant_map = earth_maps()
    q_samples, kept = placement.geographic(surf, quakes["lat"], quakes["lon"])
    bins = np.clip(np.floor((quakes["magnitude"][kept] - 5.5) / 0.5), 0, 3)
    quake_set = placement.decal_set(surf, q_samples, decal_index=bins, order=quakes["magnitude"][kept])
    p_samples, kept_p = placement.geographic(surf, plants["lat"], plants["lon"])
    plant_set = placement.decal_set(surf, p_samples, decal_index=np.clip(plants["reactors"][kept_p] - 1, 0, 4))
    # what a click on a decal reports (beside the population density under it)
    quake_set.data.update(magnitude=quakes["magnitude"][kept], year=quakes["year"][kept])
    plant_set.data.update(reactors=plants["reactors"][kept_p].astype(np.float64))
    zoom = ZoomLaw(exponent=1.0, min_scale=0.15, max_scale=2.0)
    marble = ImageLayer(data_path("earth/blue-marble-bmng.jpg")) if drape else None
    if drape:  # the image shows through where few people live and at sea
        layers = [
            marble,
            ColormapLayer("log_density", cmap=_fading("YlOrRd"), clim=(0.5, 3.5), nan_color=(0, 0, 0, 0)),
        ]
    else:
        layers = [ColormapLayer("log_density", cmap="Oranges", clim=(0, 3.5), nan_color="#dfe9f2")]
    fire_layer = None
    if fires or lens is not None:
        fire = earth.fires(min_confidence=80)
        fire_layer = PointLayer(
            {"lat": fire["lat"], "lon": fire["lon"]},
            size=2.5,
            color="#ff1a1a" if drape else "#d50000",
            opacity=0.8,
            zoom=ZoomLaw(exponent=0.3, min_scale=0.3, max_scale=2.0),
        )
    if fires:
        layers.append(fire_layer)
    layers += [
        DecalLayer(quake_map, centers=quake_set, radius=0.013, estimator="cosine", zoom=zoom, opacity=0.9),
        DecalLayer(plant_map, centers=plant_set, radius=0.03, estimator="cosine", zoom=zoom, halo=Halo(opacity=0.4)),
    ]
    if labels:
        layers.append(
            plant_labels(
                {k: np.asarray(v)[kept_p] if k != "name" else [v[i] for i in kept_p] for k, v in plants.items()}
            )
        )
    lenses = []
    if lens is not None:
        # inside: the fires alone, larger (another mapping of the same detections)
        focus = PointLayer(fire_layer.points, size=4.0, color="#ff1a1a", zoom=fire_layer.zoom)
        lenses.append(Lens(lens[0], lens[1], layers=[x for x in (marble, focus) if x is not None], border=4))
    scene = Scene(
        surf,
        layers=layers,
        lenses=lenses,
        camera=Camera.fit(surf, azimuth=75, elevation=12, fov=28, sphere=1.05),
        background="black",
        lighting=Lighting(ambient=0.35, diffuse=0.65, specular=0.06),
    )
    scene.camera.zoom(1.35)
    return scene


def look_at_latlon(lat: float, lon: float, distance: float, *, fov: float = 28.0) -> Camera:
    """A camera above (lat, lon) of the unit globe at ``distance`` from its surface, north up."""
    target = placement.latlon_to_xyz([lat], [lon])[0]
    return Camera(position=target * (1.0 + distance), target=target, up=(0.0, 0.0, 1.0), fov=fov)


# ---------------------------------------------------------------------- reservoir (Sec. 5.2)
def reservoir_maps():
    """(oil arrow map, water arrow map) as the layers tint them: red and blue arrows (Fig. 14a)."""
    arrow = DecalMap([glyphs.arrow(color="white", edge_color="#202020")])
    return arrow, "#c62828", "#1565c0"


def _hidden(point, eye, triangles) -> bool:
    """Whether the segment from ``point`` to ``eye`` crosses one of ``triangles`` (Moller-Trumbore)."""
    d = eye - point
    e1, e2 = triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0]
    p = np.cross(d, e2)
    det = np.einsum("ij,ij->i", e1, p)
    ok = np.abs(det) > 1e-12
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
    s = point - triangles[:, 0]
    u = np.einsum("ij,ij->i", s, p) * inv
    q = np.cross(s, e1)
    v = (q @ d) * inv
    t = np.einsum("ij,ij->i", q, e2) * inv
    return bool(np.any(ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 1e-6) & (t < 1)))


def reservoir_wells(grid, restart, skin, camera, *, z_scale: float, cell: float):
    """The wells of ``restart`` as tube parts (producers dark, injectors blue) from 3 cells over
    the reservoir's top down through their connection cells, and a label layer for ``skin``
    with their names at the heads: on the skin's upward face nearest (across the map) to the
    point 2 cells from the head towards the ``camera`` (so the name sits in front of its tube's
    foot), or else to its right, left or behind it, the first the camera sees (at a fault the
    upthrown block hides the downthrown one's faces)."""
    from ..core import shapes
    from ..scene.scene import Part
    from .wells import read_wells, well_path

    wells = read_wells(restart)
    paths = [well_path(grid, w, z_scale=z_scale, above=3 * cell) for w in wells]
    colors = {"producer": "#303030"}
    parts = [
        Part(shapes.tube(p, radius=0.3 * cell, sides=12), surface_color=colors.get(w.kind, "#1e88e5"))
        for w, p in zip(wells, paths)
    ]
    toward = (camera.position - camera.target)[:2]
    toward = toward / max(np.linalg.norm(toward), 1e-300)
    right = np.array([toward[1], -toward[0]])
    up = np.flatnonzero(skin.face_normals[:, 2] > 0.5)
    centroids = skin.vertices[skin.faces[up]].mean(axis=1)
    triangles = skin.vertices[skin.faces]
    anchors = []
    for path in paths:
        for side in (toward, right, -right, -toward):
            want = path[0, :2] + 2.0 * cell * side
            anchor = centroids[np.argmin(np.linalg.norm(centroids[:, :2] - want, axis=1))]
            if not _hidden(anchor + [0.0, 0.0, 1e-3 * cell], camera.position, triangles):
                break
        anchors.append(anchor)
    labels = LabelLayer([w.name for w in wells], at=np.array(anchors), size=4.5 * cell)
    return parts, labels


def reservoir_scene(*, step: int = 10, close: bool = True, wells: bool = False) -> Scene:
    """Rock type (pastel categories), porosity as normal-map grains placed by importance, oil and
    water flow as arrows on the two triangles of each quad face, sized and faded by speed, with
    halos. ``close``: the camera on the crest of the dome, where the oil moves. ``wells``: the
    step's wells as tubes through their connection cells, named at their heads."""
    from ..core.grid_io import read_grid
    from . import reservoir

    files = [
        data_path(f"reservoir/brugge/BRUGGE_0000.{ext}") for ext in ["EGRID", "INIT"] + [f"X{k:04d}" for k in range(11)]
    ]
    grid = read_grid(files[0])
    z_scale = 5.0
    field = reservoir.brugge(files[0].parent, step=step, z_scale=z_scale, grid=grid)
    field = field.with_data(
        cell_data={
            "oil_log": np.log10(1 + field["oil_speed"].values),
            "water_log": np.log10(1 + field["water_speed"].values),
        }
    )
    cell = 400.0  # the grid's cell size, about 400 ft
    tri = placement.face_centers(field)
    half = field.triangle_values("quad_half")[tri.faces]
    first, second = (Samples(tri.points[half == k], tri.faces[half == k], tri.bary[half == k]) for k in (0, 1))
    arrow, oil_tint, water_tint = reservoir_maps()
    flow = dict(
        radius=0.75 * cell,
        deform=True,
        estimator="euclidean",
        halo=Halo(opacity=0.45, width=0.25),
        factor=(0.55, 1.0),
        opacity_factor=(0.25, 1.0),
    )
    # from the side where the upthrown block hides the fault's gap: where the throw exceeds
    # the reservoir's thickness the two blocks do not touch, and from the other side one
    # looks through that (real) gap as if through a crack (docs/reservoir.md)
    camera = Camera.fit(field, azimuth=105, elevation=50, fov=30, sphere=0.62)
    if close:
        oily = field.triangle_values("oil_speed") > 0.5
        crest = field.vertices[field.faces[oily]].mean(axis=(0, 1))
        camera.position, camera.target = camera.position + (crest - camera.target), crest
        camera.zoom(2.6)
    parts, labels = [], []
    if wells:
        parts, label_layer = reservoir_wells(grid, files[2 + step], field, camera, z_scale=z_scale, cell=cell)
        labels = [label_layer]
    scene = Scene(
        field,
        layers=[
            ColormapLayer("rock", cmap="Pastel1"),
            DecalLayer(
                "sphere_normal",
                centers="importance",
                importance="porosity",
                spacing=(0.7 * cell, 2.2 * cell),
                radius=0.6 * cell,
                normal_map=True,
                opacity=0.8,
                seed=3,
            ),
            DecalLayer(arrow, centers=first, orient="oil", tint=oil_tint, scale="oil_log", opacity="oil_log", **flow),
            DecalLayer(
                arrow, centers=second, orient="water", tint=water_tint, scale="water_log", opacity="water_log", **flow
            ),
            *labels,
        ],
        camera=camera,
        parts=parts,
        lighting=Lighting(ambient=0.35, diffuse=0.65, specular=0.15),
    )
    return scene


# ---------------------------------------------------------------------- bunny (Fig. 1a)
def bunny_flow_scene() -> Scene:
    """Brush strokes oriented and bent by a synthetic flow on the Stanford bunny, over its speed."""
    bunny = read_mesh(data_path("meshes/stanford-bunny.obj"))
    p = (bunny.vertices - bunny.center) / bunny.radius
    # a swirl about the vertical axis plus a wave, projected on the tangent planes
    field = np.cross([0.0, 1.0, 0.0], p) + 0.6 * np.column_stack(
        [np.sin(6 * p[:, 1]), 0 * p[:, 0], np.cos(5 * p[:, 0])]
    )
    field -= np.sum(field * bunny.normals, axis=1, keepdims=True) * bunny.normals
    surf = bunny.with_data(point_data={"flow": field, "speed": np.linalg.norm(field, axis=1)})
    return Scene(
        surf,
        layers=[
            ColormapLayer("speed", cmap="YlOrBr", clim=(0.0, 3.0)),
            DecalLayer(
                DecalMap([glyphs.brush(color="#08306b", seed=k) for k in range(4)]),
                centers="poisson",
                n_decals=2600,
                radius=0.0045,
                orient="flow",
                deform=True,
                estimator="isophotic",
                image_by="speed",
                opacity=0.8,
                seed=2,
            ),
        ],
        camera=Camera.fit(surf, azimuth=80, elevation=15, up=(0, 1, 0), fov=28, sphere=1.0),
    )


# ---------------------------------------------------------------------- aneurysm (Fig. 8)
def aneurysm_map() -> DecalMap:
    """Five circular glyphs whose saturation rises with the pressure (Fig. 8b)."""
    levels = [to_rgba(c) for c in ("#f2e6f7", "#d9b3e6", "#b97fd1", "#8e44ad", "#5b2c6f")]
    return DecalMap([glyphs.rings(color="white", n=2, width=0.14, fill=c) for c in levels])


def aneurysm_scene(method: str = "direct", *, with_base: bool = True) -> Scene:
    """Pressure on the aneurysm wall as glyphs: ``method="quads"`` is the quad-glyph baseline the
    paper compares against, ``"direct"`` our decals (isophotic)."""
    artery = read_mesh(data_path("meshes/aneurysm-artery.vtp"))
    p = (artery.vertices - artery.center) / artery.radius
    pressure = 0.6 * p[:, 2] + 0.25 * np.sin(3 * p[:, 0]) + 0.15 * p[:, 1]
    surf = artery.with_data(point_data={"pressure": pressure})
    centers = placement.poisson(surf, count=260, seed=4)
    kw = dict(centers=centers, radius=0.55, image_by="pressure")
    glyph_layer = (
        DecalLayer(aneurysm_map(), method="quads", **kw)
        if method == "quads"
        else DecalLayer(aneurysm_map(), estimator="isophotic", **kw)
    )
    base = ColormapLayer("pressure", cmap="Greys", clim=(-3, 3))
    cam = Camera.fit(surf, azimuth=200, elevation=10, up=(0, 0, 1), fov=30, aspect=0.8, sphere=0.95)
    return Scene(surf, layers=[base, glyph_layer] if with_base else [glyph_layer], camera=cam, background="white")
