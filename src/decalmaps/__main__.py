"""``python -m decalmaps`` is the command line."""

import sys

from decalmaps_launch import run

sys.exit(run())
