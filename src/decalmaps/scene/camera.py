"""Perspective camera with look-at, orbit and fit-to-surface.

Conventions (docs/conventions.md): right-handed world; the camera looks down its view-space -z
with +y up; matrices act on column vectors (``clip = proj @ view @ world``); clip-space depth
follows WebGPU, 0 at the near plane and 1 at the far plane, and the depth test is ``less``.
Near and far planes are taken from the scene's bounding sphere at render time, so zooming never
clips the surface.

Views (docs/first-figure.md). A surface has an up axis (:attr:`Surface.up`) and a *front*: the
side a viewer faces. A y-up model faces +z (the convention of modelling and scanning tools), a
z-up surface (geodata, reservoir grids) is seen from the south (-y, looking north). Angles are
measured about up from +x (counter-clockwise seen from above), so the front is azimuth -90 for
both. Named views are angle pairs from the front: ``front``, ``back``, ``left``, ``right``,
``top``, ``bottom`` and ``iso`` (the default: 30 degrees to the model's right, 20 above).

Fitting frames the *projected silhouette*: with the view direction fixed, the camera is moved
sideways and along its axis until the projected bounding box of the surface's vertices (a
subsample of big meshes, plus the extreme vertices along the screen axes) is centred and spans
``1 - 2 margin`` of the frame's limiting side. Perspective makes that non-linear: the sideways
shift that centres the box at a given distance is a root of a monotone piecewise-linear
function (Newton on it ends on the right piece in a few steps), and the distance follows a
fixed point of ``extent ~ width / depth``.
"""

from __future__ import annotations

import numpy as np

from ..core import options
from ..core.errors import DecalmapsError

__all__ = ["Camera", "VIEWS", "auto_z_scale", "look_at", "perspective"]

