#!/usr/bin/python3
"""Fig. 3 of the paper from Python: the controls of the delayed HOSMC and of the HOSMC with -d(t).

Run (after scripts/build.sh):
    PYTHONPATH=build/python /usr/bin/python3 examples/paper.py [OUT.png]
(or without PYTHONPATH once dhosmc is installed). Writes paper-controls.png by default.
"""

import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import dhosmc  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent


def main(out="paper-controls.png"):
    result = dhosmc.simulate(HERE / "paper.toml")
    print(result["table"], end="")
    fig, ax = plt.subplots(figsize=(8, 4.5))
    runs = result["controllers"]
    for name, label in (("hosmc", "HOSMC (Theorem 1, V_min = 0.1)"),
                        ("delayed", "delayed HOSMC (Theorem 2)")):
        ax.plot(runs[name]["t"], runs[name]["u"], lw=0.6, label=label)
    first = next(iter(runs.values()))
    ax.plot(first["t"], -first["d"], "k", lw=1.2, label="-d(t)")
    ax.set(xlabel="t", ylabel="u", title="Fig. 3: controls and -d(t)")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")


if __name__ == "__main__":
    main(*sys.argv[1:2])
