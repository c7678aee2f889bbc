"""The label layer: text on the surface as glyph decals (``decalmaps.decals.text``), drawn by the
decal passes with a glyph atlas as the decal map.

What is fixed per surface (:meth:`LabelLayer.describe`): the anchors snapped to the surface,
their normals, each glyph's place along its label, and the surface's curvature along each
label. What follows the view (:meth:`LabelDescription.frame`, run by the renderer when the camera
or the zoom changes): each label turned to read left to right and upright on screen (its
tangent is the camera's right projected on the tangent plane), its glyphs spaced for the zoom
law's size and lowered onto the surface along the curvature, and the declutter: labels facing
away or off screen are hidden, and of labels whose screen boxes overlap only the one of highest
priority is shown.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...core.colors import to_rgba
from ...core.errors import DecalmapsError
from ...core.limits import BYTES_PER_DECAL, check_memory
from ...decals import placement, text
from ...decals.decalset import DecalSet, Samples
from ...decals.param import default_tangent
from .base import Layer, declared, float_array
from .decal import DecalDescription, halo_of
from .halo import Halo

__all__ = ["LabelLayer", "LabelDescription"]

#: the text's height on screen as a fraction of the glyph cell (for the declutter boxes)
TEXT_HEIGHT = 0.8


@dataclass(frozen=True)
class LabelDescription:
    decal: DecalDescription  # one decal per glyph, at the fit view; the renderer moves them per frame
    halo: DecalDescription | None
    anchor: np.ndarray  # (n, 3) surface points of the labels' middles
    normal: np.ndarray  # (n, 3)
    curvature: np.ndarray  # (n,) normal curvature along the label (> 0 bends towards the normal)
    glyph_label: np.ndarray  # (g,) label of each glyph
    glyph_offset: np.ndarray  # (g,) glyph centre from the label's middle, in cells
    width: np.ndarray  # (n,) label width in cells
    cell: float  # glyph cell size (world) at the fit view
    priority: np.ndarray  # (n,)
    opacity: float
    declutter: bool
    texts: tuple

    def frame(self, camera, width: int, height: int, scale: float = 1.0) -> dict:
        """The glyphs as this view shows them: ``center`` (g, 3), ``tangent`` (g, 3),
        ``opacity`` (g,), and ``shown`` (n,) which labels survive the declutter."""
        view = camera.view_matrix()
        right = view[0, :3]
        n = self.normal
        t = right - np.sum(right * n, axis=1, keepdims=True) * n
        length = np.linalg.norm(t, axis=1, keepdims=True)
        t = np.where(length > 1e-9, t / np.maximum(length, 1e-300), default_tangent(n))
        v = np.cross(n, t)
        cell = self.cell * scale
        x = self.glyph_offset * cell
        gl = self.glyph_label
        center = self.anchor[gl] + t[gl] * x[:, None] + n[gl] * (0.5 * self.curvature[gl] * x * x)[:, None]
        shown = self._visible(camera, view, width, height, t, v, cell)
        return {"center": center, "tangent": t[gl], "opacity": self.opacity * shown[gl], "shown": shown}

    def _visible(self, camera, view, width, height, t, v, cell) -> np.ndarray:
        eye = camera.position
        facing = np.sum(self.normal * (eye - self.anchor), axis=1) > 0
        proj = camera.projection_matrix(width / height, 1e-3, 1e3)
        half_w = (0.5 * self.width * cell)[:, None, None]
        half_h = 0.5 * TEXT_HEIGHT * cell
        corners = (
            self.anchor[:, None]
            + np.array([-1, 1, -1, 1])[None, :, None] * half_w * t[:, None]
            + np.array([-1, -1, 1, 1])[None, :, None] * half_h * v[:, None]
        )  # (n, 4, 3)
        h = np.concatenate([corners, np.ones(corners.shape[:2] + (1,))], axis=2) @ (proj @ view).T
        in_front = (h[..., 3] > 1e-12).all(axis=1)
        ndc = h[..., :2] / np.where(np.abs(h[..., 3:]) > 1e-12, h[..., 3:], 1.0)
        px = np.stack([(ndc[..., 0] + 1) * 0.5 * width, (1 - ndc[..., 1]) * 0.5 * height], axis=-1)
        boxes = np.concatenate([px.min(axis=1), px.max(axis=1)], axis=1)
        on_screen = (boxes[:, 2] > 0) & (boxes[:, 0] < width) & (boxes[:, 3] > 0) & (boxes[:, 1] < height)
        candidates = facing & in_front & on_screen
        if not self.declutter:
            return candidates
        return text.declutter(boxes + np.array([-1.0, -1.0, 1.0, 1.0]), self.priority, candidates)


@declared
class LabelLayer(Layer):
    """Text labels on the surface, as decals that follow it.

    Parameters
    ----------
    texts : list of str
        One string per label.
    at : (n, 3) points, {"lat": ..., "lon": ...} or Samples
        Where each label's middle goes; points are snapped to the surface.
    size : float, optional
        Height of a glyph cell (about 1.3 capital heights) in the surface's units at the fit
        view; a 50th of the surface's bounding radius by default.
    color : colour
    opacity : float
    priority : (n,) array, optional
        Which labels win where they would overlap on screen (higher first); earlier labels win
        by default.
    declutter : bool
        Drop labels that overlap a label of higher priority on screen (recomputed per view).
    halo : Halo, True or None
        An outline that keeps text readable on any background (white by default).
    zoom : ZoomLaw, exponent, dict of its fields, or None
        Size against zoom; by default the text keeps its size on screen
        (``ZoomLaw(exponent=1.0, min_scale=0.02, max_scale=4.0)``).
    max_distance : float, optional
        Drop labels whose point lies farther than this from the surface.
    glyph_size : int
        Texels of a glyph cell in the atlas.

    Examples
    --------
    >>> cities = LabelLayer(["Paris", "Lima"], at={"lat": [48.9, -12.0], "lon": [2.35, -77.0]})
    >>> cities.texts
    ('Paris', 'Lima')
    """

    _PER_FRAME = frozenset({"visible", "zoom"})
    # what the decal passes read from a decal layer: glyphs use the plain Euclidean map
    estimator, b, quad_offset, times = "euclidean", 5.0, 0.0, None

    _OPTIONS = "LabelLayer"

    def _check_texts(self, value):
        if isinstance(value, str) or not all(isinstance(t, str) for t in value) or len(value) == 0:
            raise DecalmapsError("texts must be a non-empty list of strings")
        chars = sum(len(t) for t in value)  # one decal per character
        check_memory(chars * BYTES_PER_DECAL, f"labels of {chars:,} characters")
        return tuple(value)

    def _check_at(self, value):
        if isinstance(value, Samples):
            return value
        if isinstance(value, dict):
            if set(value) != {"lat", "lon"}:
                raise DecalmapsError(f"at as a dict must be {{'lat': ..., 'lon': ...}}, got keys {sorted(value)}")
            return {k: float_array(f"at[{k!r}]", v).ravel() for k, v in value.items()}
        arr = float_array("at", value, "an (n, 3) array, Samples or {'lat', 'lon'}")
        if arr.ndim != 2 or arr.shape[1] != 3 or not np.isfinite(arr).all():
            raise DecalmapsError(f"at must be a finite (n, 3) array, Samples or lat/lon, got shape {arr.shape}")
        return arr.copy()

    def _check_size(self, value):
        return self._option("size", value)

    def _check_color(self, value):
        to_rgba(value, name="color")
        return value

    def _check_priority(self, value):
        if value is None:
            return None
        arr = float_array("priority", value, "one number per label")
        if arr.ndim != 1 or not np.isfinite(arr).all():
            raise DecalmapsError(f"priority must be a finite (n,) array, got shape {arr.shape}")
        return arr.copy()

    def _check_declutter(self, value):
        return bool(value)

    def _check_halo(self, value):
        if value is True:
            return Halo(color="white", opacity=0.85, width=0.3, blur=0.05)
        if value is False or value is None:
            return None
        if not isinstance(value, Halo):
            raise DecalmapsError(f"halo must be a Halo, True or None, got {type(value).__name__}")
        return value

    def _check_glyph_size(self, value):
        return self._option("glyph_size", value)

    def _check_combination(self):
        n = len(self.at) if not isinstance(self.at, dict) else len(self.at["lat"])
        if isinstance(self.at, dict) and len(self.at["lon"]) != n:
            raise DecalmapsError(f"at: {n} latitudes but {len(self.at['lon'])} longitudes")
        if n != len(self.texts):
            raise DecalmapsError(f"{len(self.texts)} texts for {n} places in at")
        if self.priority is not None and len(self.priority) != len(self.texts):
            raise DecalmapsError(f"priority has {len(self.priority)} values for {len(self.texts)} labels")

    def expected_count(self, surface) -> int:
        """Number of decals the layer makes on ``surface`` (one per character, spaces excepted)."""
        return sum(len(t.replace(" ", "")) for t in self.texts)

    def _anchors(self, surface) -> tuple[Samples, np.ndarray]:
        on_far = "drop" if self.max_distance else "raise"
        if isinstance(self.at, Samples):
            return self.at, np.arange(len(self.at))
        if isinstance(self.at, dict):
            return placement.geographic(
                surface, self.at["lat"], self.at["lon"], max_distance=self.max_distance, on_far=on_far
            )
        return placement.snap(surface, self.at, max_distance=self.max_distance, on_far=on_far)

    def _describe(self, surface) -> LabelDescription:
        samples, kept = self._anchors(surface)
        texts = tuple(self.texts[i] for i in kept)
        priority = (-np.arange(len(self.texts), dtype=float) if self.priority is None else self.priority)[kept]
        atlas = text.glyph_atlas("".join(texts), self.glyph_size)
        lay = text.layout(texts, atlas)
        if len(lay.label) == 0:
            raise DecalmapsError("labels have no characters to draw (only spaces)")
        anchor = np.asarray(samples.points, np.float64)
        normal = placement.decal_set(surface, samples).normal
        cell = self.size if self.size is not None else surface.radius / 50.0
        curvature = self._curvature(surface, anchor, normal, 0.5 * lay.width * cell)
        gl = lay.label
        tangent = default_tangent(normal)
        g = len(gl)
        decals = DecalSet(
            center=anchor[gl] + tangent[gl] * (lay.offset * cell)[:, None],
            normal=normal[gl],
            tangent_u=tangent[gl],
            radius=np.full(g, 0.5 * cell),
            decal_index=lay.image,
            tint=np.tile(np.asarray(to_rgba(self.color, name="color"), np.float64), (g, 1)),
            opacity=np.full(g, self.opacity),
            order=np.arange(g, dtype=np.float64),
            face=np.asarray(samples.faces, np.int64)[gl],
        )
        desc = DecalDescription(decals, atlas.decal_map, "euclidean", 5.0, None, False, None, "direct")
        return LabelDescription(
            desc,
            None if self.halo is None else halo_of(desc, self.halo),
            anchor,
            normal,
            curvature,
            gl,
            lay.offset,
            lay.width,
            float(cell),
            np.asarray(priority, np.float64),
            self.opacity,
            self.declutter,
            texts,
        )

    @staticmethod
    def _curvature(surface, anchor, normal, half) -> np.ndarray:
        """Normal curvature at each anchor from the surface's height under the label's two ends
        (an isotropic estimate: exact on spheres and planes, close on gentle surfaces)."""
        t = default_tangent(normal)
        x = np.maximum(half, 1e-12 * max(surface.radius, 1e-300))
        ends = np.concatenate([anchor + t * x[:, None], anchor - t * x[:, None]])
        q, _ = placement.snap(surface, ends)
        h = np.sum((q.points - ends) * np.concatenate([normal, normal]), axis=1)
        k = 2.0 * h / np.concatenate([x, x]) ** 2
        return 0.5 * (k[: len(anchor)] + k[len(anchor) :])

    def __repr__(self):
        return f"LabelLayer({len(self.texts)} labels)"
