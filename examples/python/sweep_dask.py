"""The sweep of `sweep.py` on Dask distributed: the engine to move to when one machine
is not enough. Here a `LocalCluster` of two worker processes; on a cluster, pass its
scheduler's address (`--scheduler tcp://host:8786`). Worlds and robots pickle, so they
are shipped to the workers like any other argument.

    python examples/python/sweep_dask.py [--trials 10] [--scheduler ADDRESS]
"""

from __future__ import annotations

import argparse
import itertools
from typing import Any, Dict, List, Optional

from dask.distributed import Client, LocalCluster

import smoothpath as sp
from sweep import SAFETIES, WIDTHS, report, run_cell


def sweep(client: Client, world: sp.World, trials: int) -> List[Dict[str, Any]]:
    remote_world = client.scatter(world, broadcast=True)  # one copy per worker
    futures = [client.submit(run_cell, (remote_world, w, s, trials)) for w, s in itertools.product(WIDTHS, SAFETIES)]
    rows: List[Dict[str, Any]] = client.gather(futures)
    return rows


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--world", default="clutter")
    p.add_argument("--trials", type=int, default=10)
    p.add_argument("--scheduler", default=None, help="a Dask scheduler's address (default: a 2-worker LocalCluster)")
    p.add_argument("--out", default="sweep_dask.png")
    a = p.parse_args()
    world = sp.World.builtin(a.world)
    cluster: Optional[LocalCluster] = None
    if a.scheduler is None:
        cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    with Client(a.scheduler or cluster) as client:
        rows = sweep(client, world, a.trials)
    if cluster is not None:
        cluster.close()
    # The same seeded numbers as the process pool gives for the same cells.
    report(rows, a.out)


if __name__ == "__main__":
    main()
