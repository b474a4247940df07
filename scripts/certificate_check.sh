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
# r* against both (the middle panel of the figure).
# In W (--analysis-norm): each scale is also certified with `--analysis optimize --adversary`
# (W = V_{P_a}, P_a in the certificate's JSON), and the same random runs give max W(x) over the
# second half: r*_W against the adversary's and the random noise's max W (the right panel).
#
#   scripts/certificate_check.sh [--scenario FILE] [--scales "0.01 0.1 1"] [--seeds N]
#                                [--v-seeds N] [--out DIR] [--build DIR] [--figure PNG]
#                                [--analysis-norm] [--analysis-scales "1"] [--analysis-budget N]
#                                [--recertify]
#
# --analysis-scales: the scales certified in W (default: every scale); --analysis-budget: the W
# certificates' --box-budget (default 300000: 50000 does not decide them). Every
# certificate's JSON is kept in DIR with the command and the design (K, P) that made it (a change
# reruns it); --recertify deletes them all (numeric, W, Theorem 3; a refusal too) and keeps the
# sweeps, so a new binary redoes only the certificates (and the random runs' max W, redone
# whenever P_a changes).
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
analysis_norm=0
analysis_budget=300000
analysis_scales=
recertify=0
bad() { echo "certificate_check.sh: $*" >&2; exit 2; }
while [ $# -gt 0 ]; do
  case "$1" in
    --scenario | --scales | --seeds | --v-seeds | --out | --build | --figure | --analysis-budget | \
      --analysis-scales)
      [ $# -ge 2 ] && [[ $2 != --* ]] || bad "$1 needs a value" ;;&
    --scenario) scenario=$2; shift 2 ;;
    --scales) scales=$2; shift 2 ;;
    --seeds) seeds=$2; shift 2 ;;
    --v-seeds) v_seeds=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --build) build=$2; shift 2 ;;
    --figure) figure=$2; shift 2 ;;
    --analysis-norm) analysis_norm=1; shift ;;
    --analysis-budget) analysis_budget=$2; shift 2 ;;
    --analysis-scales) analysis_scales=$2; analysis_norm=1; shift 2 ;;
    --recertify) recertify=1; shift ;;
    *) bad "unknown argument $1" ;;
  esac
done
[ -f "$scenario" ] || bad "--scenario $scenario: no such file"
[ -x "$build/dhosmc" ] || bad "--build $build: no dhosmc program"
[ -n "$figure" ] || figure=$out/certificate_check.png
[[ "$seeds" =~ ^[1-9][0-9]*$ ]] || bad "--seeds $seeds: not a positive integer"
[[ "$v_seeds" =~ ^[1-9][0-9]*$ ]] || bad "--v-seeds $v_seeds: not a positive integer"
[[ "$analysis_budget" =~ ^[1-9][0-9]*$ ]] || bad "--analysis-budget $analysis_budget: not a positive integer"
[ -n "${scales// /}" ] || bad "--scales \"$scales\": no scale"
for s in $scales; do  # a directory name and a --set value: a plain positive decimal
  [[ "$s" =~ ^([0-9]+\.?[0-9]*|\.[0-9]+)([eE][-+]?[0-9]+)?$ ]] && awk "BEGIN { exit !($s > 0) }" ||
    bad "--scales: $s is not a positive number"
done
[ -n "$analysis_scales" ] || analysis_scales=$scales
for s in $analysis_scales; do  # spelled as in --scales: they name its directories
  [[ " $scales " == *" $s "* ]] || bad "--analysis-scales: $s is not one of --scales \"$scales\""
done
[ -f "$build/python/dhosmc/__init__.py" ] || bad "--build $build: no python/dhosmc (the Python module: cmake --build $build --target dhosmc_python)"
mkdir -p "$out"
if [ "$recertify" = 1 ]; then  # the certificates only: sweeps and random runs stay
  rm -f "$out"/numeric_adversary_*.json "$out"/numeric_analysis_*.json "$out"/theorem3_*.json
fi

