#!/bin/bash
# One campaign as a Slurm array job: array task I runs shard I/N of the campaign into
# $OUT/shard-I. When the array is done, merge the shards:
#
#     CAMPAIGN=campaigns/cylinder.toml OUT=sweeps/cylinder sbatch campaigns/slurm/sweep.sbatch
#     sdh2 sweep merge sweeps/cylinder/shard-* --out sweeps/cylinder/all
#
# N is the array's size (--array=0-15 gives 16 shards; override it with sbatch --array);
# set SHARDS only to run a part of a larger split. Environment (sbatch passes the
# submitter's through):
#   CAMPAIGN  campaign file (required)
#   OUT       output folder of the shards (required)
#   SDH2      the sdh2 binary (default: sdh2 on PATH)
#   RUNS      plan this many runs instead of the file's count (optional)
#   SHARDS    shard count N (default: the array's task count)
# `--resume` makes a requeued task continue where it stopped; a task whose shard is bad
# (I >= N, or SHARDS not a number) fails with sdh2's message and exit status 2.
#SBATCH --job-name=sdh2-sweep
#SBATCH --array=0-15
#SBATCH --cpus-per-task=4
#SBATCH --time=01:00:00
#SBATCH --output=sdh2-sweep-%A_%a.out
set -euo pipefail
: "${CAMPAIGN:?set CAMPAIGN to the campaign file}"
: "${OUT:?set OUT to the output folder of the shards}"
: "${SLURM_ARRAY_TASK_ID:?submit this as an array job (sbatch --array=0-N-1)}"
shards=${SHARDS:-${SLURM_ARRAY_TASK_COUNT:-}}
: "${shards:?cannot tell the shard count: set SHARDS}"
runs=()
if [ -n "${RUNS:-}" ]; then
    runs=(--runs "$RUNS")
fi
exec "${SDH2:-sdh2}" sweep "$CAMPAIGN" \
    --out "$OUT/shard-$SLURM_ARRAY_TASK_ID" \
    --shard "$SLURM_ARRAY_TASK_ID/$shards" \
    --jobs "${SLURM_CPUS_PER_TASK:-1}" \
    --resume "${runs[@]}"
