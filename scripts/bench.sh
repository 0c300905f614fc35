#!/usr/bin/env bash
# Runs the criterion benchmarks (bench/benches/) and prints the tables of
# docs/benchmarks.md (means and ratios), the Newton iteration grid and the
# process timings (bench/bench_report.rs).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release
cargo bench -p epiflex-bench --bench energy --bench relax --bench linalg --bench sweep --bench ring
cargo run --release -p epiflex-bench --bin bench_report
