"""Quickstart
==========

The README's example: a colour map and two decal layers on a generated surface.

Run: python examples/quickstart.py [OUTPUT.png]
"""

import sys

import numpy as np

import decalmaps as dm

# %%
# A surface with three point attributes: a height, a wave and a swirling vector field.

surf, _ = dm.shapes.bumpy_sphere()  # or dm.read_mesh("scan.ply")
x, y, z = surf.vertices.T
surf = surf.with_data(
    point_data={"height": z, "wave": np.sin(4 * x) * np.cos(3 * y), "swirl": np.cross([0.0, 0.0, 1.0], surf.vertices)}
)

# %%
# The scene: height as a colour map; discs or rings picked by the wave; arrows
# oriented and bent by the swirl.

scene = dm.Scene(
    surf,
    layers=[
        dm.ColormapLayer("height", cmap="YlGnBu", clim=(-1.6, 1.6)),
        dm.DecalLayer(
            dm.DecalMap(["disc", "rings"]), n_decals=80, radius=0.12, image_by="wave", tint="orange"
        ),  # image picked by data
        dm.DecalLayer(
            "arrow", n_decals=400, radius=0.09, orient="swirl", deform=True, tint="darkred", estimator="cosine"
        ),  # oriented and bent by a field
    ],
)
# %%
# Render it on the GPU (or lavapipe) and write the PNG.

out = sys.argv[1] if len(sys.argv) > 1 else "out/quickstart.png"
print("wrote", dm.save_png(scene.render(width=800, height=640), out))
