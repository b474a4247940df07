#!/usr/bin/env python3
"""Independent exact check of LMI designs written by `dhosmc design lmi`.

For the K and P of a design file (their double values, taken exactly as rationals) and X = P^-1,
Y = KX, the LMIs of Theorem 1 (LMI_imp_Rn) are equivalent to (congruence by diag(P, 1), diag(P, P))
    P > 0,   PG + GP - I > 0,   -[Pi Pb; b'P -rho2] > 0,
    Pi = (A + bK)'P + P(A + bK) + rho1 (PG + GP),
checked here by LDL' in exact rational arithmetic (for n <= 6 also the X, Y written, in the LMIs
as the paper states them) (Sylvester: a symmetric matrix is positive
definite iff all pivots of its LDL' without pivoting are > 0). Nothing of dhosmc's own certificate
(its coordinates T, its error bounds) is used.

The same exact LDL' checks P > 0 and PG + GP > 0 (V is a norm) for every P that `design
homogeneous` writes (n <= 12).

Usage: lmi_exact_check.py DHOSMC_CLI  -- runs the designs below and checks each one (exit 1 on
       any failure or refusal of an LMI point); lmi_exact_check.py --file design.json -- checks
       one LMI design file.
"""
import json
import os
import subprocess
import sys
import tempfile
from fractions import Fraction


def pivots(M):
    """Pivots of the LDL' factorization of the symmetric rational matrix M (no pivoting); stops
    at the first non-positive one."""
    n = len(M)
    A = [row[:] for row in M]
    out = []
    for k in range(n):
        d = A[k][k]
        out.append(d)
        if d <= 0:
            return out
        for i in range(k + 1, n):
            f = A[i][k] / d
            if f:
                Ai, Ak = A[i], A[k]
                for j in range(k + 1, i + 1):
                    Ai[j] -= f * Ak[j]
        for i in range(k + 1, n):  # mirror the lower triangle just updated
            for j in range(k + 1, i):
                A[j][i] = A[i][j]
    return out


def check(design):
    n = design["n"]
    K = [Fraction(v) for v in design["K"]]
    P = [[Fraction(v) for v in row] for row in design["P"]]
    rho1, rho2 = Fraction(design["rho1"]), Fraction(design["rho2"])
    # dhosmc uses (P + P')/2 (older design files were not symmetric to the last bit).
    P = [[(P[i][j] + P[j][i]) / 2 for j in range(n)] for i in range(n)]
    g = [n - i for i in range(n)]
    PG = [[P[i][j] * (g[i] + g[j]) for j in range(n)] for i in range(n)]
    S = [[PG[i][j] - (1 if i == j else 0) for j in range(n)] for i in range(n)]
    # F = A + bK': F[i][i+1] = 1, F[n-1][j] += K[j];  (F'P)_ij = P[i-1][j] + K[i] P[n-1][j].
    FtP = [[(P[i - 1][j] if i > 0 else 0) + K[i] * P[n - 1][j] for j in range(n)]
           for i in range(n)]
    U = [[-(FtP[i][j] + FtP[j][i] + rho1 * PG[i][j]) for j in range(n)] + [-P[i][n - 1]]
         for i in range(n)]
    U.append([-P[i][n - 1] for i in range(n)] + [rho2])
    checks = [("P > 0", P), ("PG+GP-I > 0", S), ("-[Pi Pb; b'P -rho2] > 0", U)]
    if n <= 6 and "X" in design:  # the X, Y written, in the LMIs as the paper states them
        X = [[Fraction(v) for v in row] for row in design["X"]]
        Y = [Fraction(v) for v in design["Y"]]
        XG = [[X[i][j] * (g[i] + g[j]) for j in range(n)] for i in range(n)]
        AX = [[X[i + 1][j] if i + 1 < n else 0 for j in range(n)] for i in range(n)]
        b = [1 if i == n - 1 else 0 for i in range(n)]
        Ups = [[AX[i][j] + AX[j][i] + Y[i] * b[j] + b[i] * Y[j] + rho1 * XG[i][j]
                for j in range(n)] for i in range(n)]
        L1 = [[-Ups[i][j] for j in range(n)] + [-b[i]] for i in range(n)] + [[-v for v in b] + [rho2]]
        L2 = [XG[i] + X[i] for i in range(n)] + [X[i] + [int(i == j) for j in range(n)]
                                                 for i in range(n)]
        checks += [("X > 0", X), ("-[Ups b; b' -rho2] > 0", L1), ("[XG+GX X; X I] > 0", L2)]
    result = {}
    for name, M in checks:
        p = pivots(M)
        result[name] = (len(p) == len(M) and p[-1] > 0, float(min(p)))
    return result


POINTS = [(n, r1, r2, d) for n in (2, 3, 5, 8, 10, 12)
          for (r1, r2, d) in ((1.0, 0.5, 1.0), (2.0, 0.1, 2.0), (0.5, 0.1, 1.0))]


def main():
    if sys.argv[1:2] == ["--file"]:
        with open(sys.argv[2]) as f:
            r = check(json.load(f))
        print(r)
        return 0 if all(ok for ok, _ in r.values()) else 1
    cli = sys.argv[1]
    failures = 0
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    with tempfile.TemporaryDirectory() as tmp:
        for (n, r1, r2, d) in POINTS:
            out = os.path.join(tmp, "d.json")
            args = [cli, "design", "lmi", "--order", str(n), "--rho1", str(r1), "--rho2", str(r2),
                    "--delta", str(d), "--out", out]
            p = subprocess.run(args, capture_output=True, text=True, env=env)
            label = f"n={n} rho1={r1} rho2={r2} Delta={d}"
            if p.returncode == 3:  # the LMIs are strictly feasible here: a refusal is a failure
                print(f"{label}: REFUSED: {p.stderr.strip()[:200]}")
                failures += 1
                continue
            if p.returncode != 0:
                print(f"{label}: exit {p.returncode}: {p.stderr.strip()}")
                failures += 1
                continue
            with open(out) as f:
                r = check(json.load(f))
            os.remove(out)
            ok = all(v for v, _ in r.values())
            failures += not ok
            print(f"{label}: {'exact check passed' if ok else 'EXACT CHECK FAILED'} " +
                  ", ".join(f"{k}: min pivot {v:.3g}" for k, (_, v) in r.items()))
        # design homogeneous: what it writes has P > 0 and PG + GP > 0 exactly; a refusal writes
        # nothing.
        for n in range(1, 13):
            for rho in (0.5, 1.0, 2.0):
                out = os.path.join(tmp, "h.json")
                p = subprocess.run([cli, "design", "homogeneous", "--order", str(n), "--rho",
                                    str(rho), "--out", out], capture_output=True, text=True)
                label = f"homogeneous n={n} rho={rho}"
                if p.returncode == 3:
                    ok = not os.path.exists(out) and "cannot be written" in p.stderr
                    failures += not ok
                    print(f"{label}: refused ({'ok' if ok else 'BAD'})")
                    continue
                if p.returncode != 0:
                    print(f"{label}: exit {p.returncode}: {p.stderr.strip()}")
                    failures += 1
                    continue
                with open(out) as f:
                    d = json.load(f)
                os.remove(out)
                P = [[Fraction(v) for v in row] for row in d["P"]]
                PG = [[P[i][j] * (2 * n - i - j) for j in range(n)] for i in range(n)]
                ok = all(len(pivots(M)) == n and pivots(M)[-1] > 0 for M in (P, PG))
                failures += not ok
                print(f"{label}: {'exact check passed' if ok else 'EXACT CHECK FAILED'}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
