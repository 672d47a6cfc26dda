#!/bin/bash
# Spread one experiment's sweep over a Slurm job array: task I of N runs every N-th run.
#   sbatch --array=0-7 scripts/slurm/sweep.sbatch experiments/configs/speed_vs_error.toml
# then, when all tasks are done:
#   scripts/merge_results results/speed_vs_error/runs.csv results/speed_vs_error/shard_*/runs.csv
#SBATCH --job-name=octgi-sweep
#SBATCH --cpus-per-task=8
#SBATCH --mem=24G
#SBATCH --time=04:00:00
#SBATCH --output=octgi-sweep-%A_%a.log
set -euo pipefail
config=${1:?usage: sbatch --array=0-(N-1) sweep.sbatch CONFIG.toml}
root=${SLURM_SUBMIT_DIR:-$(pwd)}
cd "$root"
n=${SLURM_ARRAY_TASK_COUNT:?run as a job array}
i=${SLURM_ARRAY_TASK_ID:?run as a job array}
name=$(sed -n 's/^experiment *= *"\(.*\)".*/\1/p' "$config")
[[ -x build/run_experiment ]] || scripts/build
exec build/run_experiment "$config" --threads "${SLURM_CPUS_PER_TASK:-0}" --shard "$i/$n" \
  --out "results/$name/shard_$i"
