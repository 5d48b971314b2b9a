#!/usr/bin/env python3
"""Issue 13's and 30's targets measured in one run, the peers beside us on the same cells and pairs.

    python3 scripts/peers.py [--pairs 200] [--repeat 3] [--out results/targets.md]

Peers, each used when installed and skipped with a message when not:
  * C++ OMPL RRTConnect (Debian: `apt-get install libompl-dev g++`), compiled here from
    scripts/peers/ompl_rrtconnect.cpp, planning on the inflated grid that `smoothpath bench
    plan --grid-out` writes, with the same start/goal pairs;
  * C++ OMPL RRTConnect over SE2StateSpace (scripts/peers/ompl_se2.cpp), the 0.5 m × 0.3 m
    rectangle checked exactly against the map's cells keeping the safety pipeline's 0.07 m,
    on the safety pipeline's pairs;
  * OpenCV `dilate` and `distanceTransform` (`pip install opencv-python-headless`) on the
    obstacle grids that `smoothpath bench stages --maps-out` times.
Our own targets (no peer) come from the same run: the safety pipeline's plan time, the
simulation's real-time factor, 1000 default trials, a cold `plan` process, the nearest-
neighbour index, and `--optimise --safety 0.05` (plan time p90 and length against the
any-angle path) on the four built-in worlds, the shared ROS maps (../shared/maps/ros, when
present) and held-out worlds of other seeds (`smoothpath worlds --seeds`). Writes a Markdown table (figure, peer figure, ratio, target, verdict,
command) and a JSON file beside it.
"""

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SP = os.path.join(ROOT, "target", "release", "smoothpath")
WORLDS = ["paper_office", "clutter", "maze", "large_office"]


def run(args, **kw):
    """Runs a command (list), failing loudly with its stderr."""
    r = subprocess.run(args, capture_output=True, text=True, **kw)
    if r.returncode != 0:
        sys.exit(f"peers.py: {' '.join(args)} failed ({r.returncode}):\n{r.stderr}")
    return r.stdout


def quantile(v, q):
    v = sorted(v)
    if not v:
        return float("nan")
    k = (len(v) - 1) * q
    lo = int(k)
    hi = min(lo + 1, len(v) - 1)
    return v[lo] + (v[hi] - v[lo]) * (k - lo)


def rel(path):
    return os.path.relpath(path, ROOT)


def ompl_binary(tmp, name="ompl_rrtconnect"):
    """Compiles an OMPL peer (scripts/peers/NAME.cpp); None (with the reason) when OMPL or
    g++ is missing."""
    inc = "/usr/include/ompl-1.5"
    if shutil.which("g++") is None:
        return None, "g++ not found"
    if not os.path.isdir(inc):
        return None, f"{inc} not found (apt-get install libompl-dev)"
    out = os.path.join(tmp, name)
    src = os.path.join(ROOT, "scripts", "peers", name + ".cpp")
    r = subprocess.run(
        ["g++", "-O3", "-DNDEBUG", "-std=c++17", f"-I{inc}", "-I/usr/include/eigen3",
         src, "-o", out, "-lompl"],
        capture_output=True, text=True)
    if r.returncode != 0:
        return None, f"compiling {rel(src)} failed:\n{r.stderr}"
    return out, None


