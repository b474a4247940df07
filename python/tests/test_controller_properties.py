"""The controller classes expose the parameters they were built from, read-only."""
import math

import numpy as np
import pytest

import dhosmc

K3 = np.array([-310.4, -91.7333, -12.0])
P3 = np.array([[60.2035, 14.0373, 1.1637], [14.0373, 3.4227, 0.3023],
               [1.1637, 0.3023, 0.0302]])


def assert_read_only(c, names):
    for name in names:
        before = getattr(c, name)
        with pytest.raises(AttributeError):
            setattr(c, name, 2.0)
        with pytest.raises(AttributeError):
            delattr(c, name)
        after = getattr(c, name)
        assert np.array_equal(before, after) or (before != before and after != after), name
    for name in ("K", "P"):
        if hasattr(c, name):
            with pytest.raises(ValueError, match="read-only"):
                getattr(c, name)[0] = 1.0  # numpy refuses: the entries are read-only too


@pytest.mark.parametrize("eta,step", [(0.1, 5e-3), (0.02, 1e-3), (0.05, 1e-4), (5e-3, 5e-3)])
def test_delayed_hosmc_parameters(eta, step):
    c = dhosmc.DelayedHosmc(K=K3, P=P3, chi=1.3, eta=eta, step=step, psi_min=1e-3, u_max=40.0)
    assert c.kind == "delayed-hosmc" and c.order == 3
    assert c.chi == 1.3 and c.eta == eta and c.psi_min == 1e-3 and c.u_max == 40.0
    np.testing.assert_array_equal(c.K, K3)
    np.testing.assert_array_equal(c.P, P3)
    assert c.K.shape == (3,) and c.P.shape == (3, 3)
    # The window of eq. (Psi) holds the samples of the last eta seconds: eta / step + 1.
    assert c.window_length == round(eta / step) + 1
    assert_read_only(c, ["chi", "eta", "K", "P", "window_length", "psi_min", "u_max", "order",
                         "kind", "on_nonfinite"])


def test_hosmc_parameters_and_defaults():
    c = dhosmc.Hosmc(K=K3, P=P3, v_min=0.05, v_max=20.0, u_max=300.0)
    assert c.kind == "hosmc" and c.order == 3
    assert (c.v_min, c.v_max, c.u_max) == (0.05, 20.0, 300.0)
    np.testing.assert_array_equal(c.K, K3)
    np.testing.assert_array_equal(c.P, P3)
    assert not hasattr(c, "chi") and not hasattr(c, "window_length")
    assert_read_only(c, ["K", "P", "v_min", "v_max", "u_max", "order", "kind"])
    d = dhosmc.Hosmc(K=K3, P=P3)  # the table's defaults
    assert d.v_min == 0.0 and d.v_max == math.inf and d.u_max == math.inf
    e = dhosmc.DelayedHosmc(K=K3, P=P3, step=5e-3)
    assert (e.chi, e.eta, e.psi_min, e.u_max, e.window_length) == (1.1, 0.1, 0.0, math.inf, 21)
    assert d.on_nonfinite == "hold" and e.on_nonfinite == "hold"


def test_on_nonfinite_zero_gives_zero_for_a_lost_measurement():
    for make in (lambda r: dhosmc.Hosmc(K=K3, P=P3, v_min=0.1, on_nonfinite=r),
                 lambda r: dhosmc.DelayedHosmc(K=K3, P=P3, step=5e-3, on_nonfinite=r)):
        hold, zero = make("hold"), make("zero")
        assert zero.on_nonfinite == "zero"
        y = np.array([0.1, 1.0, 3.0])
        for k in range(5):
            assert hold.step(k * 5e-3, y).u == zero.step(k * 5e-3, y).u
        last = hold.step(5 * 5e-3, y).u
        zero.step(5 * 5e-3, y)
        lost = np.array([0.1, math.nan, 3.0])
        a, b = hold.step(6 * 5e-3, lost), zero.step(6 * 5e-3, lost)
        assert a.u == last and b.u == 0.0 and last != 0.0
        assert a.status & 2 and b.status & 2  # flagged NONFINITE under both rules


