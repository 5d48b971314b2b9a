"""The package against oracles it does not contain: shapely's geometry for the footprint
clearance of returned trajectories, the CLI's `plan --json` and `experiment` records for
the same query and seed, and the records of 1 and 2 threads."""

from __future__ import annotations

import json
import math
import multiprocessing
import pickle

import numpy as np
import pytest
from shapely.geometry import Point as ShapelyPoint
from shapely.geometry import Polygon, box
from shapely.strtree import STRtree

import smoothpath as sp
from conftest import canonical, records, untimed


def obstacle_tree(world: sp.World):
    """The blocked cells of `world` as shapely boxes (world frame, yaw 0) and the map's
    outline, from `to_array()` alone."""
    a = world.to_array()
    ox, oy, yaw = world.origin
    assert yaw == 0.0
    r = world.resolution
    rows, cols = np.nonzero(a != 0)
    boxes = [box(ox + i * r, oy + j * r, ox + (i + 1) * r, oy + (j + 1) * r) for j, i in zip(rows, cols)]
    outline = box(ox, oy, ox + world.width * r, oy + world.height * r)
    return STRtree(boxes), boxes, outline


def footprint(robot: sp.Robot, x: float, y: float, theta: float) -> Polygon:
    c, s = math.cos(theta), math.sin(theta)
    hl, hw = robot.length / 2, robot.width / 2
    return Polygon([(x + c * u - s * v, y + s * u + c * v) for u, v in [(hl, hw), (-hl, hw), (-hl, -hw), (hl, -hw)]])


def clearance(tree, boxes, outline, poly: Polygon) -> float:
    """Distance of the footprint to the nearest blocked cell and to the map edge
    (negative when it overlaps a cell, as the library's signed clearance)."""
    near = tree.query_nearest(poly, return_distance=True)
    d = float(near[1][0]) if len(near[1]) else math.inf
    edge = outline.exterior.distance(poly) if outline.contains(poly) else 0.0
    return min(d, edge)


@pytest.mark.parametrize("world_name,start,goal,seed", [
    ("paper_office", (1.0, 3.0), (8.0, 8.0), 5),
    ("clutter", (6.9, 1.6), (3.2, 9.5), 2),
    ("maze", (9.5, 6.8), (5.4, 7.2), 3),
])
def test_trajectory_clearance_against_shapely(world_name, start, goal, seed):
    world = sp.World.builtin(world_name)
    planner = sp.Planner(world, safety=0.05)
    plan = planner.plan(start, goal, seed=seed)
    run = planner.simulation().follow(plan)
    tree, boxes, outline = obstacle_tree(world)
    robot = planner.robot
    traj = run.trajectory
    # Every 5th pose and the last: none is closer than the run's minimum; the pose the run
    # reports as its minimum has shapely's distance equal to it.
    seen = [clearance(tree, boxes, outline, footprint(robot, *traj[k, 1:4])) for k in list(range(0, len(traj), 5)) + [len(traj) - 1]]
    # The trajectory is stored as simulated (f32 poses); 1e-6 covers their rounding.
    assert min(seen) >= run.min_clearance - 1e-6
    x, y, th = run.to_dict()["min_clearance_pose"]
    at_min = clearance(tree, boxes, outline, footprint(robot, x, y, th))
    assert abs(at_min - run.min_clearance) < 5e-6, (at_min, run.min_clearance)
    assert run.min_clearance >= 0.05 and run.contacts == 0


@pytest.mark.parametrize("args", [
    ("--world", "paper_office", "--start", "1,3", "--goal", "8,8", "--seed", "5"),
    ("--world", "paper_office", "--start", "1,3", "--goal", "8,8", "--seed", "5", "--safety", "0.05"),
    ("--world", "clutter", "--start", "6.9,1.6", "--goal", "3.2,9.5", "--seed", "7", "--safety", "0.05", "--optimise"),
    ("--world", "maze", "--start", "9.5,6.8", "--goal", "5.4,7.2", "--seed", "2", "--shortcut", "--rdp-tolerance", "0.05"),
])
def test_plan_to_dict_is_the_cli_record(cli, args):
    kw: dict = {}
    flags = list(args)
    world = sp.World.builtin(flags[flags.index("--world") + 1])
    start = tuple(float(v) for v in flags[flags.index("--start") + 1].split(","))
    goal = tuple(float(v) for v in flags[flags.index("--goal") + 1].split(","))
    seed = int(flags[flags.index("--seed") + 1])
    safety = float(flags[flags.index("--safety") + 1]) if "--safety" in flags else None
    if "--shortcut" in flags:
        kw["shortcut"] = True
    if "--rdp-tolerance" in flags:
        kw["rdp_tolerance"] = float(flags[flags.index("--rdp-tolerance") + 1])
    plan = sp.Planner(world, safety=safety, optimise="--optimise" in flags, **kw).plan(start, goal, seed=seed)
    ours = plan.to_dict()
    theirs = json.loads(cli("plan", *args, "--json", "-"))
    assert canonical(ours) == canonical(theirs)
    # And the JSON text itself, timing aside, byte for byte.
    text = json.loads(plan.to_json())
    assert json.dumps(untimed(text), sort_keys=True) == json.dumps(untimed(theirs), sort_keys=True)


