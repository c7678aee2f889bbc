"""The paraboloid study: GPU against analytic errors, limits, and the one-command run."""

import numpy as np
import pytest

from decalmaps.core import shapes
from decalmaps.decals import param
from decalmaps.research import study
from gpu_helpers import image_size as _image_size


@pytest.fixture(scope="module")
def renderer(ctx):
    import decalmaps as dm

    return dm.Renderer(width=192, height=192, context=ctx)


@pytest.mark.parametrize("estimator", param.ESTIMATORS)
def test_gpu_errors_agree_with_analytic_at_the_same_points(renderer, estimator, seed):
    rng = np.random.default_rng(seed)
    k1, k2 = (float(x) for x in rng.uniform(-40, 40, 2))
    R = float(rng.uniform(0.03, 0.08))
    stats, p, n_mesh, r_gpu = study.gpu_errors(renderer, k1, k2, R, estimator, return_points=True)
    assert stats["pixels"] > 5000
    # the same tangent-plane points on the exact surface with exact normals
    q, n_exact = study._surface_points(p[:, 0], p[:, 1], k1, k2)
    r_exact_geom = param.radial_coordinate(q, n_exact, np.zeros(3), study.N_Z, estimator=estimator)
    exact = param.paraboloid_exact_r(p[:, 0], p[:, 1], k1, k2)
    gpu_err = np.abs(r_gpu - exact)
    analytic_err = np.abs(r_exact_geom - exact)
    # mesh discretisation: vertex spacing h = 2.2 R / 256; positions sag by ~k h^2 / 8 and the
    # interpolated (exact vertex) normals turn by ~k h inside a triangle, entering r to second
    # order; float32 adds ~1e-5 R (the cosine quotient near its series switch). Measured over
    # many seeds: up to 2.3 (k h)^2 R (k = 35, R = 0.033); the bound allows 4 (k h)^2 R.
    h = 2.2 * R / 256
    kmax = max(abs(k1), abs(k2))
    tol = 4 * (kmax * h) ** 2 * R + 2e-5 * R
    assert np.abs(gpu_err - analytic_err).max() < tol, f"k=({k1:.1f},{k2:.1f}) R={R:.3f} (seed {seed})"


@pytest.mark.parametrize("estimator", param.ESTIMATORS)
def test_errors_vanish_with_curvature(estimator):
    errs = [
        study.analytic_errors(k, -k / 2, 0.1, estimator, n_rho=30, n_theta=60)["max_abs"]
        for k in (10.0, 1.0, 0.1, 0.01)
    ]
    assert all(b < a or max(a, b) < 1e-12 for a, b in zip(errs, errs[1:])), errs  # parabolic: rounding only
    assert errs[-1] < 1e-6


def test_fig4_setting_reproduces_paper_euclidean_and_cosine():
    e = study.fig4_errors(n=201)
    assert abs(e["euclidean"] - 0.06) < 0.005
    assert 0.55 < e["cosine"] < 0.75
    assert e["parabolic"] < 1e-12


def test_study_command_writes_csv_table_and_figures(ctx, tmp_path):

    from decalmaps.app.cli import main

    assert main(["study", "paraboloid", "--quick", "--out", str(tmp_path)]) == 0
    lines = (tmp_path / "paraboloid.csv").read_text().splitlines()
    assert lines[0] == "k1,k2,radius,estimator,source,max_abs,mean_abs,max_rel,mean_rel"
    sources = {l.split(",")[4] for l in lines[1:]}
    assert sources == {"analytic", "gpu"}
    assert "parabolic (ours)" in (tmp_path / "paraboloid.md").read_text()
    for name in ("fig3_exact.png", "fig4_errors.png"):
        assert _image_size(tmp_path / name)[0] >= 1280


def test_geodesic_study_quick(ctx, need, tmp_path):
    pytest.importorskip("pygeodesic")
    need("meshes/bumpy.off")
    from decalmaps.app.cli import main

    assert main(["study", "geodesic", "--quick", "--out", str(tmp_path)]) == 0
    lines = (tmp_path / "geodesic.csv").read_text().splitlines()
    assert lines[0].startswith("mesh,radius_edges,radius,estimator,source,curvature_bin,centres,points")
    rows = [dict(zip(lines[0].split(","), x.split(","))) for x in lines[1:]]
    every = {r["source"]: {} for r in rows}
    for r in rows:
        if r["curvature_bin"] == "all":
            every[r["source"]][r["estimator"]] = r
    estimators = {"euclidean", "cosine", "isophotic b=4", "isophotic b=5", "isophotic b=6", "parabolic", "circular"}
    assert set(every["numpy"]) == estimators | {"exact (DEM)"}
    assert set(every["points"]) == estimators | {"exact (DEM)", "exact (MMP)"}
    assert all(0 < float(r["mean"]) < 0.2 for r in every["numpy"].values())
    # the exact decals are measured where a pixel is, between the vertices, and cost something
    mmp = every["points"]["exact (MMP)"]
    best = min(float(every["points"][e]["mean"]) for e in estimators)
    assert 0 < float(mmp["mean"]) < 0.5 * best and 0 < float(mmp["seconds_per_decal"]) < 5
    assert int(mmp["holes"]) <= int(mmp["missed"]) and float(mmp["patch_vertices"]) > 20
    gpu = every["gpu"]
    assert len(gpu) == 7 and max(float(r["gpu_vs_numpy"]) for r in gpu.values()) < 2e-3  # GPU = numpy
    assert "| bumpy | parabolic |" in (tmp_path / "geodesic.md").read_text()  # the acceptance table
    assert _image_size(tmp_path / "errors_bumpy.png") == (1920, 320)


