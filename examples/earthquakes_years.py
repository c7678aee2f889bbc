"""Earthquakes year by year
========================

The earthquakes of 1965-2016 year by year on the globe (paper Sec. 5.1 data, in time).

Every M >= 5.5 earthquake is a ring decal (rings by magnitude bin) shown from its date for three
years, fading out; the decals never move or change size, only their opacity follows the clock,
so the movie does not pop. Writes a contact sheet of every fourth year (and, with a second
argument, the whole movie: .gif, .mp4 or a folder of PNG frames).

Data: earth/gpw_v4_population_count_rev11_2020_1_deg.asc, earth/earthquakes-23k.csv,
earth/nuclear_power_plants.csv (credits in docs/data.md).
Run: python examples/earthquakes_years.py [SHEET.png [MOVIE.gif]]
"""

import sys

import numpy as np

import decalmaps as dm
from decalmaps.app.movie import write_movie
from decalmaps.research import earth
from decalmaps.research.case_studies import CREDITS, earth_maps, look_at_latlon

# %%
# The globe, the earthquakes placed by latitude and longitude, and one decal layer whose
# opacity follows the clock (``times``, ``window``).

surf = earth.globe(subdivisions=6)
quakes = earth.earthquakes()
quake_map, _ = earth_maps()
samples, kept = dm.placement.geographic(surf, quakes["lat"], quakes["lon"])
bins = np.clip(np.floor((quakes["magnitude"][kept] - 5.5) / 0.5), 0, 3)
quake_set = dm.placement.decal_set(surf, samples, decal_index=bins, order=quakes["magnitude"][kept])
layer = dm.DecalLayer(
    quake_map, centers=quake_set, radius=0.025, estimator="cosine", times=quakes["year"][kept], window=3.0
)
scene = dm.Scene(
    surf,
    layers=[dm.ColormapLayer("log_density", cmap="Oranges", clim=(0, 3.5), nan_color="#dfe9f2"), layer],
    camera=look_at_latlon(5.0, 160.0, 2.6),
    background="black",
    lighting=dm.Lighting(ambient=0.4, diffuse=0.6, specular=0.04),
)

# %%
# One small frame per year, with the year written in its corner.

renderer = dm.Renderer(width=320, height=256)


def frame(year):
    scene.set_time(year)
    img = renderer.render(scene)
    from PIL import Image, ImageDraw

    im = Image.fromarray(img[..., :3])
    ImageDraw.Draw(im).text((8, 8), f"{int(year)}", fill=(255, 255, 255))
    return np.asarray(im)


# %%
# The contact sheet: every fourth year.

sheet_years = np.arange(1969, 2017, 4)  # 12 years: three rows of four
tiles = [frame(y + 0.99) for y in sheet_years]
rows = [np.concatenate(tiles[i : i + 4], axis=1) for i in range(0, len(tiles), 4)]
sheet = np.concatenate(rows, axis=0)
out = sys.argv[1] if len(sys.argv) > 1 else "out/earthquakes_years.png"
print("wrote", dm.save_png(sheet, out, metadata={"Credits": CREDITS["earth"]}))
if len(sys.argv) > 2:
    print("wrote", write_movie((frame(y) for y in np.arange(1965.0, 2017.0, 0.25)), sys.argv[2], fps=12))
