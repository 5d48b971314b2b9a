#!/usr/bin/env bash
# Every result that depends on the planner, the safety verdict or the tracker, in named
# steps (all of them, in this order, by default; about 2 hours on 2 cores):
#   core         regenerate.sh without the timing-only benchmarks and controllers.sh
#   controllers  controllers.sh (tangent steering, fixed heading)
#   smoothness   examples/command_smoothness.rs → results/command_smoothness.table.md
#                (the table of results/command_smoothness.md, to copy in)
#   robots       robots.sh (off-centre polygon, circle, L)
#   feasibility  examples/feasibility.rs on the four worlds → results/feasibility_tables.md
#                (default and --steering tangent: the tables of results/feasibility.md, to copy
#                in; the misses on stderr)
#   frobots      feasibility_robots.sh
#   fixed        feasibility_fixed.sh
#   optimum      optimum_physics.sh
#   realmaps     real_maps_budget.sh (ros_plan, optimum, feasibility_ros, movingai)
# `bash results/regenerate_all.sh robots fixed` runs only the steps named. Each step
# leaves its files complete, so steps can be run and committed one at a time.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --examples --bins
steps=("$@")
[ ${#steps[@]} -eq 0 ] && steps=(core controllers smoothness robots feasibility frobots fixed optimum realmaps)
for step in "${steps[@]}"; do
  echo "== $step ($(date -u +%H:%M:%S))" >&2
  case "$step" in
    core) SKIP_BENCH=1 SKIP_CONTROLLERS=1 bash results/regenerate.sh ;;
    controllers) bash results/controllers.sh ;;
    smoothness)
      target/release/examples/command_smoothness 1000 > results/command_smoothness.table.md ;;
    robots) bash results/robots.sh ;;
    feasibility)
      target/release/examples/feasibility 1000 200 paper_office clutter maze large_office \
        > results/feasibility_tables.md
      target/release/examples/feasibility 1000 200 paper_office clutter maze large_office \
        --steering tangent >> results/feasibility_tables.md ;;
    frobots) bash results/feasibility_robots.sh ;;
    fixed) bash results/feasibility_fixed.sh ;;
    optimum) bash results/optimum_physics.sh ;;
    realmaps) bash results/real_maps_budget.sh ;;
    *) echo "unknown step $step" >&2; exit 2 ;;
  esac
done
echo "== done ($(date -u +%H:%M:%S))" >&2
