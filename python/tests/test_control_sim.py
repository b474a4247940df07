import csv
import json
import os
import subprocess
import threading
import time

import numpy as np
import pytest

import dhosmc

PAPER_K = [-310.4, -91.7333, -12.0]
PAPER_P = [[60.2035, 14.0373, 1.1637], [14.0373, 3.4227, 0.3023],
           [1.1637, 0.3023, 0.0302]]

NOISE_FREE = {
    "plant": {"order": 3, "x0": [0.1, 1.0, 3.0]},
    "signals": {"d": "sin(10*t)", "w": ["0", "0", "0"]},
    "simulation": {"step": 5e-3, "duration": 2.0, "seed": 3},
    "controller": [
        {"name": "delayed", "kind": "delayed-hosmc", "K": PAPER_K, "P": PAPER_P,
         "chi": 1.1, "eta": 0.1},
        {"name": "hosmc", "kind": "hosmc", "K": np.array(PAPER_K),
         "P": np.array(PAPER_P), "v_min": 0.1},
    ],
}


def test_controllers_step_and_reset():
    d = dhosmc.design_homogeneous(3, 2.0)
    c = dhosmc.Hosmc(K=d["K"], P=d["P"])
    assert isinstance(c, dhosmc.Controller) and c.kind == "hosmc" and c.order == 3
    y = np.array([1.0, 0.0, 0.0])
    s = c.step(0.0, y)
    V = dhosmc.norm(d["P"], y)
    assert s.V == pytest.approx(V)
    # u = K D_r(1/V) y
    assert s.u == pytest.approx(d["K"] @ (dhosmc.dilation(3, 1 / V) @ y))
    u, v, psi = s
    assert u == s.u and np.isnan(psi)

    delayed = dhosmc.DelayedHosmc(design=d, chi=1.1, eta=0.1, step=5e-3)
    first = [delayed.step(k * 5e-3, y * (1 - 0.01 * k)).u for k in range(50)]
    delayed.reset()
    again = [delayed.step(k * 5e-3, y * (1 - 0.01 * k)).u for k in range(50)]
    assert first == again
    assert dhosmc.LinearFeedback(K=[-1.0, -2.0]).step(0.0, [1.0, 1.0]).u == -3.0
    assert dhosmc.FirstOrderSmc(k=2.0, c=[1.0, 1.0]).step(0.0, [1.0, 0.5]).u == -2.0
    made = dhosmc.make_controller("linear", K=[1.0])
    assert isinstance(made, dhosmc.LinearFeedback)
    assert set(dhosmc.controller_kinds()) >= {"hosmc", "delayed-hosmc", "linear", "smc"}


def test_controller_errors():
    with pytest.raises(dhosmc.InputError, match="chi must be > 1"):
        dhosmc.DelayedHosmc(K=PAPER_K, P=PAPER_P, chi=0.9, eta=0.1, step=5e-3)
    with pytest.raises(dhosmc.InputError, match='did you mean "chi"'):
        dhosmc.DelayedHosmc(K=PAPER_K, P=PAPER_P, chii=1.2, step=5e-3)
    with pytest.raises(dhosmc.InputError, match="P is required"):
        dhosmc.Hosmc(K=PAPER_K)
    with pytest.raises(ValueError, match="expected 3"):
        dhosmc.Hosmc(K=PAPER_K, P=PAPER_P).step(0.0, [1.0, 2.0])


