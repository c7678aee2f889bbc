"""Exact decals: geodesic polar coordinates of a decal's mesh patch, computed once on the CPU.

The per-fragment estimators (``param.py``) see only the pixel and the centre; they cannot know
the surface between them, and at large radii on curved parts their error grows like
``(curvature x R)^2 R`` (docs/study/geodesic). An exact decal instead parametrizes the mesh
patch around its centre:

* angle (and, without a geodesic solver, distance): the **discrete exponential map** (Schmidt,
  Grimm and Wyvill 2006). A Dijkstra-like front leaves the centre; every accepted vertex ``q``
  carries normal coordinates ``U_q`` in the centre's tangent frame and a tangent frame of its
  own, transported from its parent by the minimal rotation between the normals. A vertex ``p``
  is estimated from every accepted neighbour ``q`` as ``U_q`` plus the edge ``p - q`` laid
  into ``q``'s frame (projected on ``q``'s tangent plane, rescaled to the edge's length), and
  the estimates are averaged with weights ``1 / |p - q|^2`` (the paper's "upwind averaging");
  the front is ordered by ``|U_p|``.
* distance, where ``pygeodesic`` is installed (solver ``"mmp"``): the exact polyhedral
  geodesic distance on the patch (MMP), with the centre's face split at the centre so the
  source is the decal's centre itself. The DEM's direction is kept, its length replaced.

Angle 0 lies along the decal's tangent ``u_c``, so an exact decal reads like its estimator twin.
The patch is the faces touching a vertex within ``reach x R`` (1.5 by default) of the centre,
reached from it through them (a nearby other sheet of the surface is never in it), less those
that straddle the cut locus (:data:`MAX_TURN`). Per patch vertex the renderer stores ``(x, y) = r (cos, sin) / R`` and
draws the patch's triangles as geometry; :func:`pixel_uv` is its numpy twin.
"""

from __future__ import annotations

import heapq
import time
from dataclasses import dataclass

import numpy as np
from numba import njit

from ..core.errors import DecalmapsError
from ..core.options import OPTIONS
from .param import default_tangent

__all__ = [
    "Patch",
    "exact_patches",
    "dem",
    "mean_curvature",
    "auto_mask",
    "pixel_uv",
    "SOLVERS",
    "AUTO_CURVATURE",
    "REACH",
]

SOLVERS = ("auto", "dem", "mmp")
#: ``exact="auto"``: exact where ``|H| R`` (mean curvature at the centre x radius) exceeds this.
#: The geodesic study's bins: below 0.05 every estimator is within 1e-2 R of the geodesic
#: distance at R <= 5 edges; above 0.2 the best is 1.4e-2 R on the bunny, the worst 10x that.
AUTO_CURVATURE = OPTIONS["DecalLayer"]["exact_curvature"].default  # 0.1, declared with the option
#: the patch radius, in decal radii: holds every point of the sphere mask whose geodesic
#: distance is below 1.5 R (a shortest path of length l stays within l of the centre)
REACH = 1.5


@dataclass(frozen=True)
class Patch:
    """One exact decal's patch.

    vertices : (m,) int, surface vertex indices; faces : (k, 3) int, into ``vertices``;
    xy : (m, 2) float64, ``r (cos theta, sin theta) / R`` at the vertices; r : (m,) geodesic
    distance (world units); solver : "dem" or "mmp" (what gave r); face_ids : (k,) the
    surface triangle of each face.
    """

    vertices: np.ndarray
    faces: np.ndarray
    xy: np.ndarray
    r: np.ndarray
    solver: str
    face_ids: np.ndarray


def _csr(faces: np.ndarray, n: int):
    """Vertex adjacency of a triangle list as CSR (indptr, indices), both directions."""
    a = np.concatenate([faces[:, 0], faces[:, 1], faces[:, 2]]).astype(np.int64)
    b = np.concatenate([faces[:, 1], faces[:, 2], faces[:, 0]]).astype(np.int64)
    key = np.unique(np.concatenate([a * n + b, b * n + a]))  # sorted by source, then target
    src, dst = key // n, key % n
    indptr = np.zeros(n + 1, np.int64)
    np.add.at(indptr, src + 1, 1)
    return np.cumsum(indptr), dst


