"""Layers: data -> what to draw. A layer describes itself; the renderer draws descriptions.

* :class:`ColormapLayer` colours the surface by one attribute: continuous scalars through a
  colour map and ``clim``, categorical data through a qualitative palette (never interpolated
  across faces: a per-vertex category takes the nearest corner's value).
* :class:`DecalLayer` lays decals from a :class:`DecalMap`: where (placement), how big
  (``radius``, optionally ``scale`` by an attribute), how opaque, which image (``image_by``),
  which way (``orient``), deformed by a vector field or not, and with which radial estimator.

Keyword names follow PyVista / matplotlib (``scalars``, ``cmap``, ``clim``, ``opacity``,
``nan_color``, ``n_colors``; ``orient``, ``scale``, ``factor`` from ``glyph()``). Every argument
after the first is keyword-only and unknown keywords are rejected by Python itself.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..decals import param, placement
from ..core.colors import colormap_lut, palette, to_rgba
from ..decals.decalmap import DecalMap
from ..core.errors import DecalmapsError
from ..core.surface import Surface

__all__ = ["ColormapLayer", "DecalLayer", "PointLayer", "Halo", "ColormapDescription", "DecalDescription",
           "PointDescription"]


def _is_colour(text: str) -> bool:
    from matplotlib.colors import is_color_like

    return is_color_like(text)


def _range(values, clim, name):
    if clim is not None:
        lo, hi = (float(x) for x in clim)
        if not (np.isfinite(lo) and np.isfinite(hi)):
            raise DecalmapsError(f"clim for {name!r} must be finite, got {clim}")
        return lo, hi
    finite = np.asarray(values, np.float64)
    finite = finite[np.isfinite(finite)]
    if finite.size == 0:
        raise DecalmapsError(f"attribute {name!r} has no finite values to take a range from")
    return float(finite.min()), float(finite.max())


class _Layer:
    """Base of the layers: a layer caches its description per surface; setting any attribute
    that feeds the description drops the cache, so ``layer.radius = 0.1`` takes effect on the
    next frame. Attributes the renderer reads every frame do not (changing them is free).
    Assignments go through :meth:`_check`, the same checks as the constructor's."""

    _PER_FRAME = frozenset({"visible", "estimator", "b", "zoom", "radius_scale", "quad_offset"})

    def __setattr__(self, name, value):
        value = self._check(name, value)
        if not name.startswith("_") and name not in self._PER_FRAME:
            object.__setattr__(self, "_cache", None)
            object.__setattr__(self, "_halo_cache", None)
        object.__setattr__(self, name, value)

    def _check(self, name, value):
        return value


@dataclass(frozen=True)
class ColormapDescription:
    values: np.ndarray      # float32, per vertex or per triangle; NaN kept
    per_face: bool
    categorical: bool
    lut: np.ndarray         # (k, 4) float32
    clim: tuple
    n_colors: int           # 0 = continuous
    nan_color: tuple
    opacity: float

    def colors_at(self, triangles: np.ndarray, face: np.ndarray, bary: np.ndarray) -> np.ndarray:
        """Straight-alpha RGBA at surface points given by triangle ids and barycentrics: the
        numpy twin of ``colormap.wgsl`` (the tests hold the two equal)."""
        if self.per_face:
            s = self.values[face].astype(np.float64)
            nan = np.isnan(s)
        else:
            corners = self.values[triangles[face]].astype(np.float64)  # (n, 3)
            nan = np.isnan(corners).any(axis=1)
            if self.categorical:
                s = corners[np.arange(len(face)), np.argmax(bary, axis=1)]
            else:
                s = np.einsum("nk,nk->n", bary, np.nan_to_num(corners))
        if self.categorical:
            rgba = self.lut[np.round(np.nan_to_num(s)).astype(np.int64) % len(self.lut)].astype(np.float64)
        else:
            lo, hi = self.clim
            t = (s - lo) / (hi - lo) if hi > lo else np.full(s.shape, 0.5)
            if self.n_colors:
                k = self.n_colors
                t = (np.minimum(np.floor(np.clip(t, 0, 1) * k), k - 1) + 0.5) / k
            from ..core.colors import apply_lut

            rgba = apply_lut(np.nan_to_num(t), self.lut)  # NaN rows take nan_color below
        rgba[nan] = self.nan_color
        out = rgba.copy()
        out[:, 3] *= self.opacity
        return out


