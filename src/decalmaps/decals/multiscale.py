"""Multiscale decal sets: a nested hierarchy of blue-noise centres over a surface, and the
aggregate of the data points each centre stands for at every level (paper Sec. 6, item 4).

Design decisions:

* **Levels are prefixes of one progressive ordering.** The ordering is built level by level by
  dart throwing (:func:`decalmaps.decals.poisson.dart_throw`) at radii ``r_l = r_0 /
  sqrt(ratio)^l``: level ``l`` throws the centres of level ``l - 1`` first, then the remaining
  uniform candidates in one fixed random order. Earlier centres are at least ``r_{l-1} > r_l``
  apart, so none of them is rejected: every level contains the previous one, and every level
  is itself a Poisson-disk set of its radius (each prefix of the ordering is well spread), with
  about ``ratio`` times the centres of the previous one. Sample elimination, which places the
  single-level layer, gives one set per count; repeating it per level would not nest.
* **Coarse levels throw a random prefix of the candidates** (about 12 per expected centre; the
  candidates are in random order, so a prefix is a uniform subset), so the cost is dominated by
  the finest level: linear in the candidates, not in candidates x levels.
* **Membership is exact at every level**: each data point belongs to its nearest centre of that
  level (Euclidean, 3D, scipy's k-d tree with every core), not to the parent of its finer
  centre, so a coarse decal summarises exactly the points closest to it.
* **Aggregates without Python loops**: counts and sums by ``bincount``, min / max by one stable
  sort of the members per level and ``reduceat``, the mode of a category by a ``bincount`` of
  (centre, code) pairs (ties: the smallest code). Undefined values (NaN, code -1) are left out
  of every aggregate but ``count``; a centre with no defined member gets NaN (code -1).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.errors import DecalmapsError
from ..core.surface import UNDEFINED, Surface
from .decalset import Samples

__all__ = ["Hierarchy", "hierarchy", "assign", "aggregate", "AGGREGATES", "level_weights", "level_view", "morton_keys"]

#: what a decal can show of its members' values
AGGREGATES = ("mean", "min", "max", "mode", "count")

#: dart throwing to saturation leaves about this many centres per r^2 of area (random sequential
#: adsorption jams at 54.7% coverage of discs of diameter r: 0.547 / (pi / 4) = 0.70)
_JAMMED_DENSITY = 0.70

#: candidates a coarse level throws, per centre it is expected to keep
_COARSE_CANDIDATES = 12


@dataclass(frozen=True)
class Hierarchy:
    """Nested centre sets: level ``l`` is the first ``sizes[l]`` centres of ``samples``.

    Attributes
    ----------
    samples : Samples
        The centres on the surface in progressive order.
    sizes : (K,) int ndarray
        Centres in each level (increasing; the last is ``len(samples)``).
    radius : (K,) ndarray
        Each level's Poisson-disk radius: no two of its centres are closer.
    spacing : (K,) ndarray
        Each level's median distance from a centre to its nearest neighbour in the level.
    """

    samples: Samples
    sizes: np.ndarray
    radius: np.ndarray
    spacing: np.ndarray

    @property
    def n_levels(self) -> int:
        return len(self.sizes)

    def level_of(self) -> np.ndarray:
        """(n,) the coarsest level each centre belongs to."""
        return np.searchsorted(self.sizes, np.arange(len(self.samples)), side="right")


def _progress(enabled):
    from .placement import _Progress

    return _Progress("multiscale", enabled)


def hierarchy(
    surface: Surface,
    *,
    coarsest: int = 64,
    finest: int = 100_000,
    ratio: float = 4.0,
    candidates: float = 4.0,
    seed: int = 0,
    progress=None,
) -> Hierarchy:
    """A progressive blue-noise ordering of centres on ``surface``, cut into nested levels.

    Parameters
    ----------
    coarsest, finest : int
        About how many centres the coarsest and the finest level hold.
    ratio : float
        About how many times more centres each level holds than the previous (> 1).
    candidates : float
        Uniform candidates per centre of the finest level.

    Examples
    --------
    >>> from decalmaps.core import shapes
    >>> h = hierarchy(shapes.icosphere(subdivisions=3), coarsest=20, finest=1000, progress=False)
    >>> bool(np.all(np.diff(h.sizes) > 0)), h.n_levels
    (True, 4)
    """
    from scipy.spatial import cKDTree

    from .placement import uniform
    from .poisson import dart_throw

    for name, v, lo in (("coarsest", coarsest, 1), ("finest", finest, 1)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < lo:
            raise DecalmapsError(f"multiscale: {name} must be a whole number >= {lo}, got {v!r}")
    if finest < coarsest:
        raise DecalmapsError(f"multiscale: finest ({finest}) must be >= coarsest ({coarsest})")
    if not (np.isfinite(ratio) and ratio > 1.0):
        raise DecalmapsError(f"multiscale: ratio must be a number > 1, got {ratio!r}")
    if not (np.isfinite(candidates) and candidates >= 1.0):
        raise DecalmapsError(f"multiscale: candidates must be >= 1, got {candidates!r}")
    prog = _progress(progress)
    n_levels = 1 + int(np.ceil(np.log(finest / coarsest) / np.log(ratio) - 1e-9))
    r_fine = np.sqrt(_JAMMED_DENSITY * surface.area / finest)
    radii = r_fine * np.sqrt(ratio) ** np.arange(n_levels - 1, -1, -1)
    cand = uniform(surface, int(np.ceil(candidates * finest)), seed=seed)
    n_cand = len(cand)
    prog(f"{n_cand:,} candidates, {n_levels} levels")
    kept = np.zeros(0, np.int64)
    is_kept = np.zeros(n_cand, bool)
    sizes, spacing = [], []
    for level, r in enumerate(radii):
        expected = _JAMMED_DENSITY * surface.area / r**2
        m = n_cand if level == n_levels - 1 else min(n_cand, int(np.ceil(_COARSE_CANDIDATES * expected)))
        head = np.arange(m)
        order = np.concatenate([kept, head[~is_kept[:m]]])
        keep = dart_throw(cand.points[order], r)
        # the previous level's centres are 2 r apart or more: dart throwing keeps all of them
        assert len(keep) >= len(kept) and np.array_equal(keep[: len(kept)], np.arange(len(kept)))
        new = order[keep[len(kept) :]]
        kept = np.concatenate([kept, new])
        is_kept[new] = True
        pts = cand.points[kept]
        probe = pts if len(pts) <= 20_000 else pts[np.random.default_rng(seed).choice(len(pts), 20_000, replace=False)]
        d, _ = cKDTree(pts).query(probe, k=2, workers=-1) if len(pts) > 1 else (np.full((1, 2), 2 * r), None)
        sizes.append(len(kept))
        spacing.append(float(np.median(d[:, 1])))
        prog(f"level {level}: {len(kept):,} centres, radius {r:.4g}")
    samples = Samples(cand.points[kept], cand.faces[kept], cand.bary[kept])
    return Hierarchy(samples, np.asarray(sizes, np.int64), radii, np.asarray(spacing))


def assign(h: Hierarchy, points, *, progress=None) -> list[np.ndarray]:
    """For each level, the index of every data point's nearest centre of that level ((m,) int32).

    ``points`` is (m, 3) in the surface's coordinates (not modified)."""
    from scipy.spatial import cKDTree

    pts = np.asarray(points, np.float64)
    if pts.ndim != 2 or pts.shape[1] != 3 or len(pts) == 0:
        raise DecalmapsError(f"multiscale: points must be a non-empty (m, 3) array, got shape {pts.shape}")
    if not np.isfinite(pts).all():
        raise DecalmapsError(f"multiscale: points has {int((~np.isfinite(pts)).any(axis=1).sum())} non-finite rows")
    prog = _progress(progress)
    out = []
    for level, size in enumerate(h.sizes):
        _, idx = cKDTree(h.samples.points[:size]).query(pts, workers=-1)
        out.append(idx.astype(np.int32))
        prog(f"{len(pts):,} points assigned to level {level}")
    return out


