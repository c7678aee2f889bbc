"""Movies over the time steps of a scene's timeline (``decalmaps animate GRID --steps ...``).

One colour range holds for the whole movie - the range of each colour-mapped attribute over every
step shown, unless the layer has its own ``clim`` - so a colour means the same value in every
frame; a range per frame would show each step's contrast and hide the change between steps.
Each frame carries its step's label (a restart's report date) at the top, drawn after the frames
come back, so frames from Dask workers and serial ones are the same pixels.
"""

from __future__ import annotations

import numpy as np

from ..core.errors import DecalmapsError

__all__ = ["parse_steps", "fix_step_clims", "label_frame"]


def parse_steps(text: str, n_steps: int, *, what: str = "--steps") -> list[int]:
    """The 0-based steps ``all``, ``A:B`` (A to B, both included) or ``A,B,C`` name, checked
    against the ``n_steps`` a timeline has.

    >>> parse_steps("all", 3), parse_steps("1:3", 5), parse_steps("4,0", 5)
    ([0, 1, 2], [1, 2, 3], [4, 0])
    """
    text = str(text).strip()
    if n_steps < 2:
        raise DecalmapsError(f"{what}: the scene has no time steps (a reservoir grid with restart steps has them)")
    try:
        if text == "all":
            steps = list(range(n_steps))
        elif ":" in text:
            a, _, b = text.partition(":")
            lo, hi = int(a) if a.strip() else 0, int(b) if b.strip() else n_steps - 1
            steps = list(range(lo, hi + 1))
        else:
            steps = [int(x) for x in text.split(",")]
    except ValueError:
        raise DecalmapsError(f"{what}: expected all, FIRST:LAST or S,S,... (0-based steps), got {text!r}") from None
    if not steps:
        raise DecalmapsError(f"{what} {text}: the last step is before the first")
    bad = [k for k in steps if not 0 <= k < n_steps]
    if bad:
        raise DecalmapsError(f"{what}: step {bad[0]} outside 0..{n_steps - 1}")
    return steps


def fix_step_clims(scene, steps) -> None:
    """Give every continuous colour-map layer without a ``clim`` the range of its attribute over
    ``steps`` of the scene's timeline (in place: ``scene.at_step`` shares the layers)."""
    from ..scene.layers import ColormapLayer
    from ..scene.layers.mapping import magnitude, value_range

    surfaces = [scene.timeline.surface_at(k) for k in steps]
    for layer in scene.layers:
        if not isinstance(layer, ColormapLayer) or layer.clim is not None or layer.categorical:
            continue
        name = layer.scalars
        if name not in surfaces[0] or surfaces[0][name].kind == "categorical":
            continue
        values = np.concatenate([np.ravel(magnitude(s[name], s[name].values)) for s in surfaces])
        layer.clim = value_range(values.astype(np.float64), None, name, layer.norm)


def label_frame(frame, text: str) -> np.ndarray:
    """A copy of ``frame`` (uint8 RGB or RGBA) with ``text`` in a white box at its top centre,
    where no legend corner is; the text's size follows the frame's height."""
    from PIL import Image, ImageDraw, ImageFont

    arr = np.asarray(frame)
    im = Image.fromarray(arr)
    px = max(10, round(arr.shape[0] * 0.045))
    font = ImageFont.load_default(size=px)
    draw = ImageDraw.Draw(im)
    x0, y0, x1, y1 = draw.textbbox((0, 0), text, font=font)
    pad = max(2, px // 4)
    left = (arr.shape[1] - (x1 - x0)) // 2 - pad
    box = (left, pad, left + (x1 - x0) + 2 * pad, pad + (y1 - y0) + 2 * pad)
    draw.rectangle(
        box, fill=(255, 255, 255, 255)[: len(im.getbands())], outline=(90, 90, 90, 255)[: len(im.getbands())]
    )
    draw.text((left + pad - x0, 2 * pad - y0), text, font=font, fill=(0, 0, 0, 255)[: len(im.getbands())])
    return np.asarray(im)
