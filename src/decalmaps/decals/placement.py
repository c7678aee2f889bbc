"""Where decals go on a surface: samples as (face, barycentric) pairs, and DecalSet assembly.

A placement returns :class:`Samples` (points on triangles, with the triangle and barycentric
coordinates), so that every per-vertex attribute can be interpolated exactly at the decal
centre and every per-face attribute read from its face. :func:`decal_set` turns samples into the
struct-of-arrays :class:`DecalSet` that the renderer draws.

Strategies: seeded area-uniform sampling (Monte Carlo), Poisson-disk by count or by radius,
importance-driven Poisson (a radius field from an attribute), face centres, user points snapped
to the surface, and geographic latitude / longitude on a globe.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..core.errors import DecalmapsError
from ..core.surface import Surface
from .decalset import DecalSet, Samples, at_samples, decal_set, interpolate

__all__ = [
    "Samples",
    "DecalSet",
    "STRATEGIES",
    "place",
    "auto_radius",
    "uniform",
    "snap",
    "decal_set",
    "interpolate",
    "poisson",
    "importance",
    "face_centers",
    "geographic",
    "latlon_to_xyz",
    "xyz_to_latlon",
]


def uniform(surface: Surface, n: int, *, seed: int = 0) -> Samples:
    """``n`` seeded points, uniform in area over the surface.

    Examples
    --------
    >>> from decalmaps.core import shapes
    >>> s = uniform(shapes.icosphere(subdivisions=2), 100, seed=1)
    >>> s.points.shape, s.faces.shape, s.bary.shape
    ((100, 3), (100,), (100, 3))
    """
    if not isinstance(n, (int, np.integer)) or n < 1:
        raise DecalmapsError(f"number of decals must be a positive integer, got {n!r}")
    rng = np.random.default_rng(seed)
    faces = _draw_faces(np.cumsum(surface.face_areas), rng.random(n))
    r1, r2 = rng.random(n), rng.random(n)
    s1 = np.sqrt(r1)
    bary = np.column_stack([1 - s1, s1 * (1 - r2), s1 * r2])
    return Samples(at_samples(surface.vertices, surface.faces, faces, bary), faces, bary)


def _draw_faces(cdf: np.ndarray, u: np.ndarray) -> np.ndarray:
    """The face of each uniform ``u`` in [0, 1) under the cumulative weights ``cdf``:
    ``searchsorted(cdf, u * cdf[-1], side="right")``, capped at the last face.

    Millions of keys miss the cache on every probe of a plain search. Over a cdf that fits in
    cache (up to 2^20 faces), a guide table of the first index above each of ``len(cdf)``
    equal steps narrows each search to one step (4 M keys on the bunny: 0.2 s instead of 0.75);
    over a bigger cdf the keys are searched in sorted order and put back (on 10 M triangles ten
    times faster than as they come). Every path gives searchsorted's answer."""
    keys = u * cdf[-1]
    if len(keys) > 10_000 and len(cdf) <= 1 << 20:
        step = cdf[-1] / len(cdf)
        guide = np.searchsorted(cdf, np.arange(len(cdf) + 1) * step, side="right")
        return _guided_search(cdf, keys, guide, step)
    faces = np.empty(len(keys), np.int64)
    if len(keys) > 10_000:
        order = np.argsort(keys)
        faces[order] = np.searchsorted(cdf, keys[order], side="right")
    else:
        faces[:] = np.searchsorted(cdf, keys, side="right")
    return np.minimum(faces, len(cdf) - 1)


@njit(cache=True)
def _guided_search(cdf, keys, guide, step):
    n_steps, last = guide.shape[0] - 1, cdf.shape[0] - 1
    out = np.empty(keys.shape[0], np.int64)
    for i in range(keys.shape[0]):
        k = keys[i]
        b = min(max(int(k / step), 0), n_steps - 1)
        lo, hi = guide[b], guide[b + 1]
        # the answer (first index whose cdf exceeds k) lies in [lo, hi] unless k / step rounded
        # across a step boundary: widen until it does
        while lo > 0 and cdf[lo - 1] > k:
            lo -= 1
        while hi <= last and cdf[hi] <= k:
            hi += 1
        while lo < hi:
            mid = (lo + hi) // 2
            if cdf[mid] > k:
                hi = mid
            else:
                lo = mid + 1
        out[i] = min(lo, last)
    return out


