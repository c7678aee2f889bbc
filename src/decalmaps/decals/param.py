"""The decal parametrization of the paper (Sec. 3) in numpy: the reference the GPU is tested against.

Everything is vectorised over points: ``p`` and ``n_p`` are (..., 3) arrays of surface points
and unit normals, ``c``, ``n_c``, ``u_c`` the decal centre, unit normal and unit tangent (broadcast
against ``p``). The WGSL twin of this module is ``render/wgsl/param.wgsl``; the two must agree
formula for formula, and the tests check that they do pixel by pixel.

Conventions (see docs/conventions.md):

* ``v_c = n_c x u_c``; the angle ``theta0 = atan2(d.v_c, d.u_c)`` with ``d = p - c``.
* Deformation by a vector field V uses ``theta = theta0 - thetaV`` (the paper prints
  ``thetaV - theta0``, which mirrors the decal when V is uniform).
* ``uv = 0.5 + 0.5 * r * (cos theta, sin theta) / R``: u grows along ``u_c``, v along ``v_c``.
"""

from __future__ import annotations

import numpy as np

from ..core.errors import DecalmapsError

__all__ = [
    "ESTIMATORS",
    "COSINE_SERIES_THRESHOLD",
    "PARABOLIC_SERIES_THRESHOLD",
    "CIRCULAR_SERIES_THRESHOLD",
    "sphere_mask",
    "radial_coordinate",
    "angle",
    "deformation_angle",
    "decal_uv",
    "tangent_frame",
    "default_tangent",
    "orient_by_field",
    "paraboloid_exact_r",
]

ESTIMATORS = ("euclidean", "cosine", "isophotic", "parabolic", "circular")

#: Below this |q_c - q_p| the cosine estimator uses its Taylor series about the midpoint
#: instead of the difference quotient, which cancels catastrophically in float32.
COSINE_SERIES_THRESHOLD = 1e-2

#: Below this s = |h| / L the circular estimator uses the series of asin(s) / s (error < 2e-12).
CIRCULAR_SERIES_THRESHOLD = 0.05

#: Below this s = 2|h| / a the parabolic estimator uses the series of asinh(s) / s (error < 2e-12),
#: since float32 asinh loses digits there.
PARABOLIC_SERIES_THRESHOLD = 0.05


def _dot(a, b):
    return np.sum(np.asarray(a) * np.asarray(b), axis=-1)


def check_estimator(name: str) -> str:
    if name not in ESTIMATORS:
        raise DecalmapsError(f"estimator must be one of {ESTIMATORS}, got {name!r}")
    return name


def sphere_mask(p, c, radius, *, n_p=None, n_c=None, max_angle=None) -> np.ndarray:
    """True where ``|p - c| <= radius`` (and, with ``max_angle`` in degrees, ``n_p.n_c >= cos``)."""
    inside = np.linalg.norm(np.asarray(p) - np.asarray(c), axis=-1) <= radius
    if max_angle is not None:
        inside &= _dot(n_p, n_c) >= np.cos(np.radians(max_angle))
    return inside


def _asin_quotient(qc, qp):
    """(asin qc - asin qp) / (qc - qp), continuous through qc = qp."""
    qc = np.clip(qc, -1.0, 1.0)
    qp = np.clip(qp, -1.0, 1.0)
    delta = qc - qp
    m = 0.5 * (qc + qp)
    one_m2 = np.maximum(1.0 - m * m, 1e-12)
    # Taylor about the midpoint: f'(m) + f'''(m) delta^2 / 24, f = asin.
    series = 1.0 / np.sqrt(one_m2) + (1.0 + 2.0 * m * m) / one_m2**2.5 * delta * delta / 24.0
    small = np.abs(delta) < COSINE_SERIES_THRESHOLD
    safe = np.where(small, 1.0, delta)
    quotient = (np.arcsin(qc) - np.arcsin(qp)) / safe
    return np.where(small, series, quotient)


def radial_coordinate(p, n_p, c, n_c, *, estimator: str = "euclidean", b: float = 5.0) -> np.ndarray:
    """Estimate of the geodesic distance from ``c`` to ``p`` (paper eqs. 1 and 2).

    Examples
    --------
    >>> import numpy as np
    >>> c, n = np.zeros(3), np.array([0.0, 0.0, 1.0])
    >>> float(radial_coordinate(np.array([0.3, 0.4, 0.0]), n, c, n, estimator="cosine"))
    0.5
    """
    check_estimator(estimator)
    d = np.asarray(p, dtype=np.float64) - np.asarray(c, dtype=np.float64)
    L = np.linalg.norm(d, axis=-1)
    if estimator == "euclidean":
        return L
    if estimator == "isophotic":
        if not (np.isfinite(b) and b >= 0):
            raise DecalmapsError(f"b (the isophotic exponent) must be finite and >= 0, got {b}")
        w = np.clip(1.0 - _dot(n_p, n_c), 0.0, 2.0)
        return L * (1.0 + w**b)
    if estimator == "parabolic":
        return parabolic_arc(d, n_c)
    if estimator == "circular":
        return circular_arc(d, n_c)
    safe_L = np.where(L > 0, L, 1.0)
    qc = _dot(n_c, d) / safe_L
    qp = _dot(n_p, d) / safe_L
    return np.where(L > 0, L * _asin_quotient(qc, qp), 0.0)


