"""A sweep over robot widths and safety distances with a process pool: the success rate
and the physics clearance of each setting, plotted with matplotlib.

    python examples/python/sweep.py [--trials 20] [--out sweep.png]

Each cell of the sweep is one `smoothpath.experiment` call (seeded: the same command
gives the same numbers); the cells run in parallel worker processes, each using one
thread.
"""

from __future__ import annotations

import argparse
import itertools
from concurrent.futures import ProcessPoolExecutor
from typing import Any, Dict, List, Tuple

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import smoothpath as sp  # noqa: E402

WIDTHS = [0.3, 0.4, 0.5]  # metres (the length is 0.5 m)
SAFETIES = [0.02, 0.05, 0.10]  # metres

Cell = Tuple[float, float]


def run_cell(args: Tuple[sp.World, float, float, int]) -> Dict[str, Any]:
    """One setting: the share of trials with a plan proven safe, and the smallest
    physics clearance of the smoothed paths driven."""
    world, width, safety, trials = args
    robot = sp.Robot(length=0.5, width=width)
    records = sp.experiment(world, trials=trials, seed=1, safety=safety, robot=robot, baseline=False, threads=1)
    solved = [r for r in records if r["ok"]]
    clearances = [run["min_clearance"] for r in solved for run in r["runs"] if run["path"] == "smoothed"]
    return {
        "width": width,
        "safety": safety,
        "success": len(solved) / len(records),
        "min_clearance": min(clearances) if clearances else float("nan"),
    }


def sweep(world: sp.World, trials: int, workers: int) -> List[Dict[str, Any]]:
    cells = [(world, w, s, trials) for w, s in itertools.product(WIDTHS, SAFETIES)]
    with ProcessPoolExecutor(max_workers=workers) as pool:
        return list(pool.map(run_cell, cells))


def plot(rows: List[Dict[str, Any]], path: str) -> None:
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    for s in SAFETIES:
        mine = [r for r in rows if r["safety"] == s]
        a.plot([r["width"] for r in mine], [100 * r["success"] for r in mine], marker="o", label=f"D_s = {s:.2f} m")
        b.plot([r["width"] for r in mine], [1000 * r["min_clearance"] for r in mine], marker="o", label=f"D_s = {s:.2f} m")
        b.axhline(1000 * s, color=a.lines[-1].get_color(), linestyle=":", linewidth=1)
    a.set(xlabel="robot width, m", ylabel="plans proven safe, %", title="success")
    b.set(xlabel="robot width, m", ylabel="smallest physics clearance, mm", title="clearance (dotted: D_s)")
    for ax in (a, b):
        ax.grid(alpha=0.3)
        ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=100)


def report(rows: List[Dict[str, Any]], path: str) -> None:
    """Prints each cell, checks the safety pipeline's promise (every accepted plan keeps
    D_s when driven) and plots the sweep into `path`."""
    for r in rows:
        print(f"width {r['width']:.2f} m, D_s {r['safety']:.2f} m: {100 * r['success']:.0f} % safe, min clearance {1000 * r['min_clearance']:.1f} mm")
        assert not r["min_clearance"] < r["safety"], r
    plot(rows, path)
    print(f"wrote {path}")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--world", default="clutter")
    p.add_argument("--trials", type=int, default=20)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--out", default="sweep.png")
    a = p.parse_args()
    world = sp.World.builtin(a.world) if a.world in ("paper_office", "clutter", "maze", "large_office") else sp.World.load(a.world)
    report(sweep(world, a.trials, a.workers), a.out)


if __name__ == "__main__":
    main()
