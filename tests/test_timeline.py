"""Time in a scene: per-step attributes over one geometry, and events in a sliding window."""

import numpy as np
import pytest

import decalmaps as dm
from decalmaps.core import shapes
from decalmaps.scene.timeline import event_fade


def test_event_fade_is_linear_inside_the_window_and_zero_outside(seed):
    rng = np.random.default_rng(seed)
    times = rng.uniform(0, 10, 200)
    t, w = float(rng.uniform(0, 12)), float(rng.uniform(0.5, 4))
    f = event_fade(times, t, w)
    age = t - times
    inside = (age >= 0) & (age <= w)
    np.testing.assert_allclose(f[inside], 1 - age[inside] / w, rtol=1e-12)
    assert np.all(f[~inside] == 0)
    assert np.all(event_fade(times, None, w) == 1)


def test_a_decal_event_fades_on_the_gpu_and_never_moves(ctx):
    plane = shapes.plane(size=2.0, n=9)
    layer = dm.DecalLayer("disc", centers=np.array([[0.0, 0.0, 0.0]]), radius=0.5, tint="red", times=[0.0], window=2.0)
    cam = dm.Camera(position=(0, 0, 3.0), target=(0, 0, 0), up=(0, 1, 0))
    scene = dm.Scene(plane, layers=[layer], camera=cam, lighting=False, surface_color="white")
    r = dm.Renderer(width=64, height=64, context=ctx)
    desc = layer.describe(plane)
    colours = {}
    for t in (-1.0, 0.0, 1.0, 1.5, 3.0):
        scene.set_time(t)
        colours[t] = r.render(scene)[32, 32, :3].astype(int)
        assert layer.describe(plane) is desc  # the clock is per frame: no new placement
    white, red = np.array([255, 255, 255]), np.array([255, 0, 0])
    for t, alpha in ((-1.0, 0.0), (0.0, 1.0), (1.0, 0.5), (1.5, 0.25), (3.0, 0.0)):
        want = np.round(red * alpha + white * (1 - alpha))
        assert np.abs(colours[t] - want).max() <= 2, (t, colours[t], want)


def test_point_events_fade(ctx):
    plane = shapes.plane(size=2.0, n=9)
    pts = np.array([[0.0, 0.0, 0.0]])
    layer = dm.PointLayer(pts, size=20, color="blue", times=[5.0], window=4.0)
    scene = dm.Scene(
        plane,
        layers=[layer],
        camera=dm.Camera(position=(0, 0, 3.0), up=(0, 1, 0)),
        lighting=False,
        surface_color="white",
    )
    r = dm.Renderer(width=64, height=64, context=ctx)
    scene.set_time(7.0)
    c = r.render(scene)[32, 32, :3].astype(int)
    assert np.abs(c - np.round(np.array([0, 0, 255]) * 0.5 + 255 * 0.5)).max() <= 2


def test_timeline_steps_share_geometry_and_decal_places():
    s = shapes.icosphere(subdivisions=3)
    T = 5
    values = np.stack([np.sin(s.vertices[:, 0] * 3 + k) for k in range(T)])
    tl = dm.Timeline(s, point_data={"wave": values}, labels=[f"day {k}" for k in range(T)])
    layer = dm.DecalLayer("disc", n_decals=80, image_by="wave", scale="wave")
    scene = dm.Scene(s, timeline=tl, layers=[dm.ColormapLayer("wave"), layer])
    centres, radii = [], []
    for k in range(T):
        step = scene.at_step(k)
        assert step.surface.vertices is s.vertices or np.shares_memory(step.surface.vertices, s.vertices)
        np.testing.assert_array_equal(step.surface["wave"].values, values[k].astype(np.float32))
        d = layer.describe(step.surface).decals
        centres.append(d.center)
        radii.append(d.radius)
    for c in centres[1:]:
        np.testing.assert_array_equal(c, centres[0])  # no popping: the same places every step
    assert not np.array_equal(radii[0], radii[2])  # sizes follow the data
    with pytest.raises(dm.DecalmapsError, match="step 5 outside 0..4"):
        scene.at_step(5)


def test_bad_time_inputs_are_clear():
    s = shapes.icosphere(subdivisions=2)
    with pytest.raises(dm.DecalmapsError, match="leading step axis"):
        dm.Timeline(s, point_data={"x": s.vertices[:, 0]})
    with pytest.raises(dm.DecalmapsError, match="same number of steps"):
        dm.Timeline(s, point_data={"a": np.zeros((2, s.n_vertices)), "b": np.zeros((3, s.n_vertices))})
    with pytest.raises(dm.DecalmapsError, match="times has 2 values for 3 decals"):
        dm.DecalLayer("disc", centers=s.vertices[:3], times=[0, 1]).describe(s)
    with pytest.raises(dm.DecalmapsError, match="window must be > 0"):
        dm.DecalLayer("disc", times=[0.0], window=0)
    with pytest.raises(dm.DecalmapsError, match="direct method only"):
        dm.DecalLayer("disc", times=[0.0], method="sublayers")