#: named views: (azimuth, elevation) in degrees from the front, azimuth positive towards the
#: model's right (the viewer's right when facing the front)
VIEWS = {
    "front": (0.0, 0.0),
    "back": (180.0, 0.0),
    "right": (90.0, 0.0),
    "left": (-90.0, 0.0),
    "top": (0.0, 90.0),
    "bottom": (0.0, -90.0),
    "iso": (30.0, 20.0),
}
#: the azimuth of the front in the angle frame of :meth:`Camera.angles` (about up, from +x)
FRONT_AZIMUTH = -90.0
#: a pole is approached this close, so the screen's up stays defined (top / bottom views)
_POLE = 89.99
#: vertices used to fit a view (a strided subsample of bigger meshes)
_FIT_SAMPLE = 50_000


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
        view: str | None = None,
        azimuth: float | None = None,
        elevation: float | None = None,
        fov: float = 30.0,
        up=None,
        aspect: float = 1.25,
        margin: float = 0.05,
        sphere: float | None = None,
    ) -> "Camera":
        """A camera that frames the whole surface from a named view or given angles.

        ``view`` is one of :data:`VIEWS` (``iso`` when neither a view nor angles are given);
        with a view, ``azimuth`` and ``elevation`` (degrees) are offsets from it (azimuth towards
        the model's right, elevation upwards); without one they are absolute angles (azimuth
        about ``up`` from +x, the front at -90; elevation above the plane normal to ``up``), the
        one not given taken from ``iso``. ``up`` defaults to the surface's own
        (:attr:`Surface.up`: +y for OBJ / PLY / OFF files, +z otherwise). The projected
        bounding box of the vertices is centred and spans ``1 - 2 margin`` of the frame's
        limiting side (``margin`` is a fraction of each side, in [0, 0.45]); ``sphere=k``
        instead fits the bounding sphere, ``k`` radii from the edge (the older fit, for
        cameras that must not depend on the silhouette)."""
        if not (np.isfinite(margin) and 0 <= margin <= 0.45):
            raise DecalmapsError(f"margin must be a fraction of each side in [0, 0.45], got {margin}")
        if not (np.isfinite(aspect) and aspect > 0):
            raise DecalmapsError(f"aspect must be > 0, got {aspect}")
        az, el = view_angles(view, azimuth, elevation)
        center, radius = np.asarray(surface.center, np.float64), float(surface.radius)
        if up is None:
            up = surface.up
        cam = cls(position=center + np.array([0, 0, 1.0]) * max(radius, 1e-9) * 3, target=center, up=up, fov=fov)
        cam._place(az, el, cls.fit_distance(radius, fov, aspect, 1.05 if sphere is None else sphere))
        if sphere is None:
            pts = _fit_points(surface, cam)
            if pts is not None:
                cam._frame(pts, aspect, margin)
                v = np.asarray(surface.vertices, dtype=np.float64)
                for _ in range(4):  # a subsample may miss what perspective makes extreme: add it, refit
                    if len(pts) >= len(v):
                        break
                    h = np.c_[v, np.ones(len(v))] @ (cam.projection_matrix(aspect, 1.0, 2.0) @ cam.view_matrix()).T
                    ndc = h[:, :2] / h[:, 3:]
                    ext = np.concatenate([ndc.argmin(axis=0), ndc.argmax(axis=0)])
                    if np.abs(ndc).max() <= (1.0 - 2.0 * margin) * (1 + 1e-9):
                        break
                    pts = np.concatenate([pts, v[ext]])
                    cam._frame(pts, aspect, margin)
        cam._fitted = (surface, dict(az=az, el=el, fov=fov, up=cam.up, margin=margin, sphere=sphere), aspect)
        cam._fitted_at = (cam.position.copy(), cam.target.copy())
        return cam

    def for_aspect(self, aspect: float) -> "Camera":
        """This camera, or when it is an unmoved :meth:`fit` for another aspect ratio, the same fit
        for ``aspect`` (so a scene's default camera frames its surface at any image size)."""
        fitted = getattr(self, "_fitted", None)
        if fitted is None or abs(fitted[2] - aspect) < 1e-9:
            return self
        pos, tgt = self._fitted_at
        kw = fitted[1]
        moved = not (np.array_equal(pos, self.position) and np.array_equal(tgt, self.target))
        if moved or self.fov != kw["fov"] or not np.array_equal(self.up, kw["up"]):
            return self
        cache = self.__dict__.setdefault("_refits", {})
        if aspect not in cache:
            cache[aspect] = Camera.fit(
                fitted[0],
                azimuth=kw["az"],
                elevation=kw["el"],
                fov=kw["fov"],
                up=kw["up"],
                aspect=aspect,
                margin=kw["margin"],
                sphere=kw["sphere"],
            )
        return cache[aspect]

    def _frame(self, pts: np.ndarray, aspect: float, margin: float) -> None:
        """Move the camera (direction kept) so the projected box of ``pts`` is centred and spans
        ``1 - 2 margin`` of the limiting side."""
        view = self.view_matrix()
        s, u, f = view[0, :3], view[1, :3], -view[2, :3]
        rel = pts - self.target
        xs, ys, zs = rel @ s, rel @ u, rel @ f  # zs: depth behind the target
        span = float(max(np.ptp(xs), np.ptp(ys), np.ptp(zs)))
        if not span > 0:
            return
        ty = np.tan(np.radians(self.fov) / 2)
        tx, k = ty * aspect, 1.0 - 2.0 * margin
        dist = self.distance
        floor = -float(zs.min()) + 1e-6 * span  # every point stays in front of the camera
        cx = cy = 0.0
        for _ in range(60):
            dist = max(dist, floor)
            z = zs + dist
            cx, cy = _centring_shift(xs, z), _centring_shift(ys, z)
            X, Y = (xs - cx) / (z * tx), (ys - cy) / (z * ty)
            hx, hy = 0.5 * np.ptp(X), 0.5 * np.ptp(Y)
            h = max(hx, hy)
            if not h > 0:  # everything on the optical axis (a segment seen end-on): keep the sphere fit
                return
            if abs(h / k - 1.0) < 1e-7:
                break
            E = X if hx >= hy else Y
            zbar = 0.5 * (zs[int(E.argmax())] + zs[int(E.argmin())])
            # extent ~ width / (dist + zbar) for the extreme points: the distance giving k
            dist = max((dist + zbar) * h / k - zbar, floor)
        shift = cx * s + cy * u
        self.target = self.target + shift
        self.position = self.target - dist * f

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
        from ..core.limits import MAX_CAMERA_DISTANCE

        view_z = -(self.view_matrix() @ np.append(center, 1.0))[2]
        distance = float(np.linalg.norm(self.position - np.asarray(center, np.float64)))
        # farther than this the scene is under a pixel and near and far round to one number
        if not distance <= MAX_CAMERA_DISTANCE * max(float(radius), np.finfo(np.float64).tiny):
            raise DecalmapsError(
                f"the camera at {self.position.tolist()} is {distance:.3g} from the scene's centre, more than "
                f"{MAX_CAMERA_DISTANCE:g} times the scene's radius ({radius:.3g}): the scene would be under a "
                "pixel; move the camera closer (--position, camera.position)"
            )
        far = view_z + radius * 1.01
        near = max(view_z - radius * 1.01, far * 1e-4)
        if not far > near > 0:  # the scene is wholly behind the camera: any valid planes draw nothing
            near, far = max(radius, 1e-30) * 1e-4, max(radius, 1e-30) * 2.02
        return float(near), float(far)

    def projection_matrix(self, aspect, near, far) -> np.ndarray:
        """The 4 x 4 perspective projection for ``aspect`` (width / height) and the ``near`` and ``far`` planes."""
        return perspective(self.fov, aspect, near, far)

    def copy(self) -> "Camera":
        """An independent camera with the same position, target, up and field of view."""
        return Camera(position=self.position, target=self.target, up=self.up, fov=self.fov)

    def __repr__(self):
        return f"Camera(position={self.position.round(4).tolist()}, target={self.target.round(4).tolist()}, fov={self.fov})"


