#!/usr/bin/env bash
# Completeness of the safety pipeline per robot and heading mode against the independent
# SE(2) oracle of examples/feasibility.rs (issue 26): the off-centre polygon, the 0.22 m
# circle and the non-convex L under the planned and the tangent heading, 200 trials per
# built-in world (the oracle on the first 40). The rectangle's 1000-trial table is
# results/feasibility.md. Writes results/feasibility_robots.md, the misses listed at its end.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --example feasibility
ex=target/release/examples/feasibility
out=results/feasibility_robots.md
misses=$(mktemp)
{
  echo "# Completeness per robot and heading mode (\`bash results/feasibility_robots.sh\`)"
  echo
  echo "\`examples/feasibility.rs\` (its oracle: A* over an SE(2) lattice, 5 cm cells, 32 headings, every pose checked by the robot's exact footprint clearance, every move proven by Lipschitz bisection with the footprint's circumscribed radius) on trials 1–200 of \`experiment --safety 0.05\` with that footprint (the oracle on the first 40); D_s + tolerance = 0.07 m; regulated pure pursuit. The rectangle's table (1000 trials, the oracle on 200) is \`results/feasibility.md\`. The fixed heading's table, for these robots and the rectangle, is \`results/feasibility_fixed.md\`."
} > "$out"
for robot in "off-centre polygon|--footprint [[0.4,0.2],[0.4,-0.2],[-0.2,-0.2],[-0.2,0.2]]" \
  "circle r = 0.22 m|--robot-radius 0.22" \
  "non-convex L|--footprint [[0.3,-0.2],[0.3,0.0],[0.1,0.0],[0.1,0.2],[-0.3,0.2],[-0.3,-0.2]]"; do
  name=${robot%%|*}
  flags=${robot#*|}
  for heading in planned tangent; do
    printf '\n## %s, heading %s\n\n' "$name" "$heading" >> "$out"
    # shellcheck disable=SC2086 # the shape's flags split on purpose
    $ex 200 40 paper_office clutter maze large_office $flags --heading "$heading" >> "$out" \
      2> "$misses.run"
    sed "s/^/- $name, heading $heading: /" "$misses.run" >> "$misses"
  done
done
{
  printf '\n## The queries the oracle solved and the pipeline did not\n\n'
  cat "$misses"
} >> "$out"
rm -f "$misses" "$misses.run"
