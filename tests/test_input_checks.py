"""Bad input and changed input: clear errors, never stale or silently wrong results."""

import subprocess
import sys

import numpy as np
import pytest

import decalmaps as dm
from decalmaps.core import shapes


def test_with_data_replaces_across_point_and_cell():
    s = dm.Surface(np.eye(3), [[0, 1, 2]], cell_data={"t": [5.0]})
    assert s.with_data(point_data={"t": [0.0, 1.0, 2.0]})["t"].association == "point"
    p = dm.Surface(np.eye(3), [[0, 1, 2]], point_data={"t": [0.0, 1.0, 2.0]})
    assert p.with_data(cell_data={"t": [7.0]})["t"].values.tolist() == [7.0]


def test_obj_negative_indices_count_back_from_the_vertices_so_far(tmp_path):
    p = tmp_path / "two.obj"
    p.write_text("o a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\no b\nv 5 0 0\nv 6 0 0\nv 5 1 0\nf -3 -2 -1\n")
    assert dm.read_mesh(p).faces.tolist() == [[0, 1, 2], [3, 4, 5]]


def test_malformed_vtp_is_a_clear_error(tmp_path):
    p = tmp_path / "bad.vtp"
    p.write_text(
        '<VTKFile type="PolyData"><PolyData><Piece><Points><DataArray type="Float32" '
        'NumberOfComponents="3" format="ascii">0 0 0 1 0 0 0 1 0</DataArray></Points>'
        "<Polys></Polys></Piece></PolyData></VTKFile>"
    )
    with pytest.raises(dm.DecalmapsError, match="connectivity or offsets"):
        dm.read_mesh(p)


def test_layer_assignments_are_checked_and_take_effect():
    s = shapes.icosphere(subdivisions=3)
    s = s.with_data(point_data={"h": s.vertices[:, 2]})
    layer = dm.DecalLayer("disc", radius=0.1)
    layer.halo = True
    assert isinstance(layer.halo, dm.Halo)
    with pytest.raises(dm.DecalmapsError, match="radius must be > 0"):
        layer.radius = -1
    with pytest.raises(dm.DecalmapsError, match="estimator"):
        layer.estimator = "geodesic"
    with pytest.raises(dm.DecalmapsError, match="b \\(the isophotic exponent\\)"):
        dm.DecalLayer("disc", b=float("nan"))
    imp = dm.DecalLayer("disc", centers="importance", importance="h", spacing=(0.1, 0.3))
    n0 = len(imp.describe(s).decals)
    imp.n_decals = n0 // 2
    assert abs(len(imp.describe(s).decals) - n0 // 2) <= 0.02 * n0
    with pytest.raises(dm.DecalmapsError, match="zoom needs the direct method"):
        dm.DecalLayer("disc", method="sublayers", zoom=dm.ZoomLaw())


def test_negative_categories_are_rejected_and_nan_tints_gray():
    s = shapes.plane(n=3)
    for bad in (-1, 3_000_000_000, 2**32 + 1, 10**8):  # negative, past int32, past uint32, a huge LUT
        with pytest.raises(dm.DecalmapsError, match=f"category code {bad} is outside 0..65535"):
            s.with_data(cell_data={"rock": np.array([bad, 0, 1, 2, 0, 1, 2, 0], dtype=np.int64)})
    # float codes forced categorical: the colour map refuses a lookup table past the limit
    s2 = s.with_data(cell_data={"rock": np.array([1e8, 0, 1, 2, 0, 1, 2, 0])})
    with pytest.raises(dm.DecalmapsError, match="at most 65536 categories"):
        dm.ColormapLayer("rock", categorical=True).describe(s2)
    s2 = s.with_data(cell_data={"rock": np.array([-1.0, 0, 1, 2, 0, 1, 2, 0])})
    with pytest.raises(dm.DecalmapsError, match="negative codes"):
        dm.ColormapLayer("rock", categorical=True).describe(s2)
    # an undefined value is drawn, never an error: a NaN tint is the undefined colour
    s = s.with_data(point_data={"t": np.where(np.arange(9) == 4, np.nan, np.arange(9.0))})
    tint = dm.DecalLayer("disc", centers=np.array([[0.0, 0.0, 0.0]]), tint="t").describe(s).decals.tint
    np.testing.assert_allclose(tint[0], dm.colors.to_rgba("gray"))


def test_pick_follows_the_deformation(ctx):
    surf = shapes.plane(size=2, n=33)
    v = surf.vertices
    surf = surf.with_data(point_data={"V": np.column_stack([1 + 0 * v[:, 0], 3 * v[:, 0], 0 * v[:, 0]])})
    layer = dm.DecalLayer("checkerboard", centers=np.zeros((1, 3)), radius=0.6, orient="V", deform=True)
    scene = dm.Scene(surf, layers=[layer], camera=dm.Camera(position=(0, 0, 3), target=(0, 0, 0), up=(0, 1, 0)))
    r = dm.Renderer(width=128, height=128, context=ctx)
    r.render(scene)
    g = r.decal_coordinates(scene, layer)
    for x, y in ((50, 60), (80, 70), (64, 40)):
        info = r.pick(scene, x, y)
        np.testing.assert_allclose(info["decals"][0]["uv"], g["uv"][y, x], atol=2e-3)


def test_cli_rejects_zero_size():
    res = subprocess.run(
        [sys.executable, "-m", "decalmaps.app.cli", "demo", "--height", "0"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert res.returncode == 2 and "--height must be a positive" in res.stderr


def test_ascii_grid_header_must_be_complete(tmp_path):
    from decalmaps.research.earth import read_ascii_grid

    p = tmp_path / "g.asc"
    p.write_text("ncols 2\nnrows 1\nxllcorner 0\nyllcorner 0\n1 2\n")
    with pytest.raises(dm.DecalmapsError, match="cellsize"):
        read_ascii_grid(p)
    p.write_text("ncols 2\nnrows 1\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 -9999\n")
    vals, h = read_ascii_grid(p)
    assert vals.shape == (1, 2) and vals[0, 0] == 1 and np.isnan(vals[0, 1])
    p.write_text("ncols 3\nnrows 1\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2\n")
    with pytest.raises(dm.DecalmapsError, match="1 x 3 values"):
        read_ascii_grid(p)
