"""Debug views of a decal layer: its sphere masks, angular coordinate, radial coordinate or
sub-layers drawn as colours instead of its images (the paper's Figs. 2 and 7 are made of them).

:func:`debug_view` maps a layer's description to what the renderer draws (a mode, a lookup table
and per-decal labels); :meth:`DebugView.colors_at` is the numpy twin of
``render/wgsl/decal_view.wgsl`` (the tests hold the two equal at every covered pixel).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...core.colors import colormap_lut, palette
from ...decals import param
from ...decals.sublayers import split

__all__ = ["DEBUG_VIEWS", "DebugView", "debug_view"]

#: view name -> (mode code of decal_view.wgsl, colour map, what the colour means)
DEBUG_VIEWS = {
    "mask": (0, "tab20", "decal index (one colour per decal)"),
    "angle": (1, "twilight", "angular coordinate theta, -180 to 180 degrees"),
    "radius": (2, "viridis", "radial coordinate r / R, 0 to 1"),
    "sublayer": (3, "tab20", "sub-layer of Algorithm 1 (one colour per sub-layer)"),
}


@dataclass(frozen=True)
class DebugView:
    name: str
    mode: int
    lut: np.ndarray  # (k, 4) float32
    labels: np.ndarray  # (n,) per decal in draw order: the decal index, or its sub-layer

    def colors_at(self, desc, p, n_p, *, estimator, b, V_p=None, radius_scale=1.0) -> np.ndarray:
        """RGBA (alpha 0 where no decal covers) at points ``p`` with normals ``n_p``: the topmost
        decal of ``desc`` whose sphere holds the point, mapped as the shader maps it."""
        ds = desc.decals
        out = np.zeros((len(p), 4))
        R = ds.radius * radius_scale
        cos_guard = np.cos(np.radians(desc.max_angle)) if desc.max_angle is not None else None
        for k in range(len(ds)):  # in draw order: later decals overwrite
            inside = np.linalg.norm(p - ds.center[k], axis=1) <= R[k]
            if cos_guard is not None:
                inside &= n_p @ ds.normal[k] >= cos_guard
            if not inside.any():
                continue
            pk, nk = p[inside], n_p[inside]
            if self.mode in (0, 3):
                rgba = np.broadcast_to(self.lut[int(self.labels[k]) % len(self.lut)], (len(pk), 4))
            elif self.mode == 1:
                theta = param.angle(pk, ds.center[k], ds.normal[k], ds.tangent_u[k])
                if V_p is not None:
                    theta = theta - param.deformation_angle(V_p[inside], ds.normal[k], ds.tangent_u[k])
                theta = theta - 2 * np.pi * np.floor((theta + np.pi) / (2 * np.pi))
                rgba = self._lut((theta + np.pi) / (2 * np.pi))
            else:
                r = param.radial_coordinate(pk, nk, ds.center[k], ds.normal[k], estimator=estimator, b=b)
                rgba = self._lut(r / R[k])
            out[inside, :3] = rgba[:, :3]
            out[inside, 3] = 1.0
        return out

    def _lut(self, t):
        n = len(self.lut)
        i = np.minimum((np.clip(t, 0, 1) * (n - 1) + 0.5).astype(np.int64), n - 1)
        return self.lut[i].astype(np.float64)


def debug_view(name: str, desc) -> DebugView:
    """The debug view ``name`` of a decal layer's description."""
    mode, cmap, _ = DEBUG_VIEWS[name]
    n = len(desc.decals)
    if name == "sublayer":
        labels = (
            desc.sublayer
            if desc.sublayer is not None
            else split(desc.decals.center, desc.decals.radius, criterion=desc.criterion)
        )
        lut = palette(cmap, 20)
    elif name == "mask":
        labels, lut = np.arange(n), palette(cmap, 20)
    else:
        labels, lut = np.zeros(n), colormap_lut(cmap)
    return DebugView(name, mode, np.asarray(lut, np.float32), np.asarray(labels, np.float64))
