"""Earth hazards
=============

Paper Sec. 5.1, Figs. 9-11: the paper's four layers on the globe, from real
data, over the Blue Marble, with the plants' names and a lens.

The NASA Blue Marble draped by latitude / longitude, under population density as a sequential
colour map that fades out where few people live; earthquakes M >= 5.5 as concentric-ring decals
whose image (1-4 rings, yellow to purple) is picked by magnitude; nuclear power plants as
lightning-bolt decals whose saturation shows the number of reactors (5 bins), named by labels
decluttered by reactor count; one week of MODIS fire detections as red dots. A lens over East
Africa shows only the Blue Marble and the fires. Decal radii follow the zoom (details on demand).

Data: earth/gpw_v4_population_count_rev11_2020_1_deg.asc, earth/earthquakes-23k.csv,
earth/nuclear_power_plants.csv, earth/MODIS_C6_1_Global_7d.csv, earth/blue-marble-bmng.jpg
(credits in docs/data.md).
Run: python examples/earth_hazards.py [OUTPUT.png]
"""

import sys

import decalmaps as dm
from decalmaps.research.case_studies import CREDITS, earth_scene

# %%
# The case study's scene (decalmaps.research.case_studies), rendered at 1280 x 1024.

scene = earth_scene(subdivisions=7, drape=True, labels=True, lens=((140, 740), 135))
out = sys.argv[1] if len(sys.argv) > 1 else "out/earth_hazards.png"
img = dm.Renderer(width=1280, height=1024).render(scene)
print("wrote", dm.save_png(img, out, metadata={"Credits": CREDITS["earth"]}))