def test_point_geodesics_split_the_triangles_exactly(seed):
    """On a plane the geodesic distance to a point inside a triangle is its Euclidean distance:
    the split that measures it leaves the surface as it was."""
    pytest.importorskip("pygeodesic")
    from decalmaps.research import geodesic

    rng = np.random.default_rng(seed)
    plane = shapes.plane(size=2.0, n=21)
    c = int(np.argmin(np.linalg.norm(plane.vertices, axis=1)))
    faces, bary = geodesic.sample_points(plane, c, 0.5, rng, max_points=40)
    assert len(faces) == 40 and np.allclose(bary.sum(axis=1), 1.0)
    g_v, g_p = geodesic.patch_geodesics(plane, c, 0.8, (faces, bary))
    p = np.einsum("nk,nkd->nd", bary, plane.vertices[plane.faces[faces]])
    np.testing.assert_allclose(g_p, np.linalg.norm(p - plane.vertices[c], axis=1), atol=1e-9)
    np.testing.assert_allclose(g_v, geodesic.patch_geodesics(plane, c, 0.8), atol=1e-12)


def test_geodesics_are_exact_on_a_plane_and_curvature_on_a_sphere():
    pytest.importorskip("pygeodesic")
    from decalmaps.research import geodesic

    plane = shapes.plane(size=2.0, n=21)
    c = int(np.argmin(np.linalg.norm(plane.vertices, axis=1)))
    g = geodesic.patch_geodesics(plane, c, 0.8)
    near = np.linalg.norm(plane.vertices - plane.vertices[c], axis=1) <= 0.6
    np.testing.assert_allclose(g[near], np.linalg.norm(plane.vertices[near] - plane.vertices[c], axis=1), atol=1e-9)
    sphere = shapes.icosphere(subdivisions=5, radius=2.0)
    assert abs(geodesic.mean_curvature(sphere, 0, 0.3)) == pytest.approx(0.5, rel=0.02)


def test_figures_quick_writes_one_image_per_figure(ctx, need, tmp_path):
    for name in (
        "meshes/stanford-bunny.obj",
        "meshes/aneurysm-artery.vtp",
        "reservoir/brugge/BRUGGE_0000.EGRID",
        "reservoir/brugge/BRUGGE_0000.INIT",
        "reservoir/brugge/BRUGGE_0000.X0010",
        "earth/gpw_v4_population_count_rev11_2020_1_deg.asc",
        "earth/earthquakes-23k.csv",
        "earth/nuclear_power_plants.csv",
        "earth/MODIS_C6_1_Global_7d.csv",
    ):
        need(name)
    pytest.importorskip("xtgeo")  # the reservoir figures read the grid through it
    from decalmaps.app.cli import main
    from decalmaps.research.figures import FIGURES

    assert main(["figures", "--quick", "--out", str(tmp_path)]) == 0
    md = (tmp_path / "paper-figures.md").read_text()
    for f in FIGURES:
        w, h = _image_size(tmp_path / f"fig{f.number}.png")
        assert w > 150 and h > 60  # fig. 11 is a row of decal images, the others rendered panels
        assert f"## Fig. {f.number}" in md and f"](fig{f.number}.png)" in md


def test_figures_only_refreshes_its_images_and_keeps_the_page(ctx, tmp_path):
    """`figures --only N` redraws figure N; the page, which describes every figure, is left alone."""
    from decalmaps.research.figures import make_figures

    page = tmp_path / "docs" / "paper-figures.md"
    page.parent.mkdir()
    page.write_text("every figure\n")
    (entry,) = make_figures(out_dir=tmp_path / "docs" / "figures", quick=True, only=["2"], log=lambda *a: None)
    assert entry["number"] == "2" and entry["path"].exists()
    assert page.read_text() == "every figure\n"
