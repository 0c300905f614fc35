#!/usr/bin/env bash
# Runs the criterion benchmarks and prints the tables of BENCHMARKS.md (means and
# ratios), the issue's iteration grid and the process timings.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release
cargo bench --features compare-faer --bench energy --bench relax --bench linalg --bench sweep
cargo run --release --example bench_report
