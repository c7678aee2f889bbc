"""Several surfaces in one scene: depth-correct between parts, each part's layers on it alone."""

import numpy as np
import pytest

import decalmaps as dm
from decalmaps.core import shapes
from gpu_helpers import POISON_BACKGROUND, poisoned_scene


@pytest.fixture(scope="module")
def renderer(ctx):
    # exact per-pixel checks: no edge anti-aliasing (a post pass that blends silhouette pixels)
    return dm.Renderer(width=160, height=128, context=ctx, edge_aa=False)


def two_spheres(rng):
    """Two interpenetrating spheres at random offsets and sizes."""
    a = shapes.icosphere(subdivisions=4, radius=1.0)
    off = rng.normal(size=3)
    off *= rng.uniform(0.6, 1.2) / np.linalg.norm(off)
    b = shapes.icosphere(subdivisions=4, radius=float(rng.uniform(0.5, 0.9)), center=off)
    return a, b


def merged(a, b):
    """One surface holding both, with a category telling them apart."""
    v = np.vstack([a.vertices, b.vertices])
    f = np.vstack([a.faces, b.faces + a.n_vertices])
    which = np.r_[np.zeros(a.n_vertices, int), np.ones(b.n_vertices, int)]
    return dm.Surface(v, f, normals=np.vstack([a.normals, b.normals]), point_data={"which": which})


@pytest.mark.parametrize("lighting", [False, True])
def test_two_parts_occlude_each_other_like_one_merged_surface(renderer, seed, lighting):
    rng = np.random.default_rng(seed)
    a, b = two_spheres(rng)
    red, blue = dm.ImageLayer(np.array([[[255, 0, 0]]], np.uint8)), dm.ImageLayer(np.array([[[0, 0, 255]]], np.uint8))
    one = merged(a, b)
    # seen from the side of the smaller sphere, so each sphere is in front of the other somewhere
    d = b.center / np.linalg.norm(b.center) + 0.6 * rng.normal(size=3) / np.sqrt(3)
    fit = dm.Camera.fit(one, sphere=1.05)  # a distance for any direction (the silhouette fit is for one)
    cam = dm.Camera(position=one.center + fit.distance * d / np.linalg.norm(d), target=one.center, up=(0.3, 0.2, 1))
    scene = poisoned_scene(a, [red], cam)
    scene.parts = [dm.Part(b, layers=[blue])]
    scene.lighting = dm.Lighting(enabled=lighting)
    got = renderer.render(scene).astype(int)
    ref_scene = poisoned_scene(one, [dm.ColormapLayer("which", cmap=["red", "blue"], categorical=True)], cam)
    ref_scene.lighting = dm.Lighting(enabled=lighting)
    ref = renderer.render(ref_scene).astype(int)
    diff = np.abs(got - ref).max(axis=2)
    # both parts in view: red-dominant and blue-dominant pixels (lit or not; the cyan background
    # has green)
    reddish = (ref[..., 0] > ref[..., 2] + 50) & (ref[..., 1] < 100)
    bluish = (ref[..., 2] > ref[..., 0] + 50) & (ref[..., 1] < 100)
    assert reddish.sum() > 20 and bluish.sum() > 20  # (the nearer sphere may hide most of the other)
    # identical but where the two spheres meet (both depths within a rounding of each other)
    assert (diff > 1).mean() < 0.002, f"{(diff > 1).sum()} pixels differ"
    assert not np.all(got[..., :3] == np.array(POISON_BACKGROUND[:3]) * 255)


def test_picking_and_gbuffer_keep_the_first_surface(renderer):
    a = shapes.icosphere(subdivisions=3)
    b = shapes.icosphere(subdivisions=3, radius=0.3, center=(0.0, 0.0, 1.2))  # in front, towards the camera
    cam = dm.Camera(position=(0, 0, 6.0), target=(0, 0, 0), up=(0, 1, 0))
    scene = poisoned_scene(a, [], cam)
    scene.parts = [dm.Part(b, surface_color="black")]
    img = renderer.render(scene)
    g = renderer.read_gbuffer()
    assert img[64, 80, :3].max() < 10  # the small sphere, black, covers the centre
    assert g["face"][64, 80] == -1  # ... so the first surface's G-buffer is empty there
    assert renderer.pick(scene, 80, 64) is None
    assert renderer.pick(scene, 80, 64 + 30)["triangle"] >= 0  # the big sphere below it


def test_parts_frame_the_default_camera_and_check_input():
    a = shapes.icosphere(subdivisions=2)
    tube = shapes.tube([[0, 0, 0], [0, 0, 5.0]], radius=0.1)
    scene = dm.Scene(a, parts=[dm.Part(tube)])
    assert scene.extent.radius > 2.5 and scene.camera.distance > dm.Scene(a).camera.distance
    with pytest.raises(dm.DecalmapsError, match="parts\\[0\\]"):
        dm.Scene(a, parts=[tube])
    with pytest.raises(dm.DecalmapsError, match="Part.layers"):
        dm.Part(tube, layers=["z"])


def test_tube_is_closed_and_outward():
    t = shapes.tube([[0, 0, 0], [0, 0, 1], [1, 0, 2], [1, 0, 3]], radius=0.1, sides=12)
    path = np.array([[0, 0, 0], [0, 0, 1], [1, 0, 2], [1, 0, 3]], float)
    c = t.vertices[t.faces].mean(axis=1)
    # every side face's normal points away from the nearest path point
    near = path[np.argmin(np.linalg.norm(c[:, None] - path[None], axis=2), axis=1)]
    assert (np.einsum("nk,nk->n", t.face_normals, c - near) > -1e-9).mean() > 0.99
    # closed: every edge shared by exactly two triangles
    e = np.sort(np.concatenate([t.faces[:, [0, 1]], t.faces[:, [1, 2]], t.faces[:, [2, 0]]]), axis=1)
    _, counts = np.unique(e, axis=0, return_counts=True)
    assert set(counts) == {2}
    with pytest.raises(dm.DecalmapsError, match="path"):
        shapes.tube([[0, 0, 0]])
