"""The decal layer: decals from a decal map, placed, sized, faded, tinted, picked, oriented and
deformed by data (paper Secs. 3-5).

The keywords group as: *which images* (``decals``, ``image_by``, ``clim``); *where*
(``centers``, ``n_decals``, ``spacing``, ``importance``, ``max_distance``, ``seed``); *how big*
(``radius``, ``scale``, ``scale_range``, ``scale_norm``, ``factor``, ``zoom``); *how opaque and
what colour* (``opacity``, ``opacity_range``, ``opacity_norm``, ``opacity_factor``, ``tint``,
``tint_cmap``, ``tint_clim``, ``tint_norm``, ``halo``); the image pick's scale ``image_norm``; *which way* (``orient``, ``deform``); *the parametrization* (``estimator``, ``b``,
``max_angle``); *how it is drawn* (``method``, ``criterion``, ``order``, ``normal_map``,
``quad_offset``). Every one is declared once in ``core/options.py`` (``LAYER_OPTIONS``: the spec
field, the command-line option and the docs table come from there) and checked by one
``_check_<name>`` (or by its declaration), at construction and on assignment.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ...core.colors import to_rgba
from ...core.errors import DecalmapsError
from ...core.limits import BYTES_PER_DECAL, check_memory
from ...core.options import LAYER_OPTIONS
from ...decals import param, placement
from ...decals.decalmap import DecalMap
from ...decals.decalset import DecalSet, Samples
from ...decals.sublayers import CRITERIA, split
from .base import Layer, attribute_name, clim_value, cmap_value, declared, float_array, number
from .halo import Halo
from .mapping import magnitude, norm_value, per_decal, tints, value_range

__all__ = ["DecalLayer", "DecalDescription", "METHODS", "DIRECT_FORMS"]

METHODS = LAYER_OPTIONS["DecalLayer"]["method"].choices  # declared once, with every option
#: the forms of our direct method: ``direct`` picks one, ``tiled`` and ``raster`` force it
DIRECT_FORMS = ("direct", "tiled", "raster")


@dataclass(frozen=True)
class DecalDescription:
    decals: DecalSet  # sorted in draw order
    decal_map: DecalMap
    estimator: str
    b: float
    deform_values: np.ndarray | None  # (n, 3) float32 per vertex or per triangle
    deform_per_face: bool
    max_angle: float | None
    method: str
    sublayer: np.ndarray | None = None  # (n,) sub-layer of each decal (method "sublayers")
    criterion: str = "overlap"
    #: the value range of each data mapping, in data units: "scale", "opacity", "tint" (when an
    #: attribute drives it) and "image" (a list, one range per attribute of the decal map)
    ranges: dict | None = None

    @property
    def n_sublayers(self) -> int:
        return 0 if self.sublayer is None or len(self.sublayer) == 0 else int(self.sublayer.max()) + 1


def halo_of(desc: DecalDescription, h: Halo) -> DecalDescription:
    """A layer's halo as decals of its own: the same centres and frames, radii grown by
    ``h.width``, the halo's colour, images of the blurred decal alpha."""
    ds = desc.decals.take(np.arange(len(desc.decals)))
    ds.radius = ds.radius * (1.0 + h.width)
    rgba = np.array(to_rgba(h.color, name="Halo.color"))
    ds.tint = np.tile(np.append(rgba[:3], rgba[3] * h.opacity), (len(ds), 1))
    return DecalDescription(
        ds,
        h.decal_map(desc.decal_map),
        desc.estimator,
        desc.b,
        desc.deform_values,
        desc.deform_per_face,
        desc.max_angle,
        "direct",
    )


def _unit_interval(name, value):
    if isinstance(value, str):
        return value
    arr = float_array(name, value, "a number in [0, 1], one per decal, or an attribute name")
    if arr.ndim > 1 or not np.all(np.isfinite(arr) & (arr >= 0) & (arr <= 1)):
        raise DecalmapsError(f"{name} must be in [0, 1] or an attribute name, got {value!r:.80}")
    return arr.copy() if arr.ndim else float(arr)


