"""Halos: a soft shadow under a decal layer (paper Sec. 5.2)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...core.colors import to_rgba
from ...core.errors import DecalmapsError
from ...decals.decalmap import DecalMap

__all__ = ["Halo"]


@dataclass(frozen=True)
class Halo:
    """A soft shadow drawn under a decal layer: it separates decals from what lies beneath them,
    like an unsharp mask.

    All halos of a layer are drawn before its decals, so a halo never covers a decal.

    Parameters
    ----------
    color : colour
        The halo's colour.
    opacity : float
        Its opacity at the decal's edge.
    width : float
        How far the halo reaches beyond each decal, as a fraction of its radius.
    blur : float
        The Gaussian blur, as a fraction of the radius.

    Examples
    --------
    >>> Halo(opacity=0.4).width
    0.2
    """

    color: object = "black"
    opacity: float = 0.5
    width: float = 0.2
    blur: float = 0.12

    def __post_init__(self):
        to_rgba(self.color, name="Halo.color")
        if not 0 <= self.opacity <= 1:
            raise DecalmapsError(f"Halo.opacity must be in [0, 1], got {self.opacity}")
        if not (0 <= self.width <= 2 and 0 <= self.blur <= 1):
            raise DecalmapsError(f"Halo.width must be in [0, 2] and blur in [0, 1], got {self.width}, {self.blur}")

    def decal_map(self, decal_map: DecalMap) -> DecalMap:
        """The halo's images: each image's alpha shrunk into the halo's margin and blurred."""
        from PIL import Image
        from scipy.ndimage import gaussian_filter

        size = decal_map.size
        inner = max(2, int(round(size / (1.0 + self.width))))
        pad = (size - inner) // 2
        images = []
        for img in decal_map.images:
            a = np.asarray(Image.fromarray(np.ascontiguousarray(img[..., 3])).resize((inner, inner), Image.BILINEAR))
            canvas = np.zeros((size, size), np.float32)
            canvas[pad : pad + inner, pad : pad + inner] = a
            blurred = gaussian_filter(canvas, sigma=max(self.blur * size / 2.0, 0.5))
            alpha = np.clip(blurred * 1.6, 0.0, 1.0)
            images.append(np.dstack([np.ones((size, size, 3), np.float32), alpha]))
        return DecalMap(images, size=size)
