"""The pytest a user writes: load their map, plan with a 5 cm safety distance, drive
the plan in physics with their controller, and assert clearance and contacts.

    pytest examples/python/test_my_path.py

The map here is one of the built-in worlds so the example runs anywhere; point
``MAP`` at your own map_server YAML (or a ROS 2 bag) and ``QUERIES`` at your poses.
"""

from __future__ import annotations

from typing import Tuple

import pytest

import smoothpath as sp

MAP = "paper_office"
SAFETY = 0.05  # metres: what the footprint must keep from every obstacle
Query = Tuple[Tuple[float, float], Tuple[float, float], int]
QUERIES: list[Query] = [
    ((1.0, 3.0), (8.0, 8.0), 5),
    ((5.3, 6.5), (5.0, 1.8), 1),
]


@pytest.fixture(scope="module")
def planner() -> sp.Planner:
    world = sp.World.builtin(MAP)  # or sp.World.load("my_map.yaml")
    robot = sp.Robot(length=0.5, width=0.3, max_speed=0.5)
    controller = sp.PurePursuit(lookahead_dist=0.5, min_lookahead_dist=0.1, max_lookahead_dist=0.9)
    return sp.Planner(world, robot=robot, controller=controller, safety=SAFETY)


@pytest.mark.parametrize("start,goal,seed", QUERIES)
def test_path_keeps_5cm_under_pure_pursuit(planner: sp.Planner, start: Tuple[float, float], goal: Tuple[float, float], seed: int) -> None:
    plan = planner.plan(start, goal, seed=seed)
    verdict = plan.safety
    assert verdict is not None and verdict["met"]
    assert verdict["proven_clearance"] >= SAFETY

    run = planner.simulation().follow(plan)
    assert run.reached_goal
    run.check(min_clearance=SAFETY, max_contacts=0)  # raises sp.LimitsBroken otherwise


def test_an_unreachable_goal_is_refused(planner: sp.Planner) -> None:
    with pytest.raises(sp.BlockedEnd):
        planner.plan((1.0, 3.0), (-5.0, 3.0))
