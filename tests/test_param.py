"""The numpy reference of the parametrization against exact values."""

import numpy as np
import pytest
from scipy.integrate import quad

import decalmaps as dm
from decalmaps.decals import param


def random_sphere_pairs(rng, n, radius):
    c = rng.normal(size=(n, 3))
    c /= np.linalg.norm(c, axis=1, keepdims=True)
    p = c + rng.normal(scale=0.4, size=(n, 3))
    p /= np.linalg.norm(p, axis=1, keepdims=True)
    return c * radius, c, p * radius, p


@pytest.mark.parametrize("estimator", ["cosine", "circular"])
def test_cosine_and_circular_exact_on_spheres(seed, estimator):
    rng = np.random.default_rng(seed)
    for radius in (0.01, 1.0, 250.0):
        c, n_c, p, n_p = random_sphere_pairs(rng, 2000, radius)
        L = np.linalg.norm(p - c, axis=1)
        exact = 2 * radius * np.arcsin(L / (2 * radius))
        r = param.radial_coordinate(p, n_p, c, n_c, estimator=estimator)
        np.testing.assert_allclose(r, exact, rtol=1e-6, err_msg=f"seed {seed}")


def test_circular_is_the_cosine_estimator_with_a_spheres_normal_at_p(seed):
    rng = np.random.default_rng(seed)
    d = rng.normal(size=(500, 3))
    n_c = np.tile([0.0, 0.0, 1.0], (500, 1))
    # the normal a sphere tangent at c through p has at p: the reflection of n_c in the chord's normal plane
    u = d / np.linalg.norm(d, axis=1, keepdims=True)
    n_p = n_c - 2 * np.sum(n_c * u, axis=1, keepdims=True) * u
    r_cos = param.radial_coordinate(d, n_p, np.zeros(3), n_c, estimator="cosine")
    np.testing.assert_allclose(
        param.radial_coordinate(d, n_p, np.zeros(3), n_c, estimator="circular"), r_cos, rtol=1e-7
    )


def test_circular_series_branch_is_continuous():
    n_c = np.array([0.0, 0.0, 1.0])
    s = param.CIRCULAR_SERIES_THRESHOLD
    for eps in (-1e-9, 1e-9):
        h = s + eps
        d = np.array([np.sqrt(1 - h * h), 0.0, h])
        assert float(param.circular_arc(d, n_c)) == pytest.approx(np.arcsin(h) / h, rel=1e-11)


def test_all_estimators_euclidean_on_a_plane(seed):
    rng = np.random.default_rng(seed)
    p = np.column_stack([rng.uniform(-1, 1, (500, 2)), np.zeros(500)])
    n = np.tile([0.0, 0, 1], (500, 1))
    c = np.array([0.1, -0.2, 0.0])
    L = np.linalg.norm(p - c, axis=1)
    for est in param.ESTIMATORS:
        np.testing.assert_allclose(param.radial_coordinate(p, n, c, n[0], estimator=est), L, rtol=1e-12)


def test_isophotic_formula():
    n_c = np.array([0.0, 0, 1])
    n_p = np.array([np.sin(0.5), 0, np.cos(0.5)])
    p, c = np.array([0.3, 0, 0.1]), np.zeros(3)
    L = np.linalg.norm(p)
    for b in (4, 5, 6):
        r = param.radial_coordinate(p, n_p, c, n_c, estimator="isophotic", b=b)
        assert r == pytest.approx(L * (1 + (1 - np.cos(0.5)) ** b))


@pytest.mark.parametrize("k1, k2", [(-8, 16), (3, 3), (-63, 64), (0.5, -0.1), (0, 0), (10, 0)])
def test_paraboloid_exact_r_against_quadrature(k1, k2, seed):
    rng = np.random.default_rng(seed)
    for p1, p2 in rng.uniform(-0.3, 0.3, (20, 2)):
        speed = lambda t: np.linalg.norm([p1, p2, (k1 * p1 * p1 + k2 * p2 * p2) * t])
        ref = quad(speed, 0, 1, epsabs=1e-14, epsrel=1e-12)[0]
        assert param.paraboloid_exact_r(p1, p2, k1, k2) == pytest.approx(ref, rel=1e-9), (p1, p2)


def test_paraboloid_limit_b_to_zero():
    # B -> 0 along a direction where k1 p1^2 + k2 p2^2 = 0 and for vanishing curvature
    p1 = np.array([0.3, 0.3, 1e-9])
    r = param.paraboloid_exact_r(p1, np.zeros(3), 1e-12, 0.0)
    np.testing.assert_allclose(r, np.abs(p1), rtol=1e-12)
    assert param.paraboloid_exact_r(0.0, 0.0, 5, 5) == 0.0
    # continuous across the series switch
    eps = np.geomspace(1e-9, 1e-2, 50)
    r = param.paraboloid_exact_r(0.2, 0.0, eps / 0.04, 0.0)
    assert np.all(np.diff(r) >= -1e-15)