for s in $scales; do
  d=$out/scale_$s
  [ -f "$d/summary.json" ] && continue
  echo "certificate_check: sweeping scale $s ($seeds seeds)" >&2
  nice "$build/dhosmc" sweep "$scenario" --set "signals.delta_scale=$s" --grid "signals.w_scale=$s" \
    --seeds "$seeds" --out "$d" --no-figures --quiet
done

PYTHONPATH="$build/python${PYTHONPATH:+:$PYTHONPATH}" exec /usr/bin/python3 - "$scenario" "$out" "$build/dhosmc" "$figure" "$v_seeds" \
  "$analysis_norm" "$analysis_budget" "$analysis_scales" $scales <<'PY'
import csv, json, math, os, re, subprocess, sys, time, tomllib

scenario, out, dhosmc, figure, v_seeds, analysis_norm, analysis_budget, analysis_scales, *scales = sys.argv[1:]
v_seeds = int(v_seeds)
analysis_norm = analysis_norm == "1"
analysis_scales = analysis_scales.split()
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
    with open(path + ".tmp", "w") as f:
        json.dump(d, f)
    os.replace(path + ".tmp", path)
    return path


def run(args, path, design):
    """Runs dhosmc with args (the design file first) writing JSON to path, kept with the command
    and the design's contents: a rerun with both unchanged reads it (exit 3 is kept too, as
    {"refused": reason})."""
    with open(design) as f:
        key = {"command": ["DESIGN" if a == design else a for a in args], "design": json.load(f)}
    if os.path.exists(path):
        with open(path) as f:
            j = json.load(f)
        if j.get("key") == key:
            return j
    t0 = time.time()
    p = subprocess.run(["nice", dhosmc] + args + ["--out", path + ".tmp"], capture_output=True, text=True)
    if p.returncode == 3:  # not certified: kept too, so that a rerun does not repeat it
        j = {"refused": p.stderr.strip().splitlines()[-1]}
    elif p.returncode != 0:
        sys.exit(f"certificate_check: {' '.join(args)}: exit {p.returncode}: {p.stderr}")
    else:
        with open(path + ".tmp") as f:
            j = json.load(f)
    j["wall_seconds"] = time.time() - t0
    j["key"] = key
    with open(path + ".tmp", "w") as f:
        json.dump(j, f, indent=1)
    os.replace(path + ".tmp", path)
    print(f"certificate_check: {os.path.basename(path)}: {j['wall_seconds']:.1f} s wall"
          + (" (refused)" if "refused" in j else f", r* = {j['r_star']:.6g}" if "r_star" in j else ""),
          file=sys.stderr)
    return j


def csv_list(v):
    return ",".join(repr(float(x)) for x in v)


def random_max(s, norms):
    """Max over the second half of v_seeds runs of the scenario's own (random) signals at scale
    s, every sample, of each norm: norms maps a key to (controller name, the norm's P). Kept in
    a file with the matrices; a key whose matrix changed (a new P_a) is recomputed."""
    path = os.path.join(out, f"random_V_{s}.json")
    j = {"seeds": v_seeds, "P": {}, "max": {}}
    if os.path.exists(path):
        with open(path) as f:
            old = json.load(f)
        if old.get("seeds") == v_seeds and "max" in old:
            j = old
    need = {k: v for k, v in norms.items() if j["P"].get(k) != v[1]}
    if need:
        import numpy as np
        import dhosmc as dh
        ev = {k: (name, dh.HomogeneousNorm(np.array(P, float))) for k, (name, P) in need.items()}
        best = {k: 0.0 for k in need}
        for seed in range(1, v_seeds + 1):
            r = dh.simulate(scenario, [f"signals.w_scale={s}", f"signals.delta_scale={s}",
                                       f"simulation.seed={seed}"], every=1)
            for k, (name, norm) in ev.items():
                tr = r["controllers"][name]
                late = tr["t"] >= 0.5 * r["duration"]
                v = norm(tr["x"][late])
                if not np.all(np.isfinite(v)):
                    sys.exit(f"certificate_check: a non-finite norm at scale {s}, seed {seed}")
                best[k] = max(best[k], float(np.max(v)))
        for k in need:
            j["P"][k], j["max"][k] = need[k][1], best[k]
        with open(path + ".tmp", "w") as f:
            json.dump(j, f)
        os.replace(path + ".tmp", path)
    return {k: j["max"][k] for k in norms}


