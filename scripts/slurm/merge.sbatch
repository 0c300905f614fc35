#!/usr/bin/env bash
# Joins the shards of submit.sh's array into OUTDIR/all.csv (runs after it: afterok).
#SBATCH --job-name=epiflex-merge
#SBATCH --ntasks=1
set -euo pipefail
shards=()
for i in $(seq 1 "$SHARDS"); do shards+=("$OUTDIR/shard-$i.csv"); done
"$EPIFLEX" merge "${shards[@]}" -o "$OUTDIR/all.csv"
