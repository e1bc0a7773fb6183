#!/bin/bash
# A sweep as a Slurm job array: task I of N runs the I-th slice of the grid (`--shard I/N`,
# grid point i when i % N == I - 1) into its own directory; a final job, started when every
# task has succeeded, merges the slices into what one machine would have written.
#
#   bash scripts/sweep-array.slurm     # queues the array, and the merge after it succeeds
#   sbatch scripts/sweep-array.slurm   # queues only the array; merge by hand afterwards:
#                                      #   target/release/sweep merge sweep-out/shard-*-of-8 --out sweep-out
#
# Run from the repository root, after `cargo build --release --bin sweep` (or set SWEEP).
# Any other batch scheduler's array works the same way: give each task its 1-based index I.
#SBATCH --job-name=ur5cell-sweep
#SBATCH --array=0-7
#SBATCH --cpus-per-task=4
#SBATCH --time=01:00:00
#SBATCH --output=sweep-logs/%A_%a.out

set -euo pipefail
SHARDS=8                                   # must match --array=0-(SHARDS-1)
OUT=${OUT:-sweep-out}
SWEEP=${SWEEP:-target/release/sweep}
ARGS=(
  --scene scenes/default.toml
  --mission segregation
  --param gripper.force_n=0.2,0.4,0.6,0.8,1.0,1.6,3.2,10,20
  --param gripper.pad_friction=0.3,0.5,0.8,1.2
  --seeds 20
  --perturb-position-m 0.01 --perturb-yaw-rad 0.087
)

if [[ -z "${SLURM_ARRAY_TASK_ID:-}" ]]; then
  # Submitted by hand: queue the array, then the merge after all of its tasks succeed.
  mkdir -p sweep-logs
  array=$(sbatch --parsable "$0")
  sbatch --dependency="afterok:${array}" --job-name=ur5cell-sweep-merge \
    --output=sweep-logs/merge.out --wrap="$SWEEP merge $OUT/shard-*-of-$SHARDS --out $OUT"
  exit 0
fi

I=$((SLURM_ARRAY_TASK_ID + 1))
"$SWEEP" "${ARGS[@]}" --shard "$I/$SHARDS" --jobs "${SLURM_CPUS_PER_TASK:-1}" \
  --out "$OUT/shard-$I-of-$SHARDS" --quiet
