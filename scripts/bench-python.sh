#!/usr/bin/env bash
# The overhead of a Python call over the same call in Rust, side by side in one
# run: criterion's mean of the threshold at N = 40 (the Bloch root alone, and
# the whole `threshold` task with its JSON text, what the Python call runs in
# Rust), then timeit in Python of the extension's function (the JSON text) and
# of epiflex.threshold (JSON parsed into a ThresholdResult), and the CLI as a
# process. Needs the venv and the package `cargo test --release` lays out
# (scripts/test-python.sh: target/python-venv, or EPIFLEX_VENV, with
# target/python-pkg on its path): the extension of that build.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=$(realpath -m "${EPIFLEX_VENV:-target/python-venv}")
[[ -x "$venv/bin/python" ]] || { echo "no venv at $venv: run cargo test --release first" >&2; exit 1; }
[[ -f target/python-pkg/epiflex/_epiflex.abi3.so ]] ||
  { echo "no package in target/python-pkg: run cargo test --release first" >&2; exit 1; }
cargo build --release --bin epiflex
cargo bench -p epiflex-bench --bench relax -- 'stability/threshold_(bloch|task_json)_n40|relax_n20_0.5pct_above/newton'
cd target && "$venv/bin/python" - <<'PY'
import json, statistics, subprocess, timeit
import epiflex
from epiflex import _epiflex

def criterion(name, group="stability"):
    with open(f"criterion/{group}/{name}/new/estimates.json") as f:
        return json.load(f)["mean"]["point_estimate"] * 1e-9

p = epiflex.Params(n_cells=40)
def mean(stmt, number):
    runs = timeit.repeat(stmt, number=number, repeat=9)
    return statistics.median(runs) / number

assert epiflex.threshold(p).to_dict() == json.loads(_epiflex.threshold_json(p))
rows = [
    ("Rust: Bloch root (criterion)", criterion("threshold_bloch_n40")),
    ("Rust: threshold task + JSON text (criterion)", criterion("threshold_task_json_n40")),
    ("Python: _epiflex.threshold_json(p)", mean(lambda: _epiflex.threshold_json(p), 2000)),
    ("Python: epiflex.threshold(p)", mean(lambda: epiflex.threshold(p), 2000)),
    ("CLI process: epiflex threshold --n-cells 40 --json",
     mean(lambda: subprocess.run(["release/epiflex", "threshold", "--n-cells", "40", "--json"],
                                 check=True, capture_output=True), 20)),
    ("Python: epiflex.threshold(p, threshold_only=True)",
     mean(lambda: epiflex.threshold(p, threshold_only=True), 2000)),
]
base = rows[1][1]
print("| call, N = 40 | mean | over the Rust task |")
print("|---|---|---|")
for name, t in rows:
    print(f"| {name} | {t * 1e6:.2f} µs | {t / base:.3f} x |")

# a relaxation (the criterion reference problem: N = 20 at 1.005 eps_c from the
# fundamental mode at 0.05), which runs on a worker thread under Ctrl-C's watch
q = epiflex.Params()
e = 1.005 * epiflex.threshold(q, n_cells=20).eps_c
raw = lambda: _epiflex.relax(q, e, 20, None, 0.05, 1, 0.0, 0, "newton", 1e-10, 1e-6, None)
rows = [
    ("Rust: relax (criterion)", criterion("newton_tol1e-10", "relax_n20_0.5pct_above")),
    ("Python: _epiflex.relax (JSON text and the State)", mean(raw, 300)),
    ("Python: epiflex.relax (a RelaxResult)",
     mean(lambda: epiflex.relax(q, strain=e, n_cells=20, perturb=0.05, tol=1e-10), 300)),
]
print()
print("| relax, N = 20 at 1.005 eps_c | mean | over Rust |")
print("|---|---|---|")
for name, t in rows:
    print(f"| {name} | {t * 1e6:.2f} µs | {t / rows[0][1]:.3f} x |")
PY