def check(row, s, name, certified, measured, what):
    if certified is not None and measured is not None and not certified >= measured:
        bad.append(f"{row['controller']} at scale {s}: {name} {certified} < {what} {measured}")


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
        num = run(num_args, os.path.join(out, f"numeric_adversary_{c['name']}_{s}.json"), design)
        an = None
        if analysis_norm and s in analysis_scales:  # the same certificate on W = V_{P_a}'s level sets
            an = run(num_args + ["--analysis", "optimize", "--box-budget", analysis_budget],
                     os.path.join(out, f"numeric_analysis_{c['name']}_{s}.json"), design)
        t3 = None
        if c["kind"] == "delayed-hosmc":
            t3 = run(["certify", design, "--chi", repr(float(c["chi"])), "--delta",
                      repr(max(d_bar, 1e-12)), "--w-sup", repr(math.hypot(*w)), "--delta-sup",
                      repr(math.hypot(*de))], os.path.join(out, f"theorem3_{c['name']}_{s}.json"), design)
        norms = {c["name"]: (c["name"], c["P"])}
        if an is not None and "P_a" in an:
            norms["W:" + c["name"]] = (c["name"], an["P_a"])
        rand = random_max(s, norms)
        row = {"controller": c["name"], "kind": c["kind"], "scale": x, "runs": len(measured),
               "measured_max": measured[-1], "measured_median": measured[len(measured) // 2],
               "measured_min": measured[0], "numeric": num.get("x_norm_max"),
               "r_star": num.get("r_star"), "r_lower": num.get("r_lower"),
               "numeric_refused": num.get("refused"), "numeric_seconds": num.get("wall_seconds"),
               "adversarial_V": num.get("adversarial_max_V"),
               "adversarial_x": num.get("adversarial_max_x_norm"),
               "random_V": rand[c["name"]], "random_V_seeds": v_seeds,
               "theorem3": None}
        if an is not None:  # in W: the JSON's adversarial_max_V is max W (the adversary's norm)
            row.update({"W_run": True, "numeric_W": an.get("x_norm_max"), "r_star_W": an.get("r_star"),
                        "r_lower_W": an.get("r_lower"), "P_a": an.get("P_a"),
                        "P_a_is_P": an.get("P_a") == c["P"] if "P_a" in an else None,
                        "numeric_W_refused": an.get("refused"),
                        "numeric_W_seconds": an.get("wall_seconds"),
                        "adversarial_W": an.get("adversarial_max_V"),
                        "adversarial_W_x": an.get("adversarial_max_x_norm"),
                        "random_W": rand.get("W:" + c["name"])})
            if row["P_a_is_P"] and row["random_W"] != row["random_V"]:  # W = V: the same number
                sys.exit(f"certificate_check: P_a = P but max W {row['random_W']} != max V "
                         f"{row['random_V']} at scale {s}")
        if t3 is not None and "ultimate_bound" in t3 and isinstance(t3["ultimate_bound"], dict):
            row["theorem3"] = t3["ultimate_bound"].get("x")
        check(row, s, "r*", row["r_star"], row["adversarial_V"], "adversarial max V")
        check(row, s, "r*", row["r_star"], row["random_V"], "random max V")
        check(row, s, "r*_W", row.get("r_star_W"), row.get("adversarial_W"), "adversarial max W")
        check(row, s, "r*_W", row.get("r_star_W"), row.get("random_W"), "random max W")
        for name in ("numeric", "numeric_W", "theorem3"):
            check(row, s, f"{name} bound", row.get(name), row["measured_max"], "measured")
        rows.append(row)

with open(os.path.join(out, "check.json.tmp"), "w") as f:
    json.dump({"scenario": scenario, "d_sup": d_bar, "w_sup_at_scale_1": w_1,
               "delta_sup_at_scale_1": delta_1, "analysis_budget": int(analysis_budget)
               if analysis_norm else None, "rows": rows}, f, indent=1)
os.replace(os.path.join(out, "check.json.tmp"), os.path.join(out, "check.json"))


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


have_W = any(r.get("W_run") for r in rows)
lines = [f"d̄ = {d_bar:g}, w̄_i = {w_1[0]:g}·s, δ̄ = ({', '.join(f'{a:g}' for a in delta_1)})·s; "
         f"{rows[0]['runs']} runs per scale and controller",
         "",
         "| controller | scale s | measured max \\|x\\| (median) | numeric certificate max \\|x\\| (r*) | ratio | "
         + ("numeric in W max \\|x\\| (r*_W) | ratio | " if have_W else "")
         + "Theorem 3 limsup \\|x\\| | ratio |",
         "|---|---|---|---|---|" + ("---|---|" if have_W else "") + "---|---|"]
for r in rows:
    num = g(r["numeric"]) + f" ({g(r['r_star'])})" if r["numeric"] is not None else "not certified"
    ratio = g(r["numeric"] / r["measured_max"]) if r["numeric"] else "—"
    t3 = g(r["theorem3"]) if r["theorem3"] is not None else ("—" if r["kind"] == "hosmc" else "n/a")
    t3r = g(r["theorem3"] / r["measured_max"]) if r["theorem3"] else "—"
    wcol = ""
    if have_W and not r.get("W_run"):
        wcol = "not run | — | "
    elif have_W:
        nw = r.get("numeric_W")
        wcol = ((g(nw) + f" ({g(r['r_star_W'])})" if nw is not None else "not certified") + " | "
                + (g(nw / r["measured_max"]) if nw else "—") + " | ")
    lines.append(f"| {r['controller']} | {r['scale']:g} | {r['measured_max']:.3f} ({r['measured_median']:.3f}) "
                 f"| {num} | {ratio} | {wcol}{t3} | {t3r} |")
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
if have_W:
    lines += ["",
              f"In W = V_{{P_a}} (`--analysis optimize --box-budget {analysis_budget}`; P_a chosen per "
              f"certificate, so W differs between rows): r*_W against the adversary's max W and the "
              f"random noise's (max W(x) over the second half, {v_seeds} seeds, the same runs as in V)",
              "",
              "| controller | scale s | certified r*_W (sampled lower) | adversarial max W | random max W | r*_W/adversarial | r*_W/random | wall s |",
              "|---|---|---|---|---|---|---|---|"]
    for r in (r for r in rows if r.get("W_run")):
        R, a, q = r.get("r_star_W"), r.get("adversarial_W"), r.get("random_W")
        cert = f"{g(R)} ({g(r['r_lower_W'])})" if R else "not certified"
        lines.append(f"| {r['controller']} | {r['scale']:g} | {cert} | {g(a, 4) if a else '—'} "
                     f"| {g(q, 4) if q else '—'} | {g(R / a) if a and R else '—'} "
                     f"| {g(R / q) if q and R else '—'} | {r['numeric_W_seconds']:.0f} |")
table = "\n".join(lines) + "\n"
with open(os.path.join(out, "table.md.tmp"), "w") as f:
    f.write(table)
os.replace(os.path.join(out, "table.md.tmp"), os.path.join(out, "table.md"))
print(table)

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import matplotlib.ticker
panels = 3 if have_W else 2
fig, axes = plt.subplots(1, panels, figsize=(7.5 + 5.5 * (panels - 1), 8.2), dpi=100,
                         gridspec_kw={"width_ratios": [3] + [2] * (panels - 1)})
ax, av = axes[0], axes[1]
colors = {"hosmc": "tab:blue", "delayed-hosmc": "tab:red"}
# The two laws' certificates are often equal (the delayed law's r* is the ILF law's since the
# Razumikhin factor q = e^{(χ−1)/2}): the ILF law's markers filled, the delayed law's larger and
# open, so one never hides the other.
style = {"hosmc": dict(ms=6, mfc=None), "delayed-hosmc": dict(ms=11, mfc="none", mew=1.8)}


def mk(kind, **kw):
    st = {k: v for k, v in style[kind].items() if v is not None}
    st.update(kw)
    return st


nan = float("nan")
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
        ax.plot(xs, [r["numeric"] or nan for r in rs], "s--", color=col, lw=2, **mk(c["kind"]),
                label=f"numeric certificate in V ({c['name']})" +
                ("; gap: not certified" if not all(r["numeric"] for r in rs) else ""))
    rw = [r for r in rs if r.get("W_run")]  # the scales certified in W (a refusal: a gap)
    if any(r.get("numeric_W") for r in rw):
        ax.plot([r["scale"] for r in rw], [r.get("numeric_W") or nan for r in rw], "D-.", color=col,
                lw=2, **mk(c["kind"]), label=f"numeric certificate in W ({c['name']})" +
                ("; gap: not certified" if not all(r.get("numeric_W") for r in rw) else ""))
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


def level_panel(axis, cert, adv, rand, sym, rsym, title, ylabel):
    for c in controllers:
        rs = [r for r in rows if r["controller"] == c["name"] and (cert != "r_star_W" or r.get("W_run"))]
        col = colors[c["kind"]]
        xs = [r["scale"] for r in rs]
        if not any(r.get(cert) for r in rs):  # nothing to draw: say so in the legend
            tried = [f"{r['scale']:g}" for r in rs]
            axis.plot([], [], " ", label=f"{c['name']}: not certified (s = {', '.join(tried)})")
            continue
        axis.plot(xs, [r.get(cert) or nan for r in rs], "s--", color=col, lw=2, **mk(c["kind"]),
                  label=f"certified {rsym} ({c['name']})")
        axis.plot(xs, [r.get(adv) or nan for r in rs], "v-", color=col, lw=1.5,
                  **mk(c["kind"], ms=7 if c["kind"] == "hosmc" else 11),
                  label=f"adversary (greedy runs, vertex equilibria): max {sym} ({c['name']})")
        axis.plot(xs, [r.get(rand) or nan for r in rs], "o:", color=col, lw=1,
                  ms=4 if c["kind"] == "hosmc" else 8, mfc="none",
                  label=f"random noise: max {sym}, {v_seeds} seeds ({c['name']})")
    axis.set_xscale("log")
    axis.set_xlim(ax.get_xlim())  # the scales of the left panel, also where a panel has fewer
    ys = [v for line in axis.get_lines() for v in line.get_ydata() if math.isfinite(v) and v > 0]
    if ys:
        axis.set_yscale("log")
        if max(ys) < 100 * min(ys):  # under two decades: label the 2s and 5s too
            axis.yaxis.set_minor_locator(matplotlib.ticker.LogLocator(subs=(2, 5)))
            axis.yaxis.set_minor_formatter(matplotlib.ticker.FuncFormatter(lambda v, _: f"{v:g}"))
    else:  # every certificate refused: an empty panel that says so
        axis.text(0.5, 0.5, "not certified at any scale", ha="center", transform=axis.transAxes)
    axis.set_xlabel("noise scale s (dimensionless)")
    axis.set_ylabel(ylabel)
    axis.set_title(title)
    axis.grid(True, which="major", alpha=0.4)
    axis.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=1)


