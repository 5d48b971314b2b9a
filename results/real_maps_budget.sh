#!/usr/bin/env bash
# Issue 10's evidence on real maps (release build; ≈ 2 h on 2 cores, most of it the oracle):
#  - results/ros_plan/: default `plan` budgets on 60 random feasible pairs per shared ROS
#    map (one free component of the inflated grid, ≥ 3 m apart): the experiment's success
#    table and the plan-time benchmark (median / p90 / max) per map;
#  - results/movingai/: `scenario` on the six shared MovingAI maps (one problem per bucket;
#    arena five; maze512-1-0 buckets 0–199), default pipeline with physics and
#    --optimise --no-sim (point agent, 0.05 m/cell);
#  - results/optimum/: `bench optimum` (paper / --shortcut / --optimise against the
#    any-angle length) on the built-in worlds (100 pairs) and the ROS maps (30 pairs), and
#    with --safety 0.05 (paper / --optimise; 40 pairs, 20 on the ROS maps);
#  - results/feasibility_ros.md: the safety pipeline and its physics run on 50 pairs
#    per ROS map against examples/feasibility.rs's SE(2) oracle.
# Skips the shared-map parts with a message when ../shared/maps is absent.
# `bash results/real_maps_budget.sh [PART…]` runs only the parts named, of: `optimum`
# (bench optimum without --safety: paths and plan times only), `optimum_safety` (its
# --safety 0.05 tables), `ros_plan`, `feasibility_ros`, `movingai` (the default runs,
# with physics), `movingai_optimise` (--optimise --no-sim; all by default). The
# parts that drive or verify (`optimum_safety`, `feasibility_ros`, `movingai`) are the
# ones a change of the tracker or the verdict touches.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release
sp=target/release/smoothpath
maps=../shared/maps
parts=" $* "
[ $# -eq 0 ] && parts=" optimum optimum_safety ros_plan feasibility_ros movingai movingai_optimise "
part() { [[ "$parts" == *" $1 "* ]]; }
mkdir -p results/ros_plan results/movingai results/optimum
for w in paper_office clutter maze large_office; do
  if part optimum; then
    $sp bench optimum --world "$w" --trials 100 --out "results/optimum/$w.md" > /dev/null
  fi
  if part optimum_safety; then
    $sp bench optimum --world "$w" --trials 40 --safety 0.05 --variants paper,optimise \
      --out "results/optimum/${w}_safety.md" > /dev/null
  fi
done
if [ ! -d "$maps" ]; then
  echo "SKIP: $maps absent; ROS and MovingAI parts not regenerated" >&2
  exit 0
fi
for y in "$maps"/ros/*.yaml; do
  m=$(basename "$y" .yaml)
  if part ros_plan; then
    $sp experiment --world "$y" --trials 60 --no-sim --out "results/ros_plan/$m" > /dev/null
    rm -f "results/ros_plan/$m/trials.jsonl" "results/ros_plan/$m/experiment.json" "results/ros_plan/$m/figure3.png"
    $sp bench plan --world "$y" --pairs "results/ros_plan/$m/pairs.json" --repeat 1 \
      --json "results/ros_plan/$m/bench_plan.json" > "results/ros_plan/$m/bench_plan.txt"
  fi
  if part optimum; then
    $sp bench optimum --world "$y" --trials 30 --out "results/optimum/$m.md" > /dev/null
  fi
  if part optimum_safety; then
    $sp bench optimum --world "$y" --trials 20 --safety 0.05 --variants paper,optimise \
      --out "results/optimum/${m}_safety.md" > /dev/null
  fi
done
# `simulate --safety 0.05` on 50 pairs per map against the independent SE(2) oracle
# (6 minutes on one core on 2026-12-24; its A* on 50 m maps once took about an hour).
if part feasibility_ros; then
  cargo build --release --example feasibility
  {
    first=1
    for y in "$maps"/ros/*.yaml; do
      if [ $first = 1 ]; then
        target/release/examples/feasibility 50 50 "$y"
        first=0
      else
        target/release/examples/feasibility 50 50 "$y" | tail -n 1
      fi
    done
  } > results/feasibility_ros.md
fi
# `scenario` exits 1 when problems fail or the point agent touches (it does in almost
# every problem): a run counts when it wrote its scenario.md, any other failure stops.
scen() {
  local out=${*: -1}
  rm -f "$out/scenario.md"
  $sp scenario "$@" > /dev/null || test -s "$out/scenario.md"
}
for s in "$maps"/movingai/*.scen; do
  part movingai || part movingai_optimise || break
  m=$(basename "$s" .map.scen)
  case "$m" in
    arena) sel=(--per-bucket 5) ;;
    maze512-1-0) sel=(--buckets 0..199 --per-bucket 1) ;;
    *) sel=(--per-bucket 1) ;;
  esac
  # 10⁵ iterations: RRT-Connect rarely threads the one-cell doors of 8room and the
  # one-cell corridors of maze512 at all; at 10⁶ each failing problem costs ~12 s.
  if part movingai; then
    scen --scen "$s" "${sel[@]}" --max-iterations 100000 --out "results/movingai/$m"
  fi
  # Path quality only: the physics of these maps is in the default run.
  if part movingai_optimise; then
    scen --scen "$s" "${sel[@]}" --max-iterations 100000 --optimise --no-sim --out "results/movingai/${m}_optimise"
  fi
done