def rrt(world, tmp, n_pairs, repeat, ompl, rows, record):
    """RRT-Connect on `world`: ours (`bench plan`) and OMPL's on the same grid and pairs,
    in `repeat` alternating rounds (ours, then OMPL's, each over every pair once) so that a
    slow spell of the machine falls on both sides alike; the figure is the median of the
    rounds' medians."""
    d = os.path.join(tmp, world)
    run([SP, "experiment", "--world", world, "--trials", str(n_pairs), "--no-sim",
         "--progress-every", "0", "--out", d])
    pairs = os.path.join(d, "pairs.json")
    grid = os.path.join(d, "grid.pgm")
    txt = os.path.join(d, "pairs.txt")
    with open(txt, "w") as f:
        for p in json.load(open(pairs))["pairs"]:
            f.write("%r %r %r %r\n" % (p["start"][0], p["start"][1], p["goal"][0], p["goal"][1]))
    ours_rounds, ompl_rounds = [], []
    solved = [0, 0, 0, 0]  # ours solved, ours tried, OMPL solved, OMPL tried
    for r in range(repeat):
        ours_json = os.path.join(d, f"ours_{r}.json")
        # The same budget for both: 1 s per plan (ours: no iteration cap below it), so the
        # medians are over the same solved pairs rather than ours over the easy ones only.
        run([SP, "bench", "plan", "--world", world, "--pairs", pairs, "--repeat", "1",
             "--max-iterations", "100000000", "--time-limit", "1", "--json", ours_json,
             "--grid-out", grid])
        ours = json.load(open(ours_json))
        ours_rounds.append(ours["stages"]["plan"]["median_us"])
        solved[0] += ours["pairs"] - ours["failures"]
        solved[1] += ours["pairs"]
        if ompl:
            o = json.loads(run([ompl, grid, txt, "1", "0.4", "1.0"]))
            if o["times_us"]:
                ompl_rounds.append(statistics.median(o["times_us"]))
            solved[2] += o["solved"]
            solved[3] += o["solved"] + o["failed"]
    ours_med = statistics.median(ours_rounds)
    peer = statistics.median(ompl_rounds) if ompl_rounds else None
    record[f"rrt_{world}"] = {"ours_round_medians_us": ours_rounds,
                              "ompl_round_medians_us": ompl_rounds, "solved": solved}
    ratio = ours_med / peer if peer else None
    note = (f"ours solved {solved[0]}/{solved[1]}, OMPL {solved[2]}/{solved[3]}; round medians "
            f"ours {', '.join(f'{v:.0f}' for v in ours_rounds)} µs, OMPL "
            f"{', '.join(f'{v:.0f}' for v in ompl_rounds)} µs" if ompl else
            "OMPL not installed (apt-get install libompl-dev g++)")
    rows.append((f"RRT-Connect, {world} ({n_pairs} pairs, {repeat} alternating rounds)",
                 "≤ 0.3× OMPL", ours_med, "µs", peer, ratio, ratio is not None and ratio <= 0.3,
                 "smoothpath bench plan --world %s --pairs PAIRS --repeat 1 --max-iterations "
                 "100000000 --time-limit 1 --grid-out GRID; ompl_rrtconnect GRID PAIRS.txt 1 0.4 "
                 "1.0 (× %d, alternating)" % (world, repeat), note))


def read_png_grey(path):
    """An 8-bit grey, non-interlaced PNG (the built-in worlds' `worlds/*.png`) as its
    width, height and rows of bytes, read with the standard library alone."""
    import struct
    import zlib
    b = open(path, "rb").read()
    if b[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError(f"{path}: not a PNG")
    pos, idat, hdr = 8, b"", None
    while pos < len(b):
        (n,) = struct.unpack(">I", b[pos:pos + 4])
        kind, data = b[pos + 4:pos + 8], b[pos + 8:pos + 8 + n]
        pos += 12 + n
        if kind == b"IHDR":
            hdr = struct.unpack(">IIBBBBB", data)
        elif kind == b"IDAT":
            idat += data
    w, h, depth, ctype, _, _, interlace = hdr
    if (depth, ctype, interlace) != (8, 0, 0):
        raise ValueError(f"{path}: not an 8-bit grey non-interlaced PNG")
    raw, rows, prev = zlib.decompress(idat), [], bytearray(w)
    for j in range(h):
        f, line = raw[j * (w + 1)], bytearray(raw[j * (w + 1) + 1:(j + 1) * (w + 1)])
        for i in range(w):
            (a, c), up = (line[i - 1], prev[i - 1]) if i else (0, 0), prev[i]
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + up) & 255
            elif f == 3:
                line[i] = (line[i] + (a + up) // 2) & 255
            elif f == 4:
                p = a + up - c
                pa, pb, pc = abs(p - a), abs(p - up), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else up if pb <= pc else c)) & 255
        rows.append(bytes(line))
        prev = line
    return w, h, rows


