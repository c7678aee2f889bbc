"""Flow on the Stanford bunny (paper Fig. 1a): brush-stroke decals packed by Poisson-disk
sampling, oriented and deformed by a synthetic tangential vector field, over its speed as a
colour map - an effect close to line integral convolution, drawn in real time.

Data: meshes/stanford-bunny.obj (credit: Stanford Computer Graphics Laboratory; `decalmaps data fetch`).
Run: python examples/bunny_flow.py [OUTPUT.png]
"""

import sys

import numpy as np

import decalmaps as dm
from decalmaps.research.datasets import data_path

bunny = dm.read_mesh(data_path("meshes/stanford-bunny.obj"))
p = (bunny.vertices - bunny.center) / bunny.radius
# a swirl about the vertical axis plus a wave, projected on the tangent planes
field = np.cross([0.0, 1.0, 0.0], p) + 0.6 * np.column_stack([np.sin(6 * p[:, 1]), 0 * p[:, 0], np.cos(5 * p[:, 0])])
field -= np.sum(field * bunny.normals, axis=1, keepdims=True) * bunny.normals
surf = bunny.with_data(point_data={"flow": field, "speed": np.linalg.norm(field, axis=1)})

scene = dm.Scene(
    surf,
    layers=[
        dm.ColormapLayer("speed", cmap="YlOrBr", clim=(0.0, 3.0)),
        dm.DecalLayer(
            dm.DecalMap([dm.glyphs.brush(color="#08306b", seed=k) for k in range(4)]),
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
    camera=dm.Camera.fit(surf, azimuth=80, elevation=15, up=(0, 1, 0), fov=28, margin=1.0),
)

out = sys.argv[1] if len(sys.argv) > 1 else "out/bunny_flow.png"
print(
    "wrote",
    dm.save_png(
        dm.Renderer(width=1280, height=1024).render(scene),
        out,
        metadata={"Credits": "Stanford bunny: Stanford Computer Graphics Laboratory"},
    ),
)
