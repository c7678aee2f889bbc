"""Perspective camera with look-at, orbit and fit-to-surface.

Conventions (docs/conventions.md): right-handed world; the camera looks down its view-space -z
with +y up; matrices act on column vectors (``clip = proj @ view @ world``); clip-space depth
follows WebGPU, 0 at the near plane and 1 at the far plane, and the depth test is ``less``.
Near and far planes are taken from the scene's bounding sphere at render time, so zooming never
clips the surface.
"""

from __future__ import annotations

import numpy as np

from ..core.errors import DecalmapsError

__all__ = ["Camera", "look_at", "perspective"]


def _unit(v):
    v = np.asarray(v, dtype=np.float64)
    n = np.linalg.norm(v)
    if not np.isfinite(n) or n == 0:
        raise DecalmapsError(f"cannot normalise vector {v}")
    return v / n


def look_at(eye, target, up) -> np.ndarray:
    """World -> view matrix (4x4)."""
    eye = np.asarray(eye, dtype=np.float64)
    f = _unit(np.asarray(target, dtype=np.float64) - eye)
    s = np.cross(f, up)
    if np.linalg.norm(s) < 1e-9:  # looking along up: pick any perpendicular
        s = np.cross(f, [1.0, 0.0, 0.0] if abs(f[0]) < 0.9 else [0.0, 1.0, 0.0])
    s = _unit(s)
    u = np.cross(s, f)
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3] = s, u, -f
    m[:3, 3] = -m[:3, :3] @ eye
    return m


def perspective(fov_y_deg: float, aspect: float, near: float, far: float) -> np.ndarray:
    """View -> clip matrix with WebGPU depth range [0, 1]."""
    f = 1.0 / np.tan(np.radians(fov_y_deg) / 2)
    m = np.zeros((4, 4))
    m[0, 0], m[1, 1] = f / aspect, f
    m[2, 2] = far / (near - far)
    m[2, 3] = near * far / (near - far)
    m[3, 2] = -1.0
    return m


class Camera:
    """A perspective camera.

    Parameters
    ----------
    position, target : (3,) array_like
    up : (3,) array_like
    fov : float
        Vertical field of view in degrees.

    Examples
    --------
    >>> from decalmaps.core import shapes
    >>> cam = Camera.fit(shapes.icosphere(subdivisions=1), azimuth=30, elevation=20)
    >>> [round(a) for a in cam.orbit(15, 0).angles()]
    [45, 20]
    """

    def __init__(self, *, position=(0.0, 0.0, 3.0), target=(0.0, 0.0, 0.0), up=(0.0, 0.0, 1.0), fov: float = 30.0):
        self.position = np.asarray(position, dtype=np.float64).copy()
        self.target = np.asarray(target, dtype=np.float64).copy()
        self.up = _unit(up)
        if not 1.0 <= fov <= 170.0:
            raise DecalmapsError(f"fov must be in [1, 170] degrees, got {fov}")
        self.fov = float(fov)
        if not np.isfinite(self.position).all() or not np.isfinite(self.target).all():
            raise DecalmapsError(f"camera position and target must be finite, got {self.position}, {self.target}")
        if not np.linalg.norm(self.position - self.target) > 0:
            raise DecalmapsError(
                f"camera position and target coincide at {self.position.tolist()}: set camera "
                "position / target (--position, --target) apart"
            )

    @classmethod
    def fit(
        cls,
        surface,
        *,
        azimuth: float = 30.0,
        elevation: float = 20.0,
        fov: float = 30.0,
        up=None,
        aspect: float = 1.25,
        margin: float = 1.05,
    ) -> "Camera":
        """A camera that frames the whole surface, looking at its centre from the given angles
        (degrees; azimuth about ``up`` from +x, elevation above the plane normal to ``up``).
        ``up`` defaults to the surface's own (:attr:`Surface.up`: +y for OBJ / PLY / OFF files,
        +z otherwise)."""
        center, radius = surface.center, surface.radius
        if up is None:
            up = surface.up
        cam = cls(position=center + np.array([0, 0, 1.0]) * radius * 3, target=center, up=up, fov=fov)
        cam._place(azimuth, elevation, cls.fit_distance(radius, fov, aspect, margin))
        return cam

    @staticmethod
    def fit_distance(radius, fov, aspect, margin=1.05):
        """The distance at which a sphere of ``radius`` fills the view (``fov`` in degrees, ``aspect`` width / height) with ``margin``."""
        half = np.radians(fov) / 2
        half_x = np.arctan(np.tan(half) * aspect)
        return margin * radius / np.sin(min(half, half_x))

    def _basis(self):
        up = self.up
        ref = np.array([1.0, 0.0, 0.0]) if abs(up[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        e1 = _unit(ref - ref.dot(up) * up)
        e2 = np.cross(up, e1)
        return e1, e2, up

    def _place(self, azimuth, elevation, distance):
        e1, e2, up = self._basis()
        az, el = np.radians(azimuth), np.radians(elevation)
        direction = np.cos(el) * (np.cos(az) * e1 + np.sin(az) * e2) + np.sin(el) * up
        self.position = self.target + distance * direction

    @property
    def distance(self) -> float:
        """Distance from the position to the target."""
        return float(np.linalg.norm(self.position - self.target))

    def angles(self) -> tuple[float, float]:
        """(azimuth, elevation) in degrees of the position about the target."""
        e1, e2, up = self._basis()
        d = (self.position - self.target) / self.distance
        el = np.degrees(np.arcsin(np.clip(d.dot(up), -1, 1)))
        az = np.degrees(np.arctan2(d.dot(e2), d.dot(e1)))
        return float(az), float(el)

    def orbit(self, d_azimuth: float, d_elevation: float) -> "Camera":
        """Rotate about the target; elevation is clamped short of the poles (no flip)."""
        az, el = self.angles()
        self._place(az + d_azimuth, float(np.clip(el + d_elevation, -89.0, 89.0)), self.distance)
        return self

    def zoom(self, factor: float) -> "Camera":
        """Move towards (factor > 1) or away from (factor < 1) the target."""
        if factor <= 0:
            raise DecalmapsError(f"zoom factor must be > 0, got {factor}")
        self.position = self.target + (self.position - self.target) / factor
        return self

    def view_matrix(self) -> np.ndarray:
        """The 4 x 4 world-to-view matrix (right-handed, looking down -z)."""
        return look_at(self.position, self.target, self.up)

    def near_far(self, center, radius) -> tuple[float, float]:
        """Planes that enclose the bounding sphere (center, radius) seen from here."""
        view_z = -(self.view_matrix() @ np.append(center, 1.0))[2]
        far = view_z + radius * 1.01
        near = max(view_z - radius * 1.01, far * 1e-4)
        return float(near), float(far)

    def projection_matrix(self, aspect, near, far) -> np.ndarray:
        """The 4 x 4 perspective projection for ``aspect`` (width / height) and the ``near`` and ``far`` planes."""
        return perspective(self.fov, aspect, near, far)

    def copy(self) -> "Camera":
        """An independent camera with the same position, target, up and field of view."""
        return Camera(position=self.position, target=self.target, up=self.up, fov=self.fov)

    def __repr__(self):
        return f"Camera(position={self.position.round(4).tolist()}, target={self.target.round(4).tolist()}, fov={self.fov})"
