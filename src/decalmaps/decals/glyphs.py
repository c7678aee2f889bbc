"""Procedural decal images drawn from signed distance functions, anti-aliased at any size.

Each function returns an (size, size, 4) float32 RGBA image with straight (not premultiplied)
alpha, in PNG orientation: row 0 is the top of the image, which lands at v = 1 on the surface,
so an image looks on the surface as it looks in a viewer when the surface is seen from the side
its normals point to. Glyph coordinates are x to the right (along u_c) and y up (along v_c),
both in [-1, 1]; arrows point along +x, i.e. along the decal's orientation vector.

Anti-aliasing: coverage = clamp(0.5 - sdf / pixel, 0, 1), one pixel of smooth edge at the size
drawn; the mip chain of the decal map keeps edges smooth when the decal is small on screen.
"""

from __future__ import annotations

import numpy as np

from ..core.colors import to_rgba
from ..core.errors import DecalmapsError

__all__ = [
    "arrow",
    "disc",
    "rings",
    "checkerboard",
    "brush",
    "sphere_normal",
    "lightning",
    "uv_image",
    "GLYPHS",
    "glyph",
]


def _grid(size: int):
    if not isinstance(size, (int, np.integer)) or size < 4:
        raise DecalmapsError(f"size must be an integer >= 4, got {size!r}")
    c = (np.arange(size) + 0.5) / size * 2.0 - 1.0
    x, y = np.meshgrid(c, -c)  # row 0 is the top: y = +1
    return x, y, 2.0 / size


def _coverage(sdf, px):
    return np.clip(0.5 - sdf / px, 0.0, 1.0)


def _paint(sdf, px, color, edge_color=None, edge_width=0.08):
    """Fill where sdf < 0 with ``color``, with an optional outline of ``edge_width``."""
    fill = np.array(to_rgba(color), dtype=np.float32)
    out = np.zeros(sdf.shape + (4,), dtype=np.float32)
    cov = _coverage(sdf, px)
    if edge_color is None:
        out[..., :3] = fill[:3]
        out[..., 3] = cov * fill[3]
        return out
    edge = np.array(to_rgba(edge_color, name="edge_color"), dtype=np.float32)
    inner = _coverage(sdf + edge_width, px)  # inside the outline
    rgb = inner[..., None] * fill[:3] + (1 - inner[..., None]) * edge[:3]
    out[..., :3] = rgb
    out[..., 3] = cov * (inner * fill[3] + (1 - inner) * edge[3])
    return out


def _box(x, y, cx, cy, hx, hy):
    qx, qy = np.abs(x - cx) - hx, np.abs(y - cy) - hy
    outside = np.hypot(np.maximum(qx, 0), np.maximum(qy, 0))
    return outside + np.minimum(np.maximum(qx, qy), 0.0)


def _convex(x, y, pts):
    """Signed distance (exact near edges) to a convex counter-clockwise polygon."""
    d = np.full(x.shape, -np.inf)
    n = len(pts)
    for i in range(n):
        (ax, ay), (bx, by) = pts[i], pts[(i + 1) % n]
        ex, ey = bx - ax, by - ay
        length = np.hypot(ex, ey)
        nx, ny = ey / length, -ex / length  # outward normal of a CCW edge
        d = np.maximum(d, (x - ax) * nx + (y - ay) * ny)
    return d


def arrow(
    *,
    size: int = 128,
    color="white",
    edge_color=None,
    shaft_width: float = 0.28,
    head_width: float = 0.9,
    head_length: float = 0.7,
) -> np.ndarray:
    """An arrow along +x from -0.9 to 0.9.

    Examples
    --------
    >>> arrow(size=32).shape
    (32, 32, 4)
    """
    x, y, px = _grid(size)
    tip, tail = 0.9, -0.9
    base = tip - head_length
    shaft = _box(x, y, 0.5 * (tail + base + 0.05), 0.0, 0.5 * (base + 0.05 - tail), shaft_width / 2)
    head = _convex(x, y, [(base, -head_width / 2), (tip, 0.0), (base, head_width / 2)])
    return _paint(np.minimum(shaft, head), px, color, edge_color)


def disc(*, size: int = 128, color="white", edge_color=None, radius: float = 0.9) -> np.ndarray:
    """A filled disc."""
    x, y, px = _grid(size)
    return _paint(np.hypot(x, y) - radius, px, color, edge_color)


def rings(*, size: int = 128, color="white", n: int = 3, width: float = 0.12, fill=None) -> np.ndarray:
    """``n`` concentric rings out to radius 0.95 (an earthquake glyph), optionally on a filled disc."""
    if n < 1:
        raise DecalmapsError(f"rings: n must be >= 1, got {n}")
    x, y, px = _grid(size)
    rho = np.hypot(x, y)
    radii = np.linspace(0.95 - width / 2, 0.95 / n, n) if n > 1 else np.array([0.95 - width / 2])
    sdf = np.min([np.abs(rho - r) - width / 2 for r in radii], axis=0)
    ring = _paint(sdf, px, color)
    if fill is None:
        return ring
    under = _paint(rho - 0.95, px, fill)
    return _over(ring, under)


