"""The north arrow and scale bar of saved images, and the parts' entries in the legend."""

import numpy as np
import pytest

import decalmaps as dm
from decalmaps.app.furniture import _nice_length, check_furniture, draw_furniture, furniture_for, wanted
from decalmaps.app.legend import ColorBar, legend_items
from decalmaps.core import shapes
from decalmaps.core.coords import DataCoords
from decalmaps.core.errors import DecalmapsError


def _field(units="metres", matrix=None):
    """A plane in a reservoir's coordinates: East, North, depth."""
    plane = shapes.plane(n=8).with_up((0.0, 0.0, 1.0))
    coords = DataCoords(np.eye(4) if matrix is None else matrix, ("East", "North", "depth"), units)
    return plane.with_data_coords(coords)


def _screen(camera, p, w, h):
    d = camera.distance
    vp = camera.projection_matrix(w / h, 1e-3 * d, 1e3 * d) @ camera.view_matrix()
    c = vp @ np.append(p, 1.0)
    return np.array([(c[0] / c[3] + 1) * 0.5 * w, (1 - c[1] / c[3]) * 0.5 * h])


@pytest.mark.parametrize(
    "position, want",
    [((0.0, -0.3, 4.0), (0.0, -1.0)), ((4.0, 0.0, 1.0), (1.0, 0.0)), ((-4.0, 0.0, 1.0), (-1.0, 0.0))],
    ids=["from above", "from the east", "from the west"],
)
def test_north_points_where_the_data_north_is_drawn(position, want):
    surf = _field()
    cam = dm.Camera(position=position, target=(0.0, 0.0, 0.0), up=(0.0, 0.0, 1.0))
    f = furniture_for(dm.Scene(surf, camera=cam), cam, 400, 300)
    assert np.allclose(f.north, want, atol=0.02), f.north


def test_north_follows_a_rotated_data_frame(seed):
    """World axes turned by a random angle about z against the data's: the arrow shows the data's
    North, wherever the world's +y is."""
    rng = np.random.default_rng(seed)
    a = rng.uniform(-np.pi, np.pi)
    m = np.eye(4)
    m[:2, :2] = [[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]]  # data = R(a) world
    surf = _field(matrix=m)
    cam = dm.Camera(position=(0.0, -1e-3, 5.0), target=(0.0, 0.0, 0.0), up=(0.0, 0.0, 1.0))
    f = furniture_for(dm.Scene(surf, camera=cam), cam, 300, 300)
    north_world = np.linalg.solve(m[:3, :3], [0.0, 1.0, 0.0])  # world direction of data North
    d = _screen(cam, north_world * 0.1, 300, 300) - _screen(cam, np.zeros(3), 300, 300)
    assert np.allclose(f.north, d / np.linalg.norm(d), atol=1e-3), (seed, f.north)


@pytest.mark.parametrize("x_scale", [1.0, 0.3048, 2.5])
def test_scale_bar_spans_its_length_at_the_target(seed, x_scale):
    """The bar's pixels equal the projected length of its label's distance at the target (the
    camera's right direction), in the data's unit (a data frame scaled against the world's)."""
    rng = np.random.default_rng(seed)
    m = np.diag([x_scale, x_scale, 1.0, 1.0])
    surf = _field(units="feet", matrix=m)
    az = rng.uniform(0, 2 * np.pi)
    pos = np.array([np.cos(az), np.sin(az), rng.uniform(0.2, 1.5)]) * rng.uniform(2, 8)
    target = np.array([rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5), 0.0])
    cam = dm.Camera(position=pos + target, target=target, up=(0.0, 0.0, 1.0), fov=rng.uniform(20, 60))
    w, h = 640, 480
    f = furniture_for(dm.Scene(surf, camera=cam), cam, w, h)
    value, unit = f.bar_label.split()
    assert unit == "ft"
    length_world = float(value.replace(",", "")) / x_scale
    right = cam.view_matrix()[0, :3]
    a, b = _screen(cam, target - right * length_world / 2, w, h), _screen(cam, target + right * length_world / 2, w, h)
    assert f.bar_px == pytest.approx(np.linalg.norm(b - a), rel=1e-3), seed
    assert 0.07 * w <= f.bar_px <= 0.18 * w  # a round length of about a sixth of the width


