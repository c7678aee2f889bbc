import numpy as np
import pytest

import decalmaps as dm
from decalmaps.core import shapes


def test_roundtrip_formats_through_meshio(tmp_path):
    import meshio

    s = shapes.icosphere(subdivisions=2)
    for ext in ("ply", "stl", "off", "vtk", "vtu"):
        p = tmp_path / f"s.{ext}"
        meshio.write(p, meshio.Mesh(s.vertices, [("triangle", s.faces)]))
        back = dm.read_mesh(p)
        assert back.n_faces == s.n_faces, ext
        np.testing.assert_allclose(back.area, s.area, rtol=1e-5, err_msg=ext)


def test_obj_with_polygons_and_normals(tmp_path):
    p = tmp_path / "q.obj"
    p.write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0.5 0\nvn 0 0 1\nf 1//1 2//1 3//1 4//1\nf 2//1 5//1 3//1\n")
    s = dm.read_mesh(p)
    assert s.n_faces == 3
    np.testing.assert_allclose(s.area, 1.5)


def test_missing_and_broken_files(tmp_path):
    with pytest.raises(dm.DecalmapsError, match="not found"):
        dm.read_mesh(tmp_path / "nope.ply")
    bad = tmp_path / "bad.ply"
    bad.write_text("this is not a ply file")
    with pytest.raises(dm.DecalmapsError, match="bad.ply"):
        dm.read_mesh(bad)


@pytest.mark.parametrize(
    "name, n_vertices, n_faces",
    [
        ("meshes/bunny-3k.obj", 3301, None),
        ("meshes/bumpy.off", 1250, 2496),
        ("meshes/aneurysm-artery.vtp", 3862, None),
        ("meshes/stanford-bunny.obj", 35947, 69451),
    ],
)
def test_real_meshes(need, name, n_vertices, n_faces):
    s = dm.read_mesh(need(name))
    assert s.n_vertices == n_vertices
    if n_faces:
        assert s.n_faces <= n_faces and s.n_faces >= n_faces - 10
    assert np.isfinite(s.normals).all()


def test_vtp_polygons_fan_triangulated(need):
    s = dm.read_mesh(need("meshes/aneurysm-artery.vtp"))
    assert s.n_faces == 7485  # 7,407 polygons, some with more than three corners, fanned into triangles
    assert s.area == pytest.approx(197.484020, rel=1e-6)  # mm^2 of the artery wall


def test_stanford_bunny_matches_readme(need):
    s = dm.read_mesh(need("meshes/stanford-bunny.obj"))
    assert abs(s.area - 0.0571) < 0.001
    lo, hi = s.bounds
    assert abs(lo[0] + 0.095) < 0.001 and abs(hi[0] - 0.061) < 0.001