def test_cosine_branch_continuous_through_qc_equals_qp():
    # q_c - q_p sweeps through 0 and through the series threshold; r must be smooth
    c, n_c = np.zeros(3), np.array([0.0, 0, 1])
    p = np.array([0.3, 0.0, 0.05])
    L = np.linalg.norm(p)
    qc = n_c @ p / L
    deltas = np.concatenate([-np.geomspace(0.1, 1e-9, 200), [0.0], np.geomspace(1e-9, 0.1, 200)])
    rs = []
    for dlt in deltas:
        # choose n_p so that q_p = q_c - dlt, staying unit length in the xz plane
        qp = qc - dlt
        d = p / L
        perp = np.array([-d[2], 0, d[0]])
        n_p = qp * d + np.sqrt(1 - qp**2) * perp
        rs.append(float(param.radial_coordinate(p, n_p, c, n_c, estimator="cosine")))
    rs = np.array(rs)
    # eq. 1 as the integral it comes from, by quadrature
    exact = np.array(
        [
            quad(lambda t: L / np.sqrt(1 - ((1 - t) * qc + t * (qc - d)) ** 2), 0, 1, epsabs=1e-15, epsrel=1e-13)[0]
            for d in deltas
        ]
    )
    np.testing.assert_allclose(rs, exact, rtol=1e-9)
    # no jump where the series takes over
    t = param.COSINE_SERIES_THRESHOLD
    below = param._asin_quotient(np.array(qc), np.array(qc - t * (1 - 1e-9)))
    above = param._asin_quotient(np.array(qc), np.array(qc - t * (1 + 1e-9)))
    assert abs(below - above) < 1e-9


def test_uniform_field_gives_no_deformation(seed):
    rng = np.random.default_rng(seed)
    n_c = np.array([0.0, 0, 1])
    V = np.array([2.0, 1.0, 0.3])
    u_c = param.orient_by_field(V, n_c, param.default_tangent(n_c))
    p = np.column_stack([rng.uniform(-1, 1, (100, 2)), rng.uniform(-0.1, 0.1, 100)])
    assert np.isfinite(param.angle(p, np.zeros(3), n_c, u_c)).all()
    thetaV = param.deformation_angle(np.tile(V, (100, 1)), n_c, u_c)
    np.testing.assert_allclose(thetaV, 0.0, atol=1e-12)
    uv_field, _ = param.decal_uv(p, n_c, np.zeros(3), n_c, u_c, 1.0, V_p=np.tile(V, (100, 1)))
    uv_plain, _ = param.decal_uv(p, n_c, np.zeros(3), n_c, u_c, 1.0)
    np.testing.assert_allclose(uv_field, uv_plain, atol=1e-12)
    # and the decal is not mirrored: +u of the image lies along V
    uv, _ = param.decal_uv(np.array([0.5, 0.25, 0]), n_c, np.zeros(3), n_c, u_c, 1.0)
    assert uv[0] > 0.5 and abs(uv[1] - 0.5) < 1e-12


def test_orientation_fallback_never_nan():
    n = np.array([[0.0, 0, 1], [1.0, 0, 0]])
    V = np.array([[0.0, 0, 5.0], [0.0, 0, 0]])  # parallel to the normal, and zero
    u = param.orient_by_field(V, n, param.default_tangent(n))
    assert np.isfinite(u).all()
    np.testing.assert_allclose(np.linalg.norm(u, axis=1), 1.0)
    np.testing.assert_allclose(np.sum(u * n, axis=1), 0.0, atol=1e-12)
    with pytest.raises(dm.DecalmapsError, match="NaN"):
        param.orient_by_field([[np.nan, 0, 0]], n[:1], n[:1])


def test_angle_and_uv_convention():
    n_c, u_c = np.array([0.0, 0, 1]), np.array([1.0, 0, 0])
    # +v_c = n_c x u_c = +y
    uv, inside = param.decal_uv(np.array([[0.0, 0.5, 0], [0.0, 2.0, 0]]), n_c, np.zeros(3), n_c, u_c, 1.0)
    np.testing.assert_allclose(uv[0], [0.5, 0.75])
    assert inside.tolist() == [True, False]
    with pytest.raises(dm.DecalmapsError, match="radius"):
        param.decal_uv(np.zeros(3), n_c, np.zeros(3), n_c, u_c, 0.0)
    with pytest.raises(dm.DecalmapsError, match="estimator"):
        param.radial_coordinate(np.zeros(3), n_c, np.zeros(3), n_c, estimator="geodesic")
