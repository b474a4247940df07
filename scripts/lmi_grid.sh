#!/usr/bin/env bash
# Runs `dhosmc design lmi` over a grid of (n, rho1, rho2, Delta) and prints one row per point:
# the outcome (verified / refused + the reason / bad input), the wall and CPU time, and the
# certified margins of the design file (lmi_design.hpp: in the coordinates x = Tz of its "T").
# With --exact, every written design is also checked in exact rational arithmetic
# (tests/design/lmi_exact_check.py, independent of dhosmc's certificate).
# Usage: scripts/lmi_grid.sh [--exact] [build dir (default build)]
set -euo pipefail
cd "$(dirname "$0")/.."
exact=0
if [[ ${1:-} == --exact ]]; then exact=1; shift; fi
cli=${1:-build}/dhosmc
python=${PYTHON:-/usr/bin/python3}
export OPENBLAS_NUM_THREADS=1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
printf '%-3s %-5s %-5s %-5s %-9s %6s %6s %9s %9s %9s %9s %s\n' n rho1 rho2 Delta outcome wall_s cpu_s \
  X Upsilon Schur PG+GP note
verified=0 refused=0 bad=0 slow=0
for n in 2 3 4 5 6 7 8 9 10 11 12; do
  for rho1 in 0.5 1 2; do
    for rho2 in 0.1 0.5 1; do
      for Delta in 0.5 1 2; do
        out=$tmp/d.json
        rm -f "$out"
        set +e
        /usr/bin/time -f '%e %U %S' -o "$tmp/time" "$cli" design lmi --order $n --rho1 $rho1 \
          --rho2 $rho2 --delta $Delta --out "$out" 2>"$tmp/err"
        rc=$?
        set -e
        read -r wall user sys < <(tail -n 1 "$tmp/time")
        cpu=$(awk -v u="$user" -v s="$sys" 'BEGIN { printf "%.2f", u + s }')
        if awk -v w="$wall" 'BEGIN { exit !(w > 1.0) }'; then slow=$((slow + 1)); fi
        case $rc in
          0)
            verified=$((verified + 1))
            row=$("$python" - "$out" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))["margins"]
print(" ".join(f"{m[k]:9.3g}" for k in ("X", "Upsilon", "Schur", "PG+GP")))
PY
)
            note=""
            if ((exact)); then
              if "$python" tests/design/lmi_exact_check.py --file "$out" >/dev/null; then
                note="exact check passed"
              else
                note="EXACT CHECK FAILED"
              fi
            fi
            printf '%-3s %-5s %-5s %-5s %-9s %6s %6s %s %s\n' $n $rho1 $rho2 $Delta verified \
              "$wall" "$cpu" "$row" "$note"
            ;;
          2)
            bad=$((bad + 1))
            printf '%-3s %-5s %-5s %-5s %-9s %6s %6s %39s %s\n' $n $rho1 $rho2 $Delta "bad input" \
              "$wall" "$cpu" "" "$(sed 's/^dhosmc: //' "$tmp/err" | cut -c1-60)"
            ;;
          *)
            refused=$((refused + 1))
            [[ -e $out ]] && echo "ERROR: a file was written although exit $rc" >&2
            printf '%-3s %-5s %-5s %-5s %-9s %6s %6s %39s %s\n' $n $rho1 $rho2 $Delta "exit $rc" \
              "$wall" "$cpu" "" "$(sed 's/^dhosmc: //' "$tmp/err" | cut -c1-160)"
            ;;
        esac
      done
    done
  done
done
echo "verified $verified, refused $refused (numerical), bad input $bad (rho1 <= rho2 Delta^2);" \
  "points over 1 s of wall time: $slow"
