"""Procedural surfaces: plane, UV and ico spheres, paraboloids, a bumpy sphere.

Used by the demo, the tests (surfaces whose exact geometry is known) and the paraboloid study.
All return a :class:`Surface` with outward normals computed analytically where they are known.
"""

from __future__ import annotations

import numpy as np

from . import options
from .errors import DecalmapsError
from .limits import BYTES_PER_TUBE_VERTEX, check_memory
from .surface import UNDEFINED, Categorical, Surface

__all__ = ["plane", "icosphere", "paraboloid", "bumpy_sphere", "grid_faces", "tube"]


def grid_faces(nu: int, nv: int) -> np.ndarray:
    """Triangles of an (nu x nv) vertex grid (row-major), counter-clockwise seen from +z."""
    i, j = np.meshgrid(np.arange(nu - 1), np.arange(nv - 1), indexing="ij")
    a = (i * nv + j).ravel()
    b, c, d = a + nv, a + 1, a + nv + 1
    return np.concatenate([np.column_stack([a, b, d]), np.column_stack([a, d, c])])


def plane(*, size: float = 2.0, n: int = 65, point_data=None) -> Surface:
    """A square in z = 0 centred at the origin, normal +z."""
    c = np.linspace(-size / 2, size / 2, n)
    x, y = np.meshgrid(c, c, indexing="ij")
    v = np.column_stack([x.ravel(), y.ravel(), np.zeros(x.size)])
    normals = np.tile([0.0, 0.0, 1.0], (len(v), 1))
    return Surface(v, grid_faces(n, n), normals=normals, point_data=point_data)


def paraboloid(k1: float, k2: float, *, size: float = 1.0, n: int = 129, point_data=None) -> Surface:
    """``z = (k1 x^2 + k2 y^2) / 2`` over ``[-size/2, size/2]^2``, exact normals (pointing +z)."""
    c = np.linspace(-size / 2, size / 2, n)
    x, y = np.meshgrid(c, c, indexing="ij")
    x, y = x.ravel(), y.ravel()
    v = np.column_stack([x, y, 0.5 * (k1 * x * x + k2 * y * y)])
    nrm = np.column_stack([-k1 * x, -k2 * y, np.ones_like(x)])
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    return Surface(v, grid_faces(n, n), normals=nrm, point_data=point_data)


def _icosahedron():
    t = (1 + 5**0.5) / 2
    v = np.array(
        [
            [-1, t, 0],
            [1, t, 0],
            [-1, -t, 0],
            [1, -t, 0],
            [0, -1, t],
            [0, 1, t],
            [0, -1, -t],
            [0, 1, -t],
            [t, 0, -1],
            [t, 0, 1],
            [-t, 0, -1],
            [-t, 0, 1],
        ],
        dtype=np.float64,
    )
    f = np.array(
        [
            [0, 11, 5],
            [0, 5, 1],
            [0, 1, 7],
            [0, 7, 10],
            [0, 10, 11],
            [1, 5, 9],
            [5, 11, 4],
            [11, 10, 2],
            [10, 7, 6],
            [7, 1, 8],
            [3, 9, 4],
            [3, 4, 2],
            [3, 2, 6],
            [3, 6, 8],
            [3, 8, 9],
            [4, 9, 5],
            [2, 4, 11],
            [6, 2, 10],
            [8, 6, 7],
            [9, 8, 1],
        ]
    )
    return v / np.linalg.norm(v, axis=1, keepdims=True), f


def _unit_icosphere(subdivisions: int):
    if not 0 <= subdivisions <= 8:
        raise DecalmapsError(f"subdivisions must be in [0, 8], got {subdivisions}")
    v, f = _icosahedron()
    for _ in range(subdivisions):
        edges = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
        uniq, inv = np.unique(edges, axis=0, return_inverse=True)
        mid = v[uniq[:, 0]] + v[uniq[:, 1]]
        mid /= np.linalg.norm(mid, axis=1, keepdims=True)
        m = inv.reshape(3, -1).T + len(v)  # midpoints of edges 01, 12, 20 per face
        v = np.concatenate([v, mid])
        a, b, c = f[:, 0], f[:, 1], f[:, 2]
        f = np.concatenate(
            [
                np.column_stack([a, m[:, 0], m[:, 2]]),
                np.column_stack([b, m[:, 1], m[:, 0]]),
                np.column_stack([c, m[:, 2], m[:, 1]]),
                m,
            ]
        )
    return v, f


def icosphere(*, radius: float = 1.0, subdivisions: int = 4, center=(0.0, 0.0, 0.0), point_data=None) -> Surface:
    """A sphere from a subdivided icosahedron, exact outward normals."""
    v, f = _unit_icosphere(subdivisions)
    return Surface(v * radius + np.asarray(center), f, normals=v, point_data=point_data)


