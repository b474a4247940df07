"""make_controller driven by the controller table: every case generated from it (the C++ test
runs the same cases through the TOML reader, test_dhosmc.m through Octave)."""
import numpy as np
import pytest

import dhosmc


def test_every_case_of_the_table():
    design = dhosmc.design_homogeneous(2, 2.0)
    cases = dhosmc.controller_parameter_cases()
    failed = []
    for c in cases:
        kwargs = {}
        for key, value in c["params"]:
            if key == "design" and isinstance(value, str):
                value = design  # Python's design value: a dict of design_homogeneous
            if key.startswith("observer."):
                kwargs.setdefault("observer", {})[key[len("observer."):]] = value
            else:
                kwargs[key] = value
        try:
            made = dhosmc.make_controller(c["kind"], step=c["step"], n=c["n"], **kwargs)
            made.step(0.0, np.array([0.1, 0.2]))
            error = ""
        except dhosmc.InputError as e:
            error = str(e)
        ok = error == "" if c["error"] == "" else c["error"] in error
        if not ok:
            failed.append(f'{c["name"]}: expected "{c["error"]}", got "{error}"')
    assert not failed, "\n".join(failed)
    valid = sum(1 for c in cases if c["error"] == "")
    table = dhosmc.controller_parameters()
    assert valid == sum(len(p["kinds"]) for p in table if p["key"] != "kind")


def test_every_kind_from_keyword_arguments():
    st = dhosmc.make_controller("super-twisting", c=[1, 1], k1=3, k2=5, step=1e-3)
    assert isinstance(st, dhosmc.SuperTwisting) and st.step(0.0, [1.0, 0.0]).u == -3.0
    qc = dhosmc.make_controller("quasi-continuous", alpha=2.0, betas=[1.0], step=1e-3)
    assert qc.order == 2
    tw = dhosmc.Twisting(r1=6, r2=2)
    assert tw.step(0.0, [1.0, 1.0]).u == -8.0
    of = dhosmc.make_controller("linear", K=[-1.0, -2.0], step=1e-3,
                                observer={"kind": "levant", "order": 2, "L": 2.0})
    assert of.order == 2
    with pytest.raises(dhosmc.InputError, match='unknown controller parameter "k3"'):
        dhosmc.make_controller("super-twisting", c=[1, 1], k3=1, step=1e-3)
    with pytest.raises(dhosmc.InputError, match="discretization = \"implicit\" is not one of"):
        dhosmc.Hosmc(K=[-1.0, -2.0], P=np.eye(2), discretization="implicit")


def test_table_export():
    table = {p["key"]: p for p in dhosmc.controller_parameters()}
    assert table["observer.order"]["type"] == "integer" and table["observer.order"]["lo"] == 1
    assert table["norm"]["choices"] == ["newton", "bisection"]
    assert "quasi-continuous" in table["alpha"]["kinds"]