def read_csv(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    return rows[0], np.array(rows[1:], dtype=float)


def assert_same_samples(run, header, data):
    """The samples of a simulate() run are the rows of the CLI's CSV file, bit for bit."""
    cols = {h: data[:, i] for i, h in enumerate(header)}
    n = run["x"].shape[1]
    for key, col in (("t", "t"), ("u", "u"), ("d", "d"), ("V", "V"), ("psi", "Psi")):
        np.testing.assert_array_equal(run[key], cols[col])
    for key in ("x", "y"):
        np.testing.assert_array_equal(run[key],
                                      np.column_stack([cols[f"{key}{i + 1}"] for i in range(n)]))


def test_simulate_matches_the_cli_bit_for_bit(paper_toml, cli, tmp_path):
    r = dhosmc.simulate(paper_toml)
    subprocess.run([cli, "simulate", paper_toml, "--out", str(tmp_path), "--no-figures",
                    "--quiet"], check=True)
    for name in ("delayed", "hosmc"):
        header, data = read_csv(tmp_path / f"{name}.csv")
        run = r["controllers"][name]
        assert run["x"].shape == (2001, 3) and run["t"].shape == (2001,)
        assert_same_samples(run, header, data)
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    for name, m in metrics["controllers"].items():
        mine = r["metrics"][name]
        assert mine is r["controllers"][name]["metrics"]
        for key, value in m.items():
            if key in ("ultimate",):
                np.testing.assert_array_equal(mine[key], value)
            elif key in mine:
                assert mine[key] == value, key
    assert "delayed" in r["table"] and r["seed"] == 1 and r["order"] == 3


def test_every_and_xhat_agree_with_the_cli_csv(paper_toml, cli, tmp_path):
    # compare.toml's "delayed-output" has an observer: its CSV carries xhat1..xhat3.
    compare = os.path.join(os.path.dirname(paper_toml), "compare.toml")
    sets = ["simulation.duration=1", "output.every=3"]
    r = dhosmc.simulate(compare, sets)
    subprocess.run([cli, "simulate", compare, "--out", str(tmp_path), "--no-figures", "--quiet",
                    *[a for s in sets for a in ("--set", s)]], check=True)
    assert r["every"] == 3
    observers = 0
    for name, run in r["controllers"].items():
        header, data = read_csv(tmp_path / f"{name}.csv")
        assert run["t"].shape == (67,) and data.shape[0] == 67  # samples 0, 3, ..., 198
        assert_same_samples(run, header, data)
        estimates = [h for h in header if h.startswith("xhat")]
        if name == "delayed-output":
            observers += 1
            assert estimates == ["xhat1", "xhat2", "xhat3"] and run["xhat"].shape == (67, 3)
            np.testing.assert_array_equal(run["xhat"], data[:, 11:14])
            assert not np.array_equal(run["xhat"], run["y"])
        else:
            assert estimates == [] and "xhat" not in run
    assert observers == 1
    # every= overrides [output] every, counted as the CSV rows are
    r1 = dhosmc.simulate(compare, sets, every=1)
    np.testing.assert_array_equal(r1["controllers"]["delayed-output"]["xhat"][::3],
                                  r["controllers"]["delayed-output"]["xhat"])


def test_x_ref_and_kind_lqr_agree_with_the_cli_csv(paper_toml, cli, tmp_path):
    # dc_motor.toml tracks r = 0.5 sin 2t (x_ref = (r, r') with T = I) and has kind = "lqr".
    motor = os.path.join(os.path.dirname(paper_toml), "dc_motor.toml")
    sets = ["simulation.duration=0.2"]
    r = dhosmc.simulate(motor, sets)
    subprocess.run([cli, "simulate", motor, "--out", str(tmp_path), "--no-figures", "--quiet",
                    "--set", sets[0]], check=True)
    kinds = {name: run["kind"] for name, run in r["controllers"].items()}
    assert kinds == {"delayed": "delayed-hosmc", "hosmc": "hosmc",
                     "super-twisting": "super-twisting", "lqr": "lqr"}
    assert r["metrics"]["lqr"]["kind"] == "lqr"
    for name, run in r["controllers"].items():
        header, data = read_csv(tmp_path / f"{name}.csv")
        assert_same_samples(run, header, data)
        assert header[9:] == ["xref1", "xref2"] and run["x_ref"].shape == (201, 2)
        np.testing.assert_array_equal(run["x_ref"], data[:, 9:11])
        t = run["t"]
        np.testing.assert_allclose(run["x_ref"], np.column_stack([0.5 * np.sin(2 * t),
                                                                  np.cos(2 * t)]), atol=1e-15)
    # without a [reference] there is no x_ref
    assert all("x_ref" not in run
               for run in dhosmc.simulate(paper_toml, sets)["controllers"].values())


def test_simulate_arrays_are_views_of_the_collected_vectors(paper_toml):
    r = dhosmc.simulate(paper_toml, ["simulation.duration=1"])
    x = r["controllers"]["delayed"]["x"]
    assert not x.flags.owndata and x.base is not None  # owned by a capsule, not copied
    assert x.flags.c_contiguous and x.dtype == np.float64


def test_simulate_dict_equals_the_file_and_overrides(paper_toml, tmp_path):
    text = dhosmc.to_toml(NOISE_FREE)
    path = tmp_path / "s.toml"
    path.write_text(text)
    a = dhosmc.simulate(NOISE_FREE)
    b = dhosmc.simulate(str(path))
    np.testing.assert_array_equal(a["controllers"]["hosmc"]["u"], b["controllers"]["hosmc"]["u"])
    c = dhosmc.simulate(NOISE_FREE, ["simulation.duration=1.0"], every=10)
    assert c["controllers"]["delayed"]["t"].shape == (21,)
    np.testing.assert_array_equal(c["controllers"]["delayed"]["u"],
                                  a["controllers"]["delayed"]["u"][:201:10])


def test_simulate_errors_carry_the_cli_messages(paper_toml, cli, tmp_path):
    bad = dict(NOISE_FREE, simulation={"step": 5e-3, "duraton": 1.0})
    path = tmp_path / "bad.toml"
    path.write_text(dhosmc.to_toml(bad))
    proc = subprocess.run([cli, "simulate", str(path), "--out", str(tmp_path / "o"),
                           "--no-figures"], capture_output=True, text=True)
    assert proc.returncode == 2
    cli_message = proc.stderr.strip().removeprefix("dhosmc: error: ")
    with pytest.raises(dhosmc.InputError) as e:
        dhosmc.simulate(str(path))
    assert str(e.value) == cli_message and "duration" in cli_message
    with pytest.raises(ValueError) as e:  # InputError is a ValueError
        dhosmc.simulate(bad)
    assert str(e.value) == cli_message.replace(str(path), "<dict>")
    with pytest.raises(dhosmc.InputError, match="chi must be > 1"):
        dhosmc.simulate(paper_toml, ["controller.delayed.chi=1.0"])
    with pytest.raises(dhosmc.InputError, match="cannot be opened"):
        dhosmc.simulate(str(tmp_path / "missing.toml"))


def test_numbers_and_files_are_range_checked_where_read(paper_toml, tmp_path):
    # The library's readers check them, so the module refuses what the CLI refuses (issue #14).
    inf = float("inf")
    with pytest.raises(dhosmc.InputError, match=r"^k must be a finite number .*got inf$"):
        dhosmc.FirstOrderSmc(k=inf, c=[1.0, 1.0])
    with pytest.raises(dhosmc.InputError, match=r"^K\[1\] must be a finite number"):
        dhosmc.LinearFeedback(K=[-1.0, float("nan")])
    with pytest.raises(dhosmc.InputError, match="bisection_max_steps must be an integer"):
        dhosmc.Hosmc(K=PAPER_K, P=PAPER_P, bisection_max_steps=2**32 + 3)  # not 3
    assert dhosmc.Hosmc(K=PAPER_K, P=PAPER_P, v_max=inf) is not None  # the default: no limit
    with pytest.raises(dhosmc.InputError, match=r"controller\[0\] \"delayed\": chi must be a finite"):
        dhosmc.simulate(paper_toml, ["controller.delayed.chi=inf"])
    with pytest.raises(dhosmc.InputError, match="P\\[0\\]\\[0\\] must be a finite number"):
        dhosmc.simulate(paper_toml, ["controller.1.P=[[1e308,0,0],[0,1e308,0],[0,0,1e308]]"])
    with pytest.raises(dhosmc.InputError, match="right-hand-side evaluations exceed the limit"):
        dhosmc.simulate(paper_toml, ["simulation.substeps=10000", "simulation.duration=1000"])
    with pytest.raises(dhosmc.InputError, match="plant.order must be an integer >= 1 and <= 20"):
        dhosmc.simulate(paper_toml, ["plant.order=4294967299"])
    with pytest.raises(dhosmc.InputError, match="is not a regular file"):
        dhosmc.simulate("/dev/zero")
    with pytest.raises(dhosmc.InputError, match="is not a regular file"):
        dhosmc.read_design("/dev/zero")


def test_divergence_is_a_numerical_error_with_the_results(paper_toml, cli, tmp_path):
    sets = ["controller.hosmc.K=[1.0, 1.0, 1.0]", "simulation.divergence_limit=20"]
    proc = subprocess.run([cli, "simulate", paper_toml, "--out", str(tmp_path), "--no-figures",
                           "--quiet"] + [a for s in sets for a in ("--set", s)],
                          capture_output=True, text=True)
    assert proc.returncode == 3
    with pytest.raises(dhosmc.NumericalError) as e:
        dhosmc.simulate(paper_toml, sets)
    assert isinstance(e.value, RuntimeError)
    assert "dhosmc: numerical failure: " + str(e.value) == proc.stderr.strip()
    assert e.value.result["metrics"]["hosmc"]["diverged"] is True
    r = dhosmc.simulate(paper_toml, sets, allow_divergence=True)
    assert r["metrics"]["hosmc"]["diverged"] and not r["metrics"]["delayed"]["diverged"]


def test_simulate_releases_the_gil(paper_toml):
    ticks = 0
    done = threading.Event()

    def count():
        nonlocal ticks
        while not done.is_set():
            ticks += 1
            time.sleep(0.001)

    t = threading.Thread(target=count)
    t.start()
    try:
        start = time.perf_counter()
        dhosmc.simulate(paper_toml, ["simulation.duration=40"])
        elapsed = time.perf_counter() - start
    finally:
        done.set()
        t.join()
    # With the GIL held, the counter could not run at all during the simulation.
    assert elapsed < 0.05 or ticks > 5


def test_cli_format_option(paper_toml, cli, tmp_path):
    proc = subprocess.run([cli, "simulate", paper_toml, "--out", str(tmp_path), "--format",
                           "xlsx"], capture_output=True, text=True)
    assert proc.returncode == 2 and "--format must be csv or mat" in proc.stderr


def test_sweep_matches_the_cli_runs_table(paper_toml, cli, tmp_path):
    grid = {"signals.w_scale": [0.1, 1.0]}
    sets = ["simulation.duration=0.5"]
    r = dhosmc.sweep(paper_toml, grid, seeds=3, overrides=sets, threads=2)
    assert r["values"].shape == (2, 3, 2, len(r["metrics"]))
    assert r["controllers"] == ["delayed", "hosmc"]
    assert [p["signals.w_scale"] for p in r["points"]] == [0.1, 1.0]
    out = tmp_path / "sweep"
    subprocess.run([cli, "sweep", paper_toml, "--grid", "signals.w_scale=0.1,1.0", "--seeds", "3",
                    "--set", sets[0], "--out", str(out), "--no-figures", "--quiet",
                    "--threads", "1"], check=True)
    with open(out / "runs.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 2 * 3 * 2
    for row in rows:
        w_scale = float(row["signals.w_scale"])
        p = [pt["signals.w_scale"] for pt in r["points"]].index(w_scale)
        s, c = int(row["seed_index"]), r["controllers"].index(row["controller"])
        for m, name in enumerate(r["metrics"]):
            want = float(row[name]) if row[name] not in ("", "null") else float("nan")
            got = r["values"][p, s, c, m]
            assert (np.isnan(want) and np.isnan(got)) or got == want, name
    # the same seeds whatever the thread count
    again = dhosmc.sweep(paper_toml, grid, seeds=3, overrides=sets, threads=1)
    np.testing.assert_array_equal(again["values"], r["values"])
    with pytest.raises(dhosmc.InputError, match="simulation.stepp"):
        dhosmc.sweep(paper_toml, {"simulation.stepp": [1e-3]})


def test_sweep_grid_values_come_back_as_numbers(paper_toml):
    sets = ["simulation.duration=0.2"]
    grid = {"controller.delayed.chi": ["1.02", 1.5], "simulation.method": ['"euler"'],
            "simulation.substeps": ["2"]}
    r = dhosmc.sweep(paper_toml, grid, seeds=1, overrides=sets)
    assert [p["controller.delayed.chi"] for p in r["points"]] == [1.02, 1.5]
    assert all(type(p["simulation.substeps"]) is int and p["simulation.substeps"] == 2
               for p in r["points"])
    assert [p["simulation.method"] for p in r["points"]] == ['"euler"'] * 2


def test_an_untouched_controller_gives_the_values_of_a_sweep_that_touches_it(paper_toml):
    # hosmc is shared (run once per seed) in the first sweep, run at every point in the second
    # (its v_min set to the file's value by the grid): the same numbers.
    sets = ["simulation.duration=0.5"]
    chi = {"controller.delayed.chi": [1.02, 1.5, 3.0]}
    shared = dhosmc.sweep(paper_toml, chi, seeds=3, overrides=sets, threads=2)
    touched = dhosmc.sweep(paper_toml, {**chi, "controller.hosmc.v_min": [0.1]}, seeds=3,
                           overrides=sets, threads=2)
    np.testing.assert_array_equal(shared["values"], touched["values"])
    d = shared["controllers"].index("delayed")
    assert not np.array_equal(shared["values"][0, :, d], shared["values"][2, :, d])
