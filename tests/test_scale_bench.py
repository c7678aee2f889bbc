"""The scale benchmark's parts that carry numbers: the split meshes are the same closed surface
with k^2 the triangles, and the fitted exponents recover a known power law. (No timing here.)"""

import numpy as np
import pytest

from decalmaps import shapes
from decalmaps.research.bench_scale import FULL_GRID, QUICK_GRID, _markdown, _rows, exponents, split


@pytest.mark.parametrize("k", [2, 3, 5])
def test_split_keeps_the_surface_closed_with_k_squared_the_triangles(seed, k):
    surf, _ = shapes.bumpy_sphere(subdivisions=2, seed=seed % 1000)
    v, f = split(surf.vertices, surf.faces, k)
    assert len(f) == k * k * surf.n_faces
    # a closed surface: V - E + F stays 2, and every edge has two triangles
    edges = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
    _, per_edge = np.unique(edges, axis=0, return_counts=True)
    assert np.all(per_edge == 2) and len(v) - len(per_edge) + len(f) == 2

    def area(v, f):
        return 0.5 * np.linalg.norm(np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]]), axis=1).sum()

    assert np.isclose(area(v, f), area(surf.vertices, surf.faces), rtol=1e-5)  # float32 points
    # every shared point merged once: the old corners, k - 1 per old edge, the rest inside faces
    old_edges = 3 * surf.n_faces // 2
    assert len(v) == surf.n_vertices + (k - 1) * old_edges + surf.n_faces * (k - 1) * (k - 2) // 2


def test_exponents_recover_a_power_law_and_the_table_names_a_missing_peer(seed):
    rng = np.random.default_rng(seed)
    e_tri, e_dec, e_pix = rng.uniform(0.1, 1.2, 3)
    rows = []
    for level, n, res in _rows(FULL_GRID):
        size = {"720p": (1280, 720), "1080p": (1920, 1080), "4K": (3840, 2160)}[res]
        tri = 69_451 * level**2
        ms = 3.0 * tri**e_tri * n**e_dec * (size[0] * size[1]) ** e_pix
        ours = {"frame_ms": {"median": ms, "min": ms, "max": ms}, "load_s": 1e-6 * tri, "placement_s": 0.0}
        ours.update(first_frame_s=1.0, form="tiled", peak_rss_mb=1.0, triangles=tri)
        ours.update(gpu_bytes_per_decal=80.0, gpu_bytes_per_triangle=28.0)
        rows.append(
            {
                "split": level,
                "decals": n,
                "resolution": res,
                "size": list(size),
                "triangles": tri,
                "ours": ours,
                "peer": {"status": "peer not installed"},
            }
        )
    e = exponents(rows, FULL_GRID)
    assert np.isclose(e["triangles"]["ours"], e_tri, atol=0.01)
    assert np.isclose(e["decals"]["ours"], e_dec, atol=0.01)
    assert np.isclose(e["pixels"]["ours"], e_pix, atol=0.01)
    assert np.isclose(e["triangles"]["ours_load_place"], 1.0, atol=0.01)
    assert e["decals"]["peer"] is None
    md = _markdown(
        {
            "machine": {"cpu": "x", "lp_num_threads": "1", "load_average": [0, 0, 0]},
            "grid": "full",
            "device": "d",
            "frames": 5,
            "coverage": 4,
            "rows": rows,
            "exponents": e,
        }
    )
    assert md.count("peer not installed") == len(rows)
    assert len(_rows(QUICK_GRID)) == 6 and len(_rows(FULL_GRID)) == 8
