#!/usr/bin/env bash
# One ffpick campaign split into N shards as a Slurm job array: array task K runs
# `ffpick campaign --shard K/N` into its own record; a dependent job merges them.
#
#   sbatch docs/cluster/slurm-array.sh                      # the shards, 0..N-1
#   sbatch --dependency=afterok:<jobid> --wrap \
#     "target/release/ffpick campaign merge records/m6/shard-* --out records/m6/merged"
#
# Run from the checkout (profiles/ and recordings/models/ are read relative to it).
#SBATCH --job-name=ffpick-m6
#SBATCH --array=0-7
#SBATCH --cpus-per-task=1
#SBATCH --mem=512M
#SBATCH --time=01:00:00
#SBATCH --output=records/m6/slurm-%A_%a.log
set -euo pipefail
N=8   # keep equal to the number of array tasks above
K=${SLURM_ARRAY_TASK_ID:?run this under sbatch}
OUT=records/m6/shard-$K
if [ -f "$OUT/manifest.json" ]; then
  # A requeued task carries its shard on from the last finished task.
  exec target/release/ffpick campaign --resume "$OUT"
fi
exec target/release/ffpick campaign --profile profiles/m6-sim.toml \
  --trials 200 --seed 6007 --no-estimation --shard "$K/$N" --out "$OUT"
