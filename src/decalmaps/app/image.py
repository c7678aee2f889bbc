"""Image output: PNG (and JPEG, TIFF, WebP, BMP) files from rendered arrays, written atomically.

RGBA images are written as they are where the format keeps alpha (PNG, TIFF, WebP); for JPEG and
BMP they are composited over a background colour (white by default) first.
"""

from __future__ import annotations

import numpy as np

from ..core.errors import DecalmapsError
from ..core.output import atomic_write, check_output

__all__ = ["save_png", "save_image", "png_bytes", "check_image_path", "IMAGE_FORMATS"]

#: extension -> (Pillow format, keeps alpha)
IMAGE_FORMATS = {
    ".png": ("PNG", True),
    ".jpg": ("JPEG", False),
    ".jpeg": ("JPEG", False),
    ".tif": ("TIFF", True),
    ".tiff": ("TIFF", True),
    ".webp": ("WEBP", True),
    ".bmp": ("BMP", False),
}


def check_image_path(path, what: str = "output image"):
    """Check an image path before rendering (folder, permissions, a known extension)."""
    return check_output(path, suffixes=IMAGE_FORMATS, what=what)


def _checked(image) -> np.ndarray:
    arr = np.asarray(image)
    if arr.ndim != 3 or arr.shape[2] not in (3, 4) or arr.dtype != np.uint8:
        raise DecalmapsError(f"an image must be an (h, w, 3|4) uint8 array, got {arr.shape} {arr.dtype}")
    return arr


def _png_info(metadata):
    from PIL import PngImagePlugin

    info = PngImagePlugin.PngInfo()
    info.add_text("Software", "decalmaps")
    for k, v in (metadata or {}).items():
        info.add_text(str(k), str(v))
    return info


def png_bytes(image, *, metadata: dict | None = None) -> bytes:
    """An (h, w, 3|4) uint8 array as PNG bytes, for displays that take data, not files (a
    notebook's static image)."""
    import io

    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(_checked(image)).save(buf, format="PNG", pnginfo=_png_info(metadata))
    return buf.getvalue()


def save_image(image, path, *, metadata: dict | None = None, background=(255, 255, 255)) -> str:
    """Write an (h, w, 3|4) uint8 array to ``path`` in the format its extension names; returns
    the path. The file appears complete or not at all; an existing file is replaced only then."""
    from PIL import Image

    arr = _checked(image)
    p = check_image_path(path)
    fmt, alpha = IMAGE_FORMATS[p.suffix.lower()]
    if arr.shape[2] == 4 and not alpha:
        a = arr[..., 3:4].astype(np.float64) / 255.0
        arr = np.round(arr[..., :3] * a + np.asarray(background, np.float64) * (1.0 - a)).astype(np.uint8)
    kwargs = {}
    if fmt == "PNG":
        kwargs["pnginfo"] = _png_info(metadata)
    elif fmt == "JPEG":
        kwargs["quality"] = 95
    with atomic_write(p) as fh:
        Image.fromarray(arr).save(fh, format=fmt, **kwargs)
    return str(p)


def save_png(image, path, *, metadata: dict | None = None) -> str:
    """Write an (h, w, 3|4) uint8 array as an image (PNG for a .png path; other extensions as
    :func:`save_image`), creating parent folders; returns the path.

    Parameters
    ----------
    image : (h, w, 3) or (h, w, 4) uint8 array
    path : str or Path
    metadata : dict, optional
        Text entries of the PNG (e.g. ``{"Credits": ...}``).
    """
    return save_image(image, path, metadata=metadata)
