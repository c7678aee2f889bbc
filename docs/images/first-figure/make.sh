#!/bin/sh
# The pictures of docs/first-figure.md: every one with the defaults (view, framing, exaggeration,
# decal size and placement), only the data and the layers given. Run from the repository root
# with DECALMAPS_DATA pointing at the shared data: sh docs/images/first-figure/make.sh
set -e
D=${DECALMAPS_DATA:?set DECALMAPS_DATA}
O=docs/images/first-figure
S="--legend"  # the default 1280 x 1024 image, its legend inside it
decalmaps render "$D/meshes/stanford-bunny.obj" $S --scalars y --cmap viridis -o $O/bunny.png
decalmaps render "$D/meshes/stanford-bunny.obj" $S --scalars y --cmap viridis --decals arrow --n-decals 3000 --orient random -o $O/bunny-decals.png
decalmaps render "$D/meshes/stanford-bunny.obj" $S --point-data height=y --decals disc --n-decals 200000 --tint height --tint-cmap viridis -o $O/bunny-200k.png
decalmaps render "$D/meshes/stanford-bunny.obj" $S --scalars y --cmap viridis --decals arrow --n-decals 20000 --orient random -o $O/bunny-20k.png
decalmaps render "$D/meshes/aneurysm-artery.vtp" $S --scalars z --cmap magma -o $O/aneurysm.png
decalmaps render "$D/meshes/bumpy.off" $S --scalars y --decals rings --n-decals 400 -o $O/bumpy.png
decalmaps render "$D/reservoir/drogon/simgrid_with_region_zone_attr.roff" $S --scalars Zone -o $O/drogon.png
decalmaps render "$D/reservoir/brugge/BRUGGE_0000.EGRID" $S --scalars PORO -o $O/brugge.png
decalmaps render "$D/meshes/stanford-bunny.obj" --width 640 --height 512 --view front -o $O/bunny-front.png
decalmaps render "$D/meshes/stanford-bunny.obj" --width 640 --height 512 --view right -o $O/bunny-right.png
decalmaps render "$D/meshes/stanford-bunny.obj" --width 640 --height 512 --view top -o $O/bunny-top.png
