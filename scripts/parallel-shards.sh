#!/usr/bin/env bash
# The sharded path without a scheduler: N shards of a sweep run side by side by
# GNU parallel (xargs -P where it is not installed), merged, and compared with
# an unsharded run. Usage: scripts/parallel-shards.sh [CONFIG.toml] [N]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
config=$(realpath "${1:-$root/figures/2c.toml}")
n=${2:-3}
cd "$root"
cargo build --release -q
bin=$root/target/release/epiflex
work=$(mktemp -d /tmp/epiflex-parallel.XXXXXX)
if command -v parallel >/dev/null; then
  # the README's one-liner
  parallel "$bin" sweep "$config" --shard {}/"$n" --threads 1 --out "$work/shard-{}.csv" ::: $(seq 1 "$n") >/dev/null
else
  seq 1 "$n" | xargs -P "$n" -I{} "$bin" sweep "$config" --shard {}/"$n" --threads 1 --out "$work/shard-{}.csv" >/dev/null
fi
"$bin" merge "$work"/shard-*.csv -o "$work/all.csv" >/dev/null
"$bin" sweep "$config" --out "$work/whole.csv" >/dev/null 2>&1
cmp "$work/all.csv" "$work/whole.csv"
echo "parallel shards: the merged $n shards equal the unsharded run ($(($(wc -l < "$work/whole.csv") - 1)) points)"
