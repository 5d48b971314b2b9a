#!/usr/bin/env bash
# Completeness of the safety pipeline per robot and heading mode against the independent
# SE(2) oracle of examples/feasibility.rs (issue 26): the off-centre polygon, the 0.22 m
# circle and the non-convex L under the planned and the tangent heading, and the default
# rectangle under the tangent heading (its planned heading's 1000-trial table is
# results/feasibility.md), 200 trials per built-in world. The planned heading's oracle
# (a holonomic lattice, about 1 s a query) judges the first 40; the tangent heading's
# (drive along the heading, about 0.2 s a query) all 200. Writes
# results/feasibility_robots.md, the misses listed at its end.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --example feasibility
ex=target/release/examples/feasibility
out=results/feasibility_robots.md
misses=$(mktemp)
{
  echo "# Completeness per robot and heading mode (\`bash results/feasibility_robots.sh\`)"
  echo
  echo "\`examples/feasibility.rs\` on trials 1–200 of \`experiment --safety 0.05\` with that footprint; D_s + tolerance = 0.07 m; regulated pure pursuit. Every oracle pose is checked by the robot's exact footprint clearance and every oracle move proven by Lipschitz bisection with the footprint's circumscribed radius. Under the planned heading the oracle is A* over a holonomic SE(2) lattice (5 cm cells, 32 headings, translate to the 8 neighbouring cells at the heading held or turn in place), run on the first 40 trials. Under the tangent heading, whose tracker drives along its heading and cannot translate sideways, it is A* over a forward lattice (5 cm cells; the 16 headings of the moves to the 8 neighbouring and the 8 knight's-move cells; drive one move along the heading or turn in place to a neighbouring heading; the goal joined from its cell or a neighbouring one by a turn to face it and a straight move), run on all 200. The rectangle's planned-heading table (1000 trials, the oracle on 200) is \`results/feasibility.md\`. The fixed heading's table, for these robots and the rectangle, is \`results/feasibility_fixed.md\`."
} > "$out"
for robot in "off-centre polygon|--footprint [[0.4,0.2],[0.4,-0.2],[-0.2,-0.2],[-0.2,0.2]]" \
  "circle r = 0.22 m|--robot-radius 0.22" \
  "non-convex L|--footprint [[0.3,-0.2],[0.3,0.0],[0.1,0.0],[0.1,0.2],[-0.3,0.2],[-0.3,-0.2]]" \
  "rectangle 0.5 × 0.3 m (the default)|"; do
  name=${robot%%|*}
  flags=${robot#*|}
  for heading in planned tangent; do
    # The rectangle's planned heading is results/feasibility.md (1000 trials).
    [ -z "$flags" ] && [ "$heading" = planned ] && continue
    oracle=40
    [ "$heading" = tangent ] && oracle=200
    printf '\n## %s, heading %s\n\n' "$name" "$heading" >> "$out"
    # shellcheck disable=SC2086 # the shape's flags split on purpose
    $ex 200 $oracle paper_office clutter maze large_office $flags --heading "$heading" >> "$out" \
      2> "$misses.run"
    sed "s/^/- $name, heading $heading: /" "$misses.run" >> "$misses"
  done
done
{
  printf '\n## The queries the oracle solved and the pipeline did not\n\n'
  if [ -s "$misses" ]; then cat "$misses"; else echo "None: the commands printed no miss."; fi
} >> "$out"
rm -f "$misses" "$misses.run"
