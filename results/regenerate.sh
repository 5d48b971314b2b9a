#!/usr/bin/env bash
# Regenerates everything in results/ (release build). Takes about 25 minutes on 2 cores
# (results/feasibility.md is made by its own command, see results/README.md).
# SKIP_BENCH=1 leaves out the timing-only files (scaling.md, bench_*.json: the paper
# pipeline's plan times); SKIP_CONTROLLERS=1 leaves out controllers.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release
sp=target/release/smoothpath
# The README's main command: the paper's Tables 2 and 3 (+ physics) on paper_office.
cargo run --release -- experiment
for w in paper_office clutter maze large_office; do
  # The paper's pipeline in physics, 100 trials per world.
  $sp experiment --world "$w" --trials 100 --out "results/physics100/$w" > /dev/null
  # Paper pipeline vs safety pipeline, 1000 trials per world, side by side; every
  # accepted run must keep D_s = 0.05 m with no contact (exit 3 otherwise).
  $sp experiment --world "$w" --trials 1000 --safety 0.05 --require-clearance 0.05 \
    --max-contacts 0 --out "results/safety/$w" > /dev/null
  # The paper pipeline driven by the previous default (tangent) controller, for comparison.
  $sp experiment --world "$w" --trials 100 --steering tangent --out "results/physics100_tangent/$w" > /dev/null
done
# Scaling tables and per-stage benchmarks.
if [ "${SKIP_BENCH:-0}" != 1 ]; then
  $sp bench scaling --trials 100 --out results/scaling.md > /dev/null
  $sp experiment --trials 1000 --no-sim --out /tmp/smoothpath-pairs > /dev/null
  $sp bench plan --pairs /tmp/smoothpath-pairs/pairs.json --repeat 3 --json results/bench_plan.json
  $sp bench stages --repeat 20 --json results/bench_stages.json
fi
# Third-party ROS maps (skipped when ../shared/maps is absent).
if [ -d ../shared/maps/ros ]; then
  for y in ../shared/maps/ros/*.yaml; do
    m=$(basename "$y" .yaml)
    $sp experiment --world "$y" --trials 100 --safety 0.05 \
      --require-clearance 0.05 --max-contacts 0 --out "results/real_maps/$m" > /dev/null
  done
else
  echo "SKIP: ../shared/maps absent; results/real_maps not regenerated" >&2
fi
# Tangent steering and fixed heading under the safety pipeline.
if [ "${SKIP_CONTROLLERS:-0}" != 1 ]; then
  bash results/controllers.sh
fi