def test_plan_on_a_map_file_is_the_cli_record(cli, maps):
    path = str(maps / "ros" / "turtlebot3_world.yaml")
    world = sp.World.load(path)
    plan = sp.Planner(world, safety=0.05).plan((-1.5, -0.5), (1.5, 0.5), seed=3)
    theirs = json.loads(cli("plan", "--world", path, "--start=-1.5,-0.5", "--goal", "1.5,0.5", "--seed", "3", "--safety", "0.05", "--json", "-"))
    assert canonical(plan.to_dict()) == canonical(theirs)


def test_experiment_records_are_the_cli_records(cli, tmp_path):
    out = tmp_path / "cli"
    cli("experiment", "--world", "clutter", "--trials", "8", "--seed", "4", "--safety", "0.05", "--out", str(out))
    theirs = records(out / "trials.jsonl")
    ours = sp.experiment(sp.World.builtin("clutter"), trials=8, seed=4, safety=0.05)
    assert [canonical(r) for r in ours] == [canonical(r) for r in theirs]


def test_one_and_two_threads_give_the_same_records():
    w = sp.World.builtin("maze")
    one = sp.experiment(w, trials=12, seed=9, safety=0.05, threads=1)
    two = sp.experiment(w, trials=12, seed=9, safety=0.05, threads=2)
    assert [canonical(r) for r in one] == [canonical(r) for r in two]


def test_pickle_round_trips():
    world = sp.World.builtin("clutter")
    robot = sp.Robot(length=0.6, width=0.35, max_speed=0.4)
    ctrl = sp.PurePursuit(lookahead_dist=0.45, heading="tangent")
    planner = sp.Planner(world, robot=robot, controller=ctrl, safety=0.05)
    plan = planner.plan((6.9, 1.6), (3.2, 9.5), seed=4)
    run = planner.simulation().follow(plan)
    for obj in [world, robot, ctrl, plan, run]:
        again = pickle.loads(pickle.dumps(obj))
        assert type(again) is type(obj)
    w2 = pickle.loads(pickle.dumps(world))
    assert w2.world_hash == world.world_hash and w2.semantics == world.semantics
    assert pickle.loads(pickle.dumps(robot)) == robot and pickle.loads(pickle.dumps(ctrl)) == ctrl
    p2 = pickle.loads(pickle.dumps(plan))
    assert p2.to_json() == plan.to_json() and np.array_equal(p2.smoothed, plan.smoothed)
    r2 = pickle.loads(pickle.dumps(run))
    assert np.array_equal(r2.trajectory, run.trajectory)  # exact, not the JSON's 1e-6
    assert r2.to_dict() == run.to_dict()
    assert all(np.array_equal(r2.telemetry[k], v) for k, v in run.telemetry.items())
    # A pickled plan drives the same run.
    assert np.array_equal(planner.simulation().follow(p2).trajectory, run.trajectory)


def _plan_in_child(args):
    world, robot, seed = args
    plan = sp.Planner(world, robot=robot, safety=0.05).plan((6.9, 1.6), (3.2, 9.5), seed=seed)
    return plan


def test_objects_cross_process_boundaries():
    world = sp.World.builtin("clutter")
    robot = sp.Robot()
    ctx = multiprocessing.get_context("spawn")
    with ctx.Pool(2) as pool:
        plans = pool.map(_plan_in_child, [(world, robot, s) for s in (1, 2)])
    here = [_plan_in_child((world, robot, s)) for s in (1, 2)]
    assert [canonical(p.to_dict()) for p in plans] == [canonical(p.to_dict()) for p in here]


L_SHAPE = [(0.3, -0.2), (0.3, 0.0), (0.1, 0.0), (0.1, 0.2), (-0.3, 0.2), (-0.3, -0.2)]


def outline(robot: sp.Robot, x: float, y: float, theta: float) -> Polygon:
    """The footprint at a pose from its own vertices (robot frame), by numpy."""
    v = robot.footprint
    c, s = math.cos(theta), math.sin(theta)
    return Polygon([(x + c * u - s * w, y + s * u + c * w) for u, w in v])


