"""The G-buffer's surface point is where the pixel centre's ray meets its triangle (gbuffer.wgsl
``surface_point``), against numpy in float64 on a random camera: what makes the Python renderer
and the exported page (another rasteriser, another sub-pixel precision) agree on sharp decal
edges. On lavapipe alone the interpolated point is as close (its sub-pixel precision is
fine); the test that fails without the ray is the browser's bumpy example (97 % instead of
99.8 % within 2/255)."""

import numpy as np
import pytest

import decalmaps as dm
from decalmaps.core import shapes


def _ray_points(camera, face, surface, width, height):
    """float64: per pixel, the ray through its centre met with its face's plane."""
    ys, xs = np.nonzero(face >= 0)
    ndc = np.column_stack([2 * (xs + 0.5) / width - 1, 1 - 2 * (ys + 0.5) / height])
    proj = camera.projection_matrix(width / height, 0.1, 10.0)
    view = camera.view_matrix()
    d_view = np.column_stack(
        [(ndc[:, 0] + proj[0, 2]) / proj[0, 0], (ndc[:, 1] + proj[1, 2]) / proj[1, 1], -np.ones(len(xs))]
    )
    d = d_view @ view[:3, :3]  # rows: R^T d
    tri = surface.vertices[surface.faces[face[ys, xs]]]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    t = np.sum(n * (tri[:, 0] - camera.position), axis=1) / np.sum(n * d, axis=1)
    return ys, xs, camera.position + d * t[:, None], tri


def test_the_surface_point_is_on_the_pixel_ray(ctx, seed):
    rng = np.random.default_rng(seed)
    surf = shapes.icosphere(subdivisions=3)
    r = dm.Renderer(width=96, height=80, context=ctx, edge_aa=False)
    direction = rng.normal(size=3)
    cam = dm.Camera(position=3.2 * direction / np.linalg.norm(direction), target=rng.uniform(-0.2, 0.2, 3))
    r.render(dm.Scene(surf, camera=cam, lighting=False))
    g = r.read_gbuffer()
    ys, xs, want, tri = _ray_points(cam, g["face"], surf, 96, 80)
    got = g["position"][ys, xs]
    assert len(got) > 2000
    # float32 on the GPU, a few units from the camera (seen: up to 1e-5)
    assert np.abs(got - want).max() < 3e-5, np.abs(got - want).max()
    # and inside its triangle (the rasteriser's face), up to a pixel's rounding at its edges;
    # at the silhouette, where triangles are seen edge-on, that rounding is a large barycentric
    # step (seen: -0.016 at one such pixel), so those pixels are left out of this check
    bary = np.einsum("nij,nj->ni", np.linalg.pinv(np.transpose(tri, (0, 2, 1))), want)
    surface = np.pad(g["face"] >= 0, 1)
    inner = surface[:-2, 1:-1] & surface[2:, 1:-1] & surface[1:-1, :-2] & surface[1:-1, 2:]
    keep = inner[ys, xs]
    assert keep.sum() > 0.8 * len(keep)
    assert (bary[keep] > -1e-2).all(), bary[keep].min()


@pytest.mark.parametrize("size", [(48, 40), (96, 80)])
def test_the_dense_g_buffer_draws_the_same_frame(ctx, monkeypatch, seed, size):
    """A dense mesh's G-buffer finds each triangle's plane per fragment, a sparse one's per
    vertex: the same arithmetic, so the same frame, bit for bit, with decals on it."""
    from decalmaps.render import passes

    surf, _ = shapes.bumpy_sphere(subdivisions=3, seed=seed % 1000)
    scene = dm.Scene(surf, layers=[dm.DecalLayer("disc", n_decals=60, seed=seed % 1000)])
    frames = {}
    for dense in (False, True):
        monkeypatch.setattr(passes, "is_dense", lambda r, sres, d=dense: d)
        frames[dense] = dm.Renderer(width=size[0], height=size[1], context=ctx).render(scene)
    assert (frames[True][..., 3] > 0).mean() > 0.3  # the surface fills the frame's middle
    assert np.array_equal(frames[False], frames[True])
