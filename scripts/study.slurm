#!/bin/bash
# A study as a SLURM job array: each task runs one shard of the study's runs into the shared
# output folder; the report is a job of its own once every task is done (docs/studies.md).
#
#   jobid=$(sbatch --parsable --array=1-16 scripts/study.slurm)
#   sbatch --dependency=afterok:$jobid --wrap "neurogen report --config $STUDY $OUT"
#
# Any array range works (1-16, 0-15): task k of the range runs shard k of as many shards as the
# range has tasks. A task stopped by its time limit or requeued goes on where it stopped.
#SBATCH --job-name=neurogen-study
#SBATCH --cpus-per-task=2
#SBATCH --time=01:00:00
#SBATCH --requeue
#SBATCH --output=neurogen-%A_%a.log

set -euo pipefail

STUDY=${STUDY:-assets/experiments/grid.toml}   # the study file
OUT=${OUT:-study}                              # on a file system every node sees
NEUROGEN=${NEUROGEN:-neurogen}                 # the binary, e.g. target/release/neurogen
# Flags that change the study (--replications, --seed, --generations, --population, --experiments):
# the same for every task and for the report.
FLAGS=${FLAGS:-}

: "${SLURM_ARRAY_TASK_ID:?run this with sbatch --array}"
shard=$((SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN + 1))
shards=${SLURM_ARRAY_TASK_COUNT:-$((SLURM_ARRAY_TASK_MAX - SLURM_ARRAY_TASK_MIN + 1))}

# shellcheck disable=SC2086 # FLAGS is a list of flags
exec "$NEUROGEN" reproduce --config "$STUDY" --out "$OUT" $FLAGS \
    --shard "$shard/$shards" --threads "${SLURM_CPUS_PER_TASK:-1}"