level_panel(av, "r_star", "adversarial_V", "random_V", "V", "r*", "In V: certificate, worst case found, random noise",
            "ultimate bound of V = $V_P(x)$ (the controller's homogeneous norm)")
if have_W:
    level_panel(axes[2], "r_star_W", "adversarial_W", "random_W", "W", "r*_W",
                "In W: the same on the analysis norm's level sets",
                "ultimate bound of W = $V_{P_a}(x)$ ($P_a$ chosen per certificate)")
fig.text(0.5, 0.005, "Filled small markers: ILF law (hosmc); open large markers: delayed law; a filled "
         "marker inside an open one: the two laws' values are equal.\nA missing point: not "
         "certified (up to r_max = 10⁶) or not run. Each certificate's max |x| is that of its level set "
         "{V ≤ r*} or {W ≤ r*_W}.", ha="center", va="bottom", fontsize=9)
fig.tight_layout(rect=(0, 0.04, 1, 1))
fig.savefig(figure + ".tmp.png")
os.replace(figure + ".tmp.png", figure)
print(f"figure: {figure}", file=sys.stderr)
if bad:
    print("certificate_check: VIOLATION (a certified bound below a measured one):\n  " +
          "\n  ".join(bad), file=sys.stderr)
    sys.exit(1)
PY
