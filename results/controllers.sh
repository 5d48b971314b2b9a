#!/usr/bin/env bash
# The safety pipeline under the other two controllers (regulated pure pursuit, the default,
# is regenerate.sh's safety/ and real_maps/): tangent steering and fixed heading, 1000
# trials per built-in world and 100 per third-party ROS map, the safety pipeline alone
# (--no-baseline), every accepted run asserted with --require-clearance 0.05
# --max-contacts 0 (the command exits 3 if one breaks them).
# `bash results/controllers.sh [tangent] [fixed]` regenerates only the controllers named
# (both by default).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release
sp=target/release/smoothpath
run() {
  local law=$1 world=$2 trials=$3 out=$4
  local flags=(--steering tangent)
  [ "$law" = fixed ] && flags=(--heading fixed)
  $sp experiment --world "$world" --trials "$trials" --safety 0.05 --no-baseline "${flags[@]}" \
    --require-clearance 0.05 --max-contacts 0 --out "$out" > /dev/null
}
laws=("$@")
[ ${#laws[@]} -eq 0 ] && laws=(tangent fixed)
for law in "${laws[@]}"; do
  for w in paper_office clutter maze large_office; do
    run "$law" "$w" 1000 "results/controllers/$law/$w"
  done
  if [ -d ../shared/maps/ros ]; then
    for y in ../shared/maps/ros/*.yaml; do
      m=$(basename "$y" .yaml)
      run "$law" "$y" 100 "results/controllers/$law/real_maps/$m"
    done
  else
    echo "SKIP: ../shared/maps absent; results/controllers/$law/real_maps not regenerated" >&2
  fi
done