def _closest_on_triangles(p, a, b, c):
    """Closest point on triangles (a, b, c) to points p, all (n, 3); returns point and bary."""
    ab, ac, ap = b - a, c - a, p - a
    d1, d2 = np.einsum("ij,ij->i", ab, ap), np.einsum("ij,ij->i", ac, ap)
    bp = p - b
    d3, d4 = np.einsum("ij,ij->i", ab, bp), np.einsum("ij,ij->i", ac, bp)
    cp = p - c
    d5, d6 = np.einsum("ij,ij->i", ab, cp), np.einsum("ij,ij->i", ac, cp)
    va = d3 * d6 - d5 * d4
    vb = d5 * d2 - d1 * d6
    vc = d1 * d4 - d3 * d2
    n = len(p)
    bary = np.zeros((n, 3))
    done = np.zeros(n, bool)

    def put(mask, w):
        m = mask & ~done
        bary[m] = w[m] if w.ndim == 2 else w
        done[m] = True

    one = np.ones(n)
    put((d1 <= 0) & (d2 <= 0), np.column_stack([one, 0 * one, 0 * one]))
    put((d3 >= 0) & (d4 <= d3), np.column_stack([0 * one, one, 0 * one]))
    put((d6 >= 0) & (d5 <= d6), np.column_stack([0 * one, 0 * one, one]))
    with np.errstate(divide="ignore", invalid="ignore"):
        t = d1 / (d1 - d3)
        put((vc <= 0) & (d1 >= 0) & (d3 <= 0), np.column_stack([1 - t, t, 0 * one]))
        t = d2 / (d2 - d6)
        put((vb <= 0) & (d2 >= 0) & (d6 <= 0), np.column_stack([1 - t, 0 * one, t]))
        t = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        put((va <= 0) & ((d4 - d3) >= 0) & ((d5 - d6) >= 0), np.column_stack([0 * one, 1 - t, t]))
        denom = 1.0 / (va + vb + vc)
        v, w = vb * denom, vc * denom
        put(np.ones(n, bool), np.column_stack([1 - v - w, v, w]))
    q = bary[:, :1] * a + bary[:, 1:2] * b + bary[:, 2:3] * c
    return q, bary


