import numpy as np
import pytest

import dhosmc

# Reference values (docs/paper-facts.md §1, §7).
PAPER_K = [-310.4, -91.7333, -12.0]
PAPER_P = [[60.2035, 14.0373, 1.1637], [14.0373, 3.4227, 0.3023],
           [1.1637, 0.3023, 0.0302]]


def test_norm_reference_values():
    d = dhosmc.design_homogeneous(3, 2.0)
    V = dhosmc.HomogeneousNorm(d["P"])
    assert V.order == 3
    assert V([1.0, 0.0, 0.0]) == pytest.approx(1.97971947408, rel=1e-10)
    assert V(np.array([0.0, 0.0, 1.0])) == pytest.approx(0.17385827634, rel=1e-10)
    assert dhosmc.norm(PAPER_P, [1, 0, 0]) == pytest.approx(1.97971932913, rel=1e-10)


def test_norm_vectorized_matches_scalar_and_is_homogeneous():
    P = dhosmc.design_homogeneous(3, 2.0)["P"]
    V = dhosmc.HomogeneousNorm(P)
    rng = np.random.default_rng(1)
    y = rng.normal(size=(200, 3))
    v = V(y)
    assert v.shape == (200,)
    assert np.array_equal(v, [V(row) for row in y])
    lam = 1.7
    assert np.allclose(V(y @ dhosmc.dilation(3, lam).T), lam * v, rtol=1e-12)
    assert V(np.zeros(3)) == 0.0
    assert V.evaluate(y[0], 0.5) == pytest.approx(v[0], rel=1e-12)
    assert V.Q(v[0], y[0]) == pytest.approx(0.0, abs=1e-10)
    # Non-contiguous and integer input is converted.
    assert np.array_equal(V(np.asfortranarray(y)), v)
    assert V([1, 0, 0]) == V([1.0, 0.0, 0.0])


def test_norm_bisection_matches_the_toolbox_tolerance():
    P = dhosmc.design_homogeneous(3, 2.0)["P"]
    Vb = dhosmc.HomogeneousNorm(P, method="bisection")
    assert Vb([1.0, 0.0, 0.0]) == pytest.approx(1.97971947408, rel=2e-6)


def test_norm_errors():
    with pytest.raises(dhosmc.InputError):
        dhosmc.HomogeneousNorm([[1.0, 2.0], [3.0, 1.0]])  # not symmetric
    V = dhosmc.HomogeneousNorm(np.eye(2) * 3)
    with pytest.raises(ValueError, match="expected 2"):
        V([1.0, 2.0, 3.0])
    with pytest.raises(dhosmc.InputError, match="newton"):
        dhosmc.HomogeneousNorm(np.eye(2), method="secant")
    with pytest.raises(dhosmc.InputError, match="bisection_tolerance must be a finite number >= 0"):
        dhosmc.HomogeneousNorm(np.eye(2), method="bisection", bisection_tolerance=float("inf"))
    with pytest.raises(dhosmc.InputError, match="bisection_max_steps must be an integer >= 0"):
        dhosmc.HomogeneousNorm(np.eye(2), method="bisection", bisection_max_steps=10**6)


@pytest.mark.parametrize("n,rho,K", [
    (2, 1.0, [-5.5, -3.0]),
    (2, 2.0, [-19.0, -6.0]),
    (3, 1.0, [-43.681818, -24.560606, -6.0]),
    (3, 2.0, PAPER_K),
    (4, 2.0, [-7680.4849, -2161.9679, -274.42628, -20.0]),
])
def test_design_homogeneous_reference_gains(n, rho, K):
    d = dhosmc.design_homogeneous(n, rho)
    assert d["kind"] == "homogeneous" and d["n"] == n and d["rho"] == rho
    assert isinstance(d["K"], np.ndarray) and d["K"].shape == (n,)
    assert d["P"].shape == (n, n) and d["X"].shape == (n, n)
    np.testing.assert_allclose(d["K"], K, rtol=1e-6)
    np.testing.assert_allclose(d["P"] @ d["X"], np.eye(n), atol=1e-9)


def test_design_homogeneous_errors():
    with pytest.raises(dhosmc.InputError):
        dhosmc.design_homogeneous(3, -1.0)


