"""The Python binding's benchmark (issue 29): the per-call overhead of `Planner.plan`
against the same plan made by the Rust library in the same run, and thread scaling of
plans and physics runs with the GIL released.

    python scripts/python_bench.py [--rounds 5] [--calls 30]

Needs the package installed (`pip install ./python`) and the Rust side built
(`cargo build --release --example plan_calls`). Rounds alternate: the Rust program's
CALLS calls, then Python's CALLS calls of the same query, seed and parameters; each
figure is the median of the round medians. Writes `results/python_bench.json` and the
"Python bindings" section of `results/BENCHMARKS.md` (between its markers).
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import platform
import statistics
import subprocess
import time
from concurrent.futures import ThreadPoolExecutor
from typing import Any, Dict, List, Optional, Tuple

import smoothpath as sp

ROOT = pathlib.Path(__file__).resolve().parents[1]
RUST = ROOT / "target" / "release" / "examples" / "plan_calls"
BEGIN, END = "<!-- python-bench begin -->", "<!-- python-bench end -->"

# (what, world, start, goal, seed, D_s): a 0.15 ms paper plan, a ~1 ms one, a safety plan.
QUERIES: List[Tuple[str, str, Tuple[float, float], Tuple[float, float], int, Optional[float]]] = [
    ("paper pipeline, paper_office", "paper_office", (1.0, 3.0), (8.0, 8.0), 42, None),
    ("paper pipeline, large_office", "large_office", (11.03, 29.74), (16.69, 37.32), 6, None),
    ("safety pipeline D_s 0.05, paper_office", "paper_office", (1.0, 3.0), (8.0, 8.0), 5, 0.05),
]


def rust_round(world: str, s: Tuple[float, float], g: Tuple[float, float], seed: int, calls: int, safety: Optional[float]) -> Dict[str, float]:
    args = [str(RUST), world, f"{s[0]},{s[1]}", f"{g[0]},{g[1]}", str(seed), str(calls)]
    if safety is not None:
        args.append(str(safety))
    out: Dict[str, float] = json.loads(subprocess.run(args, check=True, capture_output=True, text=True).stdout)
    return out


def python_round(planner: sp.Planner, s: Tuple[float, float], g: Tuple[float, float], seed: int, calls: int) -> float:
    times = []
    for _ in range(calls):
        t = time.perf_counter()
        planner.plan(s, g, seed=seed)
        times.append((time.perf_counter() - t) * 1e6)
    return statistics.median(times)


def overhead(rounds: int, calls: int) -> List[Dict[str, Any]]:
    rows = []
    for what, world, s, g, seed, safety in QUERIES:
        planner = sp.Planner(sp.World.builtin(world), safety=safety)
        planner.plan(s, g, seed=seed)  # warm: page in the code and the grids
        rust, rust_rep, py = [], [], []
        for _ in range(rounds):
            r = rust_round(world, s, g, seed, calls, safety)
            rust.append(r["plan_median_us"])
            rust_rep.append(r["plan_report_median_us"])
            py.append(python_round(planner, s, g, seed, calls))
        row = {
            "what": what,
            "rust_plan_us": statistics.median(rust),
            "rust_plan_report_us": statistics.median(rust_rep),
            "python_plan_us": statistics.median(py),
            "rounds": {"rust": rust, "rust_report": rust_rep, "python": py},
        }
        row["overhead"] = row["python_plan_us"] / row["rust_plan_us"] - 1
        row["overhead_vs_report"] = row["python_plan_us"] / row["rust_plan_report_us"] - 1
        rows.append(row)
    return rows


def scaling(jobs: int) -> List[Dict[str, Any]]:
    world = sp.World.builtin("paper_office")
    planner = sp.Planner(world, safety=0.05)
    sim = planner.simulation()

    def plan(seed: int) -> Optional[sp.Plan]:
        try:
            return planner.plan((1.0, 3.0), (8.0, 8.0), seed=seed)
        except sp.PlanError:
            return None

    plans = [p for p in map(plan, range(jobs)) if p is not None]
    out = []
    for what, fn, items in [("Planner.plan (safety, paper_office)", plan, list(range(jobs))), ("Simulation.follow (its plans)", sim.follow, plans)]:
        t = time.perf_counter()
        one = list(map(fn, items))  # type: ignore[arg-type]
        t1 = time.perf_counter() - t
        with ThreadPoolExecutor(2) as pool:
            t = time.perf_counter()
            two = list(pool.map(fn, items))  # type: ignore[arg-type]
            t2 = time.perf_counter() - t
        same = [untimed(x) for x in one] == [untimed(x) for x in two]
        out.append({"what": what, "jobs": len(items), "one_thread_s": t1, "two_threads_s": t2, "speedup": t1 / t2, "identical": same})
    return out


def untimed(x: Any) -> Any:
    """A plan's or run's record without its wall-clock timing."""
    if x is None:
        return None
    d = x.to_dict()
    d.pop("timing_us", None)
    return d


def section(rows: List[Dict[str, Any]], scale: List[Dict[str, Any]], command: str) -> str:
    cpu = platform.processor() or platform.machine()
    lines = [
        BEGIN,
        "## Python bindings (issue 29): per-call overhead and thread scaling",
        "",
        f"Written by `{command}` on {time.strftime('%Y-%m-%d')} ({os.cpu_count()} cores, {cpu}, CPython {platform.python_version()}).",
        "The Rust side is `examples/plan_calls.rs` (`Prepared::plan` on the same pipeline, query and seed), in rounds alternating with",
        "Python's `Planner.plan`; medians of the round medians. `+ report` is the library call plus the record `plan --json` writes",
        "(`PlanReport::new`, into the world frame): a `Plan` builds it only when first read (`to_dict()`, the arrays, `safety`), so",
        "the Python call is compared with the library call alone. Thread rows: the same jobs in a loop and on a 2-thread",
        "`ThreadPoolExecutor`; the records compared timing aside.",
        "",
        "| Query | Rust `plan` | Rust `plan` + report | Python `Planner.plan` | Overhead over `plan` | over `plan` + report | Target |",
        "|---|---:|---:|---:|---:|---:|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['what']} | {r['rust_plan_us']:.1f} µs | {r['rust_plan_report_us']:.1f} µs | {r['python_plan_us']:.1f} µs | "
            f"{100 * r['overhead']:+.1f} % | {100 * r['overhead_vs_report']:+.1f} % | ≤ 5 % for a ~1 ms plan |"
        )
    lines += ["", "| Threads (GIL released) | Jobs | 1 thread | 2 threads | Speed-up | Same results |", "|---|---:|---:|---:|---:|---|"]
    for s in scale:
        lines.append(f"| {s['what']} | {s['jobs']} | {s['one_thread_s']:.3f} s | {s['two_threads_s']:.3f} s | {s['speedup']:.2f}× | {'yes' if s['identical'] else '**no**'} |")
    lines.append(END)
    return "\n".join(lines)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--rounds", type=int, default=5)
    p.add_argument("--calls", type=int, default=30)
    p.add_argument("--jobs", type=int, default=40)
    p.add_argument("--no-write", action="store_true", help="print only")
    a = p.parse_args()
    if not RUST.exists():
        raise SystemExit(f"{RUST} is missing: cargo build --release --example plan_calls")
    rows = overhead(a.rounds, a.calls)
    scale = scaling(a.jobs)
    command = f"python scripts/python_bench.py --rounds {a.rounds} --calls {a.calls} --jobs {a.jobs}"
    text = section(rows, scale, command)
    print(text)
    if a.no_write:
        return
    (ROOT / "results" / "python_bench.json").write_text(json.dumps({"command": command, "overhead": rows, "scaling": scale}, indent=1) + "\n")
    bench = ROOT / "results" / "BENCHMARKS.md"
    md = bench.read_text()
    if BEGIN in md:
        head, rest = md.split(BEGIN, 1)
        md = head + text + rest.split(END, 1)[1]
    else:
        # After the lead section (the targets of scripts/peers.py), before the rest.
        title, _, rest = md.partition("\n## ")
        lead, _, tail = rest.partition("\n## ")
        md = title + "\n## " + lead + "\n" + text + "\n\n## " + tail
    bench.write_text(md)


if __name__ == "__main__":
    main()