def _pair(name, value, *, positive=False):
    if value is None:
        return None
    try:
        lo, hi = (float(x) for x in value)
    except (TypeError, ValueError):
        raise DecalmapsError(f"{name} must be two numbers (lo, hi), got {value!r}") from None
    if not (np.isfinite(lo) and np.isfinite(hi)) or (positive and (lo <= 0 or hi <= 0)):
        raise DecalmapsError(f"{name} must be two finite numbers{' > 0' if positive else ''}, got {value!r}")
    return (lo, hi)


def _warn_if_vanishing(V, what, where, consequence="the decals there are not bent"):
    """A field that is (near) zero where it orients or deforms gives fragments, not glyphs."""
    length = np.linalg.norm(np.asarray(V, np.float64), axis=1)
    top = float(length.max()) if length.size else 0.0
    weak = int(np.sum(length <= 1e-6 * top)) if top > 0 else length.size
    if weak > 0.05 * max(length.size, 1):
        warnings.warn(f"{what} is zero or nearly zero at {weak} of {length.size} {where}; {consequence}", stacklevel=4)


@declared
class DecalLayer(Layer):
    """A layer of decals.

    Parameters
    ----------
    decals : DecalMap, str or image
        The decal map, or a glyph name / image for a one-image map.
    centers : {"auto", "uniform", "poisson", "importance", "faces"}, (n, 3) points, {"lat", "lon"}, Samples or DecalSet
        Where the decals go (:func:`decalmaps.placement.place`); a DecalSet is used as given.
        ``auto`` (default): blue noise (Poisson by count) up to 100,000 decals, uniform above.
    n_decals : int, optional
        How many (strategies that take a count); 1000 by default.
    spacing : float or (r_lo, r_hi), optional
        ``poisson``: disc radius instead of a count; ``importance``: the radius range.
    importance : str, optional
        Attribute driving ``importance`` placement.
    radius : float, optional
        Sphere radius in the surface's units. By default derived from the surface's area and the
        decal count (:func:`decalmaps.placement.auto_radius`: an average point under one decal),
        never below a dozen pixels across at the fitted default view (many decals overlap more).
    scale, scale_range, scale_norm, factor
        Size by an attribute: radius x a factor in ``factor`` mapped over ``scale_range`` (the
        attribute's range by default) through the scale ``scale_norm`` ("linear", "log",
        "symlog[:T]", "power[:G]", or a :class:`~decalmaps.core.scales.Norm`).
    opacity : float, (n,) array or str; opacity_range, opacity_norm, opacity_factor
        Opacity, or by an attribute like ``scale``.
    tint : colour, (n, 3|4) array or str; tint_cmap, tint_clim, tint_norm
        Colour multiplier, or an attribute through a colour map (over ``tint_clim`` through
        ``tint_norm``; a categorical attribute through its palette, undefined codes in gray).
    image_by : str or (str, str), optional; image_norm
        Attribute(s) that pick the image of a 1D (2D) decal map, over ``clim``: the range is cut
        into equal bins in the space of ``image_norm`` (one norm, or one per attribute of a 2D
        map). A categorical attribute with as many codes as images picks one image per code, in
        code order. Decals on undefined values (NaN, an undefined code) are hidden (opacity 0). The
        scale options read back as Norms; the ranges used are in ``describe(surface).ranges``.
    orient : None, "random", str or (x, y, z)
        Tangent direction: default frame, seeded random, a vector attribute, or a direction.
    deform : bool
        Bend each decal along the ``orient`` vector field (eq. 5, with our sign).
    estimator : {"euclidean", "cosine", "isophotic", "parabolic"}; b; max_angle
        The radial coordinate (Sec. 3.2; ``parabolic`` is ours), the isophotic exponent, and the
        optional normal guard in degrees.
    method : {"direct", "tiled", "raster", "sublayers", "quads"}
        ``direct`` (ours, default): no preprocessing, every decal evaluated exactly where its
        sphere holds the surface; it is drawn in its ``tiled`` form (decals binned into screen
        tiles, each pixel resolved front to back until covered) or its ``raster`` form (one
        instanced draw of bounding quads; normal maps), see docs/methods.md. ``sublayers``: the
        paper's pipeline (Algorithm 1 split, SM-buffer passes, mapping pass), the faithful
        reference; sub-layer 0 is drawn on top. ``quads``: the quad-glyph baseline (flat
        textured squares in the tangent planes), lifted by ``quad_offset`` radii.
    criterion : {"overlap", "paper"}
        Sphere intersection test of the sub-layer split (see :mod:`decalmaps.decals.sublayers`).
    order : None, (n,) array or "sublayers"
        Draw order, higher on top; ``"sublayers"`` makes ``direct`` reproduce ``sublayers``.
    zoom : ZoomLaw, optional
        Tie the radius to the zoom (details on demand): ``radius`` holds at the fit view.
    halo : Halo or True, optional
    normal_map : bool
        The images are normal maps (RGB = 0.5 + 0.5 n in the image frame): the decals set the
        shading normal instead of the colour (``glyphs.sphere_normal``).
    times, window, time : optional
        Events: one time per decal; at the per-frame ``time`` each decal shows from its time until
        ``window`` later, fading out (``decalmaps.scene.timeline.event_fade``); places never move.
    exact : {False, True, "auto"}
        Exact decals (docs/methods.md): each decal's mesh patch within 1.5 R parametrized by
        geodesic polar coordinates (discrete exponential map; distance from the exact geodesic
        solver where ``pygeodesic`` is installed), computed once on the CPU and drawn as
        triangles, instead of the per-fragment ``estimator``. ``"auto"``: only the decals whose
        ``|mean curvature| x radius`` exceeds ``exact_curvature`` (default 0.1); exact decals
        are drawn after the layer's others. Not for normal maps and debug views (they keep the
        estimator); the patch holds 1.5 of the layer's radii, which a zoom law enlarging the
        decals beyond that cuts.
    exact_curvature : float
    debug : {None, "mask", "angle", "radius", "sublayer"}
        Draw the layer as a debug view instead of its images: each decal's sphere mask, its
        angular coordinate, its radial coordinate (r / R, with the layer's estimator) or its
        sub-layer, colour-mapped (:mod:`decalmaps.scene.layers.debug`); changes per frame.

    Examples
    --------
    >>> layer = DecalLayer("arrow", n_decals=500, radius=0.05, orient="flow", deform=True)
    >>> layer.radius, layer.method
    (0.05, 'direct')
    """

    _PER_FRAME = frozenset({"visible", "estimator", "b", "zoom", "quad_offset", "debug", "time", "window"})

    _OPTIONS = "DecalLayer"

    # ------------------------------------------------------------------ checks, one per attribute
    def _check_decal_map(self, value):
        return value if isinstance(value, DecalMap) else DecalMap(value)

    def _check_centers(self, value):
        if isinstance(value, str):
            if value not in placement.STRATEGIES:
                raise DecalmapsError(
                    f"centers must be one of {placement.STRATEGIES}, points, lat/lon, Samples or a "
                    f"DecalSet, got {value!r}"
                )
            return value
        if isinstance(value, (DecalSet, Samples)):
            return value
        if isinstance(value, dict):
            if set(value) != {"lat", "lon"}:
                raise DecalmapsError(f"centers as a dict must be {{'lat': ..., 'lon': ...}}, got keys {sorted(value)}")
            return value
        arr = float_array(
            "centers", value, "a strategy name, an (n, 3) array of points, lat/lon, Samples or a DecalSet"
        )
        if arr.ndim != 2 or arr.shape[1] != 3 or len(arr) == 0 or not np.isfinite(arr).all():
            raise DecalmapsError(
                f"centers must be a strategy name, a non-empty finite (n, 3) array of points, "
                f"lat/lon, Samples or a DecalSet, got shape {arr.shape}"
            )
        return arr

    def _check_n_decals(self, value):
        n = self._option("n_decals", value)
        if n is not None:
            check_memory(n * BYTES_PER_DECAL, f"n_decals = {n:,}")
        return n

    def _check_seed(self, value):
        if isinstance(value, (float, np.floating)):  # a seed of 1.5 is not a seed
            raise DecalmapsError(f"seed must be an integer >= 0, got {value!r}")
        return self._option("seed", value)

    def _check_radius(self, value):
        return self._option("radius", value)

    def _check_factor(self, value):
        return _pair("factor", value)

    def _check_opacity_factor(self, value):
        return _pair("opacity_factor", value)

    def _check_scale_range(self, value):
        return _pair("scale_range", value)

    def _check_opacity_range(self, value):
        return _pair("opacity_range", value)

    def _check_opacity(self, value):
        return _unit_interval("opacity", value)

    def _check_tint(self, value):
        if not isinstance(value, (str, np.ndarray)):
            to_rgba(value, name="tint")  # a tuple must be a colour; strings may name attributes
        return value

    def _check_deform(self, value):
        return bool(value)

    def _check_estimator(self, value):
        return param.check_estimator(value)

    def _check_exact(self, value):
        if value is not True and value is not False and value != "auto":
            raise DecalmapsError(f"exact must be False, True or 'auto', got {value!r}")
        return value

    def _check_exact_curvature(self, value):
        return self._option("exact_curvature", value)

    def _check_b(self, value):
        return self._option("b", value)

    def _check_max_angle(self, value):
        return self._option("max_angle", value)

    def _check_method(self, value):
        if value not in METHODS:
            raise DecalmapsError(f"method must be one of {METHODS}, got {value!r}")
        return value

    def _check_criterion(self, value):
        if not isinstance(value, str) or value not in CRITERIA:
            raise DecalmapsError(f"criterion must be one of {tuple(CRITERIA)}, got {value!r}")
        return value

    def _check_order(self, value):
        if value is None or (isinstance(value, str) and value == "sublayers"):
            return value
        if isinstance(value, str):
            raise DecalmapsError(f"order must be None, an array or 'sublayers', got {value!r}")
        arr = float_array("order", value, "None, an (n,) array of numbers or 'sublayers'")
        if arr.ndim != 1 or not np.isfinite(arr).all():
            raise DecalmapsError(f"order must be a finite (n,) array, got shape {arr.shape}")
        return arr

    def _check_orient(self, value):
        if value is None or isinstance(value, str):
            return value
        d = float_array("orient", value, "None, 'random', an attribute name or a non-zero (x, y, z)")
        if d.shape != (3,) or not np.isfinite(d).all() or not np.any(d):
            raise DecalmapsError(
                f"orient must be None, 'random', an attribute name or a non-zero (x, y, z), got {value!r}"
            )
        return d

    def _check_image_by(self, value):
        if value is None or isinstance(value, str):
            return value
        if isinstance(value, (list, tuple)) and len(value) == 2 and all(isinstance(v, str) for v in value):
            return tuple(value)
        raise DecalmapsError(f"image_by must be an attribute name or two (for a 2D map), got {value!r}")

    def _check_clim(self, value):
        if value is None:
            return None
        if isinstance(value, (list, tuple)) and len(value) == 2 and all(isinstance(v, (list, tuple)) for v in value):
            return tuple(clim_value("clim", v) for v in value)  # one range per attribute of a 2D map
        return clim_value("clim", value)

    def _check_spacing(self, value):
        if value is None:
            return None
        if np.ndim(float_array("spacing", value, "a radius or (r_lo, r_hi)")) == 0:
            v = number("spacing", value)
            if not (np.isfinite(v) and v > 0):
                raise DecalmapsError(f"spacing must be > 0, got {value}")
            return v
        return _pair("spacing", value, positive=True)

    def _check_importance(self, value):
        return attribute_name("importance", value)

    def _check_scale(self, value):
        return attribute_name("scale", value)

    def _check_tint_cmap(self, value):
        return cmap_value("tint_cmap", value)

    def _check_tint_clim(self, value):
        return clim_value("tint_clim", value)

    def _check_scale_norm(self, value):
        return norm_value("scale_norm", value)

    def _check_opacity_norm(self, value):
        return norm_value("opacity_norm", value)

    def _check_tint_norm(self, value):
        return norm_value("tint_norm", value)

    def _check_image_norm(self, value):
        if isinstance(value, (list, tuple)):  # one per attribute of a 2D map
            if len(value) != 2:
                raise DecalmapsError(f"image_norm must be one scale or two (for a 2D map), got {value!r}")
            return tuple(norm_value("image_norm", v) for v in value)
        return norm_value("image_norm", value)

    def _check_halo(self, value):
        if value is True:
            return Halo()
        if value is False:
            return None
        if value is not None and not isinstance(value, Halo):
            raise DecalmapsError(f"halo must be a Halo, True or None, got {type(value).__name__}")
        return value

    def _check_normal_map(self, value):
        return bool(value)

    def _check_quad_offset(self, value):
        return self._option("quad_offset", value)

    def _check_debug(self, value):
        from .debug import DEBUG_VIEWS

        if value is not None and (not isinstance(value, str) or value not in DEBUG_VIEWS):
            raise DecalmapsError(f"debug must be None or one of {tuple(DEBUG_VIEWS)}, got {value!r}")
        return value

    def debug_view(self, surface):
        """The :class:`~decalmaps.scene.layers.debug.DebugView` the renderer draws for ``debug``."""
        from .debug import debug_view

        desc = self.describe(surface)
        cached = self.__dict__.get("_debug_view")
        if cached is not None and cached[0] is desc and cached[1] == self.debug:
            return cached[2]
        view = debug_view(self.debug, desc)
        object.__setattr__(self, "_debug_view", (desc, self.debug, view))
        return view

    def _check_combination(self):
        if self.deform and (not isinstance(self.orient, str) or self.orient == "random"):
            raise DecalmapsError("deform=True needs orient=<vector attribute name>")
        if self.zoom is not None and self.method == "sublayers":
            raise DecalmapsError("zoom needs the direct method: the sub-layer split holds for one radius only")
        if (self.normal_map or self.halo is not None) and self.method == "quads":
            raise DecalmapsError("normal_map and halo are not drawn by the quads baseline")
        if self.normal_map and self.method not in ("direct", "raster"):
            raise DecalmapsError(
                "normal_map=True is drawn by the direct method's raster form: method 'direct' or 'raster'"
            )
        if self.times is not None and self.method not in DIRECT_FORMS:
            raise DecalmapsError("events (times=) are drawn by the direct method only")

    # ------------------------------------------------------------------ description
    def _placed(self, surface) -> tuple[DecalSet, np.ndarray | None]:
        """The decal set at its centres, and the images a given DecalSet already chose."""
        c = self.centers
        if isinstance(c, DecalSet):
            ds = c.take(np.arange(len(c)))  # a copy: the user's set is never modified
            return ds, ds.decal_index.copy()
        samples = (
            c
            if isinstance(c, Samples)
            else placement.place(
                surface,
                c,
                count=self.n_decals,
                spacing=self.spacing,
                importance=self.importance,
                seed=self.seed,
                max_distance=self.max_distance,
            )
        )
        return placement.decal_set(surface, samples), None

    def base_radius(self, surface, count: int):
        """``radius`` (a number, or one per decal), or the automatic radius for ``count`` decals."""
        if self.radius is None:
            return placement.auto_radius(
                surface.area, count, max_radius=surface.radius / 4, min_radius=placement.readable_radius(surface)
            )
        if np.ndim(self.radius) and len(self.radius) != count:
            raise DecalmapsError(f"radius has {len(self.radius)} values for {count} decals")
        return self.radius

    def expected_count(self, surface) -> int | None:
        """The number of decals placement will make, when it is known before placing."""
        c = self.centers
        if isinstance(c, (DecalSet, Samples)):
            return len(c)
        if isinstance(c, dict):
            return int(np.size(c.get("lat", ())))
        if isinstance(c, str):
            if c == "faces":
                return surface.n_faces
            if c == "uniform" or (c in ("poisson", "auto") and self.spacing is None):
                return 1000 if self.n_decals is None else self.n_decals
            return self.n_decals
        return int(np.shape(c)[0]) if np.ndim(c) else None

    def _describe(self, surface) -> DecalDescription:
        ds, given_images = self._placed(surface)
        if self.times is not None:
            if len(self.times) != len(ds):
                raise DecalmapsError(f"times has {len(self.times)} values for {len(ds)} decals (give one per centre)")
            ds.data["_time"] = np.asarray(self.times, np.float64)
        size = (
            per_decal(self.scale, ds, surface, "scale", self.scale_range, self.factor, self.scale_norm)
            if self.scale is not None
            else np.ones(len(ds))
        )
        ds.radius = self.base_radius(surface, len(ds)) * size
        if (ds.radius <= 0).any():
            raise DecalmapsError(f"scale gives {int((ds.radius <= 0).sum())} decals a radius <= 0")
        if len(ds) > 1 and float(np.median(ds.radius)) > surface.radius:
            warnings.warn(
                f"decal radius {float(np.median(ds.radius)):.4g} is larger than the surface's bounding "
                f"radius {surface.radius:.4g}: each decal covers the whole surface (radius is in the "
                "mesh's units; leave it out for a radius from the area and the count)",
                stacklevel=3,
            )
        ds.opacity = per_decal(
            self.opacity, ds, surface, "opacity", self.opacity_range, self.opacity_factor, self.opacity_norm
        )
        ds.tint = tints(self.tint, self.tint_cmap, self.tint_clim, ds, surface, self.tint_norm)
        ds.tangent_u = self._orientation(surface, ds)
        if given_images is None or self.image_by is not None:
            ds.decal_index = self._images(surface, ds)
        deform_values, per_face = None, False
        if self.deform:
            att = surface[self.orient]
            per_face = att.association == "cell"
            deform_values = surface.triangle_values(self.orient) if per_face else att.values
            if not np.isfinite(deform_values).all():
                raise DecalmapsError(f"deform: vector field {self.orient!r} contains NaN or inf")
            deform_values = np.asarray(deform_values, np.float32)
            if not self._fades_by_data():
                _warn_if_vanishing(deform_values, f"deform: the vector field {self.orient!r}", "vertices or faces")
        if self.order is not None and not isinstance(self.order, str):
            ds.order = per_decal(self.order, ds, surface, "order", None, (0, 1))
        ds = ds.sorted()
        labels = None
        if self.method == "sublayers" or isinstance(self.order, str):
            labels = split(ds.center, ds.radius, criterion=self.criterion)
            if isinstance(self.order, str):
                # descending sub-layer: sub-layer 0 drawn last, on top, as the sub-layer pipeline shows it
                ds.order = -labels.astype(np.float64)
                idx = np.argsort(ds.order, kind="stable")
                ds, labels = ds.sorted(), labels[idx]
        return DecalDescription(
            ds,
            self.decal_map,
            self.estimator,
            self.b,
            deform_values,
            per_face,
            self.max_angle,
            self.method,
            labels,
            self.criterion,
            self.mapping_ranges(surface),
        )

    def mapping_ranges(self, surface) -> dict:
        """The value range of each attribute mapping in data units (what the legend labels):
        ``{"scale": (lo, hi), "opacity": ..., "tint": ..., "image": [(lo, hi), ...]}``, only
        the channels an attribute drives (a categorical tint has no range)."""
        out = {}
        for key, name, clim, norm in (
            ("scale", self.scale, self.scale_range, self.scale_norm),
            ("opacity", self.opacity, self.opacity_range, self.opacity_norm),
            ("tint", self.tint, self.tint_clim, self.tint_norm),
        ):
            if isinstance(name, str) and name in surface and surface[name].kind != "categorical":
                att = surface[name]
                out[key] = value_range(magnitude(att, att.values), clim, name, norm)
        names = self.image_names()
        if names:
            out["image"] = [
                value_range(magnitude(surface[n], surface[n].values), c, n, m)
                for n, c, m in zip(names, self._image_clims(names), self._image_norms(names))
            ]
        return out

    def _image_clims(self, names):
        return self.clim if (self.clim is not None and len(names) > 1) else [self.clim] * len(names)

    def _image_norms(self, names):
        n = self.image_norm
        if isinstance(n, tuple):
            if len(names) != 2:
                raise DecalmapsError("image_norm: two scales need two image_by attributes (a 2D map)")
            return n
        return (n,) * len(names)

    def halo_description(self, surface) -> DecalDescription | None:
        """The layer's halo as decals of its own: the same centres and frames, radii grown by
        ``halo.width``, the halo's colour, images of the blurred decal alpha."""
        if self.halo is None:
            return None
        desc = self.describe(surface)
        cached = self.__dict__.get("_halo_desc")
        if cached is not None and cached[0] is desc and cached[1] == self.halo:
            return cached[2]
        halo = halo_of(desc, self.halo)
        object.__setattr__(self, "_halo_desc", (desc, self.halo, halo))
        return halo

    def set_estimator(self, estimator: str) -> None:
        """Change the radial estimator; takes effect on the next frame, with no re-placement."""
        self.estimator = estimator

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
            V = ds.data[o]
            tangential = V - np.sum(V * ds.normal, axis=1, keepdims=True) * ds.normal
            if not self._fades_by_data():
                _warn_if_vanishing(
                    tangential,
                    f"orient: the vector field {o!r}",
                    "decal centres",
                    "those decals keep the default frame",
                )
            return param.orient_by_field(V, ds.normal, base)
        d = np.asarray(o, dtype=np.float64)
        if d.shape != (3,) or not np.isfinite(d).all() or not np.any(d):
            raise DecalmapsError(f"orient must be None, 'random', an attribute name or a non-zero (x, y, z), got {o!r}")
        return param.tangent_frame(ds.normal, direction=d)

    def _fades_by_data(self) -> bool:
        """Size or opacity mapped from data: where a field vanishes, its decals shrink or fade on
        purpose (the reservoir's still aquifer), so a vanishing field is no sign of a mistake."""
        return isinstance(self.scale, str) or isinstance(self.opacity, str)

    def image_names(self) -> tuple[str, ...]:
        """The attributes that pick the image (empty when the image is fixed)."""
        if self.image_by is None:
            return ()
        return (self.image_by,) if isinstance(self.image_by, str) else tuple(self.image_by)

    def _images(self, surface, ds):
        names = self.image_names()
        if not names:
            return np.zeros(len(ds), np.int64)
        atts = [surface[name] for name in names]  # an unknown name: the surface's error, naming it
        values = [ds.data[name] for name in names]
        undefined = np.zeros(len(ds), bool)
        for att, v in zip(atts, values):
            undefined |= np.isnan(np.asarray(magnitude(att, v), np.float64))
        # a decal on an undefined value (NaN, an undefined code) has no image to show: hidden
        ds.opacity = np.where(undefined, 0.0, ds.opacity)
        return self.images_of(surface, *values)

    def images_of(self, surface, *values) -> np.ndarray:
        """The image index this layer picks for attribute values (one array per ``image_by``
        attribute, as the surface holds them: codes for a categorical one); what a legend asks
        to show the image of a category or a bin. Undefined values get image 0."""
        names = self.image_names()
        if len(values) != len(names):
            raise DecalmapsError(f"images_of: {len(names)} value arrays needed (image_by), got {len(values)}")
        picked, ranges = [], []
        norms = self._image_norms(names)
        for axis, (name, clim, norm, raw) in enumerate(zip(names, self._image_clims(names), norms, values)):
            att = surface[name]  # raises a clear error for an unknown name
            if att.kind == "categorical" and not norm.is_linear:
                raise DecalmapsError(
                    f"image_norm: attribute {name!r} is categorical: a {norm.kind} scale does not apply"
                )
            v = np.asarray(magnitude(att, np.asarray(raw)), np.float64)
            codes = att.codes
            if att.kind == "categorical" and clim is None and len(codes) == self.decal_map.shape[axis] > 1:
                # one image per category, in code order: bins over the codes' span would put two
                # non-contiguous codes (1, 2, 7) in one bin; for codes 0..k-1 this is the same pick
                v = np.where(np.isnan(v), np.nan, np.searchsorted(codes, np.nan_to_num(v)))
                lo_hi = (0.0, float(len(codes) - 1))
            else:
                lo_hi = value_range(magnitude(att, att.values), clim, name, norm)
            picked.append(np.where(np.isnan(v), lo_hi[0], v))
            ranges.append(lo_hi)
        return self.decal_map.pick(*picked, ranges=ranges, norms=norms)

    def __repr__(self):
        return f"DecalLayer({self.decal_map!r}, estimator={self.estimator!r})"
