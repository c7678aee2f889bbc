"""Camera paths for movies: an orbit about the target, and smooth interpolation of keyframes.

Keyframes are interpolated in the quantities a viewer thinks in - the target (Catmull-Rom, so
the path passes through every keyframe with a continuous velocity), the viewing direction
(spherical interpolation between keyframes, eased) and the distance (geometric, so a zoom of 2x
takes as long at any scale) - rather than in raw eye positions, which would cut corners.
"""

from __future__ import annotations

import numpy as np

from ..core.errors import DecalmapsError
from .camera import Camera

__all__ = ["orbit", "keyframes"]


def orbit(camera: Camera, n_frames: int, *, degrees: float = 360.0, elevation: float | None = None) -> list[Camera]:
    """``n_frames`` cameras turning about the target by ``degrees`` in total (the last frame stops
    one step short of a full turn, so the movie loops without a repeated frame).

    Examples
    --------
    >>> cams = orbit(Camera(position=(3, 0, 0)), 4)
    >>> [round(float(c.angles()[0])) for c in cams]
    [0, 90, 180, -90]
    """
    if n_frames < 1:
        raise DecalmapsError(f"an orbit needs at least one frame, got {n_frames}")
    az0, el0 = camera.angles()
    el = el0 if elevation is None else float(elevation)
    out = []
    for k in range(n_frames):
        c = camera.copy()
        c._place(az0 + degrees * k / n_frames, el, camera.distance)
        out.append(c)
    return out


def _slerp(a, b, t):
    dot = float(np.clip(a @ b, -1.0, 1.0))
    omega = np.arccos(dot)
    if omega < 1e-9:
        return a
    return (np.sin((1 - t) * omega) * a + np.sin(t * omega) * b) / np.sin(omega)


def keyframes(cameras, n_frames: int) -> list[Camera]:
    """``n_frames`` cameras passing through the given keyframe cameras (first to last, inclusive)."""
    cams = list(cameras)
    if len(cams) < 2:
        raise DecalmapsError("keyframes need at least two cameras")
    if n_frames < 2:
        raise DecalmapsError(f"a keyframe path needs at least two frames, got {n_frames}")
    targets = np.array([c.target for c in cams])
    dirs = np.array([(c.position - c.target) / c.distance for c in cams])
    logd = np.log([c.distance for c in cams])
    m = len(cams) - 1
    out = []
    for k in range(n_frames):
        s = k * m / (n_frames - 1)
        i = min(int(s), m - 1)
        t = s - i
        p0, p1, p2, p3 = (targets[max(i - 1, 0)], targets[i], targets[i + 1], targets[min(i + 2, m)])
        t2, t3 = t * t, t * t * t
        target = 0.5 * (
            2 * p1 + (p2 - p0) * t + (2 * p0 - 5 * p1 + 4 * p2 - p3) * t2 + (3 * p1 - p0 - 3 * p2 + p3) * t3
        )
        ease = t * t * (3 - 2 * t)  # the view direction eases in and out of every keyframe
        d = _slerp(dirs[i], dirs[i + 1], ease)
        dist = float(np.exp(logd[i] + (logd[i + 1] - logd[i]) * ease))
        up = cams[i].up if ease < 0.5 else cams[i + 1].up
        fov = cams[i].fov + (cams[i + 1].fov - cams[i].fov) * ease
        out.append(Camera(position=target + dist * d, target=target, up=up, fov=fov))
    return out