def snap(
    surface: Surface, points, *, max_distance: float | None = None, on_far: str = "raise", k: int = 8
) -> tuple[Samples, np.ndarray]:
    """Snap points to the nearest surface point.

    Candidate triangles are those around the ``k`` nearest vertices; the exact closest point on
    each candidate is taken. Points farther than ``max_distance`` raise (``on_far="raise"``) or
    are dropped (``on_far="drop"``, with a warning that counts them).

    Returns
    -------
    samples : Samples
    kept : ndarray of int
        Index into ``points`` of each sample.
    """
    from scipy.spatial import cKDTree

    pts = np.asarray(points, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != 3 or len(pts) == 0:
        raise DecalmapsError(f"points must have shape (n, 3) with n >= 1, got {pts.shape}")
    if not np.isfinite(pts).all():
        raise DecalmapsError("points contain NaN or inf")
    if on_far not in ("raise", "drop"):
        raise DecalmapsError(f"on_far must be 'raise' or 'drop', got {on_far!r}")
    V, F = surface.vertices, surface.faces
    # vertex -> incident triangles as CSR
    order = np.argsort(F.ravel(), kind="stable")
    tri_of = order // 3
    starts = np.searchsorted(F.ravel()[order], np.arange(len(V) + 1))
    k = min(k, len(V))
    _, nearest = cKDTree(V).query(pts, k=k)
    nearest = nearest.reshape(len(pts), -1)
    best_d = np.full(len(pts), np.inf)
    best_q = np.zeros_like(pts)
    best_f = np.zeros(len(pts), np.int64)
    best_b = np.zeros((len(pts), 3))
    for j in range(nearest.shape[1]):
        vid = nearest[:, j]
        counts = starts[vid + 1] - starts[vid]
        rows = np.repeat(np.arange(len(pts)), counts)
        if rows.size == 0:  # isolated vertices (scans keep some) have no triangles to snap to
            continue
        offs = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
        tris = tri_of[np.repeat(starts[vid], counts) + offs]
        q, b = _closest_on_triangles(pts[rows], V[F[tris, 0]], V[F[tris, 1]], V[F[tris, 2]])
        d = np.linalg.norm(q - pts[rows], axis=1)
        # per point minimum over its candidate rows
        sort = np.lexsort((d, rows))
        first = np.concatenate([[True], rows[sort][1:] != rows[sort][:-1]])
        sel = sort[first]
        r = rows[sel]
        better = d[sel] < best_d[r]
        r, sel = r[better], sel[better]
        best_d[r], best_q[r], best_f[r], best_b[r] = d[sel], q[sel], tris[sel], b[sel]
    if np.isinf(best_d).any():
        i = int(np.argmax(np.isinf(best_d)))
        raise DecalmapsError(f"point {i} has only isolated vertices (no triangles) among its {k} nearest vertices")
    kept = np.arange(len(pts))
    if max_distance is not None:
        far = best_d > max_distance
        if far.any():
            if on_far == "raise":
                i = int(np.argmax(far))
                raise DecalmapsError(
                    f"{int(far.sum())} points lie farther than max_distance={max_distance} from the "
                    f"surface (point {i} at distance {best_d[i]:.4g})"
                )
            import warnings

            warnings.warn(f"dropped {int(far.sum())} points farther than {max_distance} from the surface", stacklevel=2)
            kept = kept[~far]
            if len(kept) == 0:
                raise DecalmapsError("no point lies within max_distance of the surface")
    return Samples(best_q[kept], best_f[kept], best_b[kept]), kept


# ---------------------------------------------------------------------- more strategies
class _Progress:
    """Prints stage timings for work that takes longer than about a second."""

    def __init__(self, label: str, enabled):
        import time

        self.label, self.enabled, self.t0, self.time = label, enabled, time.perf_counter(), time.perf_counter

    def __call__(self, msg: str):
        if self.enabled is True or (self.enabled is None and self.time() - self.t0 > 1.0):
            print(f"decalmaps: {self.label}: {msg} ({self.time() - self.t0:.1f} s)", flush=True)


def _samples_at(surface: Surface, base: Samples, idx) -> Samples:
    return Samples(base.points[idx], base.faces[idx], base.bary[idx])


def poisson(
    surface: Surface,
    *,
    count: int | None = None,
    radius: float | None = None,
    seed: int = 0,
    candidates: float = 4.0,
    progress=None,
) -> Samples:
    """Poisson-disk samples on the surface (Euclidean distance), by target count or by radius.

    ``count``: sample elimination (Yuksel 2015) from ``candidates * count`` uniform points (4x: measured
    on the bunny, 5x gains 1% in minimum distance for 60% more time); exactly
    ``count`` samples with a minimum distance close to the densest packing. ``radius``: dart
    throwing over uniform candidates in random order; every pair is at least ``radius`` apart.

    Examples
    --------
    >>> from decalmaps.core import shapes
    >>> surf = shapes.icosphere(subdivisions=2)
    >>> len(poisson(surf, count=50, seed=1, progress=False).points)
    50
    >>> s = poisson(surf, radius=0.3, seed=1, progress=False)
    >>> bool(min(np.linalg.norm(p - q) for i, p in enumerate(s.points) for q in s.points[:i]) >= 0.3)
    True
    """
    from .poisson import dart_throw, eliminate, r_max_2d

    if (count is None) == (radius is None):
        raise DecalmapsError("poisson: give exactly one of count= or radius=")
    prog = _Progress("poisson", progress)
    if count is not None:
        if not isinstance(count, (int, np.integer)) or count < 1:
            raise DecalmapsError(f"poisson: count must be a positive integer, got {count!r}")
        cand = uniform(surface, int(np.ceil(candidates * count)), seed=seed)
        prog(f"{len(cand)} candidates")
        keep = eliminate(cand.points, int(count), r_max_2d(surface.area, int(count)), progress=prog)
    else:
        if not (np.isfinite(radius) and radius > 0):
            raise DecalmapsError(f"poisson: radius must be > 0, got {radius}")
        n_cand = int(np.ceil(candidates * surface.area / (np.sqrt(3) / 2 * radius**2)))
        if n_cand > 50_000_000:
            raise DecalmapsError(f"poisson: radius {radius} is too small for this surface ({n_cand} candidates)")
        cand = uniform(surface, max(n_cand, 1), seed=seed)
        prog(f"{len(cand)} candidates")
        keep = dart_throw(cand.points, radius)
    prog(f"kept {len(keep)}")
    if len(keep) == 0:
        raise DecalmapsError("poisson: no samples")
    return _samples_at(surface, cand, keep)


#: dart throws at most to bring importance placement within 1% of its count (the closest is kept)
IMPORTANCE_PASSES = 5


def importance(
    surface: Surface,
    values,
    *,
    radius_range,
    count: int | None = None,
    mapping="linear",
    conflict: str = "min",
    seed: int = 0,
    candidates: float = 6.0,
    progress=None,
) -> Samples:
    """Importance-driven Poisson sampling: a radius field from an attribute (paper Sec. 5.2).

    Parameters
    ----------
    values : str or (n_vertices,) array
        The attribute (per vertex or per face) that drives the spacing.
    radius_range : (r_lo, r_hi)
        Spacing where the attribute is at its minimum and at its maximum (``r_lo > r_hi``
        makes high values dense). With ``count``, both are scaled together to reach the count.
    mapping : "linear" or callable
        How the normalised value ``t`` in [0, 1] becomes the interpolation weight.
    conflict : {"min", "mean"}
        Samples i, j conflict when closer than ``min(r_i, r_j)`` or ``(r_i + r_j) / 2``.

    Returns samples whose local density follows ``1 / r(x)^2``.
    """
    from .poisson import dart_throw

    if conflict not in ("min", "mean"):
        raise DecalmapsError(f"importance: conflict must be 'min' or 'mean', got {conflict!r}")
    r_lo, r_hi = (float(x) for x in radius_range)
    if not (r_lo > 0 and r_hi > 0 and np.isfinite(r_lo) and np.isfinite(r_hi)):
        raise DecalmapsError(f"importance: radius_range must be two radii > 0, got {radius_range}")
    name = values if isinstance(values, str) else None
    if name is not None:
        att = surface[name]
        v = att.values if att.association == "point" else None
        if att.kind == "vector":
            raise DecalmapsError(f"importance: attribute {name!r} is a vector; use a scalar")
    else:
        v = np.asarray(values, dtype=np.float64)
        if v.shape != (surface.n_vertices,):
            raise DecalmapsError(
                f"importance: values must have one value per vertex ({surface.n_vertices}), got {v.shape}"
            )
    full = (v if v is not None else surface.triangle_values(name)).astype(np.float64)
    if np.isnan(full).any():
        raise DecalmapsError(f"importance: the field contains {int(np.isnan(full).sum())} NaN values")
    lo, hi = float(full.min()), float(full.max())

    def radius_at(s: Samples, scale: float):
        if v is not None:
            x = at_samples(v, surface.faces, s.faces, s.bary)
        else:
            x = surface.triangle_values(name)[s.faces].astype(np.float64)
        t = (x - lo) / (hi - lo) if hi > lo else np.zeros_like(x)
        w = t if mapping == "linear" else np.asarray(mapping(t), dtype=np.float64)
        return scale * (r_lo + (r_hi - r_lo) * np.clip(w, 0, 1))

    # candidates with density ~ 1 / r^2 (area x face-centre weight), so dense regions get enough
    prog = _Progress("importance", progress)
    centre = Samples(None, np.arange(surface.n_faces), np.full((surface.n_faces, 3), 1 / 3))
    weight = surface.face_areas / radius_at(centre, 1.0) ** 2
    expected = float(weight.sum()) / (np.sqrt(3) / 2)  # samples at scale 1, hexagonal estimate

    def draw(scale):
        n_cand = int(np.ceil(candidates * expected / scale**2))
        rng = np.random.default_rng(seed)
        faces = _draw_faces(np.cumsum(weight), rng.random(n_cand))
        r1, r2 = rng.random(n_cand), rng.random(n_cand)
        s1 = np.sqrt(r1)
        bary = np.column_stack([1 - s1, s1 * (1 - r2), s1 * r2])
        pts = at_samples(surface.vertices, surface.faces, faces, bary)
        cand = Samples(pts, faces, bary)
        keep = dart_throw(pts, radius_at(cand, scale), conflict=conflict)
        return _samples_at(surface, cand, keep)

    scale = 1.0
    if count is not None:
        if not isinstance(count, (int, np.integer)) or count < 1:
            raise DecalmapsError(f"importance: count must be a positive integer, got {count!r}")
        scale = float(np.sqrt(expected * 0.5 / count))  # measured: ~0.5 of the hexagonal estimate; then correct
        result = None
        for _ in range(IMPORTANCE_PASSES):  # each pass a fresh dart throw: the count is noisy
            got = draw(scale)
            prog(f"scale {scale:.4g}: {len(got)} samples")
            if result is None or abs(len(got) - count) < abs(len(result) - count):
                result = got  # the closest pass wins, not the last
            if abs(len(got) - count) <= 0.01 * count:
                break
            scale *= np.sqrt(len(got) / count)
    else:
        result = draw(scale)
    if len(result) == 0:
        raise DecalmapsError("importance: no samples")
    return result


def face_centers(surface: Surface, *, per: str = "triangle") -> Samples:
    """One sample at the centre of each triangle (``per="triangle"``; a quad's two triangles each
    get one, as in the paper's reservoir design) or of each user face (``per="face"``)."""
    if per not in ("triangle", "face"):
        raise DecalmapsError(f"face_centers: per must be 'triangle' or 'face', got {per!r}")
    faces = np.arange(surface.n_faces)
    bary = np.full((surface.n_faces, 3), 1.0 / 3.0)
    if per == "face":
        # the first triangle of each user face, at the face's vertex centroid snapped to it
        first = np.unique(surface.face_origin, return_index=True)[1]
        pts = np.zeros((len(first), 3))
        cnt = np.zeros(len(first))
        tri_pts = surface.vertices[surface.faces].mean(axis=1) * surface.face_areas[:, None]
        np.add.at(pts, surface.face_origin, tri_pts)
        np.add.at(cnt, surface.face_origin, surface.face_areas)
        samples, _ = snap(surface, pts / cnt[:, None])
        return samples
    pts = surface.vertices[surface.faces].mean(axis=1)
    return Samples(pts, faces, bary)


def latlon_to_xyz(lat, lon, *, radius: float = 1.0) -> np.ndarray:
    """Geographic degrees to a sphere: longitude 0 at +x, +90 at +y; latitude +90 at +z."""
    lat = np.asarray(lat, dtype=np.float64)
    lon = np.asarray(lon, dtype=np.float64)
    if lat.shape != lon.shape:
        raise DecalmapsError(f"lat and lon must have the same shape, got {lat.shape} and {lon.shape}")
    if not (np.isfinite(lat).all() and np.isfinite(lon).all()):
        raise DecalmapsError("lat/lon contain NaN or inf")
    if np.any(np.abs(lat) > 90):
        i = int(np.argmax(np.abs(lat) > 90))
        raise DecalmapsError(f"latitude out of range [-90, 90]: {lat.ravel()[i]} at index {i}")
    la, lo = np.radians(lat), np.radians(lon)
    return radius * np.stack([np.cos(la) * np.cos(lo), np.cos(la) * np.sin(lo), np.sin(la)], axis=-1)


def xyz_to_latlon(points) -> tuple[np.ndarray, np.ndarray]:
    """Inverse of :func:`latlon_to_xyz` (degrees; longitude in (-180, 180])."""
    p = np.asarray(points, dtype=np.float64)
    r = np.linalg.norm(p, axis=-1)
    return np.degrees(np.arcsin(np.clip(p[..., 2] / r, -1, 1))), np.degrees(np.arctan2(p[..., 1], p[..., 0]))


def geographic(
    surface: Surface, lat, lon, *, radius: float | None = None, max_distance=None, on_far: str = "raise"
) -> tuple[Samples, np.ndarray]:
    """Samples at geographic positions on a globe surface centred at the origin.

    ``radius`` defaults to the surface's mean vertex distance from the origin. Returns the
    samples and the index of each input position kept (see :func:`snap`).
    """
    r = float(np.mean(np.linalg.norm(surface.vertices, axis=1))) if radius is None else float(radius)
    return snap(surface, latlon_to_xyz(lat, lon, radius=r).reshape(-1, 3), max_distance=max_distance, on_far=on_far)


_by_importance = importance  # place() takes a keyword of the same name

#: the strategies :func:`place` knows by name
STRATEGIES = ("auto", "uniform", "poisson", "importance", "faces")
#: ``auto`` places blue noise (Poisson by count) up to this many decals, uniform above it, where
#: sample elimination takes seconds (2-core machine: 10^5 in 0.5 s, 10^6 in 5 s, uniform 10^6 in
#: 0.2 s) and floor-sized decals overlap enough to hide uniform sampling's clumps
POISSON_AUTO_MAX = 100_000


def place(
    surface: Surface,
    centers="auto",
    *,
    count: int | None = None,
    spacing=None,
    importance: str | None = None,
    seed: int = 0,
    max_distance: float | None = None,
) -> Samples:
    """Decal centres by strategy name or from given positions: the one dispatch that layers,
    specs and the command line share.

    Parameters
    ----------
    centers : str, (n, 3) array_like, {"lat": ..., "lon": ...} or Samples
        A strategy of :data:`STRATEGIES`, points to snap to the surface, geographic positions,
        or samples used as they are. ``auto`` (the default): ``poisson`` by count up to
        :data:`POISSON_AUTO_MAX` decals (or by radius, with ``spacing``), ``uniform`` above.
    count : int, optional
        Number of decals (``uniform``, ``poisson`` by count, ``importance``); 1000 when not given.
    spacing : float or (r_lo, r_hi), optional
        ``poisson``: the disc radius (instead of a count); ``importance``: the radius range.
    importance : str, optional
        The attribute that drives ``importance`` placement.

    Examples
    --------
    >>> from decalmaps.core import shapes
    >>> len(place(shapes.icosphere(subdivisions=2), "uniform", count=50))
    50
    """
    if isinstance(centers, Samples):
        return centers
    if isinstance(centers, dict):
        if set(centers) != {"lat", "lon"}:
            raise DecalmapsError(f"centers as a dict must be {{'lat': ..., 'lon': ...}}, got keys {sorted(centers)}")
        return geographic(surface, centers["lat"], centers["lon"], max_distance=max_distance)[0]
    if isinstance(centers, str):
        n = 1000 if count is None else count
        if centers == "auto":
            centers = "poisson" if spacing is not None or n <= POISSON_AUTO_MAX else "uniform"
        if centers == "uniform":
            return uniform(surface, n, seed=seed)
        if centers == "poisson":
            if spacing is not None:
                if np.ndim(spacing) != 0:  # (r_lo, r_hi) is importance placement's
                    raise DecalmapsError(f"spacing of Poisson placement is one radius, got {spacing!r}")
                return poisson(surface, radius=float(spacing), seed=seed)
            return poisson(surface, count=n, seed=seed)
        if centers == "importance":
            if importance is None or spacing is None or np.ndim(spacing) != 1:
                raise DecalmapsError("centers='importance' needs importance=<attribute> and spacing=(r_lo, r_hi)")
            return _by_importance(surface, importance, radius_range=spacing, count=count, seed=seed)
        if centers == "faces":
            return face_centers(surface)
        raise DecalmapsError(
            f"centers must be one of {STRATEGIES}, points, lat/lon, Samples or a DecalSet, got {centers!r}"
        )
    return snap(surface, centers, max_distance=max_distance)[0]


#: decals covering an average surface point under the automatic radius
AUTO_COVERAGE = 1.0


#: the automatic radius keeps decals at least this many pixels across ...
AUTO_MIN_PIXELS = 12
#: ... in a frame whose limiting side has this many pixels (the default 1280 x 1024 image's
#: height), the surface fitted with the default margin (its box's largest side over 90% of it)
AUTO_FRAME_PIXELS = 1024


def readable_radius(surface: Surface, *, pixels: float = AUTO_MIN_PIXELS, frame: float = AUTO_FRAME_PIXELS) -> float:
    """The radius of a decal ``pixels`` across when the surface fills ``0.9 frame`` pixels.

    The floor of the automatic radius: the largest side of the surface's box is what the fitted
    default view spreads over the frame's limiting side (within the margins), so a decal of this
    radius spans about ``pixels`` pixels there, whatever the count."""
    lo, hi = surface.bounds
    return 0.5 * pixels * float(np.max(hi - lo)) / (0.9 * frame)


def auto_radius(
    area: float,
    count: int,
    *,
    coverage: float = AUTO_COVERAGE,
    max_radius: float | None = None,
    min_radius: float | None = None,
) -> float:
    """The default decal radius for ``count`` decals on a surface of ``area``.

    ``R = sqrt(coverage * area / (pi * count))``: the radius at which the decals' discs add up to
    ``coverage`` times the surface area, so that an average point lies under ``coverage`` decals
    whatever the mesh's units (the paper's future work 3). With uniform placement and the
    default coverage of 1, about 63% of the surface lies under at least one decal. ``max_radius``
    caps it (layers pass a quarter of the surface's bounding radius, so a handful of decals stay
    decals rather than covering the whole surface); ``min_radius`` is a floor (layers pass
    :func:`readable_radius`, so that many decals stay readable: they overlap more instead).

    Examples
    --------
    >>> round(auto_radius(4 * np.pi, 400), 4)
    0.1
    """
    if not (np.isfinite(area) and area > 0):
        raise DecalmapsError(f"auto_radius: surface area must be > 0, got {area}")
    if count < 1:
        raise DecalmapsError(f"auto_radius: need at least one decal, got {count}")
    r = float(np.sqrt(coverage * area / (np.pi * count)))
    if min_radius is not None:
        r = max(r, float(min_radius))
    return r if max_radius is None else min(r, float(max_radius))
