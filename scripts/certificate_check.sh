#!/usr/bin/env bash
# The numeric ISS certificate against simulation (docs/certificate.md, "Check against
# simulation"): sweeps the noise scale s (signals.w_scale = signals.delta_scale = s) of a scenario
# over seeds, certifies each scale with `dhosmc certify --numeric` (every controller of kind hosmc
# or delayed-hosmc) and Theorem 3 (`dhosmc certify`, delayed-hosmc), and asserts that every
# certified bound is above every measured one. The compared quantity is the same on both sides:
# the sweep's ultimate_bound (max |x| Euclidean over the second half of a run, analysis/metrics.hpp)
# against the certificate's x_norm_max (max |x| on {V <= r*}) and Theorem 3's limsup |x|.
# In V: each numeric certificate runs with --adversary (a greedy worst-case perturbation in the
# same box, analysis/adversarial_perturbation.hpp), and --v-seeds short runs of the scenario's
# random noise (the Python module, build/python) give the measured max V(x) over the second half:
# r* against both (the right panel of the figure).
#
#   scripts/certificate_check.sh [--scenario FILE] [--scales "0.01 0.1 1"] [--seeds N]
#                                [--v-seeds N] [--out DIR] [--build DIR] [--figure PNG]
#
# Every sup comes from the scenario: each of signals.d, delta, w must be "0" or "c*sin(...)",
# "c*cos(...)", "c*rand()" (rand() in [0, 1)), so |.| <= |c| times its *_scale. The sweeps are
# resumable (a scale whose summary.json exists is not rerun). Exit 1 when a certified bound is
# below a measured one (a bug), 2 on bad input.
set -euo pipefail
cd "$(dirname "$0")/.."
scenario=examples/certificate_check.toml
scales="0.01 0.0316 0.1 0.316 1"
seeds=1000
v_seeds=20
out=out/certificate_check
build=build
figure=
while [ $# -gt 0 ]; do
  case "$1" in
    --scenario) scenario=$2; shift 2 ;;
    --scales) scales=$2; shift 2 ;;
    --seeds) seeds=$2; shift 2 ;;
    --v-seeds) v_seeds=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --build) build=$2; shift 2 ;;
    --figure) figure=$2; shift 2 ;;
    *) echo "certificate_check.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
[ -f "$scenario" ] || { echo "certificate_check.sh: --scenario $scenario: no such file" >&2; exit 2; }
[ -x "$build/dhosmc" ] || { echo "certificate_check.sh: --build $build: no dhosmc program" >&2; exit 2; }
[ -n "$figure" ] || figure=$out/certificate_check.png
[[ "$v_seeds" =~ ^[1-9][0-9]*$ ]] || { echo "certificate_check.sh: --v-seeds $v_seeds: not a positive integer" >&2; exit 2; }
[ -f "$build/python/dhosmc/__init__.py" ] || { echo "certificate_check.sh: --build $build: no python/dhosmc (the Python module: cmake --build $build --target dhosmc_python)" >&2; exit 2; }
mkdir -p "$out"

for s in $scales; do
  d=$out/scale_$s
  [ -f "$d/summary.json" ] && continue
  echo "certificate_check: sweeping scale $s ($seeds seeds)" >&2
  nice "$build/dhosmc" sweep "$scenario" --set "signals.delta_scale=$s" --grid "signals.w_scale=$s" \
    --seeds "$seeds" --out "$d" --no-figures --quiet
done

PYTHONPATH="$build/python${PYTHONPATH:+:$PYTHONPATH}" exec /usr/bin/python3 - "$scenario" "$out" "$build/dhosmc" "$figure" "$v_seeds" $scales <<'PY'
import csv, json, math, os, re, subprocess, sys, time, tomllib

scenario, out, dhosmc, figure, v_seeds, *scales = sys.argv[1:]
v_seeds = int(v_seeds)
with open(scenario, "rb") as f:
    sc = tomllib.load(f)
sig = sc.get("signals", {})
n = sc["plant"]["order"]


def amplitude(expr, key, random_ok):
    """|expr| <= amplitude for every t (rand() in [0, 1))."""
    e = expr.replace(" ", "")
    if re.fullmatch(r"[-+]?0(\.0*)?", e):
        return 0.0
    num = r"([-+]?[0-9.]+(?:e[-+]?[0-9]+)?)"
    m = re.fullmatch(r"(?:" + num + r"\*)?(?:sin|cos)\([^()]*\)", e)
    if m:
        return abs(float(m.group(1))) if m.group(1) else 1.0
    m = re.fullmatch(num + r"\*rand\(\)", e)
    if m and random_ok:
        return abs(float(m.group(1)))
    sys.exit(f"certificate_check: {key} = \"{expr}\": not of the form c*sin(...), c*cos(...), "
             f"c*rand() or 0, so no sup can be read from it")