@njit(cache=True)
def _transport(a, n1, n2):
    """The tangent ``a`` at normal ``n1`` turned by the minimal rotation taking n1 to n2."""
    k = np.cross(n1, n2)
    c = n1[0] * n2[0] + n1[1] * n2[1] + n1[2] * n2[2]
    if c > -0.999999:
        ka = k[0] * a[0] + k[1] * a[1] + k[2] * a[2]
        b = a * c + np.cross(k, a) + k * (ka / (1.0 + c))
    else:
        b = a.copy()
    b = b - (b[0] * n2[0] + b[1] * n2[1] + b[2] * n2[2]) * n2
    nb = np.sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2])
    if nb < 1e-300:
        return a
    return b / nb


@njit(cache=True)
def _dem_kernel(P, N, indptr, indices, seeds, seed_u, seed_frame, reach):
    """Normal coordinates (m, 2) of the patch vertices (NaN where the front never reached)."""
    m = P.shape[0]
    U = np.full((m, 2), np.nan)
    frame = np.zeros((m, 3))
    done = np.zeros(m, np.bool_)
    heap = [(0.0, -1)]
    heap.pop()
    for s in range(seeds.shape[0]):
        v = seeds[s]
        U[v] = seed_u[s]
        frame[v] = seed_frame[s]
        heapq.heappush(heap, (np.sqrt(seed_u[s, 0] ** 2 + seed_u[s, 1] ** 2), v))
    while len(heap) > 0:
        d, q = heapq.heappop(heap)
        if done[q]:
            continue
        done[q] = True
        if d > reach:
            continue  # accepted (its coordinates are final) but it extends no front
        for j in range(indptr[q], indptr[q + 1]):
            p = indices[j]
            if done[p]:
                continue
            # upwind average over every accepted neighbour of p; the frame from the nearest
            sx, sy, sw = 0.0, 0.0, 0.0
            best, parent = np.inf, -1
            for i in range(indptr[p], indptr[p + 1]):
                w = indices[i]
                if not done[w]:
                    continue
                e = P[p] - P[w]
                le = np.sqrt(e[0] ** 2 + e[1] ** 2 + e[2] ** 2)
                if le <= 0.0:
                    continue
                nw = N[w]
                et = e - (e[0] * nw[0] + e[1] * nw[1] + e[2] * nw[2]) * nw
                lt = np.sqrt(et[0] ** 2 + et[1] ** 2 + et[2] ** 2)
                if lt <= 1e-300:
                    continue
                et = et * (le / lt)
                a = frame[w]
                b = np.cross(nw, a)
                ex = U[w, 0] + et[0] * a[0] + et[1] * a[1] + et[2] * a[2]
                ey = U[w, 1] + et[0] * b[0] + et[1] * b[1] + et[2] * b[2]
                wt = 1.0 / (le * le)
                sx += wt * ex
                sy += wt * ey
                sw += wt
                dw = np.sqrt(U[w, 0] ** 2 + U[w, 1] ** 2) + le
                if dw < best:
                    best, parent = dw, w
            if sw == 0.0:
                continue
            U[p, 0], U[p, 1] = sx / sw, sy / sw
            frame[p] = _transport(frame[parent], N[parent], N[p])
            heapq.heappush(heap, (np.sqrt(U[p, 0] ** 2 + U[p, 1] ** 2), p))
    return U


def _seed(P, N, corners, c, n_c, u_c):
    """The centre face's corners: their offset from c in the centre frame, at its length, and
    the centre frame carried to their normals."""
    v_c = np.cross(n_c, u_c)
    d = P[corners] - c
    t = np.column_stack([d @ u_c, d @ v_c])
    lt = np.linalg.norm(t, axis=1, keepdims=True)
    ld = np.linalg.norm(d, axis=1, keepdims=True)
    t = np.where(lt > 1e-300, t * ld / np.maximum(lt, 1e-300), 0.0)
    frames = np.array([_transport(u_c, n_c, N[v]) for v in corners])
    return t, frames


