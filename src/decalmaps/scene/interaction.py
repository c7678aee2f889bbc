"""Interaction without a window: the orbit controller and the zoom law of decal radii.

Kept apart from the viewer (and from the GPU) so that every rule a user feels - how a drag
turns the camera, how far a wheel step zooms, how decals grow and shrink with zoom - is plain
arithmetic that tests can check.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.errors import DecalmapsError
from .camera import Camera

__all__ = ["OrbitController", "ZoomLaw"]


@dataclass(frozen=True)
class ZoomLaw:
    """Decal radius as a function of zoom (paper Sec. 5.1, details on demand).

    ``scale = clip((distance / fit_distance) ** exponent, min_scale, max_scale)`` multiplies the
    layer's radius, so the radius is the base radius at the fit view. ``exponent = 1`` keeps the
    decals' size on screen constant (larger on the surface in an overview, smaller close up);
    ``0`` switches the law off; values between blend the two.

    Parameters
    ----------
    exponent : float
        Of the distance ratio.
    min_scale, max_scale : float
        Bounds of the radius factor.
    """

    exponent: float = 1.0
    min_scale: float = 0.1
    max_scale: float = 4.0

    def __post_init__(self):
        if not (np.isfinite(self.exponent) and 0.0 <= self.exponent <= 2.0):
            raise DecalmapsError(f"ZoomLaw.exponent must be in [0, 2], got {self.exponent}")
        if not (0.0 < self.min_scale <= 1.0 <= self.max_scale):
            raise DecalmapsError(
                f"ZoomLaw needs 0 < min_scale <= 1 <= max_scale, got {self.min_scale}, {self.max_scale}"
            )

    def scale(self, distance: float, fit_distance: float) -> float:
        """The decal radius factor at camera ``distance``, relative to the distance that frames the surface."""
        ratio = max(float(distance), 1e-300) / max(float(fit_distance), 1e-300)
        return float(np.clip(ratio**self.exponent, self.min_scale, self.max_scale))


class OrbitController:
    """Orbit (left drag), pan (right or middle drag), zoom (wheel) about a target.

    The camera's azimuth and elevation are the state; elevation stays within +-89 degrees, so
    the view never flips over a pole. Drags are in pixels: a drag across the window height turns
    the camera by 180 degrees, a pan moves the target by what the drag covers at the target's
    depth, and each wheel notch zooms by 10% (``dy = -100``, scrolling up, zooms in).

    Parameters
    ----------
    camera : Camera
        The camera it moves (in place); its state at construction is what :meth:`reset` returns to.
    surface : Surface, optional
        What :meth:`fit` frames; it also bounds the zoom.
    aspect : float
        Width / height of the view.
    """

    def __init__(self, camera: Camera, *, surface=None, aspect: float = 1.25):
        self.home = camera.copy()
        self.camera = camera
        self.surface = surface
        self.aspect = aspect

    @property
    def fit_distance(self) -> float:
        """The camera distance that frames the whole surface (the zoom law's reference)."""
        if self.surface is None:
            return self.home.distance
        return float(Camera.fit_distance(self.surface.radius, self.camera.fov, self.aspect))

    def orbit(self, dx: float, dy: float, height: float) -> None:
        """Rotate about the target by a mouse drag of ``(dx, dy)`` pixels in a view ``height`` pixels high."""
        k = 180.0 / max(height, 1.0)
        self.camera.orbit(-dx * k, dy * k)

    def pan(self, dx: float, dy: float, height: float) -> None:
        """Move the camera and target so the surface follows a drag of ``(dx, dy)`` pixels."""
        cam = self.camera
        world_per_px = 2 * cam.distance * np.tan(np.radians(cam.fov) / 2) / max(height, 1.0)
        view = cam.view_matrix()
        right, up = view[0, :3], view[1, :3]
        shift = (-dx * right + dy * up) * world_per_px
        cam.position = cam.position + shift
        cam.target = cam.target + shift

    def zoom(self, wheel_dy: float) -> None:
        """Move towards or away from the target by a wheel step, within limits set by the surface's size."""
        factor = 1.1 ** (-wheel_dy / 100.0)
        d = self.camera.distance / factor
        lo = (self.surface.radius * 1e-3) if self.surface is not None else 1e-6
        hi = self.fit_distance * 50
        self.camera.zoom(self.camera.distance / float(np.clip(d, lo, hi)))

    def reset(self) -> None:
        """Return to the camera the controller started with."""
        h = self.home
        self.camera.position, self.camera.target, self.camera.up = h.position.copy(), h.target.copy(), h.up.copy()

    def fit(self) -> None:
        """Frame the whole surface from the current viewing direction."""
        if self.surface is None:
            return self.reset()
        az, el = self.camera.angles()
        fitted = Camera.fit(
            self.surface, azimuth=az, elevation=el, fov=self.camera.fov, up=self.camera.up, aspect=self.aspect
        )
        self.camera.position, self.camera.target = fitted.position, fitted.target
