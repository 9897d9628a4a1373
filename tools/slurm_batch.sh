#!/usr/bin/env bash
# Slurm job array for an ihsim batch across nodes: each array task runs one shard of the plan,
# all into the same output folder (on a shared file system); then merge the tables once.
#
#   sbatch --array=1-16 tools/slurm_batch.sh            # 16 shards
#   build/ihsim batch <same plan> -o out/sweep --merge  # afterwards: summary.csv, summary.md
#
# Edit PLAN for your sweep; every shard must use the same plan so the run folders line up.
#SBATCH --job-name=ihsim-batch
#SBATCH --cpus-per-task=2
#SBATCH --time=01:00:00
#SBATCH --output=ihsim-batch-%A_%a.log
set -eu
cd "${SLURM_SUBMIT_DIR:-.}"
OUT=${IHSIM_OUT:-out/sweep}
PLAN=(--scenarios 'scenarios/*.ini' --suspensions 'models/suspensions/*.ini')
K=${SLURM_ARRAY_TASK_ID:?run as a Slurm array job}
N=${SLURM_ARRAY_TASK_COUNT:?run as a Slurm array job}
# a shard's failed runs are recorded in their folders; the merge reports them
build/ihsim batch "${PLAN[@]}" -j "${SLURM_CPUS_PER_TASK:-2}" -o "$OUT" --shard "$K/$N" || true