def _over(top, bottom):
    a = top[..., 3:4] + bottom[..., 3:4] * (1 - top[..., 3:4])
    rgb = top[..., :3] * top[..., 3:4] + bottom[..., :3] * bottom[..., 3:4] * (1 - top[..., 3:4])
    out = np.concatenate([np.where(a > 0, rgb / np.maximum(a, 1e-12), 0.0), a], axis=-1)
    return out.astype(np.float32)


def checkerboard(*, size: int = 128, n: int = 8, colors=("black", "white")) -> np.ndarray:
    """An ``n`` x ``n`` checkerboard over the whole square, box-filtered at the cell edges."""
    x, y, px = _grid(size)
    c0, c1 = (np.array(to_rgba(c), dtype=np.float32) for c in colors)

    # anti-aliased square wave: product of two smooth +-1 waves
    def wave(t):
        s = (t + 1.0) * n / 2.0  # cells in [0, n)
        frac = s - np.floor(s)
        dist = (np.minimum(frac, 1 - frac)) * 2.0 / n  # distance to the nearest cell edge
        sign = np.where(np.floor(s) % 2 == 0, 1.0, -1.0)
        return sign * np.clip(dist / px * 2.0, 0.0, 1.0)

    w = 0.5 + 0.5 * wave(x) * wave(y)
    return ((1 - w)[..., None] * c0 + w[..., None] * c1).astype(np.float32)


def brush(*, size: int = 128, color="white", seed: int = 0, bristles: int = 9) -> np.ndarray:
    """A tapered brush stroke along x with bristle streaks (for LIC-like flow pictures)."""
    x, y, px = _grid(size)
    half = 0.32 * np.sqrt(np.clip(1.0 - (x / 0.92) ** 2, 0.0, 1.0))  # tapered width
    sdf = np.abs(y) - half
    sdf = np.where(np.abs(x) > 0.92, np.maximum(sdf, np.abs(x) - 0.92), sdf)
    img = _paint(sdf, px, color)
    rng = np.random.default_rng(seed)
    phase = rng.uniform(0, 2 * np.pi, bristles)
    amp = rng.uniform(0.1, 0.3, bristles)
    streak = (
        1.0
        - np.sum(
            [a * (0.5 + 0.5 * np.cos((k + 3) * np.pi * y / 0.35 + ph)) for k, (a, ph) in enumerate(zip(amp, phase))],
            axis=0,
        )
        / bristles
    )
    img[..., :3] *= np.clip(streak, 0.55, 1.0)[..., None]
    return img


def sphere_normal(*, size: int = 128, radius: float = 0.9) -> np.ndarray:
    """Normal map of a hemisphere (a grain, a bump): RGB = 0.5 + 0.5 n, alpha its disc."""
    x, y, px = _grid(size)
    rx, ry = x / radius, y / radius
    z = np.sqrt(np.clip(1.0 - rx * rx - ry * ry, 0.0, 1.0))
    n = np.stack([rx * (z > 0), ry * (z > 0), np.where(z > 0, z, 1.0)], axis=-1)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    out = np.concatenate([0.5 + 0.5 * n, _coverage(np.hypot(x, y) - radius, px)[..., None]], axis=-1)
    return out.astype(np.float32)


def lightning(*, size: int = 128, color="white", edge_color=None, fill=None) -> np.ndarray:
    """A lightning bolt (the nuclear-plant glyph of the paper's Fig. 11), optionally on a disc."""
    x, y, px = _grid(size)
    upper = _convex(x, y, [(-0.42, -0.02), (0.14, -0.02), (0.38, 0.85), (0.05, 0.85)])  # counter-clockwise
    lower = _convex(x, y, [(-0.38, -0.85), (-0.05, -0.85), (0.42, 0.08), (-0.14, 0.08)])
    bolt = _paint(np.minimum(upper, lower), px, color, edge_color)
    if fill is None:
        return bolt
    return _over(bolt, _paint(np.hypot(x, y) - 0.95, px, fill))


def uv_image(*, size: int = 256) -> np.ndarray:
    """A debug decal whose red and green channels are its own (u, v) at each texel centre."""
    c = (np.arange(size) + 0.5) / size
    u, v = np.meshgrid(c, c[::-1])  # PNG orientation: row 0 is v = 1 - 0.5/size
    return np.stack([u, v, np.zeros_like(u), np.ones_like(u)], axis=-1).astype(np.float32)


GLYPHS = {
    "arrow": arrow,
    "disc": disc,
    "rings": rings,
    "checkerboard": checkerboard,
    "brush": brush,
    "sphere_normal": sphere_normal,
    "lightning": lightning,
    "uv": uv_image,
}


def glyph(name: str, **kwargs) -> np.ndarray:
    """A procedural decal image by name (one of :data:`GLYPHS`)."""
    try:
        fn = GLYPHS[name]
    except KeyError:
        raise DecalmapsError(f"unknown glyph {name!r}; known: {', '.join(GLYPHS)}") from None
    return fn(**kwargs)
