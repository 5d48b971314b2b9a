#!/usr/bin/env bash
# Seeds each fuzz target's corpus with small valid inputs, then fuzzes every target for
# SECONDS (default 600) one after another on one core. Usage: bash fuzz/run.sh [SECONDS] [TARGET…]
# Needs the nightly toolchain and cargo-fuzz (`cargo install cargo-fuzz`). Crashes land
# in fuzz/artifacts/<target>/; turn each into a regression test in tests/bad_input.rs.
set -euo pipefail
cd "$(dirname "$0")"
secs=${1:-600}
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(world_yaml map_image movingai_map movingai_scen path_file plan_json shard journal bag_mcap ros_message)
root=..
seed() { mkdir -p "corpus/$1"; cat > "corpus/$1/$2"; }
python3 - <<'PY'
import os, struct, zlib
def png(w, h, rows):
    raw = b''.join(b'\x00' + bytes(r) for r in rows)
    chunk = lambda t, d: struct.pack('>I', len(d)) + t + d + struct.pack('>I', zlib.crc32(t + d) & 0xffffffff)
    return b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', w, h, 8, 0, 0, 0, 0)) + chunk(b'IDAT', zlib.compress(raw)) + chunk(b'IEND', b'')
rows = [[0 if (i in (0, 15) or j in (0, 11) or (i == 7 and j < 8)) else 254 for i in range(16)] for j in range(12)]
pgm = b'P5\n16 12\n255\n' + b''.join(bytes(r) for r in rows)
yaml = b'image: m.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n'
def put(t, name, data):
    os.makedirs(f'corpus/{t}', exist_ok=True)
    open(f'corpus/{t}/{name}', 'wb').write(data)
put('world_yaml', 'pgm', struct.pack('<H', len(yaml)) + yaml + pgm)
put('map_image', 'pgm', b'\x00' + pgm)
put('map_image', 'png', b'\x01' + png(16, 12, rows))
PY
printf 'type octile\nheight 4\nwidth 6\nmap\n@@@@@@\n@..T.@\n@.G..@\n@@@@@@\n' | seed movingai_map small
printf 'version 1\n0\tsmall.map\t6\t4\t1\t1\t4\t2\t3.41421356\n1\tsmall.map\t6\t4\t1\t2\t4\t1\t4.5\n' | seed movingai_scen small
printf 'x,y\n1,1\n2,2.5\n' | seed path_file plain
printf '\xef\xbb\xbft;x;y;theta\n0;1;1;0\n1;2;2;0.1\n' | seed path_file header
printf 'x,y,theta\n1,1,0\n2,2.5,1.5\n' | seed path_file theta
shared=$root/../shared/maps/movingai
if [ -d "$shared" ]; then head -20 "$shared/arena.map.scen" | seed movingai_scen arena; fi
mkdir -p corpus/shard corpus/journal corpus/plan_json
(cd "$root" && cargo run --release -q -- experiment --trials 2 --no-sim --shard 0/1 --out fuzz/corpus/shard >/dev/null 2>&1) || true
# A journal: a finished run's records (shard 0/1), whole and cut inside its last record.
scratch=$(mktemp -d)
(cd "$root" && cargo run --release -q -- experiment --trials 3 --no-sim --out "$scratch/set" >/dev/null 2>&1) || true
if [ -f "$scratch/set/trials.jsonl" ]; then
  cp "$scratch/set/trials.jsonl" corpus/journal/whole
  head -c -200 "$scratch/set/trials.jsonl" > corpus/journal/torn
fi
rm -rf "$scratch"
(cd "$root" && cargo run --release -q -- plan --start 1,3 --goal 8,8 --seed 5 --json -) > corpus/plan_json/plan 2>/dev/null || true
(cd "$root" && cargo run --release -q -- plan --start 1,3 --goal 8,8 --seed 5 --safety 0.05 --json -) > corpus/plan_json/safety 2>/dev/null || true
# Bags: the rosbags-made fixture and one of ours (`plan --bag`, zstd chunks); each
# message of the fixture on its own for the message target (1 byte of kind, then CDR).
mkdir -p corpus/bag_mcap corpus/ros_message
cp "$root/tests/fixtures/ros/room/bag/bag.mcap" corpus/bag_mcap/rosbags_room
scratch=$(mktemp -d)
bin="$(cd "$root" && pwd)/target/release/smoothpath"
(cd "$root/tests/fixtures/ros/room" && "$bin" plan --world bag --start 0,1.5 --goal 4.2,1.5 \
  --bag "$scratch/ours" >/dev/null 2>&1) || true
[ -f "$scratch/ours/ours_0.mcap" ] && cp "$scratch/ours/ours_0.mcap" corpus/bag_mcap/ours
rm -rf "$scratch"
python3 - "$root/tests/fixtures/ros/room/bag/bag.mcap" <<'PY' || true
import sys
from mcap.reader import make_reader
with open(sys.argv[1], 'rb') as f:
    for k, (s, c, m) in enumerate(make_reader(f).iter_messages()):
        kind = {'nav_msgs/msg/OccupancyGrid': b'\x00', 'nav_msgs/msg/Path': b'\x01'}.get(s.name)
        if kind:
            open(f'corpus/ros_message/{k}', 'wb').write(kind + m.data)
PY
for t in "${targets[@]}"; do
  echo "== $t for ${secs}s"
  cargo +nightly fuzz run "$t" "corpus/$t" -- -max_total_time="$secs" -rss_limit_mb=1024 -max_len=65536 2>&1 |
    grep -E "^#[0-9]+.*(DONE|pulse)|Done [0-9]+ runs|ERROR|SUMMARY|crash-" | tail -4
done
