"""dhosmc.design_spec: the same C++ function and JSON as `dhosmc design spec`, bad input as
InputError, infeasible as NumericalError."""
import json
import subprocess

import numpy as np
import pytest

import dhosmc

BOX = {"x1": (-1, 1), "x2": (-2, 2), "x3": (-0.5, 0.5)}
BOX_ARG = "x1=-1:1,x2=-2:2,x3=-0.5:0.5"


def cli_json(cli, tmp_path, *args):
    out = tmp_path / "s.json"
    subprocess.run([cli, "design", "spec", *args, "--out", str(out)], check=True,
                   capture_output=True)
    return json.loads(out.read_text())


def same(a, b):
    """The dict of design_spec (numpy arrays) equals the CLI's JSON, number for number (but the
    certificate's solver wall time)."""
    if isinstance(a, np.ndarray):
        a = a.tolist()
    if isinstance(a, dict):
        assert set(a) == set(b), (sorted(a), sorted(b))
        for k in a:
            if k != "time_s":
                same(a[k], b[k])
    elif isinstance(a, list):
        assert len(a) == len(b)
        for x, y in zip(a, b):
            same(x, y)
    else:
        assert a == b, (a, b)


def test_design_spec_matches_the_cli(cli, tmp_path):
    r = dhosmc.design_spec(200, 3, BOX, n=3, w_sup=0.01)
    c = cli_json(cli, tmp_path, "--order", "3", "--u-max", "200", "--settle", "3", "--x0-box",
                 BOX_ARG, "--w-sup", "0.01")
    same(r, c)
    assert r["spec"]["binding"] == "settle"
    assert r["spec"]["noise"]["certified"]
    # The same with the box as pairs, and the speed end.
    s = dhosmc.design_spec(200, 3, [(-1, 1), (-2, 2), (-0.5, 0.5)], n=3, prefer="speed")
    c = cli_json(cli, tmp_path, "--order", "3", "--u-max", "200", "--settle", "3", "--x0-box",
                 BOX_ARG, "--prefer", "speed")
    same(s, c)
    assert s["spec"]["binding"] == "control"
    assert s["spec"]["rho"] > r["spec"]["rho"]


def test_design_spec_plant_matches_the_cli(cli, tmp_path):
    A = [[-1.0, 2.0, 0.0], [0.5, -3.0, 1.0], [0.0, 1.0, 0.5]]
    b = [1.0, 0.0, 1.0]
    scenario = tmp_path / "lin.toml"
    scenario.write_text('[plant]\nkind = "linear"\norder = 3\nA = [[-1, 2, 0], [0.5, -3, 1], '
                        '[0, 1, 0.5]]\nb = [1, 0, 1]\nx0 = [1, 0, 0]\n')
    box = {"x1": (-1, 1), "x2": (-0.5, 0.5), "x3": (-2, 2)}
    r = dhosmc.design_spec(50, 4, box, A=np.array(A), b=np.array(b))
    f = dhosmc.design_spec(50, 4, box, plant=str(scenario))
    c = cli_json(cli, tmp_path, "--plant", str(scenario), "--u-max", "50", "--settle", "4",
                 "--x0-box", "x1=-1:1,x2=-0.5:0.5,x3=-2:2")
    same(r, c)
    same(f, c)
    T = np.array(r["plant"]["T"])
    np.testing.assert_allclose(r["plant"]["K_x"], T.T @ r["K"], rtol=1e-12)
    # V_max is V at z = T x of the worst vertex (in x).
    V = dhosmc.HomogeneousNorm(r["P"])
    assert V(T @ np.array(r["spec"]["V_max_vertex"])) == r["spec"]["V_max"]


def test_design_spec_errors():
    with pytest.raises(dhosmc.InputError, match="--x0-box x2: lo < hi"):
        dhosmc.design_spec(10, 1, [(-1, 1), (1, -1)], n=2)
    with pytest.raises(dhosmc.InputError, match="x3 is missing"):
        dhosmc.design_spec(10, 1, {"x1": (-1, 1), "x2": (-1, 1), "x4": (-1, 1)}, n=3)
    with pytest.raises(dhosmc.InputError, match="--u-max"):
        dhosmc.design_spec(0, 1, BOX, n=3)
    with pytest.raises(dhosmc.InputError, match="--ultimate needs --w-sup"):
        dhosmc.design_spec(10, 1, BOX, n=3, ultimate=1)
    with pytest.raises(dhosmc.InputError, match="--method"):
        dhosmc.design_spec(10, 1, BOX, n=3, method="lqr")
    with pytest.raises(dhosmc.InputError, match="n is required"):
        dhosmc.design_spec(10, 1, BOX)
    with pytest.raises(dhosmc.NumericalError, match="exceeds --u-max 10 by"):
        dhosmc.design_spec(10, 0.5, [(-1, 1)] * 3, n=3)
    with pytest.raises(dhosmc.NumericalError, match="> --ultimate 5000 \\(by"):
        dhosmc.design_spec(200, 3, BOX, n=3, w_sup=0.01, ultimate=5000)
