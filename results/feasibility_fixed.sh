#!/usr/bin/env bash
# Completeness of the fixed heading mode (issue 26 item 3) per robot against the
# independent oracle of examples/feasibility.rs run at the same heading (a lattice of
# translations only, 5 cm cells, every pose checked by the exact footprint clearance at
# the query's heading — the direction from start to goal — every move proven by Lipschitz
# bisection): the default rectangle, the off-centre polygon, the 0.22 m circle and the
# non-convex L, 200 trials per built-in world (the oracle on the first 40). Writes
# results/feasibility_fixed.md, the misses listed at its end.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --example feasibility
ex=target/release/examples/feasibility
out=results/feasibility_fixed.md
misses=$(mktemp)
{
  echo "# Completeness of the fixed heading per robot (\`bash results/feasibility_fixed.sh\`)"
  echo
  echo "\`examples/feasibility.rs --heading fixed\` on trials 1–200 of \`experiment --safety 0.05 --heading fixed\` with that footprint (the oracle on the first 40). Each query's heading is the direction from its start to its goal (\`--fixed-heading\` unset); the oracle searches translations only at that heading (5 cm lattice anchored at the start, 8 neighbours, every pose the exact footprint clearance, every move proven by Lipschitz bisection). D_s + tolerance = 0.07 m; regulated pure pursuit. A wide pair's ends are measured exactly as the circumscribed disc."
} > "$out"
for robot in "rectangle 0.5 × 0.3 m|" \
  "off-centre polygon|--footprint [[0.4,0.2],[0.4,-0.2],[-0.2,-0.2],[-0.2,0.2]]" \
  "circle r = 0.22 m|--robot-radius 0.22" \
  "non-convex L|--footprint [[0.3,-0.2],[0.3,0.0],[0.1,0.0],[0.1,0.2],[-0.3,0.2],[-0.3,-0.2]]"; do
  name=${robot%%|*}
  flags=${robot#*|}
  printf '\n## %s, heading fixed\n\n' "$name" >> "$out"
  # shellcheck disable=SC2086 # the shape's flags split on purpose
  $ex 200 40 paper_office clutter maze large_office $flags --heading fixed >> "$out" \
    2> "$misses.run"
  sed "s/^/- $name: /" "$misses.run" >> "$misses"
done
{
  printf '\n## The queries the oracle solved and the pipeline did not\n\n'
  if [ -s "$misses" ]; then cat "$misses"; else echo "None."; fi
} >> "$out"
rm -f "$misses" "$misses.run"
