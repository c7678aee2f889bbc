"""Six attributes on a petroleum reservoir (paper Sec. 5.2, Figs. 1e and 12-14): the Brugge field.

Rock type as a pastel categorical colour map; porosity as the proximity of normal-mapped
"grains" (importance-driven Poisson sampling: low porosity = densely packed grains); oil and
water flow as red and blue arrows at the triangle centres of each cell face (oil on the first
triangle of a quad, water on the second, so the layers do not pile up), oriented by the phase
velocity, sized and faded by its magnitude, with a soft halo. Velocities are derived from the
pressure gradient, permeability and Corey relative permeabilities (see decalmaps.research.reservoir).
Depth is exaggerated 5x. Most of the model is aquifer (water saturation 1), so oil moves only
under the crest of the dome.

Data: reservoir/brugge/BRUGGE_0000.EGRID, reservoir/brugge/BRUGGE_0000.INIT,
reservoir/brugge/BRUGGE_0000.X0010 (OPM/ResInsight test model, Brugge benchmark by TNO)
and resfo (pip install resfo).
Run: python examples/reservoir.py [OUTPUT.png]
"""

import sys

import numpy as np

import decalmaps as dm
from decalmaps.research import reservoir
from decalmaps.research.datasets import data_path

files = [data_path(f"reservoir/brugge/BRUGGE_0000.{ext}") for ext in ("EGRID", "INIT", "X0010")]
field = reservoir.brugge(files[0].parent, step=10)
field = field.with_data(
    cell_data={
        "oil_log": np.log10(1 + field["oil_speed"].values),
        "water_log": np.log10(1 + field["water_speed"].values),
    }
)
cell = 400.0  # the grid's cell size, about 400 ft
tri = dm.placement.face_centers(field)
first, second = (dm.Samples(tri.points[k::2], tri.faces[k::2], tri.bary[k::2]) for k in (0, 1))
arrow = dm.DecalMap([dm.glyphs.arrow(color="white", edge_color="#202020")])
flow = dict(
    radius=0.75 * cell,
    deform=True,
    estimator="euclidean",
    halo=dm.Halo(opacity=0.45, width=0.25),
    factor=(0.55, 1.0),
    opacity_factor=(0.25, 1.0),
)

scene = dm.Scene(
    field,
    layers=[
        dm.ColormapLayer("rock", cmap="Pastel1"),
        dm.DecalLayer(
            "sphere_normal",
            centers="importance",
            importance="porosity",
            spacing=(0.7 * cell, 2.2 * cell),
            radius=0.6 * cell,
            normal_map=True,
            opacity=0.8,
            seed=3,
        ),
        dm.DecalLayer(arrow, centers=first, orient="oil", tint="#c62828", scale="oil_log", opacity="oil_log", **flow),
        dm.DecalLayer(
            arrow, centers=second, orient="water", tint="#1565c0", scale="water_log", opacity="water_log", **flow
        ),
    ],
    camera=dm.Camera.fit(field, azimuth=-75, elevation=50, fov=30, margin=0.62),
    lighting=dm.Lighting(ambient=0.35, diffuse=0.65, specular=0.15),
)
# a close view of the crest, where the oil moves
oily = field.triangle_values("oil_speed") > 0.5
crest = field.vertices[field.faces[oily]].mean(axis=(0, 1))
cam = scene.camera
cam.position, cam.target = cam.position + (crest - cam.target), crest
cam.zoom(2.6)

out = sys.argv[1] if len(sys.argv) > 1 else "out/reservoir.png"
print(
    "wrote",
    dm.save_png(
        dm.Renderer(width=1280, height=1024).render(scene),
        out,
        metadata={"Credits": "Brugge benchmark (TNO), OPM/ResInsight test model"},
    ),
)
