#!/usr/bin/env python3
"""Summarises results/robots.sh: one row per robot and world, read from each
experiment's comparison.md (the safety row), beside the rectangle's results/safety/."""
import pathlib
import re
import sys

WORLDS = ["paper_office", "clutter", "maze", "large_office"]
ROBOTS = [
    ("rectangle 0.5 × 0.3 m (default)", None),
    ("off-centre polygon 0.6 × 0.4 m, centre 0.1 m behind the centroid", "off_centre"),
    ("circle r = 0.22 m", "circle_0.22"),
    ("non-convex L 0.6 × 0.4 m, 0.2 × 0.2 m bay", "l_shape"),
]


def cells(line):
    """A Markdown row's cells; an escaped pipe (`\\|`) stays inside its cell."""
    return [c.strip() for c in re.split(r"(?<!\\)\|", line.strip().strip("|"))]


def safety_row(path):
    """The comparison table's header and safety row as {column: cell}."""
    lines = [l for l in path.read_text().splitlines() if l.startswith("|")]
    head = cells(lines[0])
    for line in lines[2:]:
        row = cells(line)
        if row[0] == "safety":
            return dict(zip(head, row))
    raise SystemExit(f"{path}: no safety row")


def main():
    robots, rect = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
    cols = [
        "Success",
        "Contacts",
        "Physics clearance min / p5 / median (mm)",
        "Predicted clearance min (mm)",
        "Max \\|physics − predicted\\| (mm)",
        "Plan time median / p90 (ms)",
    ]
    print("# The safety pipeline per robot (`bash results/robots.sh`)\n")
    print(
        "1000 trials per built-in world, D_s = 0.05 m, tracking tolerance 0.02 m, margin "
        "5 mm, regulated pure pursuit, heading planned; each run asserted with "
        "`--require-clearance 0.05 --max-contacts 0`. The rectangle's rows are "
        "`results/safety/` (made by `results/regenerate.sh`). Folders: "
        "`results/robots/<robot>/<world>/`.\n"
    )
    print("| Robot | World | " + " | ".join(cols) + " |")
    print("|---|---|" + "---:|" * len(cols))
    for name, folder in ROBOTS:
        for w in WORLDS:
            base = rect / w if folder is None else robots / folder / w
            row = safety_row(base / "comparison.md")
            print(f"| {name} | {w} | " + " | ".join(row[c] for c in cols) + " |")


main()
