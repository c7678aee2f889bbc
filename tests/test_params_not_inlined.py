"""The params records are uniforms (layout.UNIFORM_SPACE): no shader may test params alone in a
branch, or Mesa 22's lavapipe inlines the values and compiles a new variant of the shader at
every draw, never freeing the old (0.4 MB a pass and frame, whatever the frame size). Every
pass of every kind is drawn here frame after frame; memory must stay put. With the shade
pass's old ``if (u_shade.lighting == 0u)`` put back, the first two loops grow by 35 and 68 MB."""

import gc

import numpy as np
import pytest

import decalmaps as dm
from decalmaps.core import shapes

FRAMES = 50


def _surface():
    s = shapes.icosphere(subdivisions=3)
    v = s.vertices
    return s.with_data(
        point_data={"h": v[:, 2].copy(), "flow": np.cross(v, [0.0, 0.0, 1.0]) + 1e-3},
        cell_data={"kind": (np.arange(s.n_faces) % 3).astype(float)},
    )


def _scene(name):
    s = _surface()
    rng = np.random.default_rng(0)
    at = s.vertices[rng.choice(s.n_vertices, 20, replace=False)]
    decals = dm.DecalLayer("arrow", n_decals=40, radius=0.25, seed=1, orient="flow", deform=True)
    timed = dm.PointLayer(at, size=4, times=np.linspace(0, 10, 20), window=3.0)
    timed.time = 6.0
    lens = dm.Lens((32, 32), 16, layers=[dm.ColormapLayer("h", cmap="gray")])
    image = dm.ImageLayer(rng.random((16, 32, 3)))
    if name == "image, multiscale, supersampled":  # placing the levels takes seconds: only here
        ms = dm.MultiscaleDecalLayer("disc", coarsest=6, finest=100, seed=1)
        return dm.Scene(s, layers=[image, ms]), {"ssaa": 2}
    scenes = {
        "colour map, decals, points, lens": (
            dm.Scene(s, layers=[dm.ColormapLayer("h"), decals, timed], lenses=[lens]),
            {},
        ),
        "categories per face, unlit": (
            dm.Scene(s, layers=[dm.ColormapLayer("kind", categorical=True)], lighting=dm.Lighting(enabled=False)),
            {},
        ),
        "sub-layers, quads, tiled, debug view": (
            dm.Scene(
                s,
                layers=[
                    dm.DecalLayer("disc", n_decals=40, radius=0.25, seed=2, method="sublayers"),
                    dm.DecalLayer("disc", n_decals=40, radius=0.25, seed=3, method="quads"),
                    dm.DecalLayer("disc", n_decals=40, radius=0.25, seed=4, method="tiled", halo=True),
                    dm.DecalLayer("disc", n_decals=40, radius=0.25, seed=5, debug="radius"),
                ],
            ),
            {},
        ),
    }
    return scenes[name]


NAMES = (
    "colour map, decals, points, lens",
    "categories per face, unlit",
    "sub-layers, quads, tiled, debug view",
    "image, multiscale, supersampled",
)


@pytest.mark.parametrize("name", NAMES)
def test_every_pass_drawn_frame_after_frame_runs_in_constant_memory(ctx, name):
    psutil = pytest.importorskip("psutil")
    from decalmaps.render import Renderer

    scene, kw = _scene(name)
    r = Renderer(width=64, height=64, context=ctx, **kw)
    cam = scene.camera.for_aspect(1.0).copy()
    for _ in range(5):  # pipelines, resources, a first variant of each
        r.render(scene, camera=cam)
    gc.collect()
    before = psutil.Process().memory_info().rss
    for _ in range(FRAMES):
        cam.orbit(3.0, 0.0)
        img = r.render(scene, camera=cam)
    gc.collect()
    grown = psutil.Process().memory_info().rss - before
    assert img[..., 3].any()
    # a pass that recompiles leaks ~0.4 MB a frame: 20 MB over the loop; allocator noise is < 1 MB
    assert grown < 4 * 2**20, f"{name}: {grown / 2**20:.1f} MB over {FRAMES} frames"
    r.release()
