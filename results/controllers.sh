#!/usr/bin/env bash
# The safety pipeline under the three controllers (pure pursuit is regenerate.sh's safety/):
# tangent steering and fixed heading, 200 trials per built-in world, each run asserted with
# --require-clearance 0.05 --max-contacts 0 (the command exits 3 if an accepted run breaks them).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release
sp=target/release/smoothpath
for w in paper_office clutter maze large_office; do
  $sp experiment --world "$w" --trials 200 --safety 0.05 --steering tangent \
    --require-clearance 0.05 --max-contacts 0 --out "results/controllers/tangent/$w" > /dev/null
  $sp experiment --world "$w" --trials 200 --safety 0.05 --heading fixed \
    --require-clearance 0.05 --max-contacts 0 --out "results/controllers/fixed/$w" > /dev/null
done
