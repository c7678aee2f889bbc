"""Procedural surfaces: plane, UV and ico spheres, paraboloids, a bumpy sphere.

Used by the demo, the tests (surfaces whose exact geometry is known) and the paraboloid study.
All return a :class:`Surface` with outward normals computed analytically where they are known.
"""

from __future__ import annotations

import numpy as np

from .errors import DecalmapsError
from .surface import Surface

__all__ = ["plane", "icosphere", "paraboloid", "bumpy_sphere", "grid_faces"]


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