def obstacle_pgm(world, out):
    """The built-in world's uninflated cells as the peers' grid PGM (0 = blocked: occupied
    or unknown, by map_server's trinary thresholds in `worlds/<world>.yaml`: free below
    0.196), with its resolution and origin (0.02 m, (0, 0))."""
    w, h, rows = read_png_grey(os.path.join(ROOT, "worlds", world + ".png"))
    px = bytes(255 if (255 - v) / 255 < 0.196 else 0 for r in rows for v in r)
    with open(out, "wb") as f:
        f.write(b"P5\n# resolution 0.02 origin 0 0\n%d %d\n255\n" % (w, h) + px)


def safety_se2(tmp, repeat, ompl_se2, rows, record):
    """The safety pipeline beside C++ OMPL RRTConnect over SE2StateSpace on the same pairs
    (those `safety` planned): OMPL's time to its first solution (unsmoothed, unverified)
    with the rectangle checked exactly against the map's cells, keeping the same 0.07 m
    (D_s + tracking tolerance), in `repeat` rounds; ours is `safety`'s plan time."""
    for world in WORLDS:
        d = os.path.join(tmp, world + "_safety")
        b = record[f"safety_{world}"]
        ours = b["stages"]["total"]["median_us"]
        ours_solved = b["pairs"] * b["repeat"] - b["failures"]
        if not ompl_se2:
            rows.append((f"safety pipeline vs OMPL SE(2) RRTConnect, {world}",
                         "≤ 0.5× OMPL's first solution, solved ≥ OMPL's", ours / 1000, "ms",
                         None, None, False, "—", "OMPL not installed (apt-get install libompl-dev g++)"))
            continue
        grid = os.path.join(d, "obstacles.pgm")
        obstacle_pgm(world, grid)
        txt = os.path.join(d, "pairs.txt")
        with open(txt, "w") as f:
            for p in json.load(open(os.path.join(d, "pairs.json")))["pairs"]:
                f.write("%r %r %r %r\n" % (p["start"][0], p["start"][1], p["goal"][0], p["goal"][1]))
        medians, solved, tried = [], 0, 0
        for _ in range(repeat):
            o = json.loads(run([ompl_se2, grid, txt, "0.07", "1.0", "0.4", "0.01"]))
            if o["times_us"]:
                medians.append(statistics.median(o["times_us"]))
            solved += o["solved"]
            tried += o["pairs"]
        peer = statistics.median(medians) if medians else None
        record[f"ompl_se2_{world}"] = {"round_medians_us": medians, "solved": solved, "tried": tried}
        ratio = ours / peer if peer else None
        ok = ratio is not None and ratio <= 0.5 and ours_solved * tried >= solved * b["pairs"] * b["repeat"]
        rows.append((f"safety pipeline vs OMPL SE(2) RRTConnect, {world} ({b['pairs']} pairs)",
                     "≤ 0.5× OMPL's first solution, solved ≥ OMPL's", ours / 1000, "ms",
                     peer / 1000 if peer else None, ratio, ok,
                     f"smoothpath bench plan --world {world} --pairs PAIRS --repeat {repeat} --safety 0.05; "
                     f"ompl_se2 OBSTACLES.pgm PAIRS.txt 0.07 1.0 0.4 0.01 (× {repeat})",
                     f"solved: ours {ours_solved}/{b['pairs'] * b['repeat']}, OMPL {solved}/{tried} "
                     "(1 s each; its ends: every 1° heading keeping 0.07 m, so an end no heading "
                     "fits is not tried); OMPL's states exact as ours, its motions sampled every "
                     "0.01 of SE(2) distance where ours are proven; ours smooths and verifies too"))


def opencv_times(pgm, repeat, threads):
    """OpenCV timings (µs, medians) on a PGM of ours: square and elliptic dilation, EDT."""
    import cv2
    import numpy as np
    cv2.setNumThreads(threads)
    img = cv2.imread(pgm, cv2.IMREAD_GRAYSCALE)
    obstacles = np.where(img == 0, 255, 0).astype(np.uint8)  # dilate grows white
    free = np.where(img == 0, 0, 255).astype(np.uint8)  # distances to the zeros

    def med(f):
        f()
        ts = []
        for _ in range(repeat):
            t = time.perf_counter()
            f()
            ts.append((time.perf_counter() - t) * 1e6)
        return statistics.median(ts)

    out = {}
    for w in (15, 31, 51):
        k = cv2.getStructuringElement(cv2.MORPH_RECT, (w, w))
        out[f"square {w}"] = med(lambda: cv2.dilate(obstacles, k))
        k = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (w, w))
        out[f"disc {w}"] = med(lambda: cv2.dilate(obstacles, k))
    out["edt"] = med(lambda: cv2.distanceTransform(free, cv2.DIST_L2, cv2.DIST_MASK_PRECISE))
    return out


