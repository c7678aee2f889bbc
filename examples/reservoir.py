"""A petroleum reservoir
=====================

Six attributes on the Brugge field (paper Sec. 5.2, Figs. 1e and 12-14).

Rock type as a pastel categorical colour map; porosity as the proximity of normal-mapped
"grains" (importance-driven Poisson sampling: low porosity = densely packed grains); oil and
water flow as red and blue arrows at the triangle centres of each cell face (oil on the first
triangle of a quad, water on the second, so the layers do not pile up), oriented by the phase
velocity, sized and faded by its magnitude, with a soft halo. Velocities are derived from the
pressure gradient, permeability and Corey relative permeabilities (see decalmaps.research.reservoir).
Depth is exaggerated 5x. The surface is the grid's closed skin: where a fault offsets the
layers, its walls close what used to be a see-through crack. Most of the model is aquifer
(water saturation 1), so oil moves only under the crest of the dome. The wells of the restart
step are tubes through their connection cells (producers dark grey, water injectors blue), their
names on the skin beside each tube's foot.

Data: reservoir/brugge/BRUGGE_0000.EGRID, reservoir/brugge/BRUGGE_0000.INIT,
reservoir/brugge/BRUGGE_0000.X0000 ... X0010 (OPM/ResInsight test model, Brugge benchmark by TNO)
and the reservoir extra (pip install 'decalmaps[reservoir]': xtgeo, resfo).
Run: python examples/reservoir.py [OUTPUT.png]
"""

import sys

import decalmaps as dm
from decalmaps.research.case_studies import CREDITS, reservoir_scene

# %%
# The case study's scene (decalmaps.research.case_studies) at report step 10, rendered at 1280 x 1024.

scene = reservoir_scene(step=10, close=True, wells=True)  # the crest of the dome, where the oil moves
out = sys.argv[1] if len(sys.argv) > 1 else "out/reservoir.png"
img = dm.Renderer(width=1280, height=1024).render(scene)
print("wrote", dm.save_png(img, out, metadata={"Credits": CREDITS["reservoir"]}))
