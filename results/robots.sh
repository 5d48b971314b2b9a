#!/usr/bin/env bash
# The safety pipeline for robots other than the paper's rectangle (issue 26): an
# off-centre convex polygon (a 0.6 x 0.4 m base turning 0.1 m behind its centroid), a
# circle of radius 0.22 m (nav2_bringup's robot_radius) and a non-convex L (the same base
# with a 0.2 x 0.2 m bay at its front left). 1000 trials per built-in world, D_s = 0.05 m,
# the default regulated pure pursuit, the safety pipeline alone (--no-baseline); every
# accepted run asserted with --require-clearance 0.05 --max-contacts 0 (the command exits
# 3 if one breaks them). The rectangle's are results/safety/. Summary: results/robots/README.md.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release
sp=target/release/smoothpath
declare -A shape=(
  [off_centre]='--footprint [[0.4,0.2],[0.4,-0.2],[-0.2,-0.2],[-0.2,0.2]]'
  [circle_0.22]='--robot-radius 0.22'
  [l_shape]='--footprint [[0.3,-0.2],[0.3,0.0],[0.1,0.0],[0.1,0.2],[-0.3,0.2],[-0.3,-0.2]]'
)
for robot in off_centre circle_0.22 l_shape; do
  for w in paper_office clutter maze large_office; do
    # shellcheck disable=SC2086 # the shape's flags split on purpose
    $sp experiment --world "$w" --trials 1000 --safety 0.05 --no-baseline ${shape[$robot]} \
      --require-clearance 0.05 --max-contacts 0 --out "results/robots/$robot/$w" > /dev/null
  done
done
python3 scripts/robots_table.py results/robots results/safety > results/robots/README.md
