"""``python -m decalmaps`` is the command line."""

from decalmaps_launch import console

console()
