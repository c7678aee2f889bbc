"""Placement strategies on the Stanford bunny: uniform 10^6, Poisson 2x10^5, importance 10^5.

Run: python benchmarks/placement.py [--out DIR]   (same as `decalmaps bench placement`)
"""

import sys

from decalmaps.app.cli import main

if __name__ == "__main__":
    sys.exit(main(["bench", "placement", *sys.argv[1:]]))
