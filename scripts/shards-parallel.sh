#!/usr/bin/env bash
# One experiment as N shards run side by side by GNU parallel on this host, then merged:
# the merged tables are byte-identical to one `smoothpath experiment` of the same flags
# (tests/shards_parallel.rs checks). Each shard is a separate process, so a shard that
# fails is re-run alone (add --resume to continue it) and the merge refuses a missing one.
#
#   scripts/shards-parallel.sh N OUT [experiment flags…]
#   e.g. scripts/shards-parallel.sh 4 results/sweep --world map.yaml --trials 10000 --safety 0.05
#
# SMOOTHPATH (default: smoothpath on PATH, else target/release/smoothpath) picks the binary;
# JOBS (default: N) how many shards run at once; threads per shard default to 1.
set -euo pipefail
if [ $# -lt 2 ]; then
  echo "usage: $0 N OUT [experiment flags…]" >&2
  exit 2
fi
n=$1 out=$2
shift 2
case $n in
  '' | *[!0-9]* | 0) echo "$0: N must be a whole number ≥ 1, got '$n'" >&2; exit 2 ;;
esac
bin=${SMOOTHPATH:-$(command -v smoothpath || echo target/release/smoothpath)}
command -v parallel >/dev/null || { echo "$0: GNU parallel is not installed (apt install parallel)" >&2; exit 1; }
threads=(--threads 1)
for a in "$@"; do case $a in --threads | --threads=*) threads=() ;; esac; done
mkdir -p "$out"
# --halt now,fail=1: one failed shard stops the rest; its error is on stderr.
parallel --halt now,fail=1 --jobs "${JOBS:-$n}" \
  "$bin" experiment "${threads[@]}" "$@" --out "$out" --shard '{}'/"$n" ::: $(seq 0 $((n - 1)))
files=()
for i in $(seq 0 $((n - 1))); do files+=("$out/trials-shard-$i-of-$n.jsonl"); done
"$bin" merge --out "$out" "${files[@]}"
