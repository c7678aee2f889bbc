"""Glyphs on an aneurysm: quad-based 2D glyphs against decals (paper Sec. 4.6, Fig. 8).

The same Poisson-disk placement and the same decal map - five circular glyphs whose
saturation encodes a pressure-like scalar - drawn as flat textured quads in the tangent planes
(the standard approach, after Pelt et al.) and as decals. The quads are cut by the wall where
it curves towards them and float where it curves away, most visibly on the thin vessels; the
decals follow the wall. The scalar is synthetic (the vessel file carries no haemodynamics): a
smooth function of position standing in for pressure. Writes the two views side by side and
prints how much of each glyph is visible.

Data: meshes/aneurysm-artery.vtp (AneuRisk project, via KVSlab/VaMPy; `decalmaps data fetch`).
Run: python examples/aneurysm.py [OUTPUT.png]
"""

import sys

import numpy as np

import decalmaps as dm
from decalmaps.research.datasets import data_path

artery = dm.read_mesh(data_path("meshes/aneurysm-artery.vtp"))
p = (artery.vertices - artery.center) / artery.radius
pressure = 0.6 * p[:, 2] + 0.25 * np.sin(3 * p[:, 0]) + 0.15 * p[:, 1]
surf = artery.with_data(point_data={"pressure": pressure})

levels = [dm.colors.to_rgba(c) for c in ("#f2e6f7", "#d9b3e6", "#b97fd1", "#8e44ad", "#5b2c6f")]
glyphs = dm.DecalMap([dm.glyphs.rings(color="white", n=2, width=0.14, fill=c) for c in levels])
centers = dm.placement.poisson(surf, count=260, seed=4)
common = dict(centers=centers, radius=0.55, image_by="pressure")
base = dm.ColormapLayer("pressure", cmap="Greys", clim=(-3, 3))
cam = dm.Camera.fit(surf, azimuth=200, elevation=10, up=(0, 0, 1), fov=30, aspect=0.8, margin=0.95)


def render(layer):
    r = dm.Renderer(width=640, height=800)
    img = r.render(dm.Scene(surf, layers=[base, layer], camera=cam, background="white"))
    alone = r.render(
        dm.Scene(surf, layers=[layer], camera=cam, lighting=False, surface_color="black", background="black")
    )
    return img, int(np.count_nonzero(alone[..., :3].max(axis=-1) > 40))


quads, quad_px = render(dm.DecalLayer(glyphs, method="quads", **common))
decals, decal_px = render(dm.DecalLayer(glyphs, estimator="isophotic", **common))
print(f"visible glyph pixels: quads {quad_px}, decals {decal_px} ({quad_px / decal_px:.2f} of the decals')")
out = sys.argv[1] if len(sys.argv) > 1 else "out/aneurysm.png"
print(
    "wrote",
    dm.save_png(
        np.concatenate([quads, decals], axis=1),
        out,
        metadata={"Credits": "AneuRisk project (case C0015), via KVSlab/VaMPy"},
    ),
)
