"""Text as decals: a glyph atlas rasterised from a shipped font, the layout of strings into
glyph decals, and the on-screen declutter that keeps the labels of highest priority.

A label is a row of glyph decals, one per character, so text follows the surface like any
decal and is drawn by the decal passes unchanged. Every glyph image is one square *cell* of the
atlas (a :class:`~decalmaps.DecalMap` image): the font's line (ascent + descent) centred
vertically, the glyph's advance box centred horizontally, white with the coverage as alpha (a
tint colours it). A glyph decal's diameter is the cell's size; its centre sits at the middle of
its advance along the label, so neighbouring cells overlap where their glyphs do not.

The font is DejaVu Sans, shipped with matplotlib (a dependency), rasterised with Pillow's
FreeType; no font file is added to the package.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numba
import numpy as np

from ..core.errors import DecalmapsError
from ..core.limits import check_memory
from .decalmap import DecalMap

__all__ = ["font_path", "GlyphAtlas", "glyph_atlas", "TextLayout", "layout", "declutter"]

#: font size as a fraction of the cell: DejaVu's line (ascent + descent = 1.19 em) fills 93%
FONT_FRACTION = 0.78


def font_path() -> Path:
    """DejaVu Sans as shipped by matplotlib."""
    import matplotlib

    p = Path(matplotlib.get_data_path()) / "fonts" / "ttf" / "DejaVuSans.ttf"
    if not p.is_file():  # pragma: no cover - a broken matplotlib install
        raise DecalmapsError(f"the label font is missing: {p} (reinstall matplotlib)")
    return p


@dataclass(frozen=True)
class GlyphAtlas:
    """Glyph cells of a set of characters: ``decal_map`` holds one image per character (in
    ``chars`` order), ``advance`` each character's advance in cells (space included, without an
    image)."""

    chars: str
    decal_map: DecalMap
    advance: dict

    def index(self, ch: str) -> int:
        return self.chars.index(ch)


@lru_cache(maxsize=16)
def glyph_atlas(chars: str, size: int = 64) -> GlyphAtlas:
    """The atlas of the distinct non-space characters of ``chars`` (cached)."""
    from PIL import Image, ImageDraw, ImageFont

    font = ImageFont.truetype(str(font_path()), max(int(round(size * FONT_FRACTION)), 4))
    ascent, descent = font.getmetrics()
    top = (size - (ascent + descent)) / 2.0
    glyphs = "".join(sorted({c for c in chars if not c.isspace()}))
    if not glyphs:
        raise DecalmapsError("labels have no characters to draw (only spaces)")
    check_memory(len(glyphs) * size * size * 16 * 4, f"a glyph atlas of {len(glyphs):,} characters at {size}x{size}")
    images, advance = [], {" ": font.getlength(" ") / size}
    for ch in glyphs:
        width = font.getlength(ch)
        cell = Image.new("L", (size, size), 0)
        ImageDraw.Draw(cell).text(((size - width) / 2.0, top), ch, font=font, fill=255, anchor="la")
        alpha = np.asarray(cell, np.float32) / 255.0
        rgba = np.ones((size, size, 4), np.float32)
        rgba[..., 3] = alpha
        images.append(rgba)
        advance[ch] = width / size
    return GlyphAtlas(glyphs, DecalMap(images, size=size), advance)


@dataclass(frozen=True)
class TextLayout:
    """Strings laid out as glyphs: per glyph its label, image and centre offset along the label
    (in cells, from the label's middle); per label its width in cells."""

    label: np.ndarray  # (g,) int64
    image: np.ndarray  # (g,) int64 index into the atlas
    offset: np.ndarray  # (g,) float64
    width: np.ndarray  # (n,) float64


def layout(texts, atlas: GlyphAtlas) -> TextLayout:
    """Glyphs of ``texts`` left to right, each label centred on its anchor (no kerning)."""
    label, image, offset, width = [], [], [], []
    for i, text in enumerate(texts):
        adv = np.array([atlas.advance.get(c, atlas.advance[" "]) for c in text], np.float64)
        total = float(adv.sum())
        centres = np.cumsum(adv) - adv / 2 - total / 2
        for c, x in zip(text, centres):
            if not c.isspace():
                label.append(i)
                image.append(atlas.index(c))
                offset.append(x)
        width.append(total)
    return TextLayout(
        np.asarray(label, np.int64), np.asarray(image, np.int64), np.asarray(offset, np.float64), np.asarray(width)
    )


@numba.njit(cache=True)
def _declutter(boxes, order, cell):  # pragma: no cover - compiled
    n = boxes.shape[0]
    keep = np.zeros(n, np.bool_)
    # a grid of cell x cell pixel bins, each holding the kept boxes that touch it
    x0 = np.floor(boxes[:, 0] / cell).astype(np.int64)
    y0 = np.floor(boxes[:, 1] / cell).astype(np.int64)
    x1 = np.floor(boxes[:, 2] / cell).astype(np.int64)
    y1 = np.floor(boxes[:, 3] / cell).astype(np.int64)
    gx0, gy0 = x0.min() if n else 0, y0.min() if n else 0
    gw, gh = (x1.max() - gx0 + 1) if n else 1, (y1.max() - gy0 + 1) if n else 1
    head = -np.ones(gw * gh, np.int64)
    nxt = np.empty(0, np.int64)
    item = np.empty(0, np.int64)
    count = 0
    for k in range(n):
        i = order[k]
        clash = False
        for gy in range(y0[i] - gy0, y1[i] - gy0 + 1):
            for gx in range(x0[i] - gx0, x1[i] - gx0 + 1):
                e = head[gy * gw + gx]
                while e >= 0 and not clash:
                    j = item[e]
                    if (
                        boxes[j, 0] < boxes[i, 2]
                        and boxes[i, 0] < boxes[j, 2]
                        and boxes[j, 1] < boxes[i, 3]
                        and boxes[i, 1] < boxes[j, 3]
                    ):
                        clash = True
                    e = nxt[e]
                if clash:
                    break
            if clash:
                break
        if clash:
            continue
        keep[i] = True
        cells = (y1[i] - y0[i] + 1) * (x1[i] - x0[i] + 1)
        if count + cells > item.shape[0]:
            grow = max(2 * item.shape[0], count + cells + 64)
            item2, nxt2 = np.empty(grow, np.int64), np.empty(grow, np.int64)
            item2[:count], nxt2[:count] = item[:count], nxt[:count]
            item, nxt = item2, nxt2
        for gy in range(y0[i] - gy0, y1[i] - gy0 + 1):
            for gx in range(x0[i] - gx0, x1[i] - gx0 + 1):
                item[count] = i
                nxt[count] = head[gy * gw + gx]
                head[gy * gw + gx] = count
                count += 1
    return keep


def declutter(boxes, priority, candidates=None) -> np.ndarray:
    """Which labels to show: greedily by descending priority (ties: the lower index first), a
    label is kept when its screen box ``(x0, y0, x1, y1)`` overlaps no kept label's box.

    Examples
    --------
    >>> boxes = np.array([[0, 0, 10, 4], [5, 1, 15, 5], [20, 0, 30, 4]], float)
    >>> declutter(boxes, np.array([1.0, 2.0, 0.0])).tolist()
    [False, True, True]
    """
    boxes = np.ascontiguousarray(boxes, np.float64)
    priority = np.asarray(priority, np.float64)
    idx = np.arange(len(boxes)) if candidates is None else np.flatnonzero(candidates)
    keep = np.zeros(len(boxes), bool)
    if len(idx) == 0:
        return keep
    sub = boxes[idx]
    order = np.lexsort((idx, -priority[idx]))
    size = np.median(np.maximum(sub[:, 2] - sub[:, 0], sub[:, 3] - sub[:, 1]))
    keep[idx] = _declutter(sub, order.astype(np.int64), max(float(size), 1.0))
    return keep