if "let" in sig:
    sys.exit("certificate_check: signals.let is not supported (the sups are read from d, delta, w)")
d_bar = abs(sig.get("d_scale", 1.0)) * amplitude(sig.get("d", "0"), "signals.d", False)
delta_1 = [amplitude(e, f"signals.delta[{i}]", False) for i, e in enumerate(sig.get("delta", ["0"] * n))]
w_1 = [amplitude(e, f"signals.w[{i}]", True) for i, e in enumerate(sig.get("w", ["0"] * n))]
for k in ("w_scale", "delta_scale"):
    if sig.get(k, 1.0) != 1.0:
        sys.exit(f"certificate_check: signals.{k} must be 1 in the scenario (the script sets it)")

controllers = [c for c in sc["controller"] if c["kind"] in ("hosmc", "delayed-hosmc")]
if not controllers:
    sys.exit("certificate_check: no controller of kind hosmc or delayed-hosmc")


def design_file(c):
    """The controller's K, P as a design file with certify's homogeneous default rho (the decay
    rate min eig of -(P A_cl + A_cl'P) against PG + GP, as the sweep's Theorem 3 curve takes it)."""
    import numpy as np
    K, P = np.array(c["K"], float), np.array(c["P"], float)
    A = np.diag(np.ones(n - 1), 1)
    G = np.diag(np.arange(n, 0, -1.0))
    b = np.zeros(n); b[-1] = 1
    PG = P @ G + G @ P
    Pcl = A.T @ P + P @ A + np.outer(P @ b, K) + np.outer(K, P @ b)
    Li = np.linalg.inv(np.linalg.cholesky(0.5 * (PG + PG.T)))
    rho = float(np.linalg.eigvalsh(Li @ (-0.5 * (Pcl + Pcl.T)) @ Li.T).min())
    path = os.path.join(out, f"design_{c['name']}.json")
    d = {"kind": "homogeneous", "n": n, "K": K.tolist(), "P": P.tolist()}
    if rho > 0:
        d["rho"] = rho
    with open(path, "w") as f:
        json.dump(d, f)
    return path


def run(args, path):
    """Runs dhosmc with args writing JSON to path (kept: a rerun reads it); None on exit 3."""
    if os.path.exists(path):
        with open(path) as f:
            return json.load(f)
    t0 = time.time()
    p = subprocess.run(["nice", dhosmc] + args + ["--out", path + ".tmp"], capture_output=True, text=True)
    if p.returncode == 3:  # not certified: kept too, so that a rerun does not repeat it
        j = {"refused": p.stderr.strip().splitlines()[-1], "wall_seconds": time.time() - t0}
        with open(path + ".tmp", "w") as f:
            json.dump(j, f)
        os.replace(path + ".tmp", path)
        return j
    if p.returncode != 0:
        sys.exit(f"certificate_check: {' '.join(args)}: exit {p.returncode}: {p.stderr}")
    with open(path + ".tmp") as f:
        j = json.load(f)
    j["wall_seconds"] = time.time() - t0
    with open(path + ".tmp", "w") as f:
        json.dump(j, f, indent=1)
    os.replace(path + ".tmp", path)
    return j


def csv_list(v):
    return ",".join(repr(float(x)) for x in v)


def random_max_V(s):
    """Max V(x) over the second half of v_seeds runs of the scenario's own (random) signals at
    scale s, per controller name: V of the controller's P, every sample (kept in a file)."""
    path = os.path.join(out, f"random_V_{s}.json")
    if os.path.exists(path):
        with open(path) as f:
            j = json.load(f)
        if j.get("seeds") == v_seeds:
            return j["max_V"]
    import numpy as np
    import dhosmc as dh
    norms = {c["name"]: dh.HomogeneousNorm(np.array(c["P"], float)) for c in controllers}
    best = {c["name"]: 0.0 for c in controllers}
    for seed in range(1, v_seeds + 1):
        r = dh.simulate(scenario, [f"signals.w_scale={s}", f"signals.delta_scale={s}",
                                   f"simulation.seed={seed}"], every=1)
        for name, norm in norms.items():
            tr = r["controllers"][name]
            late = tr["t"] >= 0.5 * r["duration"]
            best[name] = max(best[name], float(np.max(norm(tr["x"][late]))))
    with open(path + ".tmp", "w") as f:
        json.dump({"seeds": v_seeds, "max_V": best}, f)
    os.replace(path + ".tmp", path)
    return best


