"""Picking: what the last frame shows at a pixel, from two G-buffer texels and the layers'
descriptions (the numpy parametrization decides which decal covers the point)."""

from __future__ import annotations

import numpy as np

from ..core.errors import DecalmapsError
from ..decals import param
from ..decals.decalset import Samples, interpolate
from ..scene.layers.registry import kind_of
from . import gpu

__all__ = ["pick"]


def _covering(layer, desc, R, weight, surf, point, tri, bary):
    """The topmost decal of a layer that covers ``point`` visibly, or None: of radius ``R`` (one
    per decal) and drawn at ``weight`` times its opacity (None: 1)."""
    ds = desc.decals
    near = np.flatnonzero(np.linalg.norm(ds.center - point, axis=1) <= R)
    if weight is not None:
        near = near[weight[near] > 0]
    n_p = surf.normals[surf.faces[tri]].T @ bary
    n_p /= np.linalg.norm(n_p)
    V_p = None
    if desc.deform_values is not None:  # the field at the point, as the shader interpolates it
        V = desc.deform_values.astype(np.float64)
        V_p = V[tri] if desc.deform_per_face else V[surf.faces[tri]].T @ bary
    for k in near[::-1]:  # the last drawn is on top
        uv, inside = param.decal_uv(
            point,
            n_p,
            ds.center[k],
            ds.normal[k],
            ds.tangent_u[k],
            R[k],
            estimator=layer.estimator,
            b=layer.b,
            V_p=V_p,
            max_angle=desc.max_angle,
        )
        if not inside:
            continue
        img = desc.decal_map.images[ds.decal_index[k]]
        s = img.shape[0]
        alpha = img[min(int((1 - uv[1]) * s), s - 1), min(int(uv[0] * s), s - 1), 3]
        if alpha * ds.opacity[k] * ds.tint[k, 3] * (1.0 if weight is None else weight[k]) > 0.01:
            return int(k), uv
    return None


def _top_decal(layer, desc, frame, surf, point, tri, bary):
    """A decal layer's topmost decal at ``point``: radii scaled by the frame's zoom law."""
    return _covering(layer, desc, desc.decals.radius * frame["radius_scale"], None, surf, point, tri, bary)


def _top_multiscale(layer, desc, frame, surf, point, tri, bary):
    """A multiscale layer's topmost record at ``point`` as the frame drew it: each record at its
    level's alpha and radius from the frame's camera (the numpy twin of the vertex stage), so a
    record of a level the view does not show is never picked."""
    alpha, radius, _ = layer.frame(frame["scene"], frame["camera"], height=frame["height"])
    return _covering(layer, desc, radius * frame["radius_scale"], alpha, surf, point, tri, bary)


#: the pickers the layer registry names (``LayerKind.picking``); a kind naming none is not picked
PICKERS = {"top_decal": _top_decal, "top_multiscale": _top_multiscale}


def pick(renderer, scene, x: float, y: float) -> dict | None:
    """What the last frame of ``scene`` shows at pixel (x, y): None on the background, else the
    surface point (``point`` in world coordinates, ``coords`` in the data's own: their
    ``values``, ``axes`` and ``units``, see :class:`~decalmaps.core.coords.DataCoords`), the
    user's face and its attributes there, and for each visible decal layer (top first) the decal
    covering the point, with its data. :func:`~decalmaps.scene.interaction.format_pick` words it."""
    if renderer._last is None or renderer._last[0] is not scene.surface:
        raise DecalmapsError("pick() needs the scene rendered by this renderer first")
    xi, yi = int(x), int(y)
    if not (0 <= xi < renderer.width and 0 <= yi < renderer.height):
        raise DecalmapsError(f"pixel ({x}, {y}) outside the {renderer.width}x{renderer.height} image")
    t = renderer.targets.textures
    s = renderer.ssaa  # the supersampled texel at the output pixel's centre
    tx, ty = xi * s + s // 2, yi * s + s // 2
    face = np.frombuffer(gpu.read_texel(renderer.device, t["face"], tx, ty, 16), np.uint32)
    if face[0] == 0:
        return None
    pos = np.frombuffer(gpu.read_texel(renderer.device, t["position"], tx, ty, 16), np.float32)
    surf, sres, decal_res = renderer._last
    tri = int(face[0]) - 1
    b12 = face[1:3].view(np.float32).astype(np.float64)
    bary = np.array([1 - b12.sum(), b12[0], b12[1]])
    samples = Samples(sres.from_gpu(pos[None, :3]), np.array([tri]), bary[None])
    point = samples.points[0]
    values = {name: interpolate(surf, name, samples)[0] for name in surf.attributes}
    decals = []
    for li in range(len(scene.layers) - 1, -1, -1):
        layer = scene.layers[li]
        picker = PICKERS.get(kind_of(layer).picking)
        if picker is None or not layer.visible or id(layer) not in decal_res:
            continue
        desc = layer.describe(surf)
        frame = {
            "radius_scale": decal_res[id(layer)].radius_scale,
            "scene": scene,
            "camera": renderer.last_camera,
            "height": renderer.height,
        }
        hit = picker(layer, desc, frame, surf, point, tri, bary)
        if hit is not None:
            k, uv = hit
            ds = desc.decals
            decals.append(
                {
                    "layer": li,
                    "decal": k,
                    "image": int(ds.decal_index[k]),
                    "center": ds.center[k],
                    "uv": uv,
                    "data": {n: v[k] for n, v in ds.data.items()},
                }
            )
    coords = surf.data_coords
    return {
        "pixel": (xi, yi),
        "point": point,
        # the point in the data's own coordinates (a grid's East, North, depth before z_scale)
        "coords": {"values": coords.to_data(point), "axes": coords.axes, "units": coords.units},
        "triangle": tri,
        "face": int(surf.face_origin[tri]),
        "bary": bary,
        "values": values,
        "decals": decals,
    }
