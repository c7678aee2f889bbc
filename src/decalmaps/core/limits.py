"""Limits known before allocating: refuse work that cannot fit, in under a second, with the
limit in the message, instead of a MemoryError (or an out-of-memory from the driver) minutes in.
"""

from __future__ import annotations

import os

from .errors import DecalmapsError

__all__ = ["available_memory", "check_memory", "MAX_CATEGORIES", "MAX_IMAGE_PIXELS", "BYTES_PER_DECAL"]

#: category codes a colour map or tint may use: its lookup table holds one colour per code
MAX_CATEGORIES = 1 << 16
#: decoded pixels of one decal image (it is resampled to the map's size, 128 by default)
MAX_IMAGE_PIXELS = 1 << 24
#: peak host bytes per decal while placing and describing a layer (measured ~320; margin kept)
BYTES_PER_DECAL = 400


def available_memory() -> int:
    """Bytes of memory the machine can give now (MemAvailable on Linux; physical otherwise)."""
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):  # pragma: no cover - no sysconf
        return 1 << 34


def check_memory(nbytes: float, what: str, *, fraction: float = 0.5) -> None:
    """Refuse ``what`` when it needs more than ``fraction`` of the memory available now."""
    budget = available_memory() * fraction
    if nbytes > budget:
        raise DecalmapsError(
            f"{what} needs {nbytes / 2**30:.1f} GiB; this machine has {budget / 2**30:.1f} GiB "
            f"to spare ({fraction:.0%} of what is available)"
        )
