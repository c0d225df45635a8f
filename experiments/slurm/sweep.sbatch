#!/bin/bash
# A tactex sweep as a Slurm array job: every array task runs its shard of one sweep
# (SLURM_ARRAY_TASK_ID of SLURM_ARRAY_TASK_COUNT, read by `tactex sweep run`) into one folder on a
# file system all nodes share; merge afterwards with `tactex sweep merge OUT`. By hand:
#
#   sbatch --array=0-7 --export=ALL,TACTEX=/path/to/tactex,SWEEP=/shared/sweep.yaml,OUT=/shared/out \
#          experiments/slurm/sweep.sbatch
#
# `tactex sweep submit SWEEP --out OUT --tasks N` writes this script into OUT/slurm/ and submits it
# the same way. Trials already done are skipped, so a resubmitted array only runs what is missing.
#SBATCH --job-name=tactex-sweep
#SBATCH --cpus-per-task=1
set -euo pipefail
: "${TACTEX:?set TACTEX to the tactex executable}"
: "${SWEEP:?set SWEEP to the sweep file}"
: "${OUT:?set OUT to the sweep folder}"
exec "$TACTEX" sweep run "$SWEEP" --out "$OUT" --jobs "${SLURM_CPUS_PER_TASK:-1}"
