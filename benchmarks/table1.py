"""The paper's Table 1: sub-layer pipeline against the direct method on the Stanford bunny.

Run: python benchmarks/table1.py [--quick] [--out DIR]   (same as `decalmaps bench table1`)
Needs meshes/stanford-bunny.obj under $DECALMAPS_DATA (or network to download it).
"""

import sys

from decalmaps.app.cli import main

if __name__ == "__main__":
    sys.exit(main(["bench", "table1", *sys.argv[1:]]))
