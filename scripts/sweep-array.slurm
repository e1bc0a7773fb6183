#!/bin/bash
# A sweep as a Slurm job array: task I of N runs the I-th slice of the grid (`--shard I/N`,
# grid point i when i % N == I - 1) into its own directory; a final job, started when every
# task has succeeded, merges the slices into what one machine would have written.
#
#   bash scripts/sweep-array.slurm [SBATCH_OPTION...]
#       queues the array (--array=0-(SHARDS-1)) and the merge after it succeeds (the merge is
#       cancelled if a task fails); prints both job ids. Options such as --partition=P,
#       --account=A or --cpus-per-task=C go to both sbatch calls and override the lines below.
#   sbatch scripts/sweep-array.slurm   # queues only the array; merge by hand afterwards:
#                                      #   target/release/sweep merge sweep-out/shard-*-of-8 --out sweep-out
#   SHARDS=4 sbatch --array=0-3 scripts/sweep-array.slurm    # the same in 4 shards
#
# Environment (read when submitting; sbatch passes it on to the tasks):
#   SHARDS      number of slices [8]; by hand this sets --array=0-(SHARDS-1), with a plain
#               sbatch give that --array yourself (the #SBATCH line says 0-7)
#   SWEEP_ARGS  the sweep's arguments, split at whitespace (no quoting) [the grid in ARGS below]
#   OUT         output directory: shards in OUT/shard-I-of-N, the merge in OUT [sweep-out]
#   SWEEP       the sweep binary [target/release/sweep]
#
# Run from the repository root (relative paths, sweep-logs/ included, are taken from where it is
# submitted), after `cargo build --release --bin sweep` (or set SWEEP).
# Any other batch scheduler's array works the same way: give each task its 1-based index I.
#SBATCH --job-name=ur5cell-sweep
#SBATCH --array=0-7
#SBATCH --cpus-per-task=4
#SBATCH --time=01:00:00
#SBATCH --output=sweep-logs/%A_%a.out

set -euo pipefail
me=sweep-array.slurm
SHARDS=${SHARDS:-8}
OUT=${OUT:-sweep-out}
SWEEP=${SWEEP:-target/release/sweep}
if [[ -n "${SWEEP_ARGS:-}" ]]; then
  read -r -a ARGS <<<"$SWEEP_ARGS"
else
  ARGS=(
    --scene scenes/default.toml
    --mission segregation
    --param gripper.force_n=0.2,0.4,0.6,0.8,1.0,1.6,3.2,10,20
    --param gripper.pad_friction=0.3,0.5,0.8,1.2
    --seeds 20
    --perturb-position-m 0.01 --perturb-yaw-rad 0.087
  )
fi
if [[ ! "$SHARDS" =~ ^[1-9][0-9]{0,5}$ ]]; then
  echo "$me: SHARDS must be a positive whole number, not '$SHARDS'" >&2
  exit 2
fi

if [[ -z "${SLURM_ARRAY_TASK_ID:-}" ]]; then
  # Submitted by hand: queue the array, then the merge after all of its tasks succeed.
  mkdir -p sweep-logs
  array=$(sbatch --parsable --array="0-$((SHARDS - 1))" "$@" "$0")
  array=${array%%;*} # --parsable prints ID or ID;CLUSTER
  merge=$(printf '%q merge %q/shard-*-of-%d --out %q' "$SWEEP" "$OUT" "$SHARDS" "$OUT")
  merge_job=$(sbatch --parsable --dependency="afterok:${array}" --kill-on-invalid-dep=yes \
    --job-name=ur5cell-sweep-merge --output=sweep-logs/merge-%j.out "$@" --wrap="$merge")
  merge_job=${merge_job%%;*}
  echo "$me: queued array job $array ($SHARDS tasks, logs sweep-logs/${array}_*.out)" \
    "and merge job $merge_job into $OUT (log sweep-logs/merge-$merge_job.out)"
  exit 0
fi

I=$((SLURM_ARRAY_TASK_ID + 1))
if ((I > SHARDS)); then
  echo "$me: array task $SLURM_ARRAY_TASK_ID is past SHARDS=$SHARDS: submit with --array=0-$((SHARDS - 1))" >&2
  exit 2
fi
"$SWEEP" "${ARGS[@]}" --shard "$I/$SHARDS" --jobs "${SLURM_CPUS_PER_TASK:-1}" \
  --out "$OUT/shard-$I-of-$SHARDS" --quiet