def test_nice_lengths():
    assert [_nice_length(x) for x in (0.73, 1.0, 3.9, 7.2, 19.0, 480.0)] == [0.5, 1.0, 2.0, 5.0, 10.0, 200.0]


def test_label_says_when_the_file_names_no_unit():
    surf = _field(units="")
    cam = dm.Camera(position=(0.0, -3.0, 3.0), target=(0.0, 0.0, 0.0), up=(0.0, 0.0, 1.0))
    assert furniture_for(dm.Scene(surf), cam, 400, 300).bar_label.endswith("(file units)")


def test_furniture_settings():
    field, mesh = dm.Scene(_field()), dm.Scene(shapes.icosphere())
    assert wanted(field, "auto") and not wanted(mesh, "auto")
    assert wanted(mesh, "on") and not wanted(field, False)
    with pytest.raises(DecalmapsError, match="furniture must be 'auto', 'on' or 'off'"):
        check_furniture("maybe")


def test_drawn_in_the_lower_left_and_leaves_the_input_alone():
    surf = _field()
    cam = dm.Camera(position=(0.0, -3.0, 3.0), target=(0.0, 0.0, 0.0), up=(0.0, 0.0, 1.0))
    img = np.full((200, 300, 4), 255, np.uint8)
    before = img.copy()
    out = draw_furniture(img, dm.Scene(surf, background="white"), cam)
    assert np.array_equal(img, before)
    ink = (out[..., :3] < 100).all(axis=2)
    ys, xs = np.nonzero(ink)
    assert len(xs) > 50  # the arrow, the bar and their text
    assert xs.max() < 150 and ys.min() > 100  # all of it in the lower left quarter


def test_save_figure_draws_it_in_the_corner_it_names(tmp_path):
    from PIL import Image

    surf = _field().with_data(point_data={"v": np.linspace(0, 1, 64)})
    scene = dm.Scene(surf, layers=[dm.ColormapLayer("v")])
    on, off = tmp_path / "on.png", tmp_path / "off.png"
    dm.save_figure(scene, on, width=160, height=120, legend=False)
    dm.save_figure(scene, off, width=160, height=120, legend=False, furniture=False)
    a, b = (np.asarray(Image.open(p).convert("RGB"), np.int16) for p in (on, off))
    ys, xs = np.nonzero(np.abs(a - b).max(axis=2) > 40)
    assert len(xs) > 20
    assert xs.max() < 80 and ys.min() > 55, "only the lower left corner changes"


def test_the_best_legend_corner_avoids_the_furniture():
    from decalmaps.app.furniture import FURNITURE_CORNER
    from decalmaps.app.legend import compose

    surf = _field().with_data(point_data={"v": np.linspace(0, 1, 64)})
    scene = dm.Scene(surf, layers=[dm.ColormapLayer("v")])
    img = np.full((240, 320, 4), 255, np.uint8)
    cover = np.ones((240, 320), bool)
    cover[120:, :160] = False  # the lower left is the emptiest corner
    free = compose(scene, 320, 240, lambda w, h: (img, cover)).loc
    avoided = compose(scene, 320, 240, lambda w, h: (img, cover), avoid=(FURNITURE_CORNER,)).loc
    assert free == FURNITURE_CORNER and avoided != FURNITURE_CORNER


def test_parts_layers_are_in_the_legend_once():
    tube = shapes.tube([[0, 0, 0], [0, 0, 1]], radius=0.05)
    tube = tube.with_data(point_data={"PHIT": np.linspace(0.1, 0.3, tube.n_vertices)})
    parts = [dm.Part(tube, layers=[dm.ColormapLayer("PHIT", clim=(0.1, 0.3))]) for _ in range(3)]
    scene = dm.Scene(shapes.icosphere(), layers=[], parts=parts)
    bars = [i for i in legend_items(scene) if isinstance(i, ColorBar)]
    assert [b.title for b in bars] == ["PHIT"]
    assert (bars[0].lo, bars[0].hi) == (0.1, 0.3)


def test_bar_labels_are_plain_numbers_before_their_unit():
    surf = _field(units="metres")
    for distance in (10_000.0, 100_000.0):
        cam = dm.Camera(position=(0.0, -1e-3, distance), target=(0.0, 0.0, 0.0), up=(0.0, 0.0, 1.0))
        value, unit = furniture_for(dm.Scene(surf), cam, 400, 300).bar_label.split()
        assert unit == "m" and "k" not in value and float(value.replace(",", "")) >= 1000