def bumpy_sphere(
    *, subdivisions: int = 5, n_bumps: int = 24, height: float = 0.08, width: float = 0.35, seed: int = 3
) -> tuple[Surface, np.ndarray]:
    """A unit sphere displaced by smooth Gaussian bumps; returns the surface (area-weighted
    normals) and the unit directions of the vertices (for defining fields on it)."""
    u, f = _unit_icosphere(subdivisions)
    rng = np.random.default_rng(seed)
    centres = rng.normal(size=(n_bumps, 3))
    centres /= np.linalg.norm(centres, axis=1, keepdims=True)
    sign = rng.choice([-0.6, 1.0], size=n_bumps)
    cosang = u @ centres.T
    r = 1.0 + height * (sign * np.exp(-(1 - cosang) / (width**2 / 2))).sum(axis=1)
    return Surface(u * r[:, None], f), u


def tube(path, *, radius=0.05, sides: int = 16, caps: bool = True, point_data=None) -> Surface:
    """A tube of ``radius`` (a number or one per path point) around a polyline ``path`` (n, 3):
    a well path, a vessel's centreline. Rings follow parallel-transported frames, so the tube
    never twists; ``caps`` closes both ends. Every ring vertex carries its path point's values of
    ``point_data`` (one value per path point) and ``arc_length``, the distance along the path.

    Examples
    --------
    >>> t = tube([[0, 0, 0], [0, 0, 1], [1, 0, 2]], radius=0.1, sides=8)
    >>> t.n_vertices, "arc_length" in t
    (26, True)
    """
    p = np.asarray(path, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 3 or len(p) < 2 or not np.isfinite(p).all():
        raise DecalmapsError(f"tube: path must be a finite (n >= 2, 3) array, got shape {p.shape}")
    seg = np.diff(p, axis=0)
    keep = np.concatenate([[True], np.linalg.norm(seg, axis=1) > 1e-12 * max(np.ptp(p, axis=0).max(), 1e-300)])
    if keep.sum() < 2:
        raise DecalmapsError("tube: the path has no length")
    p = p[keep]
    options.check("Part", "radius", radius, "tube: radius")  # as given: numpy reads "1" and True as numbers
    r = np.broadcast_to(np.asarray(radius, np.float64), (len(keep),))[keep]
    if not isinstance(sides, (int, np.integer)) or isinstance(sides, bool):
        raise DecalmapsError(f"tube: sides must be an integer >= 3, got {sides!r}")
    sides = options.check("Part", "sides", sides, "tube: sides")
    # vertices, normals, per-vertex data and two triangles per quad, before any is made
    check_memory(len(p) * sides * BYTES_PER_TUBE_VERTEX, f"a tube of {len(p):,} points x {sides:,} sides")
    seg = np.diff(p, axis=0)
    seg /= np.linalg.norm(seg, axis=1, keepdims=True)
    tangent = np.vstack([seg[:1], seg[:-1] + seg[1:], seg[-1:]])
    tangent /= np.maximum(np.linalg.norm(tangent, axis=1, keepdims=True), 1e-300)
    # parallel transport of one normal along the path
    ref = np.eye(3)[int(np.argmin(np.abs(tangent[0])))]
    normal = np.empty_like(p)
    normal[0] = np.cross(tangent[0], np.cross(ref, tangent[0]))
    for i in range(1, len(p)):
        n = normal[i - 1] - normal[i - 1].dot(tangent[i]) * tangent[i]
        length = np.linalg.norm(n)
        normal[i] = n / length if length > 1e-12 else normal[i - 1]
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    binormal = np.cross(tangent, normal)
    ang = 2 * np.pi * np.arange(sides) / sides
    ring = np.cos(ang)[None, :, None] * normal[:, None] + np.sin(ang)[None, :, None] * binormal[:, None]
    verts = (p[:, None] + r[:, None, None] * ring).reshape(-1, 3)
    normals = ring.reshape(-1, 3)
    i, j = np.meshgrid(np.arange(len(p) - 1), np.arange(sides), indexing="ij")
    a, b = i * sides + j, i * sides + (j + 1) % sides
    faces = np.concatenate(
        [
            np.column_stack([a.ravel(), b.ravel(), (b + sides).ravel()]),
            np.column_stack([a.ravel(), (b + sides).ravel(), (a + sides).ravel()]),
        ]
    )
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
    per_point, names = {"arc_length": arc}, {}
    for name, values in (point_data or {}).items():
        if isinstance(values, Categorical):  # codes along the path, their names kept
            names[str(name)] = values.names
            values = np.where(values.codes == UNDEFINED, np.nan, values.codes)
        v = np.asarray(values)
        if len(v) != len(keep):
            raise DecalmapsError(f"tube: point_data[{name!r}] has {len(v)} values for {len(keep)} path points")
        per_point[str(name)] = v[keep]
    data = {k: np.repeat(v, sides, axis=0) for k, v in per_point.items()}
    if caps:
        n0 = len(verts)
        verts = np.vstack([verts, p[0], p[-1]])
        normals = np.vstack([normals, -tangent[0], tangent[-1]])
        jj = np.arange(sides)
        start = np.column_stack([np.full(sides, n0), (jj + 1) % sides, jj])
        last = (len(p) - 1) * sides
        end = np.column_stack([np.full(sides, n0 + 1), last + jj, last + (jj + 1) % sides])
        faces = np.concatenate([faces, start, end])
        data = {k: np.concatenate([v, v[:1], v[-1:]], axis=0) for k, v in data.items()}
    data.update({k: Categorical(data[k], names[k]) for k in names})
    return Surface(verts, faces, normals=normals, point_data=data)
