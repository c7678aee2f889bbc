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

import numpy as np

import decalmaps as dm
from decalmaps.decals.glyphs import lightning, rings
from decalmaps.research import earth

surf = earth.globe(subdivisions=7)
quakes, plants, fire = earth.earthquakes(), earth.nuclear_plants(), earth.fires(min_confidence=80)

# magnitude bins 5.5-6, 6-6.5, 6.5-7, >= 7 as the decal map's image index
quake_samples, kept = dm.placement.geographic(surf, quakes["lat"], quakes["lon"])
bins = np.clip(np.floor((quakes["magnitude"][kept] - 5.5) / 0.5), 0, 3)
quake_map = dm.DecalMap(
    [rings(color=c, n=k + 1, width=0.1) for k, c in enumerate(["#fdd835", "#fb8c00", "#e53935", "#6a1b9a"])]
)
quake_set = dm.placement.decal_set(surf, quake_samples, decal_index=bins, order=quakes["magnitude"][kept])

plant_samples, kept_p = dm.placement.geographic(surf, plants["lat"], plants["lon"])
# one image per reactor-count bin (1, 2, 3, 4, 5+): the green's saturation rises with the count
greens = [(0.62 - 0.12 * k, 0.78 - 0.06 * k, 0.62 - 0.14 * k) for k in range(5)]
plant_map = dm.DecalMap([lightning(color="white", edge_color="#0d260d", fill=g) for g in greens])
plant_set = dm.placement.decal_set(surf, plant_samples, decal_index=np.clip(plants["reactors"][kept_p] - 1, 0, 4))

zoom = dm.ZoomLaw(exponent=1.0, min_scale=0.15, max_scale=2.0)
scene = dm.Scene(
    surf,
    layers=[
        dm.ColormapLayer("log_density", cmap="Oranges", clim=(0, 3.5), nan_color="#dfe9f2"),
        dm.PointLayer({"lat": fire["lat"], "lon": fire["lon"]}, size=2.5, color="#d50000", opacity=0.8),
        dm.DecalLayer(quake_map, centers=quake_set, radius=0.013, estimator="cosine", zoom=zoom, opacity=0.9),
        dm.DecalLayer(
            plant_map, centers=plant_set, radius=0.03, estimator="cosine", zoom=zoom, halo=dm.Halo(opacity=0.4)
        ),
    ],
    camera=dm.Camera.fit(surf, azimuth=75, elevation=12, fov=28),
    background="black",
    lighting=dm.Lighting(ambient=0.35, diffuse=0.65, specular=0.06),
)
scene.camera.zoom(1.35)

out = sys.argv[1] if len(sys.argv) > 1 else "out/earth_hazards.png"
img = dm.Renderer(width=1280, height=1024).render(scene)
print(
    "wrote",
    dm.save_png(
        img,
        out,
        metadata={
            "Credits": "GPWv4 (CIESIN/SEDAC, CC BY 4.0); USGS earthquakes; GeoNuclearData (ODbL); NASA FIRMS MODIS"
        },
    ),
)
