"""Earth hazards (paper Sec. 5.1, Figs. 9-11): four layers on the globe, from real data.

Population density as a light sequential colour map (sea in NaN colour); earthquakes M >= 5.5 as
concentric-ring decals whose image (1-4 rings, yellow to purple) is picked by magnitude; nuclear
power plants as lightning-bolt decals whose saturation shows the number of reactors (5 bins);
one week of MODIS fire detections as red dots. Decal radii follow the zoom (details on demand).

Data: earth/gpw_v4_population_count_rev11_2020_1_deg.asc, earth/earthquakes-23k.csv,
earth/nuclear_power_plants.csv, earth/MODIS_C6_1_Global_7d.csv (credits in docs/data.md).
Run: python examples/earth_hazards.py [OUTPUT.png]
"""

import sys

import decalmaps as dm
from decalmaps.research.case_studies import CREDITS, earth_scene

scene = earth_scene(subdivisions=7)
out = sys.argv[1] if len(sys.argv) > 1 else "out/earth_hazards.png"
img = dm.Renderer(width=1280, height=1024).render(scene)
print("wrote", dm.save_png(img, out, metadata={"Credits": CREDITS["earth"]}))