def test_polygon_and_round_robots_against_shapely():
    # A 0.6 × 0.4 m base with a 0.2 × 0.2 m bay: shapely's area 0.2 m², the outline as
    # given (counter-clockwise), and the library's outline at a pose is shapely's.
    r = sp.Robot(footprint=L_SHAPE, max_speed=0.4)
    assert np.array_equal(r.footprint, np.array(L_SHAPE))
    assert (r.length, r.width, r.robot_radius) == (0.6, 0.4, None)
    assert math.isclose(Polygon(r.footprint).area, 0.2)
    assert math.isclose(r.inscribed_radius, 0.1) and math.isclose(r.circumscribed_radius, math.hypot(0.3, 0.2))
    theirs = outline(r, 2.0, 3.0, 0.7)
    ours = Polygon(r.corners(2.0, 3.0, 0.7))
    assert ours.symmetric_difference(theirs).area < 1e-12 and math.isclose(ours.area, 0.2)
    # Clockwise as some Nav2 files write it: stored counter-clockwise, the same shape.
    cw = sp.Robot(footprint=np.array(L_SHAPE[::-1]))
    assert Polygon(cw.footprint).exterior.is_ccw and Polygon(cw.footprint).equals(Polygon(L_SHAPE))
    c = sp.Robot(robot_radius=0.22)
    assert (c.robot_radius, c.footprint, c.inscribed_radius, c.circumscribed_radius) == (0.22, None, 0.22, 0.22)
    for robot in (r, cw, c):
        assert pickle.loads(pickle.dumps(robot)) == robot
    with pytest.raises(sp.ParamError, match="vertex 2"):
        sp.Robot(footprint=[(0.0, 0.0), (0.4, 0.4), (0.4, 0.0), (0.0, 0.3)])  # a bow tie
    with pytest.raises(sp.ParamError, match="not both"):
        sp.Robot(footprint=L_SHAPE, robot_radius=0.2)
    with pytest.raises(sp.ParamError, match="vertex 1"):
        sp.Robot(footprint=[(0.0, 0.0), (1.0, 2.0, 3.0), (0.0, 1.0)])


@pytest.mark.parametrize("shape", [{"footprint": L_SHAPE}, {"robot_radius": 0.22}])
def test_an_l_and_a_round_robot_drive_clear_by_shapely(shape):
    world = sp.World.builtin("paper_office")
    robot = sp.Robot(**shape)
    planner = sp.Planner(world, robot=robot, safety=0.05)
    plan = planner.plan((1.0, 3.0), (8.0, 8.0), seed=5)
    run = planner.simulation().follow(plan)
    tree, boxes, edge = obstacle_tree(world)
    traj = run.trajectory
    seen = []
    for k in list(range(0, len(traj), 5)) + [len(traj) - 1]:
        x, y, th = traj[k, 1:4]
        if robot.footprint is not None:
            seen.append(clearance(tree, boxes, edge, outline(robot, x, y, th)))
        else:
            # The disc: the centre's distance to the nearest cell less the radius.
            centre = ShapelyPoint(x, y)
            d = float(tree.query_nearest(centre, return_distance=True)[1][0])
            seen.append(min(d, edge.exterior.distance(centre)) - 0.22)
    assert min(seen) >= run.min_clearance - 1e-6
    assert run.min_clearance >= 0.05 and run.contacts == 0 and run.reached_goal


def test_read_nav2_gives_the_bringup_robot(tmp_path):
    import pathlib
    fixture = pathlib.Path(__file__).resolve().parents[2] / "tests" / "fixtures" / "nav2" / "nav2_params.yaml"
    with pytest.warns(UserWarning, match="not Regulated Pure Pursuit"):
        robot, ctrl = sp.read_nav2(fixture)
    # nav2_bringup: robot_radius 0.22; velocity_smoother max_velocity [0.5, 0, 2.0],
    # max_accel [3.0, 0, 3.5]; general_goal_checker xy_goal_tolerance 0.25.
    assert (robot.robot_radius, robot.max_speed, robot.max_turn_rate, robot.max_accel) == (0.22, 0.5, 2.0, 3.0)
    assert robot.max_angular_accel == 3.5
    assert ctrl.to_dict()["goal_tolerance"] == 0.25
    bad = tmp_path / "bad.yaml"
    bad.write_text("local_costmap:\n  local_costmap:\n    ros__parameters:\n      robot_radius: nope\n")
    with pytest.raises(sp.ParamError, match="local_costmap.local_costmap.ros__parameters.robot_radius"):
        sp.read_nav2(bad)


def test_an_angular_acceleration_limit_holds_in_physics():
    # The body's recorded headings (rapier, f32): |Δω| / dt within the limit, where the
    # unlimited robot turns 0 → 2 rad/s in one step at the raw path's corners.
    world = sp.World.builtin("paper_office")
    plan = sp.Planner(world).plan((1.0, 3.0), (8.0, 8.0), seed=5)
    peaks = []
    assert sp.Robot().max_angular_accel == 3.2  # Nav2's default
    for robot in (sp.Robot(max_angular_accel=None), sp.Robot()):
        run = sp.Simulation(world, robot, sp.Controller(speed_smoothing_time=0.1)).follow(plan.raw)
        assert sp.Controller(speed_smoothing_time=0.1).to_dict()["speed_smoothing_time"] == 0.1
        t = run.trajectory
        dt = float(t[1, 0] - t[0, 0])
        w = np.diff(np.unwrap(t[:, 3])) / dt
        peaks.append(float(np.max(np.abs(np.diff(w))) / dt))
        assert run.reached_goal
        # The binding's measure agrees with the differences taken here.
        assert abs(run.smoothness()["peak_angular_accel"] - peaks[-1]) < 1e-6
    assert peaks[0] > 100.0 and peaks[1] <= 3.21, peaks
