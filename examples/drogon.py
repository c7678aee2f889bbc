"""A reservoir engineer's view of Drogon (Equinor's synthetic field): zones, wells, a horizon.

The simulation grid's closed skin coloured by zone (Valysar, Therys, Volon, named from the ROFF
file's codes), with the south-east block cut away; inside the cut the top of the Therys zone
(an Irap horizon, grey by depth); four wells from RMS well files as tubes coloured by their
permeability log (KLOGH, log scale, mD) along measured depth, the hole above the logged interval
grey, each named on the top of the grid; the F5 fault face in red; the field outline draped on
the top reservoir horizon. Depth exaggerated 5x; the camera is set explicitly (from the
north-east, into the cut); the legend names the zones and keys the permeability (plasma, 0.1 to
3000 mD) and the horizon's depth; a north arrow and a scale bar in the lower left.

Data: reservoir/drogon/simgrid_with_region_zone_attr.roff, reservoir/drogon/01_topvolantis.gri,
reservoir/drogon/02_toptherys.gri, reservoir/drogon/55_33-1.rmswell,
reservoir/drogon/55_33-A-1.rmswell, reservoir/drogon/55_33-A-2.rmswell,
reservoir/drogon/55_33-A-3.rmswell, reservoir/drogon/F5.ts, reservoir/drogon/drogon_boundary.pol
(Equinor's Drogon via the xtgeo test data) and the reservoir extra (pip install
'decalmaps[reservoir]').
Run: python examples/drogon.py [OUTPUT.png]   (docs/images/drogon.png is made with it)
"""

import sys

import decalmaps as dm
from decalmaps.research.drogon import CREDIT, drogon_scene

scene = drogon_scene()
out = sys.argv[1] if len(sys.argv) > 1 else "out/drogon.png"
# the legend in the corner over the least surface; the furniture (north, scale) is automatic
# for data with East and North axes
print("wrote", dm.save_figure(scene, out, width=1280, height=960, legend=True, metadata={"Credits": CREDIT}))