def aggregate(members: np.ndarray, n: int, values, how: str, *, categorical: bool = False) -> np.ndarray:
    """The ``how`` of ``values`` over the members of each of ``n`` centres.

    ``members`` is each value's centre ((m,) ints in [0, n)); ``how`` one of
    :data:`AGGREGATES`. Means and extremes are float64 (NaN for a centre with no defined
    member), modes are codes (-1 where no member is defined), counts include undefined values.

    Examples
    --------
    >>> aggregate(np.array([0, 0, 1]), 3, np.array([1.0, 3.0, 5.0]), "mean")
    array([ 2.,  5., nan])
    """
    members = np.asarray(members)
    v = np.asarray(values)
    if how not in AGGREGATES:
        raise DecalmapsError(f"multiscale: aggregate must be one of {AGGREGATES}, got {how!r}")
    if how == "count":
        return np.bincount(members, minlength=n).astype(np.float64)
    if categorical != (how == "mode"):
        raise DecalmapsError(
            f"multiscale: {'a categorical attribute takes' if categorical else 'mode is for categorical attributes;'}"
            f" {'mode or count' if categorical else 'use mean, min, max or count'}, got {how!r}"
        )
    if categorical:
        ok = v != UNDEFINED
        codes, code_of = np.unique(v[ok], return_inverse=True)
        out = np.full(n, UNDEFINED, np.int64)
        if len(codes) == 0:
            return out
        table = np.bincount(members[ok].astype(np.int64) * len(codes) + code_of, minlength=n * len(codes))
        table = table.reshape(n, len(codes))
        has = table.sum(axis=1) > 0
        out[has] = codes[np.argmax(table[has], axis=1)]  # argmax: the first, smallest code of a tie
        return out
    v = v.astype(np.float64)
    ok = ~np.isnan(v)
    members, v = members[ok], v[ok]
    count = np.bincount(members, minlength=n)
    out = np.full(n, np.nan)
    has = count > 0
    if how == "mean":
        out[has] = np.bincount(members, weights=v, minlength=n)[has] / count[has]
        return out
    order = np.argsort(members, kind="stable")
    starts = np.concatenate([[0], np.cumsum(count)[:-1]])[has]
    reduce = np.minimum if how == "min" else np.maximum
    out[has] = reduce.reduceat(v[order], starts)
    return out


