"""DecalMap: a 1D list or 2D grid of decal images and the rule that picks one from data.

Images are kept as float32 RGBA with straight alpha in PNG orientation (row 0 at the top).
:meth:`DecalMap.mip_levels` produces what the GPU stores: premultiplied alpha (so filtering
never bleeds the colour of transparent texels into edges), flipped so that texture row 0 is
v = 0, and a full mip chain by 2x2 box filtering.

Picking (quantised bins): for a 1D map of k images and a value s with range [lo, hi],
``index = clip(floor((s - lo) / (hi - lo) * k), 0, k - 1)``; a 2D map of shape (rows, cols)
picks the row from the first attribute and the column from the second, ``index = i * cols + j``.
Under a scale (:class:`~decalmaps.core.scales.Norm`, one per attribute) the bins are equal in
the scaled space: ``index = clip(floor(t * k), 0, k - 1)`` with ``t = norm.normalize(s, lo, hi)``,
so a log scale gives each decade the same number of images.
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path

import numpy as np

from ..core.errors import DecalmapsError
from ..core.limits import MAX_IMAGE_PIXELS, check_memory
from ..core.scales import Norm
from .glyphs import glyph

__all__ = ["DecalMap", "quantize"]


def _load_image(item, size: int, k: int) -> np.ndarray:
    from PIL import Image

    if isinstance(item, (str, os.PathLike)):
        p = Path(item)
        if not p.exists():
            raise DecalmapsError(f"decal image {k}: file not found: {p}")
        if p.is_dir():
            raise DecalmapsError(f"decal image {k}: {p} is a folder, not an image")
        try:
            with warnings.catch_warnings():  # the size check below is ours, with the fix in its words
                warnings.simplefilter("ignore", Image.DecompressionBombWarning)
                im = Image.open(p)
            with im:
                if im.size[0] * im.size[1] > MAX_IMAGE_PIXELS:  # checked on the header, before decoding
                    raise DecalmapsError(
                        f"decal image {k}: {p} is {im.size[0]}x{im.size[1]} pixels, more than "
                        f"{MAX_IMAGE_PIXELS:,}; decals are resampled to {size}x{size}, so "
                        f"shrink it first"
                    )
                img = im.convert("RGBA")
        except DecalmapsError:
            raise
        except Image.DecompressionBombError:
            raise DecalmapsError(
                f"decal image {k}: {p} has more than {MAX_IMAGE_PIXELS:,} pixels; decals are "
                f"resampled to {size}x{size}, so shrink it first"
            ) from None
        except Exception as exc:
            raise DecalmapsError(f"decal image {k}: cannot read {p}: {exc}") from exc
        arr = np.asarray(img, dtype=np.float32) / 255.0
    else:
        try:
            arr = np.asarray(item, dtype=np.float32) if not isinstance(item, np.ndarray) else item
        except (TypeError, ValueError):
            raise DecalmapsError(
                f"decal image {k} is neither an image array, a file nor a glyph name: {item!r}"
            ) from None
        if arr.dtype.kind not in "biuf":
            raise DecalmapsError(f"decal image {k} must hold numbers, got dtype {arr.dtype}")
        if arr.ndim != 3 or arr.shape[2] not in (3, 4):
            raise DecalmapsError(f"decal image {k} must be (h, w, 3) or (h, w, 4), got {arr.shape}")
        arr = arr.astype(np.float32) / (255.0 if arr.dtype == np.uint8 else 1.0)
        if not np.isfinite(arr).all():
            raise DecalmapsError(f"decal image {k} contains NaN or inf")
        if arr.shape[2] == 3:
            arr = np.concatenate([arr, np.ones(arr.shape[:2] + (1,), np.float32)], axis=2)
    if arr.shape[:2] != (size, size):
        # resample premultiplied, so transparent texels do not darken the edges
        pre = arr.copy()
        pre[..., :3] *= pre[..., 3:4]
        chans = [np.asarray(Image.fromarray(pre[..., c]).resize((size, size), Image.BICUBIC)) for c in range(4)]
        pre = np.clip(np.stack(chans, axis=-1), 0.0, 1.0)
        a = pre[..., 3:4]
        arr = np.concatenate([np.where(a > 1e-6, pre[..., :3] / np.maximum(a, 1e-6), 0), a], axis=-1)
    return np.clip(arr, 0.0, 1.0).astype(np.float32)


class DecalMap:
    """A set of decal images, 1D (a list) or 2D (a grid), picked per decal by data.

    Parameters
    ----------
    images : sequence
        RGBA / RGB arrays (float in [0, 1] or uint8), PNG paths, or glyph names
        (``"arrow"``, ``"rings"``, ...), all resampled to ``size`` x ``size``.
    shape : (rows, cols), optional
        Makes a 2D map of ``rows * cols`` images given row by row.
    size : int
        Texture size in texels (a power of two keeps the mip chain exact).

    Examples
    --------
    >>> import decalmaps as dm
    >>> m = dm.DecalMap([dm.glyphs.rings(color=c) for c in ("yellow", "orange", "red")])
    >>> m.n_images
    3
    """

    def __init__(self, images, *, shape=None, size: int = 128):
        if isinstance(images, (str, os.PathLike, np.ndarray)) and not (
            isinstance(images, np.ndarray) and images.ndim == 4
        ):
            images = [images]
        try:
            images = list(images)
        except TypeError:
            raise DecalmapsError(
                f"decals must be a glyph name, an image file or array, or a list of them; "
                f"got {type(images).__name__} {images!r}"
            ) from None
        if not images:
            raise DecalmapsError("a DecalMap needs at least one image")
        if isinstance(size, bool) or not isinstance(size, (int, np.integer)) or size < 4 or size > 4096:
            raise DecalmapsError(f"size must be in [4, 4096], got {size}")
        # float32 RGBA images, their stack and the mip chain (a third more), before any is made
        check_memory(len(images) * size * size * 16 * 3, f"a decal map of {len(images):,} images of {size}x{size}")
        loaded = []
        for k, item in enumerate(images):
            if isinstance(item, str) and not Path(item).suffix:
                item = glyph(item, size=size)
            loaded.append(_load_image(item, size, k))
        self.images = np.stack(loaded)
        self.images.flags.writeable = False
        if shape is None:
            shape = (len(loaded),)
        shape = tuple(int(s) for s in shape)
        if int(np.prod(shape)) != len(loaded) or len(shape) not in (1, 2):
            raise DecalmapsError(f"shape {shape} does not match {len(loaded)} images")
        self.shape = shape
        self.size = size

    @property
    def n_images(self) -> int:
        """Number of images in the map."""
        return self.images.shape[0]

    @property
    def ndim(self) -> int:
        """1 for a row of images picked by one attribute, 2 for a grid picked by two."""
        return len(self.shape)

    def mip_levels(self) -> list[np.ndarray]:
        """Premultiplied, v-flipped float32 mip chain, level 0 first, each (n, s, s, 4)."""
        pre = self.images[:, ::-1].copy()
        pre[..., :3] *= pre[..., 3:4]
        levels = [pre]
        while levels[-1].shape[1] > 1:
            a = levels[-1]
            h = a.shape[1] // 2
            a = a[:, : 2 * h, : 2 * h]
            levels.append(0.25 * (a[:, 0::2, 0::2] + a[:, 1::2, 0::2] + a[:, 0::2, 1::2] + a[:, 1::2, 1::2]))
        return levels

    def pick(self, *values, ranges, norms=None) -> np.ndarray:
        """Image index per decal from one (1D map) or two (2D map) value arrays, binned over
        ``ranges`` in the space of ``norms`` (one Norm per array; linear by default)."""
        if len(values) != self.ndim:
            raise DecalmapsError(
                f"a {self.ndim}D decal map needs {self.ndim} attributes to pick images, got {len(values)}"
            )
        norms = (None,) * self.ndim if norms is None else tuple(norms)
        idx = [quantize(v, n, rng, norm) for v, n, rng, norm in zip(values, self.shape, ranges, norms)]
        return idx[0] if self.ndim == 1 else idx[0] * self.shape[1] + idx[1]

    def __repr__(self) -> str:
        return f"DecalMap(shape={self.shape}, size={self.size})"


def quantize(values, n_bins: int, value_range, norm: Norm | None = None) -> np.ndarray:
    """Bin index in ``[0, n_bins)`` of each value over ``value_range = (lo, hi)``, the bins
    equal in the space of ``norm`` (linear by default)."""
    v = np.asarray(values, dtype=np.float64)
    if np.isnan(v).any():
        raise DecalmapsError(f"cannot pick decal images: {int(np.isnan(v).sum())} values are NaN")
    lo, hi = float(value_range[0]), float(value_range[1])
    if hi <= lo:
        return np.zeros(v.shape, dtype=np.int64)
    t = (Norm() if norm is None else norm).normalize(v, lo, hi)
    return np.clip(np.floor(t * n_bins), 0, n_bins - 1).astype(np.int64)
