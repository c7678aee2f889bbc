"""Exact decals (``DecalLayer(exact=True | "auto")``): each chosen decal's mesh patch drawn as
triangles carrying its geodesic polar coordinates (``decals/exact.py``), depth-tested against the
G-buffer so only the visible surface takes it; the decal map is sampled like the direct pass.

The patches are computed once per layer description on the CPU and kept with the layer's
resources. The chosen decals are made transparent in the records the estimator passes read (so
they are not drawn twice) and keep their opacity in this pass's own copy. All exact decals are
drawn after the layer's estimator decals: within each group the layer's draw order holds.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass

import numpy as np

from ..decals import exact
from . import gpu
from .draw import begin_pass, draw

__all__ = ["ExactResources", "prepare_exact", "encode_exact", "corner_records", "PROGRESS_ABOVE"]

#: progress lines on stderr when a layer has more exact decals than this
PROGRESS_ABOVE = 100


@dataclass
class ExactResources:
    which: np.ndarray  # (n,) bool, in record order: drawn exactly
    patches: list  # Patch or None per decal, in record order
    records: np.ndarray  # this pass's Decal records (opacity kept)
    decals: object  # their buffer
    corners: object  # sb_exact
    n_corners: int
    bind_group: object

    def release(self):
        for b in (self.decals, self.corners):
            b.destroy()


def corner_records(patches) -> np.ndarray:
    """(3 k, 4) float32, per corner of every patch triangle in decal order: x, y, the surface
    vertex and the decal (both bitcast from uint32), what ``decal_exact.wgsl`` reads."""
    parts = []
    for i, p in enumerate(patches):
        if p is None or len(p.faces) == 0:
            continue
        c = p.faces.ravel()
        rec = np.zeros((len(c), 4), np.float32)
        rec[:, :2] = p.xy[c]
        rec[:, 2] = p.vertices[c].astype(np.uint32).view(np.float32)
        rec[:, 3] = np.full(len(c), i, np.uint32).view(np.float32)
        parts.append(rec)
    return np.concatenate(parts) if parts else np.zeros((0, 4), np.float32)


def _record_order(desc):
    """The decals in the order of the uploaded records (the sub-layer method groups them)."""
    ds = desc.decals
    if desc.method == "sublayers":
        ds = ds.take(np.argsort(desc.sublayer, kind="stable"))
    return ds


def prepare_exact(r, layer, desc, res, scene) -> ExactResources | None:
    """The layer's exact resources (built on the first frame of a description; the event fade is
    the shader's, from the records' times); None where no decal is drawn exactly (normal maps:
    the exact pass draws colour only)."""
    if layer.normal_map:
        return None
    ex = getattr(res, "exact", None)
    if ex is None:
        surface = scene.surface
        ds = _record_order(desc)
        which = np.ones(len(ds), bool) if layer.exact is True else exact.auto_mask(surface, ds, layer.exact_curvature)
        if not which.any():
            ex = res.exact = False
            return None
        log = (lambda s: print(s, file=sys.stderr)) if which.sum() > PROGRESS_ABOVE else None
        patches = exact.exact_patches(surface, ds, which=which, log=log)
        records = res.records.copy()
        # the estimator passes see these decals transparent; this pass keeps their opacity
        res.records["opacity"][which] = 0.0
        gpu.write(r.device, res.decals, res.records)
        corners = corner_records(patches)
        sres = r._resources_of(surface)
        dbuf, cbuf = gpu.storage(r.device, records), gpu.storage(r.device, corners)
        bindings = {**res.bindings, "sb_decals": dbuf, "sb_positions": sres.positions, "sb_exact": cbuf}
        group = r.bind_group("decal_exact", **bindings)
        ex = res.exact = ExactResources(which, patches, records, dbuf, cbuf, len(corners), group)
    return None if ex is False else ex


def encode_exact(r, enc, ex) -> None:
    if ex is None or ex.n_corners == 0:
        return
    draw(begin_pass(r, enc, "albedo", depth=True), r.pipeline("decal_exact"), ex.bind_group, ex.n_corners)
