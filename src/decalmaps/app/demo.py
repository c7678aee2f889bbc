"""The embedded demo: a bumpy sphere with a colour map, flow arrows and picked ring glyphs.

Everything is generated here (no download): a procedurally bumped icosphere; ``temperature``, a
smooth scalar field, as the colour-map base; ``flow``, a tangential field of a few vortices,
orienting and deforming arrow decals that are sized and faded by its magnitude; and
``pressure``, a second scalar that picks one of four ring glyphs per decal (quantised bins).
"""

from __future__ import annotations

import numpy as np

from ..core.shapes import bumpy_sphere
from ..decals.decalmap import DecalMap
from ..decals.glyphs import arrow, rings
from ..scene.camera import Camera
from ..scene.layers import ColormapLayer, DecalLayer
from ..scene.scene import Scene

__all__ = ["demo_scene", "vortex_field"]


def vortex_field(directions, points, normals, *, centres, strengths, width=0.6):
    """Sum of vortices on the sphere (rotation about each centre, Gaussian falloff), projected
    on the surface's tangent planes."""
    V = np.zeros_like(points)
    for c, s in zip(centres, strengths):
        c = np.asarray(c, float) / np.linalg.norm(c)
        w = np.exp(-np.sum((directions - c) ** 2, axis=1) / width**2)
        V += s * w[:, None] * np.cross(c, directions)
    V -= np.sum(V * normals, axis=1, keepdims=True) * normals
    return V


def demo_scene() -> Scene:
    """The scene ``decalmaps demo`` renders."""
    base, u = bumpy_sphere(n_bumps=40, height=0.06, width=0.28)
    x, y, z = u.T
    temperature = 20 + 12 * z + 4 * np.sin(3 * x + 1) * np.cos(2 * y)
    pressure = np.cos(2.5 * x) * np.sin(2 * y + 0.5) + 0.5 * z
    flow = vortex_field(
        u,
        base.vertices,
        base.normals,
        centres=[(1, 0.3, 0.4), (-0.4, 1, 0.2), (0.2, -0.6, 0.9), (-0.5, -0.8, -0.4), (0.1, 0.9, -0.6)],
        strengths=[1.0, -1.2, 0.9, -0.8, 1.1],
    )
    surf = base.with_data(point_data={"temperature": temperature, "pressure": pressure, "flow": flow})

    ring_colors = ["#ffd92f", "#fc8d62", "#e7298a", "#7b3294"]
    ring_map = DecalMap([rings(color=c, n=k + 1, fill=(1, 1, 1, 0.35)) for k, c in enumerate(ring_colors)])
    layers = [
        ColormapLayer("temperature", cmap="YlGnBu", clim=(6, 48)),
        DecalLayer(ring_map, n_decals=70, radius=0.1, image_by="pressure", seed=11, estimator="cosine"),
        DecalLayer(
            DecalMap([arrow(color="#d7301f", edge_color="#3b0a05")]),
            n_decals=500,
            radius=0.11,
            orient="flow",
            deform=True,
            scale="flow",
            factor=(0.5, 1.0),
            opacity="flow",
            opacity_factor=(0.45, 1.0),
            seed=5,
            estimator="isophotic",
        ),
    ]
    cam = Camera.fit(surf, azimuth=35, elevation=25, fov=30, aspect=1.25, sphere=1.02)
    return Scene(surf, layers=layers, camera=cam, background="white")
