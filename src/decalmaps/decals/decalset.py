"""Decals and surface samples as plain arrays: what placement produces and layers consume.

:class:`Samples` are points on a surface (triangle id + barycentrics); :class:`DecalSet` is one
decal layer's decals as a struct of arrays, one row per decal, the record the renderer uploads.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..core.errors import DecalmapsError
from ..core.surface import Surface
from .param import default_tangent

__all__ = ["Samples", "DecalSet", "decal_set", "interpolate"]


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
        """The same decals in draw order (stable in the index for equal ``order``)."""
        return self.take(np.argsort(self.order, kind="stable"))


def interpolate(surface: Surface, name: str, samples: Samples) -> np.ndarray:
    """An attribute at sample points: barycentric for per-vertex data (nearest corner for
    categorical data, which is never interpolated), the face's value for per-face data."""
    att = surface[name]
    if att.association == "cell":
        return att.values[surface.face_origin[samples.faces]]
    corner_vals = att.values[surface.faces[samples.faces]]  # (n, 3) or (n, 3, 3)
    if att.kind == "categorical":
        return corner_vals[np.arange(len(samples)), np.argmax(samples.bary, axis=1)]
    if att.kind == "vector":
        return np.einsum("nk,nkd->nd", samples.bary, corner_vals.astype(np.float64))
    return np.einsum("nk,nk->n", samples.bary, corner_vals.astype(np.float64))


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
    vn = surface.normals[surface.faces[samples.faces]]
    normal = np.einsum("nk,nkd->nd", samples.bary, vn)
    length = np.linalg.norm(normal, axis=1, keepdims=True)
    normal = np.where(length > 1e-12, normal / np.maximum(length, 1e-300), surface.face_normals[samples.faces])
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