def view_angles(view, azimuth=None, elevation=None) -> tuple[float, float]:
    """(azimuth, elevation) in the frame of :meth:`Camera.angles` for a named view and offsets,
    or for absolute angles (see :meth:`Camera.fit`); elevation stops short of the poles."""
    # the declared ranges (core/options.py), as the spec and the command line check them
    azimuth = None if azimuth is None else options.check("camera", "azimuth", azimuth)
    elevation = None if elevation is None else options.check("camera", "elevation", elevation)
    if view is None and azimuth is None and elevation is None:
        view = "iso"
    if view is not None:
        if view not in VIEWS:
            raise DecalmapsError(f"view must be one of {', '.join(VIEWS)}, got {view!r}")
        a, e = VIEWS[view]
        az, el = FRONT_AZIMUTH + a + (azimuth or 0.0), e + (elevation or 0.0)
    else:
        a, e = VIEWS["iso"]
        az = FRONT_AZIMUTH + a if azimuth is None else float(azimuth)
        el = e if elevation is None else float(elevation)
    if not (np.isfinite(az) and np.isfinite(el)):
        raise DecalmapsError(f"camera angles must be finite, got azimuth {az}, elevation {el}")
    return float(az), float(np.clip(el, -_POLE, _POLE))


def _centring_shift(xs: np.ndarray, z: np.ndarray) -> float:
    """The sideways camera shift ``c`` with ``max((xs - c) / z) = -min((xs - c) / z)``.

    ``g(c) = max + min`` decreases monotonically and is piecewise linear, positive at
    ``min(xs)`` and negative at ``max(xs)``: Newton steps, kept inside that bracket (bisection
    when a step leaves it), land on the root's piece and stop there."""
    lo, hi = float(xs.min()), float(xs.max())
    if hi - lo <= 0:
        return lo
    c = 0.5 * (lo + hi)
    tol = 1e-12 * (hi - lo) / float(z.max())
    for _ in range(100):
        q = (xs - c) / z
        i, j = int(q.argmax()), int(q.argmin())
        g = q[i] + q[j]
        if abs(g) <= tol:
            break
        if g > 0:
            lo = c
        else:
            hi = c
        step = c + g / (1.0 / z[i] + 1.0 / z[j])
        c = step if lo < step < hi else 0.5 * (lo + hi)
    return float(c)


def _fit_points(surface, cam: "Camera"):
    """The vertices a fit frames: all of a small mesh; a strided subsample of a big one plus its
    extreme vertices along the screen axes and diagonals (which hold the projected box)."""
    v = getattr(surface, "vertices", None)
    if v is None:
        return None
    v = np.asarray(v, dtype=np.float64)
    if len(v) <= _FIT_SAMPLE:
        return v
    view = cam.view_matrix()
    s, u = view[0, :3], view[1, :3]
    proj = v @ np.stack([s, u, s + u, s - u], axis=1)
    extremes = np.concatenate([proj.argmin(axis=0), proj.argmax(axis=0)])
    stride = int(np.ceil(len(v) / _FIT_SAMPLE))
    return v[np.concatenate([np.arange(0, len(v), stride), extremes])]


def auto_z_scale(bounds, up, *, flat: float = 1.0 / 20, target: float = 1.0 / 8) -> float:
    """The default vertical exaggeration of a surface with box ``bounds`` (lo, hi) and ``up``.

    1 unless ``up`` is a coordinate axis and the thickness along it is positive and below
    ``flat`` times the horizontal extent (the larger side across ``up``): flat data such as a
    reservoir grid or a terrain. Then the factor that brings the thickness to about ``target``
    of the horizontal extent, rounded (in ratio) to the nearest of 2, 5, 10, 20, 50, ... (a
    number a caption can state), so the thickness ends between about 1/13 and 1/5 of it.

    Examples
    --------
    >>> auto_z_scale(([0, 0, -2000], [10000, 8000, -1850]), (0, 0, 1))
    10.0
    >>> auto_z_scale(([0, 0, 0], [1, 1, 1]), (0, 0, 1))
    1.0
    """
    lo, hi = (np.asarray(b, dtype=np.float64) for b in bounds)
    up = np.abs(np.asarray(up, dtype=np.float64))
    axis = int(up.argmax())
    if not up[axis] > 0.999 * np.linalg.norm(up):
        return 1.0
    size = hi - lo
    thick = float(size[axis])
    horizontal = float(np.delete(size, axis).max())
    if not (thick > 0 and horizontal > 0 and thick < flat * horizontal):
        return 1.0
    want = target * horizontal / thick
    nice = np.array([m * 10.0**e for e in range(0, 7) for m in (1.0, 2.0, 5.0)])[1:]
    return float(nice[np.abs(np.log(nice / want)).argmin()])