def circular_arc(d, n_c) -> np.ndarray:
    """Ours: the arc length from c to p of the circle in the normal plane through c and p that is
    tangent to T_c at c and passes through p: ``L asin(s) / s`` with ``s = |n_c . d| / L``.

    It is the cosine estimator (eq. 1) with the normal at p replaced by the one a sphere would
    have there (``q_p = -q_c``): exact on spheres like the cosine estimator, but it needs no
    normal at p, so the noise of a scanned mesh's vertex normals does not enter; on real meshes
    it is the closest of the estimators to the geodesic distance (docs/paraboloid-study.md).

    Examples
    --------
    >>> import numpy as np
    >>> theta = 0.5  # an arc of 0.5 on the unit sphere
    >>> d = np.array([np.sin(theta), 0.0, np.cos(theta) - 1.0])
    >>> round(float(circular_arc(d, np.array([0.0, 0.0, 1.0]))), 12)
    0.5
    """
    d = np.asarray(d, dtype=np.float64)
    L = np.linalg.norm(d, axis=-1)
    s = np.clip(np.abs(_dot(d, n_c)) / np.where(L > 0, L, 1.0), 0.0, 1.0)
    s2 = s * s
    series = 1.0 + s2 * (1.0 / 6.0 + s2 * (3.0 / 40.0 + s2 * 5.0 / 112.0))
    big = s > CIRCULAR_SERIES_THRESHOLD
    return L * np.where(big, np.arcsin(s) / np.where(big, s, 1.0), series)


def parabolic_arc(d, n_c) -> np.ndarray:
    """Ours: the arc length from c to p of the parabola in the normal plane through c and p that
    is tangent to T_c at c and passes through p (height ``h = n_c . d`` over tangent distance
    ``a = |d - h n_c|``): ``0.5 (sqrt(a^2 + 4 h^2) + a asinh(s) / s)``, ``s = 2 |h| / a``.

    On the osculating paraboloid of the paper's Sec. 3.3 this is eq. 4 exactly (there
    ``sqrt(B) = 2 |h|`` and ``A = a^2``), it is the Euclidean distance on a plane, and it needs
    only p, c and n_c - no normal at p, no curvature.
    """
    d = np.asarray(d, dtype=np.float64)
    h = _dot(d, n_c)
    a = np.linalg.norm(d - h[..., None] * np.asarray(n_c), axis=-1)
    s = 2.0 * np.abs(h) / np.where(a > 0, a, 1.0)
    # the same series as param.wgsl below the threshold
    s2 = s * s
    series = 1.0 + s2 * (-1.0 / 6.0 + s2 * (3.0 / 40.0 - s2 * 5.0 / 112.0))
    big = s > PARABOLIC_SERIES_THRESHOLD
    ratio = np.where(big, np.arcsinh(s) / np.where(big, s, 1.0), series)
    return np.where(a > 0, 0.5 * (np.sqrt(a * a + 4.0 * h * h) + a * ratio), np.abs(h))


def angle(p, c, n_c, u_c) -> np.ndarray:
    """theta0: angle of ``p - c`` projected on the tangent plane, from ``u_c`` towards ``v_c``."""
    d = np.asarray(p) - np.asarray(c)
    v_c = np.cross(n_c, u_c)
    return np.arctan2(_dot(d, v_c), _dot(d, u_c))


def deformation_angle(V_p, n_c, u_c) -> np.ndarray:
    """thetaV: signed angle in T_c from ``u_c`` to the projection of ``V(p)``; 0 where it vanishes."""
    V_p = np.asarray(V_p, dtype=np.float64)
    v_c = np.cross(n_c, u_c)
    x, y = _dot(V_p, u_c), _dot(V_p, v_c)
    # the same relative test as param.wgsl: the projection must not vanish against |V|
    return np.where(x * x + y * y > 1e-12 * np.maximum(_dot(V_p, V_p), 1e-30), np.arctan2(y, x), 0.0)


