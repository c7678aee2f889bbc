import numpy as np
import pytest

import decalmaps as dm
from decalmaps.core import shapes


def quad_mesh():
    v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0, 0], [2, 1, 0]], float)
    f = np.array([[0, 1, 2, 3], [1, 4, 5, 2]])
    return v, f


def test_quads_split_and_cell_data_follow():
    v, f = quad_mesh()
    s = dm.Surface(v, f, cell_data={"rock": np.array([3, 7])})
    assert s.n_faces == 4
    assert s.face_origin.tolist() == [0, 0, 1, 1]
    assert s.triangle_values("rock").tolist() == [3, 3, 7, 7]
    assert s["rock"].kind == "categorical"
    np.testing.assert_allclose(s.area, 2.0)


def test_area_weighted_normals_and_kinds():
    s = shapes.icosphere(subdivisions=3)
    raw = dm.Surface(
        s.vertices,
        s.faces,
        point_data={"t": s.vertices[:, 0], "V": s.vertices},
        cell_data={"label": np.array(["a", "b"] * (s.n_faces // 2))},
    )
    # area-weighted normals of a fine sphere point outwards
    assert np.min(np.sum(raw.normals * s.vertices, axis=1)) > 0.99
    assert raw["t"].kind == "scalar" and raw["V"].kind == "vector"
    assert raw["label"].kind == "categorical" and raw["label"].categories == ("a", "b")


def test_user_arrays_never_modified():
    v, f = quad_mesh()
    t = np.arange(6, dtype=float)
    v0, f0, t0 = v.copy(), f.copy(), t.copy()
    s = dm.Surface(v, f, point_data={"t": t})
    s2 = s.with_data(point_data={"u": t * 2})
    assert np.array_equal(v, v0) and np.array_equal(f, f0) and np.array_equal(t, t0)
    with pytest.raises(ValueError):
        s.vertices[0, 0] = 5.0  # read-only view
    assert "u" in s2 and "u" not in s


@pytest.mark.parametrize(
    "bad, match",
    [
        (dict(vertices=[[0, 0, np.nan], [1, 0, 0], [0, 1, 0]]), "NaN or inf"),
        (dict(vertices=[[0, 0, np.inf], [1, 0, 0], [0, 1, 0]]), "NaN or inf"),
        (dict(faces=[[0, 1, 3]]), "out of range"),
        (dict(faces=[[0, -1, 2]]), "out of range"),
        (dict(vertices=np.zeros((0, 3)), faces=np.zeros((0, 3), int)), "empty"),
        (dict(faces=np.zeros((0, 3), int)), "empty"),
        (dict(point_data={"t": [1.0, 2.0]}), r"point_data\['t'\] has length 2, but the surface has 3 vertices"),
        (dict(cell_data={"c": [1.0, 2.0]}), r"cell_data\['c'\] has length 2, but the surface has 1 faces"),
        (dict(vertices=[[0, 0], [1, 0], [0, 1]]), "shape"),
        (dict(faces=[[0.5, 1, 2]]), "integer"),
        (dict(normals=[[0, 0, 0], [0, 0, 1], [0, 0, 1]]), "zero-length"),
    ],
)
def test_bad_input_names_the_problem(bad, match):
    kwargs = dict(vertices=[[0, 0, 0], [1, 0, 0], [0, 1, 0]], faces=[[0, 1, 2]])
    kwargs.update(bad)
    with pytest.raises(dm.DecalmapsError, match=match):
        dm.Surface(kwargs.pop("vertices"), kwargs.pop("faces"), **kwargs)


def test_degenerate_faces_dropped_with_count():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 0, 0]], float)
    f = np.array([[0, 1, 2], [0, 0, 1], [0, 1, 3]])  # repeated index; collinear (zero area)
    with pytest.warns(UserWarning, match="dropped 2 degenerate"):
        s = dm.Surface(v, f, cell_data={"c": [1.0, 2.0, 3.0]})
    assert s.n_faces == 1 and s.triangle_values("c").tolist() == [1.0]
    with pytest.raises(dm.DecalmapsError, match="all 1 triangles are degenerate"):
        dm.Surface(v, [[0, 0, 1]])


def test_unknown_attribute_lists_known():
    s = shapes.plane(n=3, point_data={"h": np.zeros(9)})
    with pytest.raises(dm.DecalmapsError, match=r"no attribute 'q' \(known: h\)"):
        s["q"]