def dem(P, N, faces, seed_face, c, n_c, u_c, reach) -> np.ndarray:
    """Discrete exponential map on a local mesh (positions P, unit normals N, triangles
    ``faces``), centre c on triangle ``seed_face`` with unit normal n_c and tangent u_c:
    (m, 2) normal coordinates (x along u_c), NaN where unreached within ``reach``."""
    P, N = np.ascontiguousarray(P, np.float64), np.ascontiguousarray(N, np.float64)
    indptr, indices = _csr(np.asarray(faces), len(P))
    corners = np.asarray(faces[seed_face], np.int64)
    t, frames = _seed(
        P, N, corners, np.asarray(c, np.float64), np.asarray(n_c, np.float64), np.asarray(u_c, np.float64)
    )
    return _dem_kernel(P, N, indptr, indices, corners, t, frames, float(reach))


def _mmp(P, faces, seed_face, bary):
    """Exact geodesic distance from the point ``bary`` of triangle ``seed_face`` to every vertex
    (pygeodesic, MMP), on the mesh with that triangle split at the point; None if unavailable."""
    try:
        import pygeodesic.geodesic as geodesic
    except ImportError:
        return None
    corners = faces[seed_face]
    k = int(np.argmax(bary))
    if bary[k] > 1.0 - 1e-6:  # the centre is a vertex
        verts, tris, src = P, faces, int(corners[k])
    else:
        # a sliver of zero area would stall MMP: keep the split point off the edges
        b = np.maximum(bary, 1e-4)
        b = b / b.sum()
        src = len(P)
        verts = np.vstack([P, b @ P[corners]])
        a, bb, cc = corners
        split = np.array([[a, bb, src], [bb, cc, src], [cc, a, src]])
        tris = np.vstack([np.delete(faces, seed_face, axis=0), split])
    try:
        alg = geodesic.PyGeodesicAlgorithmExact(
            np.ascontiguousarray(verts, np.float64), np.ascontiguousarray(tris, np.int32)
        )
        d, _ = alg.geodesicDistances(np.array([src]), np.arange(len(P)))
    except OverflowError:  # pygeodesic's MMP overflows an int32 on a few scanned patches
        return None
    d = np.asarray(d, np.float64)
    return np.where(np.isfinite(d) & (d < 1e300), d, np.nan)


def _has_mmp() -> bool:
    try:
        import pygeodesic.geodesic  # noqa: F401
    except ImportError:
        return False
    return True


