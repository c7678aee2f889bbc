"""Map furniture for saved images: a north arrow and a scale bar, where the data has a north.

A reservoir grid, horizon or well is drawn in world coordinates whose map to the file's own
(East, North, depth) is the surface's :class:`~decalmaps.core.coords.DataCoords`. From it and the
camera of the frame this module finds where north points on the screen (the data's +North axis at
the view's target, projected) and how many pixels a round length in the file's unit spans at the
target's depth (a perspective view has no single scale: the bar is true at the point the camera
looks at, and says so in the docs). Both are drawn with matplotlib into the render before the
legend is laid over it, in the lower left corner, which the legend then avoids.

``furniture="auto"`` (the default of :func:`~decalmaps.app.image.save_figure` and ``decalmaps
render``) draws them when the surface's data axes are East and North, i.e. for reservoir data;
``True`` asks for them on any surface (the bar in the data's unit, the arrow along +y), ``False``
leaves them out.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.errors import DecalmapsError

__all__ = ["Furniture", "furniture_for", "draw_furniture", "check_furniture", "FURNITURE_CORNER"]

#: the corner the furniture takes (the legend's "best" place then chooses among the others)
FURNITURE_CORNER = "lower left"

_UNIT = {"metres": "m", "meters": "m", "metre": "m", "meter": "m", "feet": "ft", "foot": "ft", "km": "km"}


def check_furniture(value) -> str | bool:
    """``"auto"``, True or False (also "on" / "off" from a spec or the command line)."""
    if value in ("auto", None):
        return "auto"
    if value is True or value in ("on", "yes", "true"):
        return True
    if value is False or value in ("off", "no", "false"):
        return False
    raise DecalmapsError(f"furniture must be 'auto', 'on' or 'off' (or True / False), got {value!r}")


def wanted(scene, furniture) -> bool:
    """Whether ``scene`` gets furniture for the setting ``furniture``."""
    f = check_furniture(furniture)
    if f == "auto":
        return tuple(scene.surface.data_coords.axes[:2]) == ("East", "North")
    return bool(f)


@dataclass(frozen=True)
class Furniture:
    """What the furniture shows in one frame: the screen direction of north (unit (dx, dy),
    y down; None when the view looks along north) and the scale bar (its length in pixels and
    its label)."""

    north: tuple | None
    bar_px: float
    bar_label: str


def _nice_length(target: float) -> float:
    """The largest 1, 2 or 5 x 10^k at most ``target`` (> 0)."""
    k = np.floor(np.log10(target))
    for m in (5.0, 2.0, 1.0):
        if m * 10**k <= target:
            return float(m * 10**k)
    return float(10**k)


def _plain(length: float) -> str:
    """A round length as digits (a unit follows it, so no "k" suffix: "5000 m", "0.2 km")."""
    return f"{length:,.0f}" if length >= 1 else f"{length:g}"


def furniture_for(scene, camera, width: int, height: int) -> Furniture:
    """North and the scale bar of ``scene`` seen by ``camera`` in a ``width`` x ``height`` frame."""
    coords = scene.surface.data_coords
    m3 = coords.matrix[:3, :3]
    target = np.asarray(camera.target, np.float64)
    view = camera.view_matrix()
    aspect = width / height
    proj = camera.projection_matrix(aspect, 1e-3 * max(camera.distance, 1e-30), 1e3 * max(camera.distance, 1e-30))
    vp = proj @ view

    def screen(p):
        c = vp @ np.append(p, 1.0)
        return np.array([(c[0] / c[3] + 1) * 0.5 * width, (1 - c[1] / c[3]) * 0.5 * height])

    # north: the world direction that moves a point along the data's +North (+y) axis only
    north_world = np.linalg.solve(m3, np.array([0.0, 1.0, 0.0]))
    step = 0.05 * camera.distance / max(np.linalg.norm(north_world), 1e-300)
    d = screen(target + step * north_world) - screen(target)
    # looking (almost) straight along north: no arrow direction worth drawing
    north = tuple(d / np.linalg.norm(d)) if np.linalg.norm(d) > 1e-3 * height else None
    # the scale: world length across the screen at the target's depth, in the data's unit
    right_world = np.asarray(view[0, :3], np.float64)  # the camera's right axis in world
    px_per_world = height / (2.0 * np.tan(np.radians(camera.fov) / 2.0) * camera.distance)
    data_per_world = float(np.linalg.norm(m3 @ right_world))
    want_px = 0.18 * width
    length = _nice_length(want_px / px_per_world * data_per_world)
    unit = _UNIT.get(coords.units.lower(), coords.units)
    # a file that names no length unit gets a bar that says so rather than a bare number
    label = f"{_plain(length)} {unit}" if unit else f"{_plain(length)} (file units)"
    return Furniture(north, length / data_per_world * px_per_world, label)


def draw_furniture(image: np.ndarray, scene, camera, *, background=None) -> np.ndarray:
    """``image`` (h, w, 4) uint8 with the north arrow and scale bar drawn into its lower left
    corner (a new array; ``image`` is not changed)."""
    from matplotlib.patches import FancyArrow, Rectangle

    from .legend import _agg_rgba, _figure, _ink, legend_margin

    img = np.asarray(image)
    h, w = img.shape[:2]
    f = furniture_for(scene, camera, w, h)
    bg = tuple(scene.background) if background is None else background
    ink = _ink(bg)
    font = max(10.0, h / 46.0)
    margin = legend_margin(w, h)
    fig = _figure(w, h)
    fig.patch.set_alpha(0.0)

    def xy(px, py):  # pixels, y down -> figure fraction
        return px / w, 1.0 - py / h

    # the scale bar along the bottom, its label above it
    # the arrow's circle leaves room for its "N" in any direction
    x0, y0 = margin + 4.4 * font, h - margin - 0.9 * font
    bar_h = 0.35 * font
    cx, cy, r = margin + 2.1 * font, h - margin - 2.1 * font, 0.9 * font
    # on a semi-opaque box of the background's colour, like the legend, so it reads over the surface
    top, right = cy - 2.1 * font, x0 + f.bar_px + 0.8 * font
    box = Rectangle(xy(margin, h - margin), (right - margin) / w, (h - margin - top) / h, transform=fig.transFigure)
    box.set(facecolor=tuple(bg[:3]), alpha=0.8, lw=0, zorder=2)
    fig.add_artist(box)
    fig.add_artist(Rectangle(xy(x0, y0), f.bar_px / w, bar_h / h, transform=fig.transFigure, color=ink, lw=0, zorder=3))
    fig.text(
        *xy(x0 + f.bar_px / 2, y0 - bar_h - 0.25 * font),
        f.bar_label,
        ha="center",
        va="bottom",
        color=ink,
        fontsize=font * 72 / 100,
        zorder=4,
    )
    # the north arrow to the left of the bar
    if f.north is None:
        fig.text(*xy(cx, cy), "N \u2299", ha="center", va="center", color=ink, fontsize=font * 72 / 100)
    else:
        dx, dy = f.north
        tail = (cx - dx * r, cy - dy * r)
        fig.add_artist(
            FancyArrow(
                *xy(*tail),
                2 * r * dx / w,
                -2 * r * dy / h,
                width=0.18 * font / h,
                head_width=0.7 * font / h,
                head_length=0.7 * font / h,
                length_includes_head=True,
                transform=fig.transFigure,
                color=ink,
                lw=0,
                zorder=3,
            )
        )
        lx, ly = cx + dx * (r + 0.65 * font), cy + dy * (r + 0.65 * font)
        fig.text(*xy(lx, ly), "N", ha="center", va="center", color=ink, fontsize=font * 72 / 100, weight="bold")
    over = _agg_rgba(fig, w, h)
    a = over[..., 3:4].astype(np.float64) / 255.0
    out = img.astype(np.float64)
    out[..., :3] = over[..., :3] * a + out[..., :3] * (1.0 - a)
    out[..., 3:4] = 255.0 * a + out[..., 3:4] * (1.0 - a)
    return np.round(out).astype(np.uint8)
