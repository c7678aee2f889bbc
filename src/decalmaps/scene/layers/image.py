"""The image layer: one image draped over the surface, by the mesh's texture coordinates or by
latitude / longitude (an equirectangular image on a globe), with its own opacity and its place
in the layer order like any other layer.

The image is kept as straight-alpha RGBA8 in PNG orientation (row 0 at the top);
:meth:`ImageDescription.mip_levels` makes what the GPU stores: premultiplied, with a full mip
chain, so a whole-Earth image seen from afar is filtered rather than aliased. Texture
coordinates follow OBJ / OpenGL: ``(u, v)`` in [0, 1], ``v = 0`` at the image's bottom row.
Latitude / longitude follow docs/conventions.md: the image's left edge is longitude -180, its
top row latitude +90, so the Blue Marble lands where :func:`decalmaps.placement.latlon_to_xyz`
puts cities. The pixel's coordinate is computed per pixel from its surface point (never
interpolated across the date line).
"""

from __future__ import annotations

import os
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ...core.errors import DecalmapsError
from ...core.limits import MAX_IMAGE_PIXELS
from .base import Layer, declared, float_array

__all__ = ["ImageLayer", "ImageDescription", "load_rgba8"]


def load_rgba8(image, name: str = "image") -> np.ndarray:
    """An image file or array as (h, w, 4) uint8 straight-alpha RGBA (a new array)."""
    if isinstance(image, (str, os.PathLike)):
        from PIL import Image

        p = Path(image)
        if not p.is_file():
            raise DecalmapsError(f"{name}: file not found: {p}" if not p.exists() else f"{name}: {p} is not a file")
        try:
            with warnings.catch_warnings():  # the size check below says what to do
                warnings.simplefilter("ignore", Image.DecompressionBombWarning)
                im = Image.open(p)
            with im:
                if im.size[0] * im.size[1] > MAX_IMAGE_PIXELS:
                    raise DecalmapsError(
                        f"{name}: {p} is {im.size[0]}x{im.size[1]} pixels, more than {MAX_IMAGE_PIXELS:,}; shrink it first"
                    )
                return np.asarray(im.convert("RGBA"), dtype=np.uint8).copy()
        except DecalmapsError:
            raise
        except Exception as exc:
            raise DecalmapsError(f"{name}: cannot read {p}: {exc}") from None
    arr = np.asarray(image) if not isinstance(image, np.ndarray) else image
    if arr.dtype.kind not in "biuf" or arr.ndim != 3 or arr.shape[2] not in (3, 4) or min(arr.shape[:2]) < 1:
        raise DecalmapsError(f"{name} must be a file or an (h, w, 3|4) array of numbers, got {arr.dtype} {arr.shape}")
    if arr.shape[0] * arr.shape[1] > MAX_IMAGE_PIXELS:
        raise DecalmapsError(f"{name} has {arr.shape[0] * arr.shape[1]:,} pixels, more than {MAX_IMAGE_PIXELS:,}")
    if arr.dtype == np.uint8:
        out = arr.copy()
    else:
        f = arr.astype(np.float64)
        if not np.isfinite(f).all() or f.min() < 0 or f.max() > 1:
            raise DecalmapsError(f"{name}: float images must hold values in [0, 1]")
        out = np.round(f * 255).astype(np.uint8)
    if out.shape[2] == 3:
        out = np.concatenate([out, np.full(out.shape[:2] + (1,), 255, np.uint8)], axis=2)
    return out