class ColormapLayer(_Layer):
    """Colour the surface by an attribute.

    Parameters
    ----------
    scalars : str
        Attribute name (point or cell data).
    cmap : str or list of colours
        A matplotlib colour map (continuous data) or palette (categorical data).
    clim : (float, float), optional
        Value range mapped to the colour map; the data range by default.
    opacity : float
    nan_color : colour
    n_colors : int, optional
        Quantise a continuous map into this many bands.
    categorical : bool, optional
        Force categorical (palette) or continuous treatment; by default from the data.

    Examples
    --------
    >>> layer = ColormapLayer("temperature", cmap="coolwarm", clim=(0, 40))
    """

    def __init__(self, scalars: str, *, cmap=None, clim=None, opacity: float = 1.0, nan_color="gray",
                 n_colors: int | None = None, categorical: bool | None = None, visible: bool = True):
        if not isinstance(scalars, str):
            raise DecalmapsError(f"scalars must be an attribute name, got {type(scalars).__name__}")
        if not 0.0 <= float(opacity) <= 1.0:
            raise DecalmapsError(f"opacity must be in [0, 1], got {opacity}")
        if n_colors is not None and int(n_colors) < 1:
            raise DecalmapsError(f"n_colors must be >= 1, got {n_colors}")
        self.scalars, self.cmap, self.clim = scalars, cmap, clim
        self.opacity, self.nan_color, self.n_colors = float(opacity), nan_color, n_colors
        self.categorical, self.visible = categorical, visible
        self._cache = None

    def describe(self, surface: Surface) -> ColormapDescription:
        if self._cache is not None and self._cache[0] is surface:
            return self._cache[1]
        desc = self._describe(surface)
        self._cache = (surface, desc)
        return desc

    def _describe(self, surface: Surface) -> ColormapDescription:
        att = surface[self.scalars]
        if att.kind == "vector":
            raise DecalmapsError(f"ColormapLayer: attribute {self.scalars!r} is a vector; colour by a scalar")
        categorical = att.kind == "categorical" if self.categorical is None else bool(self.categorical)
        per_face = att.association == "cell"
        values = surface.triangle_values(self.scalars) if per_face else att.values
        values = np.asarray(values, dtype=np.float32)
        if categorical:
            if np.isnan(values).any():
                raise DecalmapsError(f"categorical attribute {self.scalars!r} contains NaN")
            codes = values.astype(np.int64)
            if codes.size and codes.min() < 0:
                raise DecalmapsError(f"categorical attribute {self.scalars!r} has negative codes "
                                     f"(min {int(codes.min())}); use codes 0, 1, 2, ...")
            n_cat = int(codes.max()) + 1 if codes.size else 1
            lut = palette(self.cmap or "tab10", n_cat)
            clim = (0.0, float(len(lut)))
        else:
            lut = colormap_lut(self.cmap or "viridis")
            clim = _range(values, self.clim, self.scalars)
        return ColormapDescription(values, per_face, categorical, lut, clim, int(self.n_colors or 0),
                                   to_rgba(self.nan_color, name="nan_color"), self.opacity)

    def __repr__(self):
        return f"ColormapLayer({self.scalars!r}, cmap={self.cmap!r})"


@dataclass(frozen=True)
class DecalDescription:
    decals: placement.DecalSet   # sorted in draw order
    decal_map: DecalMap
    estimator: str
    b: float
    deform_values: np.ndarray | None   # (n, 3) float32 per vertex or per triangle
    deform_per_face: bool
    max_angle: float | None
    method: str
    sublayer: np.ndarray | None = None  # (n,) sub-layer of each decal (method "sublayers")
    criterion: str = "overlap"

    @property
    def n_sublayers(self) -> int:
        return 0 if self.sublayer is None or len(self.sublayer) == 0 else int(self.sublayer.max()) + 1


