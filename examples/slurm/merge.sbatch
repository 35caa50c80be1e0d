#!/bin/bash
# SLURM job that merges the shards written by array.sbatch into one batch.
# Submit it to start only after every array task has succeeded:
#
#   JOBID=$(sbatch --parsable examples/slurm/array.sbatch)
#   sbatch --dependency=afterok:$JOBID examples/slurm/merge.sbatch
#
# (afterok on an array job waits for all its tasks, and never starts if one of
# them failed; the merge job then stays pending with reason
# DependencyNeverSatisfied: `scancel` it, fix, resubmit only the failed tasks
# with `SHARDS=<total> sbatch --array=<ids> array.sbatch` (the finished shard
# directories stay as they are), and submit the merge again.)
#
# Environment (must match the array job's OUT):
#   OUT          the directory holding shard-*                 [results/slurm-batch]
#   MERGED       where the merged batch goes                   [$OUT/merged]
#   SWARMSEARCH  the binary                                    [swarmsearch on PATH]
#   FORCE        non-empty: replace an existing MERGED dir     []
#
# `swarmsearch merge` checks that the shards come from one batch and that none
# is missing, and names what is wrong otherwise. Its runs.csv and summary.json
# are byte-identical to an unsharded `swarmsearch batch`.

#SBATCH --job-name=swarmsearch-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=00:15:00
#SBATCH --output=slurm-%j-merge.out

set -euo pipefail

OUT="${OUT:-results/slurm-batch}"
MERGED="${MERGED:-$OUT/merged}"
SWARMSEARCH="${SWARMSEARCH:-swarmsearch}"

shopt -s nullglob
shards=("$OUT"/shard-*)
if [ "${#shards[@]}" -eq 0 ]; then
    echo "no shard directories under $OUT (expected $OUT/shard-<task id>)" >&2
    exit 1
fi

echo "merging ${#shards[@]} shard(s) from $OUT into $MERGED"
exec "$SWARMSEARCH" merge ${FORCE:+--force} --out "$MERGED" "${shards[@]}"