class _Index:
    """What every decal of one surface shares: the vertex k-d tree and the unit normals."""

    def __init__(self, surface):
        from scipy.spatial import cKDTree

        self.v = np.asarray(surface.vertices, np.float64)
        self.f = np.asarray(surface.faces, np.int64)
        n = np.asarray(surface.normals, np.float64)
        ln = np.linalg.norm(n, axis=1, keepdims=True)
        self.n = np.where(ln > 0, n / np.maximum(ln, 1e-300), [0.0, 0.0, 1.0])
        self.tree = cKDTree(self.v)
        self._vf = None

    def patch(self, c, face, reach):
        """(vertex ids, local faces, their surface ids, local index of the centre face): the
        faces touching a vertex within ``reach`` of c or a corner of the centre's face (so a
        decal smaller than the triangles still gets the ring around it)."""
        near = np.asarray(self.tree.query_ball_point(c, reach), np.int64)
        seed = np.union1d(near, self.f[face])
        if len(seed) > 0.2 * len(self.v):
            inside = np.zeros(len(self.v), bool)
            inside[seed] = True
            cand = np.flatnonzero(inside[self.f].any(axis=1))
        else:
            cand = self._faces_of(seed)
        verts = np.unique(self.f[cand])
        local = np.full(len(self.v), -1, np.int64)
        local[verts] = np.arange(len(verts))
        return verts, local[self.f[cand]], cand, int(np.searchsorted(cand, face))

    def _faces_of(self, vertices):
        if self._vf is None:  # vertex -> faces, CSR, built on first use
            order = np.argsort(self.f.ravel(), kind="stable")
            counts = np.bincount(self.f.ravel(), minlength=len(self.v))
            self._vf = (np.concatenate([[0], np.cumsum(counts)]), order // 3)
        ptr, fid = self._vf
        counts = ptr[vertices + 1] - ptr[vertices]
        starts = np.repeat(ptr[vertices] - np.cumsum(counts) + counts, counts)
        return np.unique(fid[starts + np.arange(counts.sum())])


#: a patch triangle whose corners' angles differ by more than this (radians), away from the
#: centre, straddles the cut locus, where fronts from two sides meet (around a bump, behind a
#: bunny's ear): interpolated across, it would smear the image through one triangle. The
#: distance is continuous there, only the angle jumps; a large stretch alone is no sign of it
#: (geodesic polar coordinates stretch legitimately on bumps)
MAX_TURN = 2.0
#: ... and by more than this many times the angle the edge subtends from the centre in space
#: (|p_a - p_b| / min r): near the centre one triangle spans any angle
TURN_SUBTENDED = 2.0


def _not_torn(P, U, faces) -> np.ndarray:
    """Per face: False where an edge turns by more than MAX_TURN and TURN_SUBTENDED times the
    angle it subtends."""
    ang = np.arctan2(U[:, 1], U[:, 0])
    r = np.linalg.norm(U, axis=1)
    ok = np.ones(len(faces), bool)
    for i in range(3):
        a, b = faces[:, i], faces[:, (i + 1) % 3]
        turn = np.abs(np.angle(np.exp(1j * (ang[a] - ang[b]))))
        with np.errstate(divide="ignore"):
            subtended = np.linalg.norm(P[a] - P[b], axis=1) / np.minimum(r[a], r[b])
        ok &= ~((turn > MAX_TURN) & (turn > TURN_SUBTENDED * subtended))
    return ok


def _bary(P, tri, c):
    """Barycentric coordinates of c projected on triangle tri (3, 3)."""
    a, b, cc = tri
    v0, v1, v2 = b - a, cc - a, c - a
    d00, d01, d11 = v0 @ v0, v0 @ v1, v1 @ v1
    d20, d21 = v2 @ v0, v2 @ v1
    den = d00 * d11 - d01 * d01
    if abs(den) < 1e-300:
        return np.array([1.0, 0.0, 0.0])
    y = (d11 * d20 - d01 * d21) / den
    z = (d00 * d21 - d01 * d20) / den
    out = np.clip(np.array([1.0 - y - z, y, z]), 0.0, 1.0)
    return out / out.sum()


def exact_patches(surface, decals, *, solver: str = "auto", reach: float = REACH, which=None, log=None) -> list:
    """The :class:`Patch` of every decal of a ``DecalSet`` (``None`` where ``which`` is False).

    ``solver``: ``"dem"`` (distance and angle from the exponential map), ``"mmp"`` (distance
    from the exact geodesic solver, pygeodesic; an error if it is missing) or ``"auto"`` (mmp
    where pygeodesic is installed). ``log``: called with a progress line about every second.
    """
    if solver not in SOLVERS:
        raise DecalmapsError(f"exact solver must be one of {SOLVERS}, got {solver!r}")
    if solver == "mmp" and not _has_mmp():
        raise DecalmapsError("exact solver 'mmp' needs pygeodesic: pip install pygeodesic")
    use_mmp = solver == "mmp" or (solver == "auto" and _has_mmp())
    n = len(decals)
    which = np.ones(n, bool) if which is None else np.asarray(which, bool)
    idx = _Index(surface)
    out = [None] * n
    t0 = last = time.perf_counter()
    todo = np.flatnonzero(which)
    for k, i in enumerate(todo):
        c = np.asarray(decals.center[i], np.float64)
        R = float(decals.radius[i])
        verts, faces, fids, f0 = idx.patch(c, int(decals.face[i]), reach * R)
        P, N = idx.v[verts], idx.n[verts]
        U = dem(P, N, faces, f0, c, decals.normal[i], decals.tangent_u[i], np.inf)  # the patch is bounded
        r = np.linalg.norm(U, axis=1)
        used = "dem"
        if use_mmp:
            g = _mmp(P, faces, f0, _bary(P, P[faces[f0]], c))
            if g is not None:
                ok = np.isfinite(g) & np.isfinite(r)
                U = np.where(ok[:, None], U * (g / np.maximum(r, 1e-300))[:, None], U)
                U[r <= 1e-300] = 0.0
                r, used = np.where(ok, g, r), "mmp"
        keep = np.isfinite(U).all(axis=1)
        kf = keep[faces].all(axis=1) & _not_torn(P, U, faces)
        fk = faces[kf]
        sel = np.unique(fk)
        local = np.full(len(verts), -1, np.int64)
        local[sel] = np.arange(len(sel))
        out[i] = Patch(verts[sel], local[fk], U[sel] / R, r[sel], used, fids[kf])
        now = time.perf_counter()
        if log is not None and (now - last > 1.0 or k == len(todo) - 1) and len(todo) > 1:
            log(f"exact decals: {k + 1}/{len(todo)} ({now - t0:.1f} s)")
            last = now
    return out


def mean_curvature(surface, points, normals, radius) -> np.ndarray:
    """Mean curvature H at each point (n, 3) with unit normal (n, 3): a least-squares quadric
    ``z = d1 x + d2 y + (a x^2 + 2 b x y + c y^2) / 2`` over the vertices within ``radius`` (a
    scalar or one per point) in the normal's tangent frame, ``H = (a + c) / 2``. Where fewer
    than 12 vertices are that near (a decal smaller than the mesh's edges), the 12 nearest;
    NaN on a mesh of fewer."""
    from scipy.spatial import cKDTree

    v = np.asarray(surface.vertices, np.float64)
    points = np.atleast_2d(np.asarray(points, np.float64))
    normals = np.atleast_2d(np.asarray(normals, np.float64))
    radius = np.broadcast_to(np.asarray(radius, np.float64), (len(points),))
    tree = cKDTree(v)
    u = default_tangent(normals)
    w = np.cross(normals, u)
    out = np.full(len(points), np.nan)
    for i, near in enumerate(tree.query_ball_point(points, radius)):
        if len(near) < 12:
            if len(v) < 12:
                continue
            near = tree.query(points[i], k=12)[1]
        d = v[near] - points[i]
        x, y, z = d @ u[i], d @ w[i], d @ normals[i]
        A = np.column_stack([x, y, 0.5 * x * x, x * y, 0.5 * y * y])
        coef, *_ = np.linalg.lstsq(A, z, rcond=None)
        out[i] = 0.5 * (coef[2] + coef[4])
    return out


def auto_mask(surface, decals, threshold: float = AUTO_CURVATURE) -> np.ndarray:
    """``exact="auto"``: True for the decals whose ``|H| R`` exceeds ``threshold``."""
    R = np.asarray(decals.radius, np.float64)
    h = mean_curvature(surface, decals.center, decals.normal, R)
    return np.nan_to_num(np.abs(h) * R, nan=0.0) > threshold


def pixel_uv(patch: Patch, local_face: np.ndarray, bary: np.ndarray, scale: float = 1.0) -> np.ndarray:
    """The numpy twin of the exact pass: uv at points of the patch's triangles ``local_face``
    (n,) with barycentrics (n, 3): ``0.5 + 0.5 (x, y) / scale``, (x, y) interpolated linearly
    (the GPU's interpolation of the per-vertex coordinates)."""
    xy = np.einsum("nk,nkd->nd", bary, patch.xy[patch.faces[local_face]])
    return 0.5 + 0.5 * xy / scale