rows, bad = [], []
for c in controllers:
    design = design_file(c)
    for s in scales:
        x = float(s)
        w = [x * a for a in w_1]
        de = [x * a for a in delta_1]
        measured = []
        with open(os.path.join(out, f"scale_{s}", "runs.csv")) as f:
            for r in csv.DictReader(f):
                if r["controller"] == c["name"]:
                    if r["diverged"] != "0":
                        sys.exit(f"certificate_check: a run diverged at scale {s}")
                    measured.append(float(r["ultimate_bound"]))
        measured.sort()
        num_args = ["certify", design, "--numeric", "--w-sup", csv_list(w), "--delta-sup",
                    csv_list(de), "--d-sup", repr(d_bar), "--adversary"]
        if c["kind"] == "hosmc":
            num_args += ["--controller", "hosmc", "--v-min", repr(float(c.get("v_min", 0.0)))]
        else:
            num_args += ["--controller", "delayed", "--chi", repr(float(c["chi"])), "--eta",
                         repr(float(c["eta"]))]
        num = run(num_args, os.path.join(out, f"numeric_adversary_{c['name']}_{s}.json"))
        t3 = None
        if c["kind"] == "delayed-hosmc":
            t3 = run(["certify", design, "--chi", repr(float(c["chi"])), "--delta",
                      repr(max(d_bar, 1e-12)), "--w-sup", repr(math.hypot(*w)), "--delta-sup",
                      repr(math.hypot(*de))], os.path.join(out, f"theorem3_{c['name']}_{s}.json"))
        row = {"controller": c["name"], "kind": c["kind"], "scale": x, "runs": len(measured),
               "measured_max": measured[-1], "measured_median": measured[len(measured) // 2],
               "measured_min": measured[0], "numeric": num.get("x_norm_max"),
               "r_star": num.get("r_star"), "r_lower": num.get("r_lower"),
               "numeric_refused": num.get("refused"), "numeric_seconds": num.get("wall_seconds"),
               "adversarial_V": num.get("adversarial_max_V"),
               "adversarial_x": num.get("adversarial_max_x_norm"),
               "random_V": random_max_V(s)[c["name"]], "random_V_seeds": v_seeds,
               "theorem3": None}
        if t3 is not None and "ultimate_bound" in t3 and isinstance(t3["ultimate_bound"], dict):
            row["theorem3"] = t3["ultimate_bound"].get("x")
        if row["adversarial_V"] is not None and not row["adversarial_V"] <= row["r_star"]:
            bad.append(f"{c['name']} at scale {s}: r* {row['r_star']} < adversarial {row['adversarial_V']}")
        if row["r_star"] is not None and not row["r_star"] >= row["random_V"]:
            bad.append(f"{c['name']} at scale {s}: r* {row['r_star']} < random max V {row['random_V']}")
        for name in ("numeric", "theorem3"):
            v = row[name]
            if v is not None and not v >= row["measured_max"]:
                bad.append(f"{c['name']} at scale {s}: {name} bound {v} < measured {row['measured_max']}")
        rows.append(row)

with open(os.path.join(out, "check.json"), "w") as f:
    json.dump({"scenario": scenario, "d_sup": d_bar, "w_sup_at_scale_1": w_1,
               "delta_sup_at_scale_1": delta_1, "rows": rows}, f, indent=1)


def g(v, digits=3):
    if v is None:
        return "—"
    e = math.floor(math.log10(abs(v))) if v else 0
    if -2 <= e < 3:
        return f"{v:.{digits}g}"
    if e < 5:
        return f"{v:.0f}"
    m = v / 10 ** e
    return f"{m:.{digits - 1}f}·10^{e}"


lines = [f"d̄ = {d_bar:g}, w̄_i = {w_1[0]:g}·s, δ̄ = ({', '.join(f'{a:g}' for a in delta_1)})·s; "
         f"{rows[0]['runs']} runs per scale and controller",
         "",
         "| controller | scale s | measured max \\|x\\| (median) | numeric certificate max \\|x\\| (r*) | ratio | Theorem 3 limsup \\|x\\| | ratio |",
         "|---|---|---|---|---|---|---|"]
for r in rows:
    num = g(r["numeric"]) + f" ({g(r['r_star'])})" if r["numeric"] is not None else "not certified"
    ratio = g(r["numeric"] / r["measured_max"]) if r["numeric"] else "—"
    t3 = g(r["theorem3"]) if r["theorem3"] is not None else ("—" if r["kind"] == "hosmc" else "n/a")
    t3r = g(r["theorem3"] / r["measured_max"]) if r["theorem3"] else "—"
    lines.append(f"| {r['controller']} | {r['scale']:g} | {r['measured_max']:.3f} ({r['measured_median']:.3f}) "
                 f"| {num} | {ratio} | {t3} | {t3r} |")
lines += ["",
          f"In V (the certificate's quantity): r* against the adversary's max V (greedy runs after "
          f"the transient and constant vertex equilibria: realizable perturbations in the same box) "
          f"and the random noise's "
          f"(max V(x) over the second half, {v_seeds} seeds)",
          "",
          "| controller | scale s | certified r* | adversarial max V | random max V | r*/adversarial | adversarial/random |",
          "|---|---|---|---|---|---|---|"]
for r in rows:
    a, q = r["adversarial_V"], r["random_V"]
    lines.append(f"| {r['controller']} | {r['scale']:g} | {g(r['r_star']) if r['r_star'] else 'not certified'} "
                 f"| {g(a, 4) if a else '—'} | {g(q, 4)} | {g(r['r_star'] / a) if a and r['r_star'] else '—'} "
                 f"| {g(a / q) if a else '—'} |")
table = "\n".join(lines) + "\n"
with open(os.path.join(out, "table.md"), "w") as f:
    f.write(table)
print(table)

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
fig, (ax, av) = plt.subplots(1, 2, figsize=(15, 7.5), dpi=100, gridspec_kw={"width_ratios": [3, 2]})
colors = {"hosmc": "tab:blue", "delayed-hosmc": "tab:red"}
for c in controllers:
    rs = [r for r in rows if r["controller"] == c["name"]]
    col = colors[c["kind"]]
    xs = [r["scale"] for r in rs]
    ax.fill_between(xs, [r["measured_min"] for r in rs], [r["measured_max"] for r in rs],
                    color=col, alpha=0.2, lw=0)
    ax.plot(xs, [r["measured_max"] for r in rs], "-", color=col, lw=1,
            label=f"{c['name']}: measured max (band: min–max over {rs[0]['runs']} runs)")
    ax.plot(xs, [r["measured_median"] for r in rs], "o-", color=col, ms=4, lw=1.5,
            label=f"{c['name']}: measured median")
    if any(r["numeric"] for r in rs):  # a scale it does not certify is a gap in the line
        ax.plot(xs, [r["numeric"] or float("nan") for r in rs], "s--", color=col, lw=2, ms=6,
                label=f"numeric certificate ({c['name']})" +
                ("; gap: not certified" if not all(r["numeric"] for r in rs) else ""))
    tx = [r["scale"] for r in rs if r["theorem3"]]
    if tx:
        ax.plot(tx, [r["theorem3"] for r in rs if r["theorem3"]], "^:", color="black", lw=2, ms=6,
                label=f"Theorem 3 certificate ({c['name']})")
ax.set_xscale("log")
ax.set_yscale("log")
ax.set_xlabel("noise scale s (w̄ᵢ = %g·s, δ̄ = (%s)·s; dimensionless)" %
              (w_1[0], ", ".join(f"{a:g}" for a in delta_1)))
ax.set_ylabel("ultimate bound max |x| (state units, Euclidean)")
ax.set_title(f"Certified and measured ultimate bounds, d̄ = {d_bar:g} ({os.path.basename(scenario)})")
ax.grid(True, which="major", alpha=0.4)
ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2)
for c in controllers:  # the right panel: in V, r* against the adversary and random noise
    rs = [r for r in rows if r["controller"] == c["name"]]
    col = colors[c["kind"]]
    xs = [r["scale"] for r in rs]
    av.plot(xs, [r["r_star"] or float("nan") for r in rs], "s--", color=col, lw=2, ms=6,
            label=f"certified r* ({c['name']})")
    av.plot(xs, [r["adversarial_V"] or float("nan") for r in rs], "v-", color=col, lw=1.5, ms=7,
            label=f"adversary (greedy runs, constant vertex equilibria): max V ({c['name']})")
    av.plot(xs, [r["random_V"] for r in rs], "o:", color=col, lw=1, ms=4, mfc="none",
            label=f"random noise: max V, {v_seeds} seeds ({c['name']})")
av.set_xscale("log")
av.set_yscale("log")
av.set_xlabel("noise scale s (dimensionless)")
av.set_ylabel("ultimate bound of V (the homogeneous norm of the controller's P)")
av.set_title("In V: certificate, worst case found, random noise")
av.grid(True, which="major", alpha=0.4)
av.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=1)
fig.tight_layout()
fig.savefig(figure + ".tmp.png")
os.replace(figure + ".tmp.png", figure)
print(f"figure: {figure}", file=sys.stderr)
if bad:
    print("certificate_check: VIOLATION (a certified bound below a measured one):\n  " +
          "\n  ".join(bad), file=sys.stderr)
    sys.exit(1)
PY
