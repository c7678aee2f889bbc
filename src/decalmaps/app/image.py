"""Image output: PNG (and JPEG, TIFF, WebP, BMP) files from rendered arrays, written atomically.

RGBA images are written as they are where the format keeps alpha (PNG, TIFF, WebP); for JPEG and
BMP they are composited over a background colour (white by default) first.

:func:`save_figure` renders a scene with its legend at exactly the size asked for: an image file,
or for papers an SVG or PDF in which the render is embedded pixel for pixel and the legend is
vector text and patches (SVG text stays ``<text>``, editable and searchable).
"""

from __future__ import annotations

import numpy as np

from ..core.errors import DecalmapsError
from ..core.output import atomic_write, check_output

__all__ = [
    "save_png",
    "save_image",
    "save_figure",
    "png_bytes",
    "check_image_path",
    "check_figure_path",
    "IMAGE_FORMATS",
    "VECTOR_FORMATS",
]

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


#: vector figures: the render as an embedded image, the legend as text
VECTOR_FORMATS = (".svg", ".pdf")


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


def check_figure_path(path, what: str = "output"):
    """Check a figure path before rendering: an image format or a vector one (.svg, .pdf)."""
    return check_output(path, suffixes=(*IMAGE_FORMATS, *VECTOR_FORMATS), what=what)


def _vector_rc():
    # text stays text: <text> in SVG, a real font in PDF (Type 42), never outlines
    return {"svg.fonttype": "none", "pdf.fonttype": 42, "svg.image_inline": True}


def save_composition(comp, path, *, metadata: dict | None = None) -> str:
    """Write a :class:`decalmaps.app.legend.Composition` in the format the extension names."""
    p = check_figure_path(path)
    if p.suffix.lower() not in VECTOR_FORMATS:
        return save_image(comp.raster(), p, metadata=metadata)
    import io

    import matplotlib

    fmt = p.suffix.lower()[1:]
    meta = {"Creator": "decalmaps"}
    for k, v in (metadata or {}).items():
        if fmt == "pdf" and k in ("Title", "Author", "Subject", "Keywords"):
            meta[k] = str(v)
    buf = io.BytesIO()
    with matplotlib.rc_context(_vector_rc()):
        fig = comp.figure()
        fig.savefig(buf, format=fmt, dpi=fig.dpi, metadata=meta, facecolor=fig.get_facecolor())
    with atomic_write(p) as fh:
        fh.write(buf.getvalue())
    return str(p)


def save_figure(
    scene,
    path,
    *,
    width: int = 1280,
    height: int = 1024,
    legend=True,
    camera=None,
    renderer=None,
    ssaa: int = 1,
    edge_aa: bool = True,
    metadata: dict | None = None,
    furniture="auto",
) -> str:
    """Render ``scene`` and write it with its legend as a figure of exactly ``width`` x ``height``.

    Parameters
    ----------
    path : str or Path
        ``.png`` (or another image format) or ``.svg`` / ``.pdf``: the render embedded at its
        pixel size, the legend as vector text.
    legend : bool or str
        ``True`` (the corner over the least surface), ``False``, or a place:
        ``"upper right"``, ``"upper left"``, ``"lower left"``, ``"lower right"``,
        ``"outside right"``, ``"outside left"`` (the render gets the width that remains).
    renderer : Renderer, optional
        Reused (resized as needed) instead of a new one.
    furniture : "auto", bool
        A north arrow and a scale bar in the lower left corner (:mod:`decalmaps.app.furniture`):
        ``"auto"`` where the data has East and North axes (reservoir grids, horizons, wells).

    Examples
    --------
    Not run in the tests: it writes a file where the doctest runs.

    >>> dm.save_figure(scene, "figure.pdf", width=1200, height=900, legend="lower left")  # doctest: +SKIP
    """
    from . import furniture as furn
    from .legend import check_loc, compose

    check_figure_path(path)
    loc = check_loc(legend) if legend is not False else None
    with_furniture = furn.wanted(scene, furniture)
    state = {"r": renderer}

    def render(w, h):
        from ..render import Renderer

        r = state["r"]
        if r is None:
            r = state["r"] = Renderer(width=w, height=h, ssaa=ssaa, edge_aa=edge_aa)
        elif (r.width, r.height) != (w, h):
            r.resize(w, h)
        img = r.render(scene, camera=camera)
        if with_furniture:  # the camera the renderer drew with: refitted to this frame's shape
            img = furn.draw_furniture(img, scene, camera or scene.camera.for_aspect(w / h))
        if loc != "best":
            return img
        face = r.read_gbuffer()["face"] >= 0  # the surface pixels, whatever their colour
        if face.shape != img.shape[:2]:  # supersampled: a pixel is covered if any subsample is
            s = face.shape[0] // img.shape[0]
            face = face[: img.shape[0] * s, : img.shape[1] * s].reshape(img.shape[0], s, img.shape[1], s).any((1, 3))
        return img, face

    try:
        avoid = (furn.FURNITURE_CORNER,) if with_furniture else ()
        comp = compose(scene, width, height, render, loc=loc or "best", items=None if loc else [], avoid=avoid)
        return save_composition(comp, path, metadata=metadata)
    finally:
        if renderer is None and state["r"] is not None:
            state["r"].release()
