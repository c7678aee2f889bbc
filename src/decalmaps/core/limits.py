"""Limits known before allocating: refuse work that cannot fit, in under a second, with the
limit in the message, instead of a MemoryError (or an out-of-memory from the driver) minutes in.
"""

from __future__ import annotations

import os

from .errors import DecalmapsError

__all__ = [
    "available_memory",
    "check_memory",
    "check_workers",
    "cpu_count",
    "MAX_CATEGORIES",
    "MAX_IMAGE_PIXELS",
    "BYTES_PER_DECAL",
    "MAX_LENGTH",
    "MAX_PIXELS",
    "MAX_DECALS",
    "MAX_TUBE_SIDES",
    "MAX_FRAMES",
    "MAX_CAMERA_DISTANCE",
]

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


def _limit(name: str, default):
    """A limit, raised (or lowered) by the environment variable ``DECALMAPS_<name>``."""
    text = os.environ.get(f"DECALMAPS_{name}")
    if text is None:
        return default
    try:
        number = float(text)
    except ValueError:
        raise DecalmapsError(f"DECALMAPS_{name} must be a number, got {text!r}") from None
    if not (number > 0 and number != float("inf")):
        raise DecalmapsError(f"DECALMAPS_{name} must be a finite number > 0, got {text!r}")
    return type(default)(number)


# Ranges of the options (core/options.py reads these when it checks, so a program may raise one
# by assigning it, and a user by the environment variable of the same name: docs/limits.md).
#: world lengths and coordinates (radii, sizes, camera position): beyond this a scene is in the
#: wrong units; the GPU draws in a unit frame, so any finite value would render as nothing
MAX_LENGTH = _limit("MAX_LENGTH", 1e15)
#: screen sizes in pixels (lens radius and centre, point size): four times the largest texture
MAX_PIXELS = _limit("MAX_PIXELS", 65536.0)
#: decals in one layer: indices are 32-bit on the GPU (the memory check usually refuses sooner)
MAX_DECALS = _limit("MAX_DECALS", 2**31 - 1)
#: sides of a tube's cross-section (a smooth circle needs 64 at most)
MAX_TUBE_SIDES = _limit("MAX_TUBE_SIDES", 1024)
#: peak host bytes per vertex of a tube (positions, normals, data, faces, the surface's copies)
BYTES_PER_TUBE_VERTEX = 400
#: frames of one animation
MAX_FRAMES = _limit("MAX_FRAMES", 1_000_000)
#: local Dask worker processes per CPU core (each holds a GPU device and a scene)
WORKERS_PER_CORE = _limit("WORKERS_PER_CORE", 2)
#: host memory one local render worker needs besides its frames (interpreter, Dask, the device)
BYTES_PER_WORKER = _limit("BYTES_PER_WORKER", 400 * 2**20)
#: the farthest a camera may be from the scene, in scene radii: farther, the scene is under a
#: pixel and the depth range between near and far planes vanishes in float precision
MAX_CAMERA_DISTANCE = _limit("MAX_CAMERA_DISTANCE", 1e6)


def cpu_count() -> int:
    """CPU cores this process may use (its affinity mask where the OS has one)."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # pragma: no cover - macOS, Windows
        return os.cpu_count() or 1


def check_workers(workers: int, frame_bytes: int = 0) -> None:
    """Refuse more local worker processes than the machine's cores and memory can run."""
    cores = cpu_count()
    most = max(1, int(cores * WORKERS_PER_CORE))
    if workers > most:
        raise DecalmapsError(
            f"--workers {workers}: this machine has {cores} CPU core{'s' * (cores != 1)}, so at most {most} "
            f"local workers ({WORKERS_PER_CORE:g} per core; DECALMAPS_WORKERS_PER_CORE raises it); for more "
            "use a cluster (--scheduler)"
        )
    check_memory(workers * (BYTES_PER_WORKER + frame_bytes), f"--workers {workers}")
