"""The reservoir in time
=====================

The Brugge model through its 11 restart steps (1 Jan - 28 Oct 1997): water saturation as the
colour map, oil and water flow as arrows (paper Fig. 1e, in time).

Every step's properties go into one Timeline over the same closed grid skin (fault walls
included), so the arrows sit on the same cell faces at every step and only their direction,
size and opacity follow the flow. Writes
a contact sheet of the 11 steps (and, with a second argument, the movie: .gif, .mp4 or a folder).

Data: reservoir/brugge/BRUGGE_0000.EGRID, reservoir/brugge/BRUGGE_0000.INIT, the restart files
reservoir/brugge/BRUGGE_0000.X0000 ... X0010 (OPM/ResInsight test model, Brugge benchmark by TNO)
and the reservoir extra (pip install 'decalmaps[reservoir]': xtgeo, resfo).
Run: python examples/reservoir_steps.py [SHEET.png [MOVIE.gif]]
"""

import sys

import numpy as np

import decalmaps as dm
from decalmaps.app.movie import write_movie
from decalmaps.core.grid_io import read_grid
from decalmaps.research import reservoir
from decalmaps.research.case_studies import CREDITS, reservoir_scene
from decalmaps.research.datasets import data_path

# %%
# Every step's properties on the same closed skin, in one Timeline.

files = [
    data_path(f"reservoir/brugge/BRUGGE_0000.{ext}") for ext in ["EGRID", "INIT"] + [f"X{k:04d}" for k in range(11)]
]
grid = read_grid(files[0])  # the grid, its INIT and all 11 restart steps, read once
steps = [reservoir.brugge(files[0].parent, step=k, grid=grid) for k in range(11)]
names = ("swat", "oil", "water", "oil_speed", "water_speed")
per_step = {n: np.stack([s[n].values for s in steps]) for n in names}
per_step["oil_log"] = np.log10(1 + per_step["oil_speed"])
per_step["water_log"] = np.log10(1 + per_step["water_speed"])
base = reservoir_scene(step=10, close=True)  # the case study's layers and its view of the crest
timeline = dm.Timeline(base.surface, cell_data=per_step, labels=[f"report step {k}" for k in range(11)])
scene = dm.Scene(
    base.surface,
    timeline=timeline,
    camera=base.camera,
    lighting=base.lighting,
    layers=[dm.ColormapLayer("swat", cmap="Blues", clim=(0.0, 1.0)), *base.layers[2:]],
)

# %%
# One frame per report step, labelled with its date.

renderer = dm.Renderer(width=400, height=320)


def frame(k):
    from PIL import Image, ImageDraw

    im = Image.fromarray(renderer.render(scene.at_step(k))[..., :3])
    ImageDraw.Draw(im).text((8, 8), timeline.labels[k], fill=(0, 0, 0))
    return np.asarray(im)


# %%
# The contact sheet of the 11 steps.

tiles = [frame(k) for k in range(11)] + [np.full((320, 400, 3), 255, np.uint8)]
sheet = np.concatenate([np.concatenate(tiles[i : i + 4], axis=1) for i in range(0, 12, 4)], axis=0)
out = sys.argv[1] if len(sys.argv) > 1 else "out/reservoir_steps.png"
print("wrote", dm.save_png(sheet, out, metadata={"Credits": CREDITS["reservoir"]}))
if len(sys.argv) > 2:
    print("wrote", write_movie((frame(k) for k in range(11)), sys.argv[2], fps=2))