def test_design_lmi_and_certificate():
    d = dhosmc.design_lmi(3, 1.0, 0.5, 1.0)
    assert d["kind"] == "lmi" and d["objective"] == "balanced"
    assert d["margins"]["X"] > 0 and d["solver"]["status"]
    A, b, G = dhosmc.shift_matrix(3), dhosmc.input_vector(3), dhosmc.dilation_generator(3)
    X, Y = d["X"], d["Y"]
    ups = X @ A.T + A @ X + np.outer(Y, b) + np.outer(b, Y) + 1.0 * (X @ G + G @ X)
    M = np.block([[ups, b[:, None]], [b[None, :], -0.5 * np.eye(1)]])
    assert np.linalg.eigvalsh(M).max() < 0
    np.testing.assert_allclose(d["K"], Y @ np.linalg.inv(X), rtol=1e-8)
    c = dhosmc.certify(d, chi=1.1)
    h = c["hypotheses"]
    assert h["LMI_imp_Rn"] is True and h["theorem1"] is True
    assert c["chi"] == 1.1 and c["n"] == 3
    # A dict round trip through the design file format.
    again = dhosmc.certify({k: v for k, v in d.items()}, chi=1.1)
    assert again["gamma1"] == pytest.approx(c["gamma1"])
    # Theorem 3's certified ultimate bound grows with the noise and is V = max(rho_d, rho_delta).
    b1 = dhosmc.certify(d, chi=1.1, w_sup=0.01, delta_sup=0.0)["ultimate_bound"]
    b2 = dhosmc.certify(d, chi=1.1, w_sup=0.1, delta_sup=0.0)["ultimate_bound"]
    assert b1["V"] == pytest.approx(max(b1["rho_d"], b1["rho_delta"]))
    assert 0 < b1["V"] < b2["V"] and 0 < b1["x"] < b2["x"]
    assert "ultimate_bound" not in c
    with pytest.raises(dhosmc.InputError, match="w_sup"):
        dhosmc.certify(d, w_sup=-1.0)


def test_certificate_of_the_homogeneous_design_and_errors(tmp_path):
    d = dhosmc.design_homogeneous(3, 2.0)
    c = dhosmc.certify(d, chi=1.5)
    assert c["rho_source"].startswith("homogeneous default")
    # docs/paper-facts.md §1: the paper's gains do not solve the LMI.
    assert c["hypotheses"]["LMI_imp_Rn"] is False
    path = tmp_path / "d.json"
    path.write_text(dhosmc.design_to_json(d))
    assert dhosmc.certify(str(path), chi=1.5)["xi"] == c["xi"]
    np.testing.assert_array_equal(dhosmc.read_design(str(path))["K"], d["K"])
    with pytest.raises(dhosmc.InputError, match="chi"):
        dhosmc.certify(d, chi=0.5)
    # chi is bounded (it printed -nan at 1e300); n and P of a design dict are checked as in a file.
    with pytest.raises(dhosmc.InputError, match="chi must be a finite number > 1 and <= 1e150"):
        dhosmc.certify(d, chi=1e300)
    with pytest.raises(dhosmc.InputError, match='"n" must be an integer >= 1 and <= 20'):
        dhosmc.certify(dict(d, n=2**32 + 3))
    with pytest.raises(dhosmc.InputError, match=r'"P\[0\]\[0\]" must be a finite number'):
        dhosmc.certify(dict(d, P=(1e308 * np.eye(3)).tolist()))
    with pytest.raises(dhosmc.InputError, match="w_sup must be a finite number >= 0"):
        dhosmc.certify(d, w_sup=float("inf"))
    bad = dict(d, P=d["P"][:2])
    with pytest.raises(dhosmc.InputError, match="P"):
        dhosmc.certify(bad)
    with pytest.raises(dhosmc.InputError, match="rho1"):
        dhosmc.design_lmi(3, 0.1, 1.0, 1.0)  # rho1 <= rho2 Delta^2
    with pytest.raises(dhosmc.InputError, match="objective|balanced"):
        dhosmc.design_lmi(3, 1.0, 0.5, 1.0, objective="fastest")
