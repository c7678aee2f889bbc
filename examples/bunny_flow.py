"""Flow on the Stanford bunny
==========================

Paper Fig. 1a: brush-stroke decals packed by Poisson-disk
sampling, oriented and deformed by a synthetic tangential vector field, over its speed as a
colour map - an effect close to line integral convolution, drawn in real time.

Data: meshes/stanford-bunny.obj (credit: Stanford Computer Graphics Laboratory; `decalmaps data fetch`).
Run: python examples/bunny_flow.py [OUTPUT.png]
"""

import sys

import decalmaps as dm
from decalmaps.research.case_studies import CREDITS, bunny_flow_scene

# %%
# The case study's scene (decalmaps.research.case_studies), rendered at 1280 x 1024.

scene = bunny_flow_scene()
out = sys.argv[1] if len(sys.argv) > 1 else "out/bunny_flow.png"
img = dm.Renderer(width=1280, height=1024).render(scene)
print("wrote", dm.save_png(img, out, metadata={"Credits": CREDITS["bunny"]}))