def stages(tmp, repeat, rows, record):
    maps = os.path.join(tmp, "maps")
    out = os.path.join(tmp, "stages.json")
    cmd = [SP, "bench", "stages", "--repeat", str(repeat), "--json", out, "--maps-out", maps]
    run(cmd)
    st = json.load(open(out))
    record["stages"] = st
    s = st["stages"]
    # The distance transform spreads its rows over the thread pool; once more on one thread.
    out1 = os.path.join(tmp, "stages_1thread.json")
    run([SP, "bench", "stages", "--repeat", str(repeat), "--json", out1],
        env=dict(os.environ, RAYON_NUM_THREADS="1"))
    s1 = json.load(open(out1))["stages"]
    record["stages_1thread"] = s1
    try:
        import cv2  # noqa: F401
        cv = {t: opencv_times(os.path.join(maps, "office_2000.pgm"), repeat, t) for t in (1, 0)}
        record["opencv"] = {"version": cv2.__version__, "1 thread": cv[1], "default threads": cv[0]}
        why = None
    except ImportError:
        cv, why = None, "OpenCV not installed (pip install opencv-python-headless)"
    bench = f"smoothpath bench stages --repeat {repeat} --maps-out MAPS; OpenCV on MAPS/office_2000.pgm"
    for w in (15, 31, 51):
        ours = s[f"inflate square {w} px, 2000x2000"]["median_us"]
        peer = cv[1][f"square {w}"] if cv else None
        ratio = ours / peer if peer else None
        note = f"OpenCV {cv2.__version__}, 1 thread (2 threads: {cv[0][f'square {w}']:.0f} µs)" if cv else why
        rows.append((f"square dilation {w} px, 2000²", "≤ 0.5× OpenCV `dilate`", ours, "µs", peer,
                     ratio, ratio is not None and ratio <= 0.5, bench, note))
    for w in (15, 31, 51):
        ours = s[f"inflate disc {w} px, 2000x2000"]["median_us"]
        peer = cv[1][f"disc {w}"] if cv else None
        ratio = ours / peer if peer else None
        edt = s["exact EDT, 2000x2000"]["median_us"]
        note = (f"our EDT on the same grid {edt:.0f} µs (disc ÷ EDT {ours / edt:.2f}); "
                f"OpenCV elliptic element, 1 thread" if cv else why)
        rows.append((f"disc dilation {w} px, 2000²", "near our EDT's cost", ours, "µs", peer, ratio,
                     ours <= edt, bench, note))
    for label, ours, peer in [
        ("all cores", s["exact EDT, 2000x2000"]["median_us"], cv[0]["edt"] if cv else None),
        ("1 thread", s1["exact EDT, 2000x2000"]["median_us"], cv[1]["edt"] if cv else None),
    ]:
        ratio = ours / peer if peer else None
        note = (f"OpenCV DIST_L2 + DIST_MASK_PRECISE ({label}; `RAYON_NUM_THREADS=1` / "
                f"`cv2.setNumThreads(1)` for 1 thread); ours counts the ring outside the map as "
                f"obstacle, OpenCV does not" if cv else why)
        rows.append((f"exact EDT, 2000², {label}", "≤ 0.5× OpenCV `distanceTransform`", ours, "µs",
                     peer, ratio, ratio is not None and ratio <= 0.5, bench, note))
    rtf = st["real_time_factor"]
    step = s["simulation step incl. clearance (per step)"]["median_us"]
    rows.append(("simulation with exact clearance every step", "≥ 3000× real time", rtf, "×",
                 None, None, rtf >= 3000, f"smoothpath bench stages --repeat {repeat}",
                 f"{step:.1f} µs per step (dt 0.01 s), smoothed runs of paper_office"))
    floor = s["rapier floor, recorded commands (per step)"]["median_us"]
    rows.append(("physics step vs rapier's floor", "≤ 1.3× the floor", step, "µs", floor,
                 step / floor, step <= 1.3 * floor, f"smoothpath bench stages --repeat {repeat}",
                 "the floor: the same rapier scene and body stepped at the commands the controller "
                 "gave, with no controller, projection or clearance (scene build included in both)"))


