"""Decals and surface samples as plain arrays: what placement produces and layers consume.

:class:`Samples` are points on a surface (triangle id + barycentrics); :class:`DecalSet` is one
decal layer's decals as a struct of arrays, one row per decal, the record the renderer uploads.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numba import njit

from ..core.errors import DecalmapsError
from ..core.surface import Surface
from .param import default_tangent

__all__ = ["Samples", "DecalSet", "decal_set", "interpolate", "at_samples"]


@njit(cache=True)
def _at_corners(values, faces, tri, bary):
    n, d = tri.shape[0], values.shape[1]
    out = np.empty((n, d))
    for i in range(n):
        f = tri[i]
        a, b, c = faces[f, 0], faces[f, 1], faces[f, 2]
        w0, w1, w2 = bary[i, 0], bary[i, 1], bary[i, 2]
        for k in range(d):
            out[i, k] = w0 * values[a, k] + w1 * values[b, k] + w2 * values[c, k]
    return out


def at_samples(values, faces, tri, bary) -> np.ndarray:
    """Per-vertex ``values`` (n_vertices,) or (n_vertices, d) interpolated at points on
    triangles: row i is ``sum_k bary[i, k] * values[faces[tri[i], k]]`` in float64.

    The same sums, in the same order, as ``np.einsum("nk,nkd->nd", bary, values[faces[tri]])``,
    without the (n, 3, d) gather and its float64 copy (hundreds of MB for a million samples).

    >>> v = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    >>> at_samples(v, np.array([[0, 1, 2]]), np.array([0]), np.array([[0.5, 0.25, 0.25]])).tolist()
    [[0.25, 0.25, 0.0]]
    """
    vals = np.asarray(values)
    if vals.ndim == 1:  # (n, 3) corners only: einsum's own summation order, kept
        return np.einsum("nk,nk->n", bary, vals[faces[tri]].astype(np.float64))
    vals = np.ascontiguousarray(vals.reshape(len(vals), -1))
    if vals.dtype.kind != "f":
        vals = vals.astype(np.float64)
    out = _at_corners(
        vals,
        np.ascontiguousarray(faces),
        np.ascontiguousarray(tri, dtype=np.int64),
        np.ascontiguousarray(bary, dtype=np.float64),
    )
    return out


@dataclass(frozen=True)
class Samples:
    """Points on a surface, each on a triangle at barycentric coordinates.

    Parameters
    ----------
    points : (n, 3) ndarray
        World positions.
    faces : (n,) ndarray
        Triangle of each point.
    bary : (n, 3) ndarray
        Barycentric coordinates of each point in its triangle.
    """

    points: np.ndarray
    faces: np.ndarray
    bary: np.ndarray

    def __len__(self) -> int:
        return len(self.faces)


@dataclass
class DecalSet:
    """Decals as struct-of-arrays (DESIGN.md); every array has one row per decal.

    Parameters
    ----------
    center, normal, tangent_u : (n, 3) ndarray
        World position, unit surface normal there, and the unit tangent along the image's +u.
    radius : (n,) ndarray
        Radius of each decal's sphere, in world units.
    decal_index : (n,) ndarray
        Image of the decal map each decal shows.
    tint : (n, 4) ndarray
        RGBA multiplier of the image.
    opacity : (n,) ndarray
        In [0, 1].
    order : (n,) ndarray
        Draw order: higher is drawn later (on top).
    face : (n,) ndarray
        Triangle under each centre.
    data : dict, optional
        Attribute name -> its values at the centres.
    """

    center: np.ndarray  # (n, 3) world
    normal: np.ndarray  # (n, 3) unit surface normal at the centre
    tangent_u: np.ndarray  # (n, 3) unit tangent: the image's +u direction
    radius: np.ndarray  # (n,) sphere radius, world units
    decal_index: np.ndarray  # (n,) image in the decal map
    tint: np.ndarray  # (n, 4) RGBA multiplier
    opacity: np.ndarray  # (n,) in [0, 1]
    order: np.ndarray  # (n,) draw order: higher is drawn later (on top)
    face: np.ndarray  # (n,) triangle under the centre
    data: dict = field(default_factory=dict)  # attribute name -> values at the centres

    def __len__(self) -> int:
        return len(self.radius)

    def take(self, idx) -> "DecalSet":
        """The decals at ``idx``, in that order."""
        return DecalSet(
            **{
                k: (v[idx] if isinstance(v, np.ndarray) else {n: a[idx] for n, a in v.items()})
                for k, v in self.__dict__.items()
            }
        )

    def sorted(self) -> "DecalSet":
        """The same decals in draw order (stable in the index for equal ``order``): a new set,
        whose arrays are this set's own where it is in draw order already (no copy of a million
        rows to get the same rows back)."""
        if len(self) < 2 or bool(np.all(self.order[1:] >= self.order[:-1])):
            return self.take(slice(None))
        return self.take(np.argsort(self.order, kind="stable"))


def interpolate(surface: Surface, name: str, samples: Samples) -> np.ndarray:
    """An attribute at sample points: barycentric for per-vertex data (nearest corner for
    categorical data, which is never interpolated), the face's value for per-face data."""
    att = surface[name]
    if att.association == "cell":
        return att.values[surface.face_origin[samples.faces]]
    if att.kind == "categorical":
        corner = surface.faces[samples.faces, np.argmax(samples.bary, axis=1)]
        return att.values[corner]
    return at_samples(att.values, surface.faces, samples.faces, samples.bary)


def decal_set(
    surface: Surface,
    samples: Samples,
    *,
    radius=1.0,
    tangent_u=None,
    decal_index=0,
    tint=(1.0, 1.0, 1.0, 1.0),
    opacity=1.0,
    order=None,
) -> DecalSet:
    """Assemble a :class:`DecalSet` at samples, with normals and all attributes sampled there."""
    n = len(samples)
    if n == 0:
        raise DecalmapsError("no decals to place: the placement returned no samples")
    normal = at_samples(surface.normals, surface.faces, samples.faces, samples.bary)
    length = np.linalg.norm(normal, axis=1, keepdims=True)
    short = np.flatnonzero(length[:, 0] <= 1e-12)  # normals that cancel: the face's normal there
    normal /= np.maximum(length, 1e-300)
    if short.size:
        raw = surface._face_normals_raw[samples.faces[short]]
        normal[short] = raw / np.linalg.norm(raw, axis=1, keepdims=True)
    r = np.broadcast_to(np.asarray(radius, dtype=np.float64), (n,)).copy()
    if not np.isfinite(r).all() or (r <= 0).any():
        bad = r[~(np.isfinite(r) & (r > 0))][0]
        raise DecalmapsError(f"radius must be finite and > 0, got {bad}")
    op = np.broadcast_to(np.asarray(opacity, dtype=np.float64), (n,)).copy()
    if not np.isfinite(op).all():
        raise DecalmapsError("opacity contains NaN or inf")
    data = {name: interpolate(surface, name, samples) for name in surface.attributes}
    return DecalSet(
        center=np.asarray(samples.points, dtype=np.float64),
        normal=normal,
        tangent_u=default_tangent(normal) if tangent_u is None else np.asarray(tangent_u, np.float64),
        radius=r,
        decal_index=np.broadcast_to(np.asarray(decal_index, np.int64), (n,)).copy(),
        tint=np.broadcast_to(np.asarray(tint, np.float64), (n, 4)).copy(),
        opacity=np.clip(op, 0.0, 1.0),
        order=np.arange(n, dtype=np.float64) if order is None else np.asarray(order, np.float64),
        face=np.asarray(samples.faces, np.int64),
        data=data,
    )