@dataclass(frozen=True)
class Halo:
    """A soft shadow drawn under a decal layer (paper Sec. 5.2: it separates decals from what
    lies beneath them, like an unsharp mask).

    ``width``: how far the halo reaches beyond each decal, as a fraction of its radius;
    ``blur``: the Gaussian blur, as a fraction of the radius; ``color`` and ``opacity`` its look.
    All halos of a layer are drawn before its decals, so a halo never covers a decal.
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
        from PIL import Image
        from scipy.ndimage import gaussian_filter

        size = decal_map.size
        inner = max(2, int(round(size / (1.0 + self.width))))
        pad = (size - inner) // 2
        images = []
        for img in decal_map.images:
            a = np.asarray(Image.fromarray(np.ascontiguousarray(img[..., 3])).resize((inner, inner), Image.BILINEAR))
            canvas = np.zeros((size, size), np.float32)
            canvas[pad:pad + inner, pad:pad + inner] = a
            blurred = gaussian_filter(canvas, sigma=max(self.blur * size / 2.0, 0.5))
            alpha = np.clip(blurred * 1.6, 0.0, 1.0)
            images.append(np.dstack([np.ones((size, size, 3), np.float32), alpha]))
        return DecalMap(images, size=size)


def _per_decal(value, ds, surface, name, value_range, out_range):
    """A number, an (n,) array, or an attribute name mapped linearly from value_range onto out_range."""
    if isinstance(value, str):
        att = surface[value]
        v, full = ds.data[value], att.values
        if att.kind == "vector":
            v, full = np.linalg.norm(v, axis=1), np.linalg.norm(full, axis=1)
        lo, hi = _range(full, value_range, value)  # the surface's range: same value, same size
        t = np.clip((v - lo) / (hi - lo), 0, 1) if hi > lo else np.ones_like(v)
        if np.isnan(t).any():
            raise DecalmapsError(f"{name}: attribute {value!r} is NaN at {int(np.isnan(t).sum())} decal centres")
        return out_range[0] + (out_range[1] - out_range[0]) * t
    arr = np.asarray(value, dtype=np.float64)
    if arr.ndim == 1 and len(arr) != len(ds):
        raise DecalmapsError(f"{name} has {len(arr)} values for {len(ds)} decals")
    if not np.isfinite(arr).all():
        raise DecalmapsError(f"{name} contains NaN or inf")
    return np.broadcast_to(arr, (len(ds),)).astype(np.float64)


def _tints(tint, cmap, clim, ds, surface):
    """Per-decal RGBA: a colour, an (n, 4) / (n, 3) array, or an attribute through ``cmap``."""
    if isinstance(tint, str) and tint in surface:
        att = surface[tint]
        v, full = ds.data[tint], att.values
        if np.isnan(np.asarray(v, np.float64)).any():
            raise DecalmapsError(f"tint / color: attribute {tint!r} is NaN at {int(np.isnan(v).sum())} "
                                 "decal or point positions")
        if att.kind == "categorical":
            return palette(cmap or "tab10", int(att.values.max()) + 1)[v.astype(np.int64)].astype(np.float64)
        if att.kind == "vector":
            v, full = np.linalg.norm(v, axis=1), np.linalg.norm(full, axis=1)
        lo, hi = _range(full, clim, tint)
        from ..core.colors import apply_lut

        return apply_lut(np.where(hi > lo, (v - lo) / (hi - lo if hi > lo else 1.0), 0.5),
                         colormap_lut(cmap or "viridis"))
    if isinstance(tint, np.ndarray) and tint.ndim == 2:
        if len(tint) != len(ds) or tint.shape[1] not in (3, 4):
            raise DecalmapsError(f"tint array must be ({len(ds)}, 3|4), got {tint.shape}")
        if not np.isfinite(tint).all():
            raise DecalmapsError("tint contains NaN or inf")
        t = np.ones((len(ds), 4))
        t[:, : tint.shape[1]] = np.clip(tint, 0, 1)
        return t
    if isinstance(tint, str) and not _is_colour(tint):
        raise DecalmapsError(f"tint: {tint!r} is neither a colour nor an attribute of the surface")
    return np.broadcast_to(np.asarray(to_rgba(tint, name="tint")), (len(ds), 4)).copy()


class DecalLayer(_Layer):
    """A layer of decals.

    Parameters
    ----------
    decals : DecalMap, str or image
        The decal map, or a glyph name / image for a one-image map.
    centers : "uniform", "poisson", "importance", "faces", (n, 3) array, Samples or DecalSet
        Placement (:mod:`decalmaps.placement`): ``"uniform"`` places ``n_decals`` seeded
        area-uniform points; ``"poisson"`` a Poisson-disk set of ``n_decals`` (or every
        ``spacing`` apart); ``"importance"`` variable spacing from the attribute ``importance``
        over ``spacing=(r_lo, r_hi)`` (``n_decals`` optional); ``"faces"`` one per triangle
        centre; an array of points is snapped to the surface (``max_distance``);
        ``{"lat": ..., "lon": ...}`` places at geographic degrees on a globe centred at the origin.
        A DecalSet keeps its own image indices (unless ``image_by`` is given) and draw order;
        radius, opacity, tint and orientation come from the layer.
    n_decals : int
        Number of decals (default 1000).
    radius : float
        Sphere radius in world units (with ``scale``: the largest radius).
    scale : str, optional
        Attribute (a vector's magnitude) that scales each radius linearly over ``scale_range``,
        times ``radius``.
    opacity : float or str
        Constant, or an attribute mapped over ``opacity_range``.
    tint : colour, (n, 3|4) array or str
        Multiplies the decal image: one colour, one per decal, or an attribute mapped through
        ``tint_cmap`` over ``tint_clim`` (a palette for categorical data).
    radius, opacity : float, (n,) array
        ``opacity`` may also name an attribute.
    image_by : str or (str, str), optional
        Attribute(s) that pick the image of a 1D (2D) decal map by quantised bins over ``clim``.
    orient : None, "random", (x, y, z) or str
        The image's +u direction: a deterministic default, a seeded random angle, a fixed world
        direction projected on the tangent plane, or a vector attribute (Sec. 3.4).
    deform : bool
        Deform by the ``orient`` vector field (eq. 5, with ``theta = theta0 - thetaV``).
    estimator : {"euclidean", "cosine", "isophotic", "parabolic"}
        Radial coordinate (paper Sec. 3.2); ``parabolic`` is ours, exact on osculating
        paraboloids (docs/paraboloid-study.md).
    b : float
        Isophotic exponent (the paper uses 4..6).
    max_angle : float, optional
        Normal guard in degrees: reject surface points whose normal turns more than this from the
        decal normal (keeps a decal off a nearby opposite sheet).
    seed : int
    method : {"direct", "sublayers", "quads"}
        ``direct`` (ours, default): one instanced draw, no preprocessing. ``sublayers``: the
        paper's pipeline (Algorithm 1 split, SM-buffer passes, mapping pass), kept as the
        faithful reference; sub-layer 0 is drawn on top. ``quads``: the quad-glyph baseline
        the paper compares against (flat textured squares in the tangent planes, depth-tested
        as geometry), lifted by ``quad_offset`` radii along the normal (default 0.01: just
        enough to avoid z-fighting with the surface they lie on).
    criterion : {"overlap", "paper"}
        Sphere intersection test of the sub-layer split (see :mod:`decalmaps.sublayers`).
    normal_map : bool
        The decal map holds normal maps (RGB = 0.5 + 0.5 n in the image frame: x along +u, y
        along +v, z out of the surface): the decals set the shading normal instead of the
        colour, so lighting embosses them into the layers beneath (``glyphs.sphere_normal``).
    halo : Halo or True, optional
        A soft shadow under the layer's decals.
    zoom : ZoomLaw, optional
        Tie the radius to the zoom (details on demand): ``radius`` holds at the fit view.
    order : None, (n,) array or "sublayers"
        Draw order, higher on top: the decals' index order by default; ``"sublayers"`` draws
        in descending sub-layer order, which makes ``direct`` reproduce ``sublayers``.

    Examples
    --------
    >>> layer = DecalLayer("arrow", n_decals=500, radius=0.05, orient="flow", deform=True)
    """

    def __init__(self, decals, *, centers="uniform", n_decals: int | None = None, spacing=None,
                 importance: str | None = None, radius: float = 0.05,
                 scale: str | None = None, scale_range=None, factor=(0.3, 1.0),
                 opacity=1.0, opacity_range=None, opacity_factor=(0.2, 1.0), tint="white",
                 tint_cmap=None, tint_clim=None,
                 image_by=None, clim=None, orient=None, deform: bool = False,
                 estimator: str = "euclidean", b: float = 5.0, max_angle: float | None = None,
                 max_distance: float | None = None, seed: int = 0, method: str = "direct",
                 criterion: str = "overlap", order=None, zoom=None, halo=None, normal_map: bool = False,
                 quad_offset: float = 0.01, visible: bool = True):
        self.decal_map = decals if isinstance(decals, DecalMap) else DecalMap(decals)
        param.check_estimator(estimator)
        if method not in ("direct", "sublayers", "quads"):
            raise DecalmapsError(f"method must be 'direct', 'sublayers' or 'quads', got {method!r}")
        if not (np.isfinite(quad_offset) and quad_offset >= 0):
            raise DecalmapsError(f"quad_offset must be >= 0, got {quad_offset}")
        self.quad_offset = float(quad_offset)
        from ..decals.sublayers import CRITERIA

        if criterion not in CRITERIA:
            raise DecalmapsError(f"criterion must be one of {tuple(CRITERIA)}, got {criterion!r}")
        if isinstance(order, str) and order != "sublayers":
            raise DecalmapsError(f"order must be None, an array or 'sublayers', got {order!r}")
        self.criterion, self.order = criterion, order
        from .interaction import ZoomLaw

        if zoom is not None and not isinstance(zoom, ZoomLaw):
            raise DecalmapsError(f"zoom must be a ZoomLaw or None, got {type(zoom).__name__}")
        if zoom is not None and method == "sublayers":
            raise DecalmapsError("zoom needs the direct method: the sub-layer split holds for one radius only")
        self.zoom = zoom
        self.halo = halo  # validated by _check
        self._halo_cache = None
        if (normal_map or halo is not None) and method == "quads":
            raise DecalmapsError("normal_map and halo are not drawn by the quads baseline")
        if normal_map and method != "direct":
            raise DecalmapsError("normal_map=True is drawn by the direct method only")
        self.normal_map = bool(normal_map)
        self._init_done = True
        if not (np.isfinite(radius) and radius > 0):
            raise DecalmapsError(f"radius must be > 0, got {radius}")
        if not isinstance(opacity, str) and not np.all((np.asarray(opacity) >= 0) & (np.asarray(opacity) <= 1)):
            raise DecalmapsError(f"opacity must be in [0, 1] or an attribute name, got {opacity}")
        if deform and not isinstance(orient, str) or (deform and orient == "random"):
            raise DecalmapsError("deform=True needs orient=<vector attribute name>")
        if max_angle is not None and not 0 < max_angle <= 180:
            raise DecalmapsError(f"max_angle must be in (0, 180] degrees, got {max_angle}")
        self.n_decals_given = n_decals is not None
        self.centers, self.n_decals, self.radius = centers, 1000 if n_decals is None else n_decals, float(radius)
        self.spacing, self.importance = spacing, importance
        self.scale, self.scale_range, self.factor = scale, scale_range, factor
        self.opacity, self.opacity_range, self.opacity_factor = opacity, opacity_range, opacity_factor
        if not isinstance(tint, (str, np.ndarray)):
            to_rgba(tint, name="tint")  # a tuple must be a colour; strings may name attributes
        self.tint, self.tint_cmap, self.tint_clim = tint, tint_cmap, tint_clim
        self.image_by, self.clim = image_by, clim
        self.orient, self.deform = orient, bool(deform)
        self.estimator, self.b, self.max_angle = estimator, float(b), max_angle
        if not (np.isfinite(self.b) and self.b >= 0):
            raise DecalmapsError(f"b (the isophotic exponent) must be finite and >= 0, got {b}")
        self.max_distance, self.seed, self.method, self.visible = max_distance, seed, method, visible
        self._cache = None

    # ------------------------------------------------------------------ placement
    def _samples(self, surface):
        c = self.centers
        if isinstance(c, placement.DecalSet):
            return None, c.take(np.arange(len(c)))  # a copy: the user's set is never modified
        if isinstance(c, placement.Samples):
            return c, None
        if isinstance(c, dict):
            if set(c) != {"lat", "lon"}:
                raise DecalmapsError(f"centers as a dict must be {{'lat': ..., 'lon': ...}}, got keys {sorted(c)}")
            samples, _ = placement.geographic(surface, c["lat"], c["lon"], max_distance=self.max_distance)
            return samples, None
        if isinstance(c, str):
            if c == "uniform":
                return placement.uniform(surface, self.n_decals, seed=self.seed), None
            if c == "poisson":
                if self.spacing is not None:
                    return placement.poisson(surface, radius=float(self.spacing), seed=self.seed), None
                return placement.poisson(surface, count=self.n_decals, seed=self.seed), None
            if c == "importance":
                if self.importance is None or self.spacing is None or np.ndim(self.spacing) != 1:
                    raise DecalmapsError("centers='importance' needs importance=<attribute> and spacing=(r_lo, r_hi)")
                return placement.importance(surface, self.importance, radius_range=self.spacing,
                                            count=self.n_decals if self.n_decals_given else None, seed=self.seed), None
            if c == "faces":
                return placement.face_centers(surface), None
            raise DecalmapsError(f"centers must be 'uniform', 'poisson', 'importance', 'faces', points, Samples "
                                 f"or a DecalSet, got {c!r}")
        samples, _ = placement.snap(surface, c, max_distance=self.max_distance)
        return samples, None

    def describe(self, surface: Surface) -> DecalDescription:
        if self._cache is not None and self._cache[0] is surface:
            return self._cache[1]
        samples, ds = self._samples(surface)
        given_images = None if ds is None else ds.decal_index.copy()
        if ds is None:
            ds = placement.decal_set(surface, samples)
        ds.radius = self.radius * (_per_decal(self.scale, ds, surface, "scale", self.scale_range, self.factor)
                                   if self.scale is not None else np.ones(len(ds)))
        if (ds.radius <= 0).any():
            raise DecalmapsError(f"scale gives {int((ds.radius <= 0).sum())} decals a radius <= 0")
        ds.opacity = _per_decal(self.opacity, ds, surface, "opacity", self.opacity_range, self.opacity_factor)
        ds.tint = _tints(self.tint, self.tint_cmap, self.tint_clim, ds, surface)
        ds.tangent_u = self._orientation(surface, ds)
        ds.decal_index = self._images(surface, ds) if (given_images is None or self.image_by is not None) \
            else given_images
        deform_values, per_face = None, False
        if self.deform:
            att = surface[self.orient]
            per_face = att.association == "cell"
            deform_values = surface.triangle_values(self.orient) if per_face else att.values
            if not np.isfinite(deform_values).all():
                raise DecalmapsError(f"deform: vector field {self.orient!r} contains NaN or inf")
        if self.order is not None and not isinstance(self.order, str):
            ds.order = _per_decal(self.order, ds, surface, "order", None, (0, 1))
        ds = ds.sorted()
        labels = None
        if self.method == "sublayers" or isinstance(self.order, str):
            from ..decals.sublayers import split

            labels = split(ds.center, ds.radius, criterion=self.criterion)
            if isinstance(self.order, str):
                # descending sub-layer: sub-layer 0 drawn last, on top, as the sub-layer pipeline shows it
                ds.order = -labels.astype(np.float64)
                idx = np.argsort(ds.order, kind="stable")
                ds, labels = ds.sorted(), labels[idx]
        desc = DecalDescription(ds, self.decal_map, self.estimator, self.b,
                                None if deform_values is None else np.asarray(deform_values, np.float32),
                                per_face, self.max_angle, self.method, labels, self.criterion)
        self._cache = (surface, desc)
        return desc

    def halo_description(self, surface: Surface) -> DecalDescription | None:
        """The layer's halo as decals of its own: the same centres and frames, radii grown by
        ``halo.width``, the halo's colour, images of the blurred decal alpha."""
        if self.halo is None:
            return None
        desc = self.describe(surface)
        if self._halo_cache is not None and self._halo_cache[0] is desc:
            return self._halo_cache[1]
        h = self.halo
        ds = desc.decals.take(np.arange(len(desc.decals)))
        ds.radius = ds.radius * (1.0 + h.width)
        rgba = np.array(to_rgba(h.color, name="Halo.color"))
        ds.tint = np.tile(np.append(rgba[:3], rgba[3] * h.opacity), (len(ds), 1))
        halo = DecalDescription(ds, h.decal_map(desc.decal_map), desc.estimator, desc.b, desc.deform_values,
                                desc.deform_per_face, desc.max_angle, "direct")
        self._halo_cache = (desc, halo)
        return halo

    def set_estimator(self, estimator: str) -> None:
        """Change the radial estimator; takes effect on the next frame, with no re-placement."""
        self.estimator = estimator

    def _check(self, name, value):
        if name == "estimator":
            return param.check_estimator(value)
        if name == "radius" and not (np.isfinite(value) and value > 0):
            raise DecalmapsError(f"radius must be > 0, got {value}")
        if name == "b" and not (np.isfinite(value) and value >= 0):
            raise DecalmapsError(f"b (the isophotic exponent) must be finite and >= 0, got {value}")
        if name == "halo":
            if value is True:
                value = Halo()
            if value is not None and not isinstance(value, Halo):
                raise DecalmapsError(f"halo must be a Halo, True or None, got {type(value).__name__}")
        if name == "n_decals" and getattr(self, "_init_done", False):
            object.__setattr__(self, "n_decals_given", True)
        if name == "zoom" and value is not None and getattr(self, "method", "direct") == "sublayers":
            raise DecalmapsError("zoom needs the direct method: the sub-layer split holds for one radius only")
        return value

    def _orientation(self, surface, ds):
        o = self.orient
        base = param.default_tangent(ds.normal)
        if o is None:
            return base
        if isinstance(o, str) and o == "random":
            rng = np.random.default_rng(self.seed + 1)
            return param.tangent_frame(ds.normal, angle=rng.uniform(0, 2 * np.pi, len(ds)))
        if isinstance(o, str):
            att = surface[o]
            if att.kind != "vector":
                raise DecalmapsError(f"orient: attribute {o!r} is {att.kind}, need a vector field")
            return param.orient_by_field(ds.data[o], ds.normal, base)
        d = np.asarray(o, dtype=np.float64)
        if d.shape != (3,) or not np.isfinite(d).all() or not np.any(d):
            raise DecalmapsError(f"orient must be None, 'random', an attribute name or a non-zero (x, y, z), got {o!r}")
        return param.tangent_frame(ds.normal, direction=d)

    def _images(self, surface, ds):
        m = self.decal_map
        if self.image_by is None:
            return np.zeros(len(ds), np.int64)
        names = (self.image_by,) if isinstance(self.image_by, str) else tuple(self.image_by)
        values, ranges = [], []
        clims = self.clim if (self.clim is not None and len(names) > 1) else [self.clim] * len(names)
        for name, clim in zip(names, clims):
            att = surface[name]  # raises a clear error for an unknown name
            v, full = ds.data[name], att.values
            if att.kind == "vector":
                v, full = np.linalg.norm(v, axis=1), np.linalg.norm(full, axis=1)
            values.append(v)
            ranges.append(_range(full, clim, name))
        return m.pick(*values, ranges=ranges)

    def __repr__(self):
        return f"DecalLayer({self.decal_map!r}, estimator={self.estimator!r})"


@dataclass(frozen=True)
class PointDescription:
    positions: np.ndarray  # (n, 3) world, on the surface
    colors: np.ndarray     # (n, 4) straight alpha
    sizes: np.ndarray      # (n,) diameter in pixels


class PointLayer(_Layer):
    """Dots of a fixed size on screen at surface points (paper Sec. 5.1, the fire layer).

    Parameters
    ----------
    points : (n, 3) array, Samples or {"lat": ..., "lon": ...}
        Where; arrays and geographic positions are snapped to the surface.
    size : float or (n,) array
        Diameter in pixels.
    color : colour, (n, 3|4) array, or str
        One colour, one per point, or a surface attribute mapped through ``cmap`` over ``clim``.
    opacity : float
    zoom : ZoomLaw, optional
        Grows the dots as the view closes in (the paper's fire layer): sizes are divided by the
        law's scale, e.g. ``ZoomLaw(exponent=0.3)`` makes them 23% larger at half the distance.

    Examples
    --------
    >>> fires = PointLayer({"lat": lat, "lon": lon}, size=3, color="red")  # doctest: +SKIP
    """

    def __init__(self, points, *, size=4.0, color="red", cmap=None, clim=None, opacity: float = 1.0,
                 max_distance: float | None = None, zoom=None, visible: bool = True):
        if not 0.0 <= float(opacity) <= 1.0:
            raise DecalmapsError(f"opacity must be in [0, 1], got {opacity}")
        sz = np.asarray(size, dtype=np.float64)
        if not np.isfinite(sz).all() or (sz <= 0).any():
            raise DecalmapsError(f"size must be > 0 pixels, got {size}")
        if not isinstance(color, (str, np.ndarray)):
            to_rgba(color, name="color")
        self.points, self.size, self.color, self.cmap, self.clim = points, sz, color, cmap, clim
        self.opacity, self.max_distance, self.zoom, self.visible = float(opacity), max_distance, zoom, visible
        self._cache = None

    def describe(self, surface: Surface) -> PointDescription:
        if self._cache is not None and self._cache[0] is surface:
            return self._cache[1]
        p = self.points
        if isinstance(p, placement.Samples):
            samples = p
        elif isinstance(p, dict):
            samples, _ = placement.geographic(surface, p["lat"], p["lon"], max_distance=self.max_distance,
                                              on_far="drop" if self.max_distance else "raise")
        else:
            samples, _ = placement.snap(surface, p, max_distance=self.max_distance,
                                        on_far="drop" if self.max_distance else "raise")
        n = len(samples)
        ds = placement.DecalSet(samples.points, np.zeros((n, 3)), np.zeros((n, 3)), np.ones(n), np.zeros(n, np.int64),
                                np.ones((n, 4)), np.ones(n), np.arange(n, dtype=float), samples.faces,
                                {k: placement.interpolate(surface, k, samples) for k in surface.attributes})
        colors = _tints(self.color, self.cmap, self.clim, ds, surface)
        colors[:, 3] *= self.opacity
        sizes = np.broadcast_to(self.size, (n,)).astype(np.float64)
        desc = PointDescription(np.asarray(samples.points, np.float64), colors, sizes)
        self._cache = (surface, desc)
        return desc

    def __repr__(self):
        return f"PointLayer(color={self.color!r})"