def safety(tmp, n_pairs, repeat, rows, record):
    """The safety pipeline's plan time (`timing_us.total`) on the built-in worlds."""
    for world in WORLDS:
        d = os.path.join(tmp, world + "_safety")
        run([SP, "experiment", "--world", world, "--trials", str(n_pairs), "--no-sim",
             "--safety", "0.05", "--progress-every", "0", "--out", d])
        out = os.path.join(d, "ours.json")
        cmd = [SP, "bench", "plan", "--world", world, "--pairs", os.path.join(d, "pairs.json"),
               "--repeat", str(repeat), "--safety", "0.05", "--json", out]
        run(cmd)
        b = json.load(open(out))
        record[f"safety_{world}"] = b
        t = b["stages"]["total"]
        ok = t["median_us"] <= 2000 and t["p90_us"] <= 10000
        rows.append((f"safety pipeline plan, {world}, D_s = 0.05 m", "≤ 2 ms median, ≤ 10 ms p90",
                     t["median_us"] / 1000, "ms", None, None, ok,
                     f"smoothpath bench plan --world {world} --pairs PAIRS --repeat {repeat} --safety 0.05",
                     f"p90 {t['p90_us'] / 1000:.1f} ms, max {t['max_us'] / 1000:.0f} ms; "
                     f"{b['failures']} of {b['pairs'] * b['repeat']} not solved"))


def trials_1000(tmp, rows, record):
    d = os.path.join(tmp, "e1000")
    t = time.perf_counter()
    run([SP, "experiment", "--trials", "1000", "--progress-every", "0", "--out", d])
    wall = time.perf_counter() - t
    record["experiment_1000_s"] = wall
    rows.append(("1000 trials of the default experiment (plan + raw and smoothed physics)",
                 "≤ 6 s", wall, "s", None, None, wall <= 6, "smoothpath experiment --trials 1000",
                 f"{os.cpu_count()} cores, process start to tables written"))


SHARED_ROS = os.path.join(ROOT, "..", "shared", "maps", "ros")
HELD_OUT_SEEDS = "1,2,3"


def optimise_safety(tmp, n_builtin, n_other, rows, record):
    """`--optimise --safety 0.05` (issue 30, item 1): plan time p90 ≤ 1 s on the ten worlds
    it was tuned on (the four built-in ones, the six shared ROS maps), and its length
    (≤ 1.02 median, ≤ 1.05 p90 of the any-angle path) on those and on held-out worlds the
    planner was not tuned on: `clutter` and `maze` drawn from other world seeds."""
    worlds = [(w, w, n_builtin, "tuned") for w in WORLDS]
    if os.path.isdir(SHARED_ROS):
        for y in sorted(f for f in os.listdir(SHARED_ROS) if f.endswith(".yaml")):
            worlds.append((os.path.join(SHARED_ROS, y), y[:-5], n_other, "tuned"))
    else:
        print(f"SKIP ROS maps in --optimise --safety: {SHARED_ROS} absent", file=sys.stderr)
    held = os.path.join(tmp, "held_out")
    run([SP, "worlds", "--seeds", HELD_OUT_SEEDS, "--out", held])
    for y in sorted(f for f in os.listdir(held) if f.endswith(".yaml")):
        worlds.append((os.path.join(held, y), y[:-5], n_builtin, "held out"))
    for world, name, n, kind in worlds:
        out = os.path.join(tmp, f"optimise_{name}.json")
        run([SP, "bench", "optimum", "--world", world, "--trials", str(n), "--safety", "0.05",
             "--variants", "optimise", "--json", out])
        v = json.load(open(out))["variants"][0]
        record[f"optimise_safety_{name}"] = {k: v[k] for k in v if k != "per_pair"}
        shown = name if kind == "tuned" else f"{name} ({kind}, `worlds --seeds {HELD_OUT_SEEDS}`)"
        cmd = (f"smoothpath bench optimum --world {name} --trials {n} --safety 0.05 "
               f"--variants optimise")
        solved = f"{v['solved']}/{v['pairs']} solved"
        if kind == "tuned":
            p90 = v["plan_ms_p90"] / 1000
            rows.append((f"`--optimise --safety` plan time p90, {shown}", "≤ 1 s p90", p90, "s",
                         None, None, p90 <= 1.0, cmd,
                         f"median {v['plan_ms_median']:.0f} ms, max {v['plan_ms_max'] / 1000:.1f} s; "
                         f"{solved}"))
        med, p90r = v["ratio_median"], v["ratio_p90"]
        # Ratios near 1 need four decimals (three significant digits would show 1.0047 as 1).
        rows.append((f"`--optimise --safety` length ÷ any-angle, {shown}", "≤ 1.02 median, ≤ 1.05 p90",
                     f"{med:.4f}", "", None, None, med <= 1.02 and p90r <= 1.05, cmd,
                     f"p90 {p90r:.4f}, max {v['ratio_max']:.4f}; plan time median "
                     f"{v['plan_ms_median']:.0f} ms, p90 {v['plan_ms_p90']:.0f} ms; {solved}"))


