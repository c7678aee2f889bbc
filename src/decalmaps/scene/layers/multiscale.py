"""The multiscale decal layer: decals that summarise many data points, at the density the view
asks for (paper Sec. 6, future work 4).

A :class:`MultiscaleDecalLayer` is a :class:`DecalLayer` whose decals are the records of every
level of a nested hierarchy (:mod:`decalmaps.decals.multiscale`): level ``l`` holds its
centres, each with the aggregate of the data points nearest to it at that level, a radius of
``size`` times the level's spacing, and the level's spacing in world units. The renderer draws
all records in one instanced pass whose vertex stage gives each record a weight from its
level's spacing as projected at the record's depth (``decal_multiscale.wgsl``): a level shows
where its spacing on screen is ``target`` pixels and cross-fades with its neighbours over one
level step, so the set shown changes continuously with the zoom and, per region, with depth:
nothing pops. Records are sorted by level (coarse first, fine drawn over), which is the draw
order; the layer's other options (images, tints, sizes, opacities by attribute, orientation,
estimator) act on the aggregated values as on any decal layer.

The data are ``points`` (m, 3) with ``data`` (name -> (m,) values: float for scalars, integer
codes for categories), or, without ``points``, the surface's own vertices (point data) or
triangle centres (cell data). An attribute named in ``data`` shadows the surface's one of the
same name for this layer; ``count`` (the members of each decal) and ``density`` (count over
its level's mean, so a size by it reads the same at every level) are always available.

Its options are declared with every layer kind's in :data:`decalmaps.core.options.LAYER_OPTIONS`
(``MultiscaleDecalLayer``: the decal layer's images and mappings, and its own), from which its
constructor, its spec table (``[[layers]] type = "multiscale"``) and its docs table come.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from ...core import options
from ...core.colors import to_rgba
from ...core.errors import DecalmapsError
from ...core.surface import Attribute
from ...decals import multiscale, placement
from ...decals.decalset import Samples
from .base import declared
from .decal import DecalDescription, DecalLayer

__all__ = ["MultiscaleDecalLayer", "MultiscaleDescription", "OPTIONS"]

#: this layer's own options (declared with the decal layer's in :data:`decalmaps.core.options.LAYER_OPTIONS`)
OPTIONS: dict[str, options.Option] = {
    n: o for n, o in options.LAYER_OPTIONS["MultiscaleDecalLayer"].items() if n in options._MULTISCALE_OWN
}

#: the finest level's default centre count at most (one per data point below it)
DEFAULT_FINEST_MAX = 1_000_000

#: what every decal knows of its members besides the data's aggregates: how many, and how many
#: over its level's mean (sizes by ``density`` read the same at every level)
_DERIVED = ("count", "density")


@dataclass(frozen=True)
class MultiscaleDescription(DecalDescription):
    """A decal description whose records belong to levels (records sorted by level)."""

    level: np.ndarray | None = None  # (n,) level of each record, in draw order
    spacing: np.ndarray | None = None  # (K,) each level's centre spacing, world units
    members: np.ndarray | None = None  # (K,) mean data points per non-empty decal of each level
    n_points: int = 0
    step: float = 2.0  # spacing factor between neighbouring levels


class _DataView:
    """The surface as this layer's mappings see it: its attributes, shadowed by the data's
    (so ranges, kinds and categories are the data points', as the user gave them)."""

    def __init__(self, surface, attributes):
        self._surface, self._attributes = surface, attributes

    def __getitem__(self, name):
        return self._attributes[name] if name in self._attributes else self._surface[name]

    def __contains__(self, name):
        return name in self._attributes or name in self._surface

    def __getattr__(self, name):
        return getattr(self._surface, name)


def _is_colour(name: str) -> bool:
    """Whether ``name`` is a colour (a tint of "white" or "#c62828"), not an attribute's name."""
    try:
        to_rgba(name)
    except DecalmapsError:
        return False
    return True


def _attribute(name, values) -> Attribute:
    v = np.asarray(values)
    if v.ndim != 1:
        raise DecalmapsError(f"data[{name!r}] must be one value per point, got shape {v.shape}")
    if v.dtype.kind in "iu":
        return Attribute(v.astype(np.int32), "point", "categorical")
    if v.dtype.kind not in "f":
        raise DecalmapsError(f"data[{name!r}] must be floats (scalars) or integers (category codes), got {v.dtype}")
    # float64 kept (a copy): the aggregates are of the values as given, not of float32 roundings
    return Attribute(v.astype(np.float64), "point", "scalar")


@declared
class MultiscaleDecalLayer(DecalLayer):
    """A decal layer over a hierarchy of levels: about ``target`` pixels between decals at any
    zoom, each decal the aggregate of the data points it stands for.

    Parameters
    ----------
    decals : DecalMap, str or image
        As for :class:`DecalLayer`.
    points : (m, 3) array, optional
        Data point positions (cells, events, samples) in the surface's coordinates; without
        them, the surface's vertices (point data) or triangle centres (cell data).
    data : dict, optional
        Attribute name -> (m,) values at ``points``: floats (scalars) or integer codes
        (categories). Needs ``points``.
    aggregate : str or dict
        What a decal shows of its members, per attribute (``{"mag": "max"}``) or for all:
        ``mean``, ``min``, ``max`` (scalars), ``mode`` (categories), ``count``. Default: mean
        of scalars, mode of categories. Every attribute the layer's mappings name is aggregated.
    target : float
        Pixels between neighbouring decals on screen (per frame, no rebuild).
    size : float
        Decal radius in level spacings (0.5: neighbouring discs touch).
    coarsest, finest, ratio, candidates, seed
        The hierarchy: about ``coarsest`` centres at the coarsest level, ``finest`` at the
        finest (one per data point by default, at most 10^6), ``ratio`` times more per level.
    members : str
        What a data point is called in the legend ("cells", "events").
    **kwargs
        The decal layer's options of images, colour, size and opacity by attribute,
        orientation and parametrization (``tint``, ``tint_cmap``, ``image_by``, ``scale``,
        ``opacity``, ``orient``, ``estimator``, ...).

    Examples
    --------
    >>> import numpy as np
    >>> pts = np.random.default_rng(0).normal(size=(5000, 3))
    >>> pts /= np.linalg.norm(pts, axis=1, keepdims=True)
    >>> layer = MultiscaleDecalLayer("disc", points=pts, data={"t": pts[:, 2]}, tint="t", target=24)
    >>> layer.target, layer.aggregate_of("t")
    (24.0, 'mean')
    """

    _PER_FRAME = DecalLayer._PER_FRAME | {"target"}

    _OPTIONS = "MultiscaleDecalLayer"
    #: the decal layer's options the levels set (the constructor refuses them)
    _FIXED = options.MULTISCALE_FIXED
    _FIXED_WHY = (
        "set by the levels (placement, radius per level spacing, draw order by level); "
        "use target, size, coarsest, finest"
    )

    # ------------------------------------------------------------------ checks
    def _check_target(self, value):
        return self._option("target", value)

    def _check_size(self, value):
        return self._option("size", value)

    def _check_coarsest(self, value):
        return self._option("coarsest", value)

    def _check_finest(self, value):
        return self._option("finest", value)

    def _check_ratio(self, value):
        return self._option("ratio", value)

    def _check_candidates(self, value):
        return self._option("candidates", value)

    def _check_members(self, value):
        if not isinstance(value, str) or not value.strip():
            raise DecalmapsError(f"members must be a word for the data points (e.g. 'cells'), got {value!r}")
        return value

    def _check_points(self, value):
        if value is None:
            return None
        pts = np.array(value, dtype=np.float64)  # a copy: the user's array is never modified
        if pts.ndim != 2 or pts.shape[1] != 3 or len(pts) == 0 or not np.isfinite(pts).all():
            raise DecalmapsError(f"points must be a non-empty finite (m, 3) array, got shape {pts.shape}")
        return pts

    def _check_data(self, value):
        if value is None:
            return None
        if not isinstance(value, dict):
            raise DecalmapsError(f"data must be a dict of name -> (m,) values, got {type(value).__name__}")
        return {str(k): _attribute(k, v) for k, v in value.items()}

    def _check_aggregate(self, value):
        pairs = value.items() if isinstance(value, dict) else ([] if value is None else [(None, value)])
        for name, how in pairs:
            if how not in multiscale.AGGREGATES:
                where = f"aggregate[{name!r}]" if name is not None else "aggregate"
                raise DecalmapsError(f"{where} must be one of {multiscale.AGGREGATES}, got {how!r}")
        return dict(value) if isinstance(value, dict) else value

    def _check_combination(self):
        super()._check_combination()
        if self.data is not None:
            if self.points is None:
                raise DecalmapsError("data needs points: the positions of the data points, one per value")
            for name, att in self.data.items():
                if len(att.values) != len(self.points):
                    raise DecalmapsError(f"data[{name!r}] has {len(att.values)} values for {len(self.points)} points")
        if self.finest is not None and self.finest < self.coarsest:
            raise DecalmapsError(f"finest ({self.finest}) must be >= coarsest ({self.coarsest})")

    # ------------------------------------------------------------------ data and levels
    def aggregate_of(self, name: str, surface=None) -> str:
        """How attribute ``name`` is summarised: the user's choice, else mean (scalars) or mode
        (categories)."""
        a = self.aggregate
        if isinstance(a, dict) and name in a:
            return a[name]
        if isinstance(a, str) and (a == "count" or self._kind(name, surface) != "categorical" or a == "mode"):
            return a
        return "mode" if self._kind(name, surface) == "categorical" else "mean"

    def _kind(self, name, surface):
        if self.data is not None and name in self.data:
            return self.data[name].kind
        return surface[name].kind if surface is not None and name in surface else "scalar"

    def _mapped_names(self) -> list[str]:
        names = [v for v in (self.scale, self.opacity, self.tint) if isinstance(v, str)]
        names += list(self.image_names())
        if isinstance(self.aggregate, dict):
            names += list(self.aggregate)
        return [n for n in dict.fromkeys(names) if n not in _DERIVED]

    def _point_values(self, surface):
        """(positions, {name: Attribute}) of the data points of every mapped attribute."""
        names = self._mapped_names()
        if self.points is not None:
            atts = dict(self.data or {})
            missing = [n for n in names if n not in atts and n not in surface and not _is_colour(n)]
            if missing:
                raise DecalmapsError(f"{missing[0]!r} is neither in data nor an attribute of the surface")
            for n in names:  # a colour name like "white" is no attribute: left to the decal layer
                if n not in atts and n in surface:
                    raise DecalmapsError(f"{n!r} is a surface attribute: give its values at the points in data")
            return self.points, atts
        assoc = {surface[n].association for n in names if n in surface}
        if len(assoc) > 1:
            raise DecalmapsError("multiscale: the attributes mix point and cell data; give points and data instead")
        if assoc == {"cell"}:
            tri = surface.vertices[surface.faces].mean(axis=1)
            return tri, {n: Attribute(surface.triangle_values(n), "point", surface[n].kind, surface[n].categories)
                         for n in names if n in surface}  # fmt: skip
        return surface.vertices, {n: surface[n] for n in names if n in surface}

    def levels(self, surface):
        """(hierarchy, data points, {name: Attribute}, per-level aggregates): built once per
        surface and hierarchy options; the mappings' options do not rebuild it."""
        pts, atts = self._point_values(surface)
        key = (
            surface, id(self.points), id(self.data), repr(self.aggregate), tuple(sorted(atts)),
            self.coarsest, self.finest, self.ratio, self.candidates, self.seed,
        )  # fmt: skip
        cached = self.__dict__.get("_levels")
        if cached is not None and cached[0] == key:
            return cached[1]
        finest = self.finest if self.finest is not None else min(len(pts), DEFAULT_FINEST_MAX)
        h = multiscale.hierarchy(
            surface,
            coarsest=min(self.coarsest, finest),
            finest=finest,
            ratio=self.ratio,
            candidates=self.candidates,
            seed=self.seed,
        )
        member_of = multiscale.assign(h, pts)
        aggs = []
        for level, size in enumerate(h.sizes):
            m = member_of[level]
            count = multiscale.aggregate(m, int(size), None, "count")
            # members over the level's mean: the same scale at every level (1 = an average decal)
            mean = float(count.sum()) / max(int(np.count_nonzero(count)), 1)
            agg = {"count": count, "density": count / max(mean, 1.0)}
            for name, att in atts.items():
                how = self.aggregate_of(name, surface)
                agg[name] = multiscale.aggregate(m, int(size), att.values, how, categorical=att.kind == "categorical")
            aggs.append(agg)
        out = (h, len(pts), atts, aggs)
        object.__setattr__(self, "_levels", (key, out))
        return out

    def expected_count(self, surface):
        """None: the levels' sizes are known once the hierarchy is built."""
        return None

    def _placed(self, surface):
        surface = surface._surface if isinstance(surface, _DataView) else surface
        h, _, _, aggs = self.levels(surface)
        # within a level in Morton order, so runs of records are compact regions the renderer
        # can cull as a whole (render/multiscale_pass.py)
        key = multiscale.morton_keys(h.samples.points)
        orders = [np.argsort(key[:size], kind="stable") for size in h.sizes]
        centre = np.concatenate(orders)
        level = np.repeat(np.arange(h.n_levels), h.sizes)
        samples = Samples(h.samples.points[centre], h.samples.faces[centre], h.samples.bary[centre])
        ds = placement.decal_set(surface, samples)
        for name in aggs[0]:
            ds.data[name] = np.concatenate([a[name][o] for a, o in zip(aggs, orders)])
        # a decal of no data point, or whose members' mapped values are all undefined, shows
        # nothing; its values are set to a defined one of theirs so no mapping meets a NaN
        hidden = ds.data["count"] == 0
        for name, v in ds.data.items():
            if name in aggs[0] and v.dtype.kind == "f":
                bad = np.isnan(v) | (hidden if name in _DERIVED else False)
                if bad.any() and not bad.all():
                    v[bad] = np.min(v[~bad])
                hidden |= np.isnan(v)
        ds.data["_hidden"] = hidden
        ds.data["_level"] = level
        ds.order = level.astype(np.float64)  # coarse first: each finer level is drawn over it
        object.__setattr__(self, "_record_radius", self.size * h.spacing[level])
        return ds, None

    def base_radius(self, surface, count):
        """Each record's radius: ``size`` times its level's spacing (set by the placement)."""
        return self.__dict__["_record_radius"]

    def _describe(self, surface) -> MultiscaleDescription:
        h, n_points, atts, aggs = self.levels(surface)
        desc = DecalLayer._describe(self, self.data_view(surface))
        ds = desc.decals
        ds.opacity = np.where(ds.data["_hidden"], 0.0, ds.opacity)
        members = np.array([n_points / max(int(np.count_nonzero(a["count"])), 1) for a in aggs])
        base = {f.name: getattr(desc, f.name) for f in fields(DecalDescription)}
        return MultiscaleDescription(
            **base,
            level=ds.data["_level"].copy(),
            spacing=h.spacing.copy(),
            members=members,
            n_points=n_points,
            step=float(np.sqrt(self.ratio)),
        )

    def data_view(self, surface):
        """The surface with this layer's data attributes (and ``count``) in front of its own:
        what the layer's mappings, and its legend, read kinds, ranges and categories from."""
        if isinstance(surface, _DataView):
            return surface
        _, _, atts, aggs = self.levels(surface)
        # the range of count and density is that of the decals that stand for something
        extra = {
            k: Attribute(np.concatenate([a[k][a["count"] > 0] for a in aggs]), "point", "scalar") for k in _DERIVED
        }
        return _DataView(surface, {**atts, **extra})

    def mapping_ranges(self, surface) -> dict:
        """The decal layer's ranges, read from the data points' values (and ``count``)."""
        return super().mapping_ranges(self.data_view(surface))

    # ------------------------------------------------------------------ per view
    def frame(self, scene, camera=None, *, height: int):
        """(alpha, radius, weight) of each record, in draw order, in a view ``height`` frame
        pixels high: the numpy twin of the vertex stage of ``decal_multiscale.wgsl`` (radius in
        world units; weight: its level's, which sums to one over a centre's records)."""
        camera = scene.camera if camera is None else camera
        desc = self.describe(scene.surface)
        centres = desc.decals.center
        depth = -(np.c_[centres, np.ones(len(centres))] @ camera.view_matrix().T)[:, 2]
        near, _ = camera.near_far(scene.extent.center, scene.extent.radius)
        focal = 0.5 * height / np.tan(np.radians(camera.fov) / 2)
        per_px = focal / np.maximum(depth, near)
        nxt = np.append(desc.spacing[1:], 0.0)[desc.level]
        px = desc.spacing[desc.level] * per_px
        k = len(desc.spacing)
        alpha, factor = multiscale.level_view(desc.level, px, nxt * per_px, k, self.target, step=desc.step)
        alpha = np.where(depth >= near, alpha, 0.0)  # nearer than the near plane: not shown
        return (
            alpha,
            desc.decals.radius * factor,
            multiscale.level_weights(desc.level, px, k, self.target, step=desc.step),
        )

    def level_at(self, surface, camera, height: int = 1024) -> float:
        """The (fractional) level shown at the camera's target: where the legend reads."""
        desc = self.describe(surface)
        focal = 0.5 * height / np.tan(np.radians(camera.fov) / 2)
        px = desc.spacing * focal / max(camera.distance, 1e-30)
        x = np.log(px / self.target) / np.log(desc.step)  # 0 where a level shows fully
        return float(np.clip(np.interp(0.0, -x, np.arange(len(px))), 0, len(px) - 1))

    def legend_note(self, surface, camera=None, height: int = 1024) -> str:
        """What a decal stands for at the level shown at the camera's target in a frame
        ``height`` pixels high (the coarsest without a camera):
        ``each decal: mean t of ~1,200 cells (level 3 of 7)``."""
        desc = self.describe(surface)
        level = 0 if camera is None else int(round(self.level_at(surface, camera, height)))
        n = float(desc.members[level])
        shown = [v for v in (self.tint, *self.image_names(), self.scale, self.opacity) if isinstance(v, str)]
        shown = [s for s in dict.fromkeys(shown) if s in self._mapped_names()]
        what = ", ".join(f"{self.aggregate_of(s, surface)} {s}" for s in shown)
        amount = f"~{n:,.0f}" if n >= 1.5 else "1"
        head = f"each decal: {what} of {amount} {self.members}" if what else f"each decal: {amount} {self.members}"
        tail = f"level {level + 1} of {len(desc.spacing)}"
        for channel, v in (("size", self.scale), ("opacity", self.opacity)):
            if isinstance(v, str) and v in _DERIVED:
                tail += f"; {channel} by {'members over the level mean' if v == 'density' else 'members'}"
        return f"{head} ({tail})"

    def __repr__(self):
        return f"MultiscaleDecalLayer({self.decal_map!r}, target={self.target!r})"
