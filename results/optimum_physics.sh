#!/usr/bin/env bash
# Issue 10's optimisation mode with --safety, driven: every pair `bench optimum --safety
# 0.05 --variants optimise` solves on maze, paper_office, clutter (40 pairs) and the
# hospital and turtlebot3_world ROS maps (20 pairs) is planned again by `simulate
# --optimise --safety 0.05 --require-clearance 0.05 --max-contacts 0` with the bench's seed
# (pair k, seed k) and driven by the default pure-pursuit controller in rapier2d; writes
# results/optimum/physics_safety.md (per world: runs, reached, contacts, least footprint
# clearance, band plans). ≈ 12 min on 2 cores. Needs python3; the ROS maps are skipped
# with a message when ../shared/maps is absent.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release
sp=target/release/smoothpath
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
worlds=(maze paper_office clutter)
if [ -d ../shared/maps/ros ]; then
  worlds+=(../shared/maps/ros/hospital.yaml ../shared/maps/ros/turtlebot3_world.yaml)
else
  echo "SKIP hospital, turtlebot3_world: ../shared/maps absent" >&2
fi
for w in "${worlds[@]}"; do
  name=$(basename "$w" .yaml)
  case "$w" in *.yaml) n=20 ;; *) n=40 ;; esac
  "$sp" bench optimum --world "$w" --trials "$n" --safety 0.05 --variants optimise \
    --json "$tmp/$name.bench.json" > /dev/null
  python3 - "$tmp/$name.bench.json" "$w" "$name" >> "$tmp/jobs.txt" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1]))
for r in d["variants"][0]["per_pair"]:
    if r["solved"]:
        (sx, sy), (gx, gy) = r["start"], r["goal"]
        print(f"{sys.argv[3]} {sys.argv[2]} {sx!r},{sy!r} {gx!r},{gy!r} {r['pair']}")
EOF
done
run() {
  set -- $1
  "$sp" simulate --world "$2" --start "$3" --goal "$4" --seed "$5" --safety 0.05 --optimise \
    --require-clearance 0.05 --max-contacts 0 --json "$tmp/$1_$5.sim.json" > /dev/null
}
export -f run; export sp tmp
xargs -P 2 -I{} bash -c 'run "{}"' < "$tmp/jobs.txt"
python3 - "$tmp" > results/optimum/physics_safety.md <<'EOF'
import glob, json, sys
from collections import defaultdict
by = defaultdict(list)
for f in sorted(glob.glob(sys.argv[1] + "/*.sim.json")):
    d = json.load(open(f))
    r = d["runs"][0]
    by[f.split("/")[-1].rsplit("_", 1)[0]].append(
        (r["min_clearance"], r["contacts"], r["reached_goal"], d["plan"]["planner"]))
print("`bash results/optimum_physics.sh`: every solved pair of `bench optimum --safety 0.05"
      " --variants optimise` driven by `simulate --optimise --safety 0.05"
      " --require-clearance 0.05 --max-contacts 0` (default pure pursuit, rapier2d)\n")
print("| world | runs | reached goal | contacts | least footprint clearance (m) | taut-band plans |")
print("|---|---:|---:|---:|---:|---:|")
for w, v in by.items():
    print(f"| {w} | {len(v)} | {sum(x[2] for x in v)} | {sum(x[1] for x in v)} | "
          f"{min(x[0] for x in v):.4f} | {sum(x[3] == 'taut-band' for x in v)} |")
EOF
echo "wrote results/optimum/physics_safety.md"
