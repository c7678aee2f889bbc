"""Helpers for GPU tests: cameras aimed at a decal, poisoned scenes, colour decoding."""

import numpy as np

import decalmaps as dm

POISON_SURFACE = (1.0, 0.0, 1.0, 1.0)  # magenta: a surface pixel no layer touched
POISON_BACKGROUND = (0.0, 1.0, 1.0, 1.0)  # cyan: no surface


def aim(center, normal, *, distance, tilt_deg=20.0, up=(0.0, 0.0, 1.0), fov=30.0, turn=0.0):
    """A camera looking at ``center`` from ``distance`` along ``normal`` tilted by ``tilt_deg``."""
    n = np.asarray(normal, float) / np.linalg.norm(normal)
    a = np.cross(n, [0.3, 0.5, 0.8])
    a /= np.linalg.norm(a)
    b = np.cross(n, a)
    t, s = np.radians(tilt_deg), np.radians(turn)
    d = np.cos(t) * n + np.sin(t) * (np.cos(s) * a + np.sin(s) * b)
    up = np.asarray(up, float)
    if abs(np.dot(up, d)) > 0.95:
        up = a
    return dm.Camera(position=np.asarray(center) + distance * d, target=center, up=up, fov=fov)


def poisoned_scene(surface, layers, camera):
    return dm.Scene(
        surface,
        layers=layers,
        camera=camera,
        lighting=False,
        surface_color=POISON_SURFACE,
        background=POISON_BACKGROUND,
    )


def as_u8(rgba):
    return np.round(np.asarray(rgba)[..., :3] * 255).astype(int)


def one_point(surface, rng, *, within=0.3):
    """One area-uniform sample whose centre lies within ``within`` of the surface centre's x, y."""
    s = dm.placement.uniform(surface, 4000, seed=int(rng.integers(1 << 31)))
    ok = np.flatnonzero(np.linalg.norm(s.points[:, :2] - surface.center[:2], axis=1) < within)
    if surface.center[2] == 0 and np.ptp(surface.vertices[:, 2]) > 1.5:  # a sphere: keep the front cap
        ok = np.flatnonzero(s.points[:, 2] > 0.3)
    i = ok[int(rng.integers(len(ok)))]
    return dm.Samples(s.points[i : i + 1], s.faces[i : i + 1], s.bary[i : i + 1])


def image_array(path):
    """A PNG's pixels, with the file closed (warnings are errors: no unclosed files)."""
    from PIL import Image

    with Image.open(path) as im:
        return np.asarray(im).copy()


def image_size(path):
    from PIL import Image

    with Image.open(path) as im:
        return im.size


def peak_python_mb(fn):
    """The peak of the memory Python and numpy allocate while ``fn`` runs (MB): how a test says
    that a size is refused before any work, without timing it."""
    import tracemalloc

    tracemalloc.start()
    try:
        fn()
    finally:
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
    return peak / 1e6
