"""Bad input raises the library's typed errors with its message: never a panic, a hang
or a result made of garbage. The same classes of bad input as the CLI's tests."""

from __future__ import annotations

import math

import numpy as np
import pytest

import smoothpath as sp
from smoothpath import _smoothpath

W = sp.World.builtin("paper_office")
BAD_NUMBERS = [math.nan, math.inf, -math.inf, -1e300]


def test_the_error_hierarchy():
    for cls in [sp.MapError, sp.ParamError, sp.PlanError, sp.SimError, sp.LimitsBroken, sp.BatchError, sp.InternalError]:
        assert issubclass(cls, sp.Error)
    assert issubclass(sp.Error, ValueError)
    assert issubclass(sp.BudgetExhausted, sp.NoPath) and issubclass(sp.NoPath, sp.PlanError)
    assert issubclass(sp.Unsafe, sp.PlanError) and issubclass(sp.BlockedEnd, sp.PlanError)


@pytest.mark.parametrize("key", ["length", "width", "max_speed", "max_accel", "max_turn_rate"])
@pytest.mark.parametrize("bad", BAD_NUMBERS + [0.0, -1.0])
def test_robot_numbers(key, bad):
    with pytest.raises(sp.ParamError) as e:
        sp.Robot(**{key: bad})
    assert e.value.name.startswith(("robot_", "max_"))


NUMERIC_PIPELINE = ["inflation_radius", "step", "threshold", "rdp_tolerance", "t_end", "t_step", "tracking_tolerance"]


@pytest.mark.parametrize("key", NUMERIC_PIPELINE)
@pytest.mark.parametrize("bad", BAD_NUMBERS)
def test_pipeline_numbers(key, bad):
    with pytest.raises(sp.ParamError):
        sp.Planner(W, safety=0.05, **{key: bad})


@pytest.mark.parametrize("bad", BAD_NUMBERS + [-0.01])
def test_safety_distance(bad):
    with pytest.raises(sp.ParamError):
        sp.Planner(W, safety=bad)


CONTROLLER_NUMBERS = ["lookahead", "velocity_lookahead_time", "min_lookahead_dist", "max_lookahead_dist", "goal_tolerance", "heading_gain", "lateral_gain", "dt", "stall_time", "prediction_margin"]


@pytest.mark.parametrize("key", CONTROLLER_NUMBERS)
def test_controller_numbers(key):
    for bad in [math.nan, -1.0, math.inf]:
        with pytest.raises(sp.ParamError):
            sp.Planner(W, safety=0.05, controller=sp.Controller(**{key: bad}))


@pytest.mark.parametrize("key", NUMERIC_PIPELINE + ["max_speed", "max_accel"])
def test_huge_numbers_are_refused_or_planned_never_a_crash(key):
    try:
        if key.startswith("max_"):
            sp.Planner(W, robot=sp.Robot(**{key: 1e300})).plan((1.0, 3.0), (8.0, 8.0))
        else:
            sp.Planner(W, **{key: 1e300}).plan((1.0, 3.0), (8.0, 8.0))
    except sp.Error:
        pass


def test_unknown_and_mistyped_keywords():
    with pytest.raises(sp.ParamError, match="max_iteration"):
        sp.Planner(W, max_iteration=10)
    with pytest.raises(sp.ParamError, match="lookahed"):
        sp.Controller(lookahed=0.4)
    with pytest.raises(sp.ParamError):
        sp.Controller(steering="bicycle")
    with pytest.raises(sp.ParamError):
        sp.Controller(lookahead="far")
    with pytest.raises(sp.ParamError):
        sp.Planner(W, inflation="hexagon")
    with pytest.raises(sp.ParamError):
        sp.Planner(W, max_iterations=-5)
    with pytest.raises(sp.ParamError):
        sp.Planner(W, heading_preview=0.1)  # a controller field, not the pipeline's
    with pytest.raises(sp.ParamError):
        sp.experiment(W, trials=1, threads=10_000)
    with pytest.raises(sp.ParamError):
        sp.experiment(W, trials=1, min_distance=math.nan)


def test_bad_maps(tmp_path):
    with pytest.raises(sp.MapError, match="nope.yaml"):
        sp.World.load(tmp_path / "nope.yaml")
    (tmp_path / "garbage.yaml").write_text("image: [unclosed\n")
    with pytest.raises(sp.MapError, match="garbage.yaml"):
        sp.World.load(tmp_path / "garbage.yaml")
    (tmp_path / "noimage.yaml").write_text("image: missing.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.2\n")
    with pytest.raises(sp.MapError, match="missing.pgm"):
        sp.World.load(tmp_path / "noimage.yaml")
    (tmp_path / "bad.map").write_text("type octile\nheight 99999999\nwidth 99999999\nmap\n")
    with pytest.raises(sp.MapError):
        sp.World.load(tmp_path / "bad.map")
    (tmp_path / "empty").mkdir()
    with pytest.raises(sp.MapError):
        sp.World.load(tmp_path / "empty")
    with pytest.raises(sp.MapError, match="built-in"):
        sp.World.builtin("paper_ofice")
    with pytest.raises(sp.ParamError):
        sp.World.load(tmp_path / "x.yaml", unknown="maybe")
    with pytest.raises(sp.ParamError):
        sp.World.load(tmp_path / "x.yaml", lethal_threshold=0)


