"""dhosmc.tune: the same search and numbers as `dhosmc tune`, bad input as InputError."""
import csv
import subprocess

import numpy as np
import pytest

import dhosmc

VARY = {"controller.delayed.chi": (1.001, 3), "controller.delayed.eta": (0.005, 1, "log")}
SHORT = ["simulation.duration=2.0"]


def test_tune_matches_the_cli(paper_toml, cli, tmp_path):
    r = dhosmc.tune(paper_toml, VARY, ["chattering", "ultimate_bound"], seeds=3, evaluations=24,
                    overrides=SHORT)
    subprocess.run([cli, "tune", paper_toml, "--vary", "controller.delayed.chi=1.001:3",
                    "--vary", "controller.delayed.eta=0.005:1:log", "--minimize", "chattering",
                    "--minimize", "ultimate_bound", "--seeds", "3", "--evaluations", "24",
                    "--set", SHORT[0], "--out", str(tmp_path / "out"), "--no-figures",
                    "--quiet"], check=True)
    with open(tmp_path / "out" / "evaluations.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == len(r["stage"]) == r["x"].shape[0]
    chat = r["metrics"].index("chattering")
    for i, row in enumerate(rows):
        assert row["stage"] == r["stage"][i]
        assert float(row["controller.delayed.chi"]) == r["x"][i, 0]
        assert float(row["chattering_mean"]) == r["values"][i, chat]
        assert (row["chosen"] == "1") == (i == r["best"])
        assert (row["pareto"] == "1") == (i in r["pareto"])
    # The chosen point: the least mean chattering of all (no constraint).
    assert r["best"] == int(np.argmin(r["values"][:, chat]))
    assert r["controller"] == "delayed"


def test_tune_refuses_bad_input(paper_toml):
    with pytest.raises(dhosmc.InputError, match="not a metric"):
        dhosmc.tune(paper_toml, VARY, "chatter", seeds=1, evaluations=4, overrides=SHORT)
    with pytest.raises(dhosmc.InputError, match="reversed"):
        dhosmc.tune(paper_toml, {"controller.delayed.chi": (3, 1.5)}, "chattering",
                    overrides=SHORT)