def wall_ms(cmd, runs):
    """Median and minimum wall time of `cmd` as a whole process, in ms: hyperfine (Debian's
    `hyperfine`; no shell, 3 warm-up runs) when installed, else a loop of process starts
    timed here (which adds Python's own fork and exec)."""
    if shutil.which("hyperfine"):
        out = os.path.join(tempfile.mkdtemp(prefix="hf-"), "hf.json")
        subprocess.run(["hyperfine", "--warmup", "3", "--runs", str(runs), "-N", "--export-json", out,
                        " ".join(cmd)], check=True, capture_output=True)
        times = json.load(open(out))["results"][0]["times"]
        ms = [t * 1e3 for t in times]
        return statistics.median(ms), min(ms), "hyperfine"
    ts = []
    for _ in range(runs):
        t = time.perf_counter()
        run(cmd)
        ts.append((time.perf_counter() - t) * 1e3)
    return statistics.median(ts), min(ts), "a Python loop"


def cold_plan(tmp, rows, record, runs=50):
    """Start-up (issue 30, item 3): `--version`, a cold `plan` on paper_office, and the
    machine's floor for any process (`true`), all measured the same way."""
    pairs = json.load(open(os.path.join(tmp, "paper_office", "pairs.json")))["pairs"]
    p = pairs[0]
    out = os.path.join(tmp, "plan.json")
    cmd = [SP, "plan", "--start", "%r,%r" % tuple(p["start"]), "--goal", "%r,%r" % tuple(p["goal"]),
           "--json", out]
    med, low, how = wall_ms(cmd, runs)
    ver, ver_low, _ = wall_ms([SP, "--version"], runs)
    true_bin = shutil.which("true") or "/bin/true"
    floor, _, _ = wall_ms([true_bin], runs)
    record["cold_plan_ms"] = {"median": med, "min": low, "runs": runs, "how": how,
                              "version_median": ver, "version_min": ver_low, "true_median": floor}
    inside = json.load(open(out))["timing_us"]
    rows.append(("`smoothpath --version` (process start to exit)", "≤ 1.5 ms", ver, "ms", floor,
                 ver / floor, ver <= 1.5, "hyperfine -N 'smoothpath --version'",
                 f"peer: `true` ({how}, {runs} runs); min {ver_low:.2f} ms"))
    rows.append(("cold single `plan`, paper_office (process start to JSON written)", "≤ 3 ms",
                 med, "ms", floor, med / floor, med <= 3,
                 "hyperfine -N 'smoothpath plan --start S --goal G --json FILE' (pair 0)",
                 f"peer: `true`; min {low:.2f} ms of {runs} ({how}); inside the process: inflate "
                 f"{inside['inflate']:.0f} µs, plan + prune + smooth {inside['total']:.0f} µs"))


