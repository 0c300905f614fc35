#!/usr/bin/env bash
# Wrinkles on a half-space stroma (K = 0.01), boxes of m wrinkles of the optimal
# 47 cells: certified Newton-CG relaxation time, CG iterations and lowest
# eigenvalue, the table of docs/benchmarks.md "Wrinkles on a half-space stroma".
# Usage: scripts/halfspace.sh [factor ...] (multiples of eps_c; default 1.2
# 1.002). EPIFLEX_PRECONDITIONER=sparse scripts/halfspace.sh: the same with the
# sparse factor and its Winkler stand-in instead of the stroma's layers.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q
bin=target/release/epiflex
common=(--stroma-model half-space --stroma-modulus 0.01)
ec=$($bin threshold --n-cells 47 "${common[@]}" --json | python3 -c 'import json,sys; print(json.load(sys.stdin)["eps_c"])')
echo "| eps / eps_c | cells (wrinkles) | Newton iterations | CG iterations | certified | lowest eigenvalue | wall |"
echo "|---|---|---|---|---|---|---|"
factors=("$@")
[[ ${#factors[@]} -gt 0 ]] || factors=(1.2 1.002)
for f in "${factors[@]}"; do
  for m in 5 10 20 21 25 50 100 210; do
    # the long boxes only near threshold (210 wrinkles take minutes)
    if [[ $m -ge 50 && $f != 1.002 ]]; then continue; fi
    n=$((47 * m))
    e=$(python3 -c "print($ec * $f)")
    t0=$(date +%s.%N)
    out=$($bin relax --n-cells $n --strain "$e" "${common[@]}" --harmonic $m --perturb 0.25 --json 2>/dev/null || true)
    t1=$(date +%s.%N)
    python3 - "$f" "$n" "$m" "$t0" "$t1" "$out" <<'PY'
import json, sys
f, n, m, t0, t1, out = sys.argv[1:]
wall = float(t1) - float(t0)
try:
    d = json.loads(out)
    # relax exits 0 only with a certified state; a near-symmetry is named
    soft = d.get("soft_mode")
    cert = f"yes, modulo a soft mode ({soft['stiffness']:.1e})" if soft else "yes"
    print(f"| {f} | {n} ({m}) | {d['iterations']} | {d['cg_iterations']} | {cert} | {d['min_eigenvalue']:.2e} | {wall:.2f} s |")
except Exception:
    print(f"| {f} | {n} ({m}) | - | - | no (relax exits 1) | - | {wall:.2f} s |")
PY
  done
done
