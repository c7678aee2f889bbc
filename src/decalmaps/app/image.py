"""Image output: PNG files from rendered arrays."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..core.errors import DecalmapsError

__all__ = ["save_png"]


def save_png(image, path, *, metadata: dict | None = None) -> str:
    """Write an (h, w, 3|4) uint8 array as PNG, creating parent folders; returns the path."""
    from PIL import Image, PngImagePlugin

    arr = np.asarray(image)
    if arr.ndim != 3 or arr.shape[2] not in (3, 4) or arr.dtype != np.uint8:
        raise DecalmapsError(f"save_png needs an (h, w, 3|4) uint8 array, got {arr.shape} {arr.dtype}")
    p = Path(os.fspath(path))
    p.parent.mkdir(parents=True, exist_ok=True)
    info = PngImagePlugin.PngInfo()
    info.add_text("Software", "decalmaps")
    for k, v in (metadata or {}).items():
        info.add_text(str(k), str(v))
    Image.fromarray(arr).save(p, pnginfo=info)
    return str(p)