def nearest(rows, record):
    md = run([SP, "bench", "nearest", "--queries", "2000"])
    record["nearest"] = md
    for line in md.splitlines():
        cells = [c.strip() for c in line.strip("|").split("|")]
        if len(cells) >= 3 and cells[0].replace(" ", "").isdigit() and int(cells[0].replace(" ", "")) in (10_000, 100_000):
            n = int(cells[0].replace(" ", ""))
            try:
                lin, idx = float(cells[1]), float(cells[2])
            except ValueError:
                continue
            rows.append((f"nearest neighbour, {n} nodes", "faster than the linear scan", idx, "µs",
                         lin, idx / lin, idx < lin, "smoothpath bench nearest",
                         "peer = our linear scan, same nodes and queries"))


def fmt(v):
    if v is None:
        return "—"
    if isinstance(v, str):
        return v
    return f"{v:.3g}" if abs(v) < 100 else f"{v:.0f}"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--pairs", type=int, default=200, help="start/goal pairs per world")
    ap.add_argument("--repeat", type=int, default=3, help="repetitions of each measurement")
    ap.add_argument("--out", default=os.path.join(ROOT, "results", "targets.md"))
    ap.add_argument("--no-build", action="store_true", help="use target/release as it is")
    ap.add_argument("--optimise-pairs", type=int, default=40,
                    help="pairs per built-in or held-out world for --optimise --safety (half on a ROS map)")
    a = ap.parse_args()
    if not a.no_build:
        subprocess.run(["cargo", "build", "--release", "--quiet"], cwd=ROOT, check=True)
    tmp = tempfile.mkdtemp(prefix="smoothpath-peers-")
    ompl, why = ompl_binary(tmp)
    if why:
        print(f"SKIP OMPL: {why}", file=sys.stderr)
    rows, record = [], {}
    for w in WORLDS:
        rrt(w, tmp, a.pairs, a.repeat, ompl, rows, record)
        print(f"done: RRT-Connect on {w}", file=sys.stderr)
    stages(tmp, max(a.repeat, 5), rows, record)
    print("done: stages", file=sys.stderr)
    safety(tmp, a.pairs, a.repeat, rows, record)
    print("done: safety pipeline", file=sys.stderr)
    ompl_se2, why = ompl_binary(tmp, "ompl_se2")
    if why:
        print(f"SKIP OMPL SE(2): {why}", file=sys.stderr)
    safety_se2(tmp, a.repeat, ompl_se2, rows, record)
    print("done: OMPL SE(2) beside the safety pipeline", file=sys.stderr)
    nearest(rows, record)
    optimise_safety(tmp, a.optimise_pairs, a.optimise_pairs // 2, rows, record)
    print("done: --optimise --safety", file=sys.stderr)
    cold_plan(tmp, rows, record)
    trials_1000(tmp, rows, record)
    cpu = "?"
    for line in open("/proc/cpuinfo"):
        if line.startswith("model name"):
            cpu = line.split(":", 1)[1].strip()
            break
    head = (f"# Targets of issues 13 and 30, measured in one run\n\n"
            f"Made by `python3 scripts/peers.py --pairs {a.pairs} --repeat {a.repeat}` on "
            f"{time.strftime('%Y-%m-%d')}, {os.cpu_count()} × {cpu}. Ratios are ours ÷ the peer's, "
            f"both measured in this run on the same cells and pairs; medians unless stated.\n\n"
            "| What | Target | Ours | Peer | Ratio | Met | Command | Note |\n"
            "|---|---|---:|---:|---:|---|---|---|\n")
    body = "".join(
        f"| {what} | {target} | {fmt(ours)} {unit} | {fmt(peer) + ' ' + unit if peer is not None else '—'} "
        f"| {fmt(ratio) if ratio is not None else '—'} | {'yes' if ok else '**no**'} | `{cmd}` | {note} |\n"
        for what, target, ours, unit, peer, ratio, ok, cmd, note in rows)
    text = head + body
    with open(a.out, "w") as f:
        f.write(text)
    with open(os.path.splitext(a.out)[0] + ".json", "w") as f:
        json.dump(record, f, indent=1, sort_keys=True)
    print(text)
    shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
