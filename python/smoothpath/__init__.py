"""smoothpath: smooth, collision-free paths for a holonomic robot, with a safety distance
proven for the controller that drives them, checked in rapier2d physics.

Units are metres, radians and seconds; coordinates are in the map's world frame (ROS
map_server, REP 103). Arrays are numpy ``float64``: paths ``(N, 2)`` of x, y.

>>> import smoothpath as sp
>>> world = sp.World.builtin("paper_office")
>>> planner = sp.Planner(world, safety=0.05)
>>> plan = planner.plan((1.0, 3.0), (8.0, 8.0), seed=5)
>>> run = planner.simulation().follow(plan)
>>> run.check(min_clearance=0.05, max_contacts=0)
"""

from __future__ import annotations

from typing import Any

from . import errors
from ._smoothpath import (
    PIPELINE_PARAMS,
    Controller,
    Plan,
    Planner,
    Robot,
    Run,
    Simulation,
    World,
    __version__,
    experiment,
    read_nav2,
)
from .errors import (
    BatchError,
    BlockedEnd,
    BudgetExhausted,
    Error,
    InternalError,
    LimitsBroken,
    MapError,
    NoPath,
    ParamError,
    PlanError,
    SimError,
    Unsafe,
)

# Nav2's Regulated Pure Pursuit names that differ from ours: Nav2's `lookahead_time`
# is the scaled lookahead's time (ours is `velocity_lookahead_time`; our own
# `lookahead_time` adds L + v·t and is reachable through `Controller`).
_NAV2_NAMES = {
    "lookahead_dist": "lookahead",
    "lookahead_time": "velocity_lookahead_time",
}


def PurePursuit(**params: Any) -> Controller:
    """Regulated pure pursuit (the default controller) with parameters under Nav2's
    names: ``lookahead_dist``, ``lookahead_time``, ``min_lookahead_dist``,
    ``max_lookahead_dist``, ``use_velocity_scaled_lookahead_dist``,
    ``regulated_linear_scaling_min_radius``, ``regulated_linear_scaling_min_speed``,
    ``approach_velocity_scaling_dist``, ``min_approach_linear_velocity`` (metres,
    seconds, m/s), and any other :class:`Controller` keyword (``heading``, ``dt``, …)."""
    named = {_NAV2_NAMES.get(k, k): v for k, v in params.items()}
    return Controller(steering="pure-pursuit", **named)


def Tangent(**params: Any) -> Controller:
    """The tangent-following law (feed-forward along the path plus a lateral
    correction), with any :class:`Controller` keyword."""
    return Controller(steering="tangent", **params)


__all__ = [
    "PIPELINE_PARAMS",
    "BatchError",
    "BlockedEnd",
    "BudgetExhausted",
    "Controller",
    "Error",
    "InternalError",
    "LimitsBroken",
    "MapError",
    "NoPath",
    "ParamError",
    "Plan",
    "PlanError",
    "Planner",
    "PurePursuit",
    "Robot",
    "Run",
    "Simulation",
    "SimError",
    "Tangent",
    "Unsafe",
    "World",
    "__version__",
    "errors",
    "experiment",
    "read_nav2",
]