def test_parameters_from_a_design_and_make_controller():
    for n in (2, 5, 8):  # up to high order: K spans many decades
        D = dhosmc.design_homogeneous(n, 2.0)
        c = dhosmc.make_controller("delayed-hosmc", design=D, chi=1.05, eta=0.03, step=1e-3)
        assert isinstance(c, dhosmc.DelayedHosmc) and c.order == n
        np.testing.assert_array_equal(c.K, D["K"])
        np.testing.assert_array_equal(c.P, D["P"])
        assert c.chi == 1.05 and c.eta == 0.03 and c.window_length == 31
        h = dhosmc.make_controller("hosmc", design=D, v_min=1e-3)
        assert isinstance(h, dhosmc.Hosmc) and h.v_min == 1e-3
        np.testing.assert_array_equal(h.K, D["K"])


def test_parameters_do_not_change_with_use():
    c = dhosmc.DelayedHosmc(K=K3, P=P3, chi=1.1, eta=0.1, step=5e-3)
    y = np.array([0.1, 1.0, 3.0])
    for k in range(50):
        c.step(k * 5e-3, y * 0.9 ** k)
    c.reset()
    assert c.chi == 1.1 and c.eta == 0.1 and c.window_length == 21
    np.testing.assert_array_equal(c.K, K3)
    k = c.K
    assert k is not c.K  # a fresh read-only array each time, never the controller's storage


def test_order_and_kind_of_every_class():
    made = {
        "linear": dhosmc.LinearFeedback(K=[-1.0, -2.0, -3.0]),
        "smc": dhosmc.FirstOrderSmc(k=2.0, c=[1.0, 1.0]),
        "super-twisting": dhosmc.SuperTwisting(c=[1.0, 2.0, 1.0], step=1e-3),
        "twisting": dhosmc.Twisting(r1=6, r2=2),
        "quasi-continuous": dhosmc.QuasiContinuous(alpha=2.0, n=4, step=1e-3),
    }
    orders = {"linear": 3, "smc": 2, "super-twisting": 3, "twisting": 2, "quasi-continuous": 4}
    for kind, c in made.items():
        assert c.kind == kind and c.order == orders[kind], kind
        assert_read_only(c, ["order", "kind"])
    np.testing.assert_array_equal(made["linear"].K, [-1.0, -2.0, -3.0])
    observed = dhosmc.make_controller("delayed-hosmc", K=K3, P=P3, step=1e-3,
                                      observer={"kind": "levant"})
    assert observed.kind == "delayed-hosmc" and observed.order == 3
    assert type(observed) is dhosmc.Controller  # output feedback: not a DelayedHosmc


def test_stepping_reproduces_simulate_bit_for_bit(paper_toml):
    # The same controller stepped from Python on the loop's measured y gives the simulator's u,
    # V and Psi (the paper's run, every sample: output.every = 1).
    r = dhosmc.simulate(paper_toml)
    for name, make in (("delayed", lambda: dhosmc.DelayedHosmc(K=K3, P=P3, chi=1.1, eta=0.1,
                                                                 step=5e-3)),
                       ("hosmc", lambda: dhosmc.Hosmc(K=K3, P=P3, v_min=0.1))):
        run = r["controllers"][name]
        c = make()
        out = np.array([tuple(c.step(t, y)) for t, y in zip(run["t"], run["y"])])
        np.testing.assert_array_equal(out[:, 0], run["u"])
        np.testing.assert_array_equal(out[:, 1], run["V"])
        np.testing.assert_array_equal(out[:, 2], run["psi"])


def test_step_status_reports_the_sample_rules():
    """kernel.h's rules through Python: a normal sample is 0; a lost measurement holds u (flag 2);
    a time stamp not after the last is rejected, u held (flag 1); a gap holds V (flag 8)."""
    c = dhosmc.DelayedHosmc(K=K3, P=P3, chi=1.1, eta=0.1, step=5e-3)
    y = np.array([0.1, 1.0, 3.0])
    first = c.step(0.0, y)
    assert first.status == 0 and math.isfinite(first.u)
    lost = c.step(5e-3, np.array([0.1, float("nan"), 3.0]))
    assert lost.status == 2 and lost.u == first.u
    again = c.step(5e-3, y)  # the lost sample did not advance time: 5e-3 is after 0
    assert again.status == 0
    back = c.step(5e-3, y)  # not after the last used sample
    assert back.status == 1 and back.u == again.u
    late = c.step(5e-3 + 4 * 5e-3, y)
    assert late.status == 8
