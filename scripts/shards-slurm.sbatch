#!/usr/bin/env bash
# One experiment as a Slurm job array across hosts: task I of N runs shard I/N into a
# shared folder; a job that depends on the whole array merges them.
#
#   sbatch --array=0-15 scripts/shards-slurm.sbatch OUT [experiment flags…]
#   sbatch --dependency=afterok:<array job id> --wrap \
#     "smoothpath merge --out OUT OUT/trials-shard-*-of-16.jsonl"
#
# OUT must be on a file system every host sees. The array index is the shard index, so
# the array is 0-(N-1). A task that was pre-empted or failed is re-submitted alone with the
# shard count given (`SHARDS=16 sbatch --array=5 … --resume`): --resume keeps the
# trials it had journaled. Every record carries the experiment's identity, so `merge`
# refuses shards of another experiment, a missing shard or a truncated file.
#SBATCH --job-name=smoothpath-shard
#SBATCH --cpus-per-task=2
#SBATCH --output=%x-%A_%a.log
set -euo pipefail
out=${1:?usage: sbatch --array=0-(N-1) $0 OUT [experiment flags…]}
shift
i=${SLURM_ARRAY_TASK_ID:?run as a job array: sbatch --array=0-(N-1)}
# The whole array's size, unless SHARDS says it (a task re-submitted alone is an array of
# one: its own count would make it shard 0 of 1, the whole experiment).
n=${SHARDS:-${SLURM_ARRAY_TASK_COUNT:?run as a job array}}
if [ "$i" -ge "$n" ]; then
  echo "array index $i is not a shard of $n: the array is 0-(N-1); a task re-submitted alone needs SHARDS=N" >&2
  exit 2
fi
threads=(--threads "${SLURM_CPUS_PER_TASK:-1}")
for a in "$@"; do case $a in --threads | --threads=*) threads=() ;; esac; done
# Not on a terminal, so experiment logs a progress line every 60 s to the job's log.
exec "${SMOOTHPATH:-smoothpath}" experiment "$@" "${threads[@]}" --progress-every 60 --out "$out" --shard "$i/$n"