def level_weights(level, spacing_px, n_levels: int, target: float, *, step: float = 2.0) -> np.ndarray:
    """The weight of each record's level (numpy twin of ``decal_multiscale.wgsl``'s level_tent).

    A record of level ``l`` whose level spacing projects to ``spacing_px`` pixels shows fully
    where that is the target, and fades linearly in ``log(spacing_px / target)`` over one
    level step on either side (``step``: the spacing factor between levels, ``sqrt(ratio)``),
    so two neighbouring levels cross-fade and their weights sum to one. The coarsest level stays
    where even it is denser than the target, the finest where even it is sparser.

    Examples
    --------
    >>> level_weights(np.array([0, 1, 1]), np.array([32.0, 16.0, 64.0]), 2, 32.0)
    array([1., 0., 1.])
    """
    level = np.asarray(level)
    x = np.log2(np.maximum(np.asarray(spacing_px, np.float64), 1e-30) / target) / np.log2(step)
    w = np.clip(1.0 - np.abs(x), 0.0, 1.0)
    w = np.where((level == 0) & (x < 0), 1.0, w)
    return np.where((level == n_levels - 1) & (x > 0), 1.0, w)


def level_view(level, spacing_px, next_px, n_levels: int, target: float, *, step: float = 2.0):
    """(alpha, radius factor) of each record in a view (numpy twin of ``decal_multiscale.wgsl``).

    ``spacing_px`` is the record's level spacing projected at its depth, ``next_px`` the next
    level's (0 for the finest). A record drawn under its finer twin (the same centre, the next
    level) gets ``w / (1 - w_next)``, so the two composite "over" to ``w`` of this level and
    ``w_next`` of the next one; the radius factor ``min(target / spacing_px, step)`` keeps every
    record of the cross-fade the same size on screen.

    Examples
    --------
    >>> a, f = level_view(np.array([0, 1]), np.array([45.25, 22.63]), np.array([22.63, 0.0]), 2, 32.0)
    >>> np.round(a, 2), np.round(f, 2)
    (array([1. , 0.5]), array([0.71, 1.41]))
    """
    level = np.asarray(level)
    w = level_weights(level, spacing_px, n_levels, target, step=step)
    next_px = np.asarray(next_px, np.float64)
    has_next = next_px > 0
    w_next = level_weights(level + 1, np.where(has_next, next_px, 1.0), n_levels, target, step=step)
    alpha = np.where(has_next, np.clip(w / np.maximum(1.0 - w_next, 1e-6), 0.0, 1.0), w)
    factor = np.minimum(target / np.maximum(np.asarray(spacing_px, np.float64), 1e-30), step)
    return alpha, factor


def _spread_bits(v: np.ndarray) -> np.ndarray:
    """The 10 low bits of ``v`` spread to every third bit (x -> x..x..x)."""
    v = v.astype(np.uint64) & np.uint64(0x3FF)
    for shift, mask in ((16, 0x30000FF), (8, 0x300F00F), (4, 0x30C30C3), (2, 0x9249249)):
        v = (v | (v << np.uint64(shift))) & np.uint64(mask)
    return v


def morton_keys(points) -> np.ndarray:
    """(n,) Z-order keys of points on a 1024^3 grid over their box: sorting by them puts
    neighbours near each other, so consecutive runs are compact regions.

    Examples
    --------
    >>> morton_keys(np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])).tolist()
    [0, 153391689, 306783378, 613566756]
    """
    p = np.asarray(points, np.float64)
    lo, hi = p.min(axis=0), p.max(axis=0)
    q = np.floor((p - lo) / np.maximum(hi - lo, 1e-300) * 1023.999).astype(np.int64)
    return _spread_bits(q[:, 0]) | (_spread_bits(q[:, 1]) << np.uint64(1)) | (_spread_bits(q[:, 2]) << np.uint64(2))
