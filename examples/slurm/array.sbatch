#!/bin/bash
# SLURM array job: one `swarmsearch batch` shard per array task.
#
# Submit (from the directory the results should go under), then merge once
# every task has succeeded:
#
#   JOBID=$(sbatch --parsable examples/slurm/array.sbatch)
#   sbatch --dependency=afterok:$JOBID examples/slurm/merge.sbatch
#
# or, after the array has finished, merge by hand:
#
#   swarmsearch merge --out "$OUT/merged" "$OUT"/shard-*
#
# Settings come from the environment (sbatch exports the submitting shell's
# environment by default, so `RUNS=100 OUT=results/big sbatch ...` works; the
# merge job must see the same OUT):
#
#   SCENARIO     scenario file or embedded name (paper, small, swarm8)  [paper]
#   RUNS         number of worlds in the whole batch, NOT per shard      [30]
#   OUT          parent directory of the shard-<task id> directories     [results/slurm-batch]
#   SEED         base seed; empty = the scenario's own                   []
#   BATCH_ARGS   extra batch options, word-split, e.g.
#                "--methods mtpm,tpm --set map.width=300 --set uavs.resource=800"  []
#   SWARMSEARCH  the binary                                              [swarmsearch on PATH]
#   FORCE        non-empty: pass --force (replace an existing shard dir) []
#   SHARDS       total shard count; set it only to re-run some tasks of an
#                1-based array, e.g. `SHARDS=8 sbatch --array=3,7 array.sbatch`:
#                the shard is then --shard $SLURM_ARRAY_TASK_ID/$SHARDS instead
#                of being derived from this (smaller) array's size            []
#
# How the shards fit together: world i's seed derives from (seed, i) alone, and
# task I of N runs exactly the worlds i with i mod N == I-1. swarmsearch reads
# I and N itself from SLURM_ARRAY_TASK_ID / SLURM_ARRAY_TASK_COUNT (minus
# SLURM_ARRAY_TASK_MIN), so --array=1-N and --array=0-(N-1) both work. The
# array must be a contiguous range with step 1 (no "1-8:2", no "1,3,5");
# a throttle such as --array=1-8%2 is fine (to re-run a few tasks, see SHARDS).
# The merged runs.csv/summary.json are byte-identical to one unsharded run,
# whatever N or --cpus-per-task is.
#
# The #SBATCH lines below are defaults; options given to sbatch on the command
# line win, e.g. `sbatch --array=1-3 --cpus-per-task=1 array.sbatch`.

#SBATCH --job-name=swarmsearch
#SBATCH --array=1-8
#SBATCH --cpus-per-task=4
#SBATCH --time=02:00:00
# %A = array job id, %a = task id; relative to the submit directory.
#SBATCH --output=slurm-%A_%a.out

set -euo pipefail

SCENARIO="${SCENARIO:-paper}"
RUNS="${RUNS:-30}"
OUT="${OUT:-results/slurm-batch}"
SEED="${SEED:-}"
BATCH_ARGS="${BATCH_ARGS:-}"
SWARMSEARCH="${SWARMSEARCH:-swarmsearch}"
SHARDS="${SHARDS:-}"

# Outside an array job there is no shard to run: refuse rather than silently
# running the whole batch into shard-.
: "${SLURM_ARRAY_TASK_ID:?not an array task: submit with sbatch (--array)}"

mkdir -p "$OUT"

echo "task ${SLURM_ARRAY_TASK_ID} of ${SLURM_ARRAY_TASK_COUNT:-?} (min ${SLURM_ARRAY_TASK_MIN:-?})" \
     "on $(hostname), ${SLURM_CPUS_PER_TASK:-1} cpu(s): $SCENARIO, $RUNS worlds -> $OUT/shard-$SLURM_ARRAY_TASK_ID"

# No --shard (unless SHARDS is set): swarmsearch takes it from the
# SLURM_ARRAY_* variables.
# --jobs: use exactly the CPUs SLURM gave this task (the default would be every
# core of the node). Thread count never changes the results.
# BATCH_ARGS is deliberately unquoted so that it splits into options.
# shellcheck disable=SC2086
exec "$SWARMSEARCH" batch "$SCENARIO" \
    --runs "$RUNS" \
    --jobs "${SLURM_CPUS_PER_TASK:-1}" \
    ${SEED:+--seed "$SEED"} \
    ${FORCE:+--force} \
    ${SHARDS:+--shard "$SLURM_ARRAY_TASK_ID/$SHARDS"} \
    $BATCH_ARGS \
    --out "$OUT/shard-$SLURM_ARRAY_TASK_ID" \
    --no-report
