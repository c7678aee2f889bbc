"""Glyphs on an aneurysm
=====================

Quad-based 2D glyphs against decals (paper Sec. 4.6, Fig. 8).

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
from decalmaps.research.case_studies import CREDITS, aneurysm_scene

# %%
# Each method renders the scene with its wall, then its glyphs alone on black, to count
# the glyph pixels that stay visible.


def render(method):
    r = dm.Renderer(width=640, height=800)
    img = r.render(aneurysm_scene(method))
    glyphs_only = aneurysm_scene(method, with_base=False)
    glyphs_only.lighting.enabled = False
    glyphs_only.surface_color = glyphs_only.background = dm.colors.to_rgba("black")
    alone = r.render(glyphs_only)
    return img, int(np.count_nonzero(alone[..., :3].max(axis=-1) > 40))


# %%
# Quads on the left, decals on the right.

quads, quad_px = render("quads")
decals, decal_px = render("direct")
print(f"visible glyph pixels: quads {quad_px}, decals {decal_px} ({quad_px / decal_px:.2f} of the decals')")
out = sys.argv[1] if len(sys.argv) > 1 else "out/aneurysm.png"
print("wrote", dm.save_png(np.concatenate([quads, decals], axis=1), out, metadata={"Credits": CREDITS["aneurysm"]}))
