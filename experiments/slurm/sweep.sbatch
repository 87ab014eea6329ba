#!/bin/bash
# One SLURM job array = one experiment: array task I of N runs slice I/N of the plan (round
# robin over the plan order), all tasks writing run files into the same output folder.
#
# Task ids must be 0-based: submit with --array=0-(N-1). spikenav reads the slice from
# SLURM_ARRAY_TASK_ID / SLURM_ARRAY_TASK_COUNT (no --shard needed) and its pool size from
# SLURM_CPUS_PER_TASK. A shard writes no summary; when every task has finished:
#
#   N=8
#   sbatch --array=0-$((N-1)) --cpus-per-task=2 \
#       --export=ALL,EXPERIMENT=experiments/tau_sweep.toml,OUT=results/tau_sweep \
#       experiments/slurm/sweep.sbatch
#   # … wait (squeue), or submit with --wait …
#   spikenav merge results/tau_sweep      # writes results/tau_sweep/summary.h5; lists missing runs, non-zero exit if any
#
# A tuned experiment ([tune]) runs its selection stage in the first array; submit the same
# array again once it has finished (the report stage), then `spikenav merge OUT/report`.
#
# A failed or killed task loses only its unfinished run; resubmit the same array (or just the
# failed task ids) and it continues (--resume skips the finished runs).
#
# Variables: EXPERIMENT, OUT (required); SPIKENAV (binary, default `spikenav` on PATH);
# SPIKENAV_ARGS (extra arguments, e.g. "--seeds 2 --trials 5 --model rate").
#SBATCH --job-name=spikenav-sweep
#SBATCH --cpus-per-task=1
#SBATCH --output=slurm-%A_%a.out

set -euo pipefail
: "${EXPERIMENT:?set EXPERIMENT=path/to/experiment.toml (sbatch --export=ALL,EXPERIMENT=...)}"
: "${OUT:?set OUT=output folder (sbatch --export=ALL,OUT=...)}"
: "${SLURM_ARRAY_TASK_ID:?submit as a job array: sbatch --array=0-(N-1)}"
SPIKENAV=${SPIKENAV:-spikenav}
# shellcheck disable=SC2086  # SPIKENAV_ARGS is a list of words
exec "$SPIKENAV" experiment "$EXPERIMENT" --out "$OUT" --resume ${SPIKENAV_ARGS:-}
