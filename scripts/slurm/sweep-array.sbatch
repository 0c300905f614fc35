#!/usr/bin/env bash
# One shard of a sweep per array task: shard I/N with I = SLURM_ARRAY_TASK_ID.
# Submitted by submit.sh, which passes CONFIG, SHARDS, OUTDIR and EPIFLEX.
#SBATCH --job-name=epiflex-sweep
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
set -euo pipefail
i=${SLURM_ARRAY_TASK_ID:?run as a job array}
# --resume: a requeued task goes on with its shard instead of starting over
"$EPIFLEX" sweep "$CONFIG" --shard "$i/$SHARDS" --threads "${SLURM_CPUS_PER_TASK:-1}" \
  --out "$OUTDIR/shard-$i.csv" $( [[ -f "$OUTDIR/shard-$i.csv" ]] && echo --resume )