def test_bad_arrays():
    with pytest.raises(sp.ParamError, match="occupancy"):
        sp.World.from_array(np.full((4, 4), 101), 0.1)
    with pytest.raises(sp.ParamError):
        sp.World.from_array(np.zeros((4, 4)), math.nan)
    with pytest.raises(sp.ParamError):
        sp.World.from_array(np.zeros((4, 4)), 0.1, (math.inf, 0.0, 0.0))
    with pytest.raises(sp.ParamError):
        sp.World.from_array(np.zeros((0, 4)), 0.1)
    with pytest.raises((sp.ParamError, TypeError)):
        sp.World.from_array(np.zeros((2, 2, 2)), 0.1)


def test_bad_paths_to_follow():
    sim = sp.Simulation(W)
    with pytest.raises(sp.SimError, match="empty"):
        sim.follow(np.zeros((0, 2)))
    with pytest.raises(sp.SimError, match="not finite"):
        sim.follow(np.array([[1.0, 3.0], [math.nan, 3.0]]))
    with pytest.raises(sp.SimError, match="outside the map"):
        sim.follow(np.array([[1.0, 3.0], [50.0, 3.0]]))
    with pytest.raises(sp.SimError):
        sim.follow(np.array([[1.0, 3.0, 0.0], [4.0, 3.0, math.inf]]))
    with pytest.raises(sp.ParamError, match="shape"):
        sim.follow(np.zeros((3, 5)))
    with pytest.raises(sp.ParamError):
        sim.follow("a path")


def test_planning_failures_are_typed():
    planner = sp.Planner(W)
    with pytest.raises(sp.BlockedEnd, match="outside the map") as e:
        planner.plan((-1.0, 3.0), (8.0, 8.0))
    assert e.value.termination == "failed" and e.value.failure["kind"] == "start_outside"
    with pytest.raises(sp.BudgetExhausted) as b:
        sp.Planner(W, max_iterations=3).plan((1.0, 3.0), (8.0, 8.0))
    assert (b.value.budget, b.value.iterations, b.value.termination) == ("iterations", 3, "iterations")
    assert "raise max_iterations" in str(b.value)  # the keyword, not the CLI flag
    with pytest.raises(sp.BudgetExhausted) as n:
        sp.Planner(W, max_nodes=5).plan((1.0, 3.0), (8.0, 8.0))
    assert n.value.budget == "nodes" and n.value.nodes == 5
    with pytest.raises(sp.PlanError):
        planner.plan((math.nan, 3.0), (8.0, 8.0))


def test_unsafe_names_both_causes(cli, maps, tmp_path):
    # Trial 11 of the committed results/real_maps/hospital set (tests/failure_shape.rs):
    # the disc-based rounds fail, then the SE(2) fallback's budget runs out.
    path = str(maps / "ros" / "hospital.yaml")
    start, goal, seed = (7.773244305905911, 10.25796407145818), (-13.118607922610199, 16.647491928640395), 453629437536120477
    with pytest.raises(sp.Unsafe) as e:
        sp.Planner(sp.World.load(path), safety=0.05).plan(start, goal, seed=seed)
    err = e.value
    assert isinstance(err.primary, sp.Unsafe) and err.primary.reason
    assert isinstance(err.fallback, sp.BudgetExhausted) and err.fallback.budget == "expansions"
    assert err.fallback.expansions > 0 and err.termination == "failed"
    assert str(err) == f"no path keeps the safety distance: {err.primary.reason}; the SE(2) fallback: {err.fallback}"
    # The same failure record as `plan --json` writes.
    out = tmp_path / "plan.json"
    try:
        cli("plan", "--world", path, "--start", f"{start[0]},{start[1]}", f"--goal={goal[0]},{goal[1]}", "--seed", str(seed), "--safety", "0.05", "--json", str(out))
    except AssertionError:
        pass  # exit 1, with its record written
    record = __import__("json").loads(out.read_text())
    assert record["failure"] == err.failure
    # The budget's remedy names the CLI's flag there and the keyword here.
    assert "(raise --se2-max-expansions)" in record["error"]
    assert str(err).endswith("(raise se2_max_expansions)")
    assert record["error"].replace("--se2-max-expansions", "se2_max_expansions") == str(err)


def test_limits_broken_lists_every_limit():
    planner = sp.Planner(W, safety=0.05)
    run = planner.simulation().follow(planner.plan((1.0, 3.0), (8.0, 8.0), seed=5))
    with pytest.raises(sp.LimitsBroken) as e:
        run.check(min_clearance=10.0, max_contacts=0)
    assert [v["limit"] for v in e.value.violations] == ["min_clearance"]
    assert e.value.violations[0]["value"] == run.min_clearance
    with pytest.raises(sp.ParamError):
        run.check(min_clearance=math.nan)


@pytest.mark.parametrize("detach", [False, True])
def test_a_rust_panic_is_an_internal_error(detach):
    with pytest.raises(sp.InternalError, match="test panic"):
        _smoothpath._panic_for_test(detach)
    # The interpreter and the library go on working.
    assert sp.Planner(W).plan((1.0, 3.0), (8.0, 8.0)).collision_free
