#!/usr/bin/env bash
# Submits a sweep to SLURM as a job array of SHARDS tasks and a dependent merge.
# Usage: scripts/slurm/submit.sh CONFIG.toml SHARDS OUTDIR [sbatch options...]
# Prints the two job ids (array, merge). The merged file is OUTDIR/all.csv.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
config=$(realpath "$1"); shards=$2; outdir=$(realpath -m "$3"); shift 3
epiflex=${EPIFLEX:-$(command -v epiflex || echo "$here/../../target/release/epiflex")}
[[ -x $epiflex ]] || { echo "no epiflex binary at $epiflex (cargo build --release, or set EPIFLEX)" >&2; exit 2; }
mkdir -p "$outdir"
export CONFIG=$config SHARDS=$shards OUTDIR=$outdir EPIFLEX=$(realpath "$epiflex")
array=$(sbatch --parsable --export=ALL --array="1-$shards" --output="$outdir/slurm-%A_%a.out" "$@" "$here/sweep-array.sbatch")
array=${array%%;*}
merge=$(sbatch --parsable --export=ALL --dependency="afterok:$array" --output="$outdir/slurm-merge-%j.out" "$@" "$here/merge.sbatch")
echo "$array ${merge%%;*}"