def decal_uv(p, n_p, c, n_c, u_c, radius, *, estimator="euclidean", b=5.0, V_p=None, max_angle=None):
    """Texture coordinates and mask of one decal at surface points.

    Returns
    -------
    uv : ndarray (..., 2)
        ``0.5 + 0.5 r (cos theta, sin theta) / R``.
    mask : ndarray (...,) of bool
        Inside the sphere (and the normal guard) and inside the unit square of the image.
    """
    if np.any(np.asarray(radius) <= 0):
        raise DecalmapsError(f"radius must be > 0, got {radius}")
    r = radial_coordinate(p, n_p, c, n_c, estimator=estimator, b=b)
    theta = angle(p, c, n_c, u_c)
    if V_p is not None:
        theta = theta - deformation_angle(V_p, n_c, u_c)
    R = np.asarray(radius, dtype=np.float64)
    uv = 0.5 + 0.5 * np.stack([r * np.cos(theta), r * np.sin(theta)], axis=-1) / R[..., None]
    inside = sphere_mask(p, c, R, n_p=n_p, n_c=n_c, max_angle=max_angle)
    inside &= np.all((uv >= 0.0) & (uv <= 1.0), axis=-1)
    return uv, inside


def default_tangent(n) -> np.ndarray:
    """A deterministic unit tangent for unit normals ``n`` (..., 3), never NaN.

    The world axis least aligned with ``n`` is projected onto the tangent plane; ties go to
    the lower axis (x before y before z), so the choice is the same on every machine.
    """
    n = np.asarray(n, dtype=np.float64)
    axis = np.argmin(np.abs(n) + np.array([0.0, 1e-9, 2e-9]), axis=-1)
    a = np.zeros(n.shape)
    np.put_along_axis(a, axis[..., None], 1.0, axis=-1)
    t = a - _dot(a, n)[..., None] * n
    return t / np.linalg.norm(t, axis=-1, keepdims=True)


def _project_tangent(vec, n, fallback):
    t = vec - _dot(vec, n)[..., None] * n
    length = np.linalg.norm(t, axis=-1, keepdims=True)
    ok = length > 1e-12 * np.maximum(np.linalg.norm(vec, axis=-1, keepdims=True), 1e-300)
    ok &= length > 0
    return np.where(ok, t / np.where(ok, length, 1.0), fallback)


def tangent_frame(n, *, direction=None, angle=None) -> np.ndarray:
    """Unit tangents ``u_c`` for normals ``n``: a fixed world direction projected on T_c,
    rotated by ``angle`` (radians, per decal) about ``n``. Falls back to :func:`default_tangent`
    where the direction is parallel to the normal."""
    n = np.asarray(n, dtype=np.float64)
    base = default_tangent(n)
    u = (
        base
        if direction is None
        else _project_tangent(np.broadcast_to(np.asarray(direction, dtype=np.float64), n.shape), n, base)
    )
    if angle is not None:
        a = np.asarray(angle, dtype=np.float64)[..., None]
        v = np.cross(n, u)
        u = np.cos(a) * u + np.sin(a) * v
    return u


def orient_by_field(V_c, n, fallback) -> np.ndarray:
    """``u_c = normalize(V(c) projected on T_c)``; ``fallback`` where V vanishes (Sec. 3.4)."""
    V_c = np.asarray(V_c, dtype=np.float64)
    if not np.isfinite(V_c).all():
        raise DecalmapsError("the orientation vector field contains NaN or inf at decal centres")
    return _project_tangent(V_c, np.asarray(n, dtype=np.float64), fallback)


def paraboloid_exact_r(p1, p2, k1, k2) -> np.ndarray:
    """Exact radial coordinate on ``z = (k1 x^2 + k2 y^2) / 2`` (paper eq. 4).

    The arc length of the surface curve over the straight tangent-plane ray from the origin to
    ``(p1, p2)``; ``sqrt(A)`` in the limit ``B -> 0``.
    """
    p1 = np.asarray(p1, dtype=np.float64)
    p2 = np.asarray(p2, dtype=np.float64)
    A = p1 * p1 + p2 * p2
    B = (k1 * p1 * p1 + k2 * p2 * p2) ** 2
    sA = np.sqrt(A)
    s = np.sqrt(B / np.where(A > 0, A, 1.0))
    # (A / sqrt B) asinh(sqrt(B/A)) = sqrt(A) asinh(s) / s, with asinh(s)/s -> 1 - s^2/6
    ratio = np.where(s > 1e-4, np.arcsinh(s) / np.where(s > 1e-4, s, 1.0), 1.0 - s * s / 6.0)
    return np.where(A > 0, 0.5 * (np.sqrt(A + B) + sA * ratio), 0.0)
