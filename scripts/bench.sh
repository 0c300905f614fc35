#!/usr/bin/env bash
# Runs the criterion benchmarks and prints the table of BENCHMARKS.md (means and ratios).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo bench --bench energy --bench relax
cargo run --release --example bench_report
