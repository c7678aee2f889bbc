"""The scale benchmark: triangles x decals x resolution, ours beside PyVista in the same run.

Run: python benchmarks/scale.py [--quick] [--frames N] [--out DIR]   (same as `decalmaps bench scale`)
Needs meshes/stanford-bunny.obj under $DECALMAPS_DATA; the peer needs `pip install decalmaps[bench]`.
The subdivided meshes are written once under out/bench-meshes (large; never committed).
"""

import sys

from decalmaps.app.cli import main

if __name__ == "__main__":
    sys.exit(main(["bench", "scale", *sys.argv[1:]]))