def _premultiplied_mips(rgba: np.ndarray) -> list[np.ndarray]:
    """Premultiplied RGBA8 mip chain by 2x2 box filtering (an odd last row or column is dropped,
    as WebGPU's level sizes floor)."""
    a = rgba[..., 3:4].astype(np.uint16)
    level = np.concatenate([(rgba[..., :3] * a + 127) // 255, a], axis=2).astype(np.uint16)
    levels = [level.astype(np.uint8)]
    while max(level.shape[:2]) > 1:
        h, w = max(level.shape[0] // 2, 1), max(level.shape[1] // 2, 1)
        if level.shape[0] == 1:
            level = np.repeat(level, 2, axis=0)
        if level.shape[1] == 1:
            level = np.repeat(level, 2, axis=1)
        q = level[: 2 * h, : 2 * w]
        level = (q[0::2, 0::2] + q[1::2, 0::2] + q[0::2, 1::2] + q[1::2, 1::2] + 2) >> 2
        levels.append(level.astype(np.uint8))
    return levels


@dataclass(frozen=True)
class ImageDescription:
    image: np.ndarray  # (h, w, 4) uint8 straight RGBA, row 0 at the top
    uv: np.ndarray | None  # (n_vertices, 2) float32 texture coordinates, or None for lat/lon
    center: np.ndarray  # the globe's centre (lat/lon), surface coordinates
    opacity: float

    def mip_levels(self) -> list[np.ndarray]:
        """What the GPU stores: premultiplied RGBA8 levels, level 0 first, row 0 at the top."""
        return _premultiplied_mips(self.image)

    def coords_at(self, points: np.ndarray, triangles=None, face=None, bary=None) -> np.ndarray:
        """Image coordinates (s, t) in [0, 1], t = 0 at the top row, of surface points: the numpy
        twin of ``render/wgsl/image.wgsl``'s ``image_coord``."""
        if self.uv is None:
            d = np.asarray(points, np.float64) - self.center
            lat = np.arcsin(np.clip(d[:, 2] / np.linalg.norm(d, axis=1), -1, 1))
            lon = np.arctan2(d[:, 1], d[:, 0])
            return np.column_stack([(lon + np.pi) / (2 * np.pi), 0.5 - lat / np.pi])
        uv = np.einsum("nk,nkd->nd", bary, self.uv[triangles[face]].astype(np.float64))
        return np.column_stack([uv[:, 0], 1.0 - uv[:, 1]])


@declared
class ImageLayer(Layer):
    """An image draped over the surface.

    Parameters
    ----------
    image : path or (h, w, 3|4) array
        PNG / JPEG file, or pixels (uint8, or float in [0, 1]); row 0 is the top.
    uv : "latlon" or (n_vertices, 2) array
        Texture coordinates per vertex (OBJ convention: v = 0 at the image's bottom), or
        ``"latlon"``: an equirectangular image on a globe (longitude -180..180 left to right,
        latitude 90..-90 top to bottom) about ``center``.
    center : (x, y, z)
        The globe's centre for ``uv="latlon"``; the origin by default, as for geographic placement.
    opacity : float

    Examples
    --------
    >>> import numpy as np
    >>> layer = ImageLayer(np.zeros((4, 8, 3), np.uint8), uv="latlon", opacity=0.5)
    >>> layer.image.shape, layer.opacity
    ((4, 8, 4), 0.5)
    """

    _OPTIONS = "ImageLayer"

    def _check_image(self, value):
        img = load_rgba8(value)
        img.flags.writeable = False
        return img

    def _check_uv(self, value):
        if isinstance(value, str):
            if value != "latlon":
                raise DecalmapsError(f"uv must be 'latlon' or an (n_vertices, 2) array, got {value!r}")
            return value
        arr = float_array("uv", value, "'latlon' or an (n_vertices, 2) array")
        if arr.ndim != 2 or arr.shape[1] != 2 or not np.isfinite(arr).all():
            raise DecalmapsError(f"uv must be 'latlon' or a finite (n_vertices, 2) array, got shape {arr.shape}")
        return arr.copy()

    def _check_center(self, value):
        c = float_array("center", value, "a point (x, y, z)")
        if c.shape != (3,) or not np.isfinite(c).all():
            raise DecalmapsError(f"center must be a finite (x, y, z), got {value!r}")
        return c.copy()

    def _describe(self, surface) -> ImageDescription:
        uv = None
        if not isinstance(self.uv, str):
            if len(self.uv) != surface.n_vertices:
                raise DecalmapsError(f"uv has {len(self.uv)} rows for {surface.n_vertices} vertices")
            uv = self.uv.astype(np.float32)
        return ImageDescription(self.image, uv, self.center, self.opacity)

    def __repr__(self):
        h, w = self.image.shape[:2]
        return f"ImageLayer({w}x{h}, uv={'latlon' if isinstance(self.uv, str) else 'per vertex'})"
