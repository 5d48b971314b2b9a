"""Every entry point of the package, on built-in worlds and the third-party maps."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import smoothpath as sp
from conftest import records


def test_builtin_worlds_and_arrays_round_trip():
    for name in ["paper_office", "clutter", "maze", "large_office"]:
        w = sp.World.builtin(name)
        a = w.to_array()
        assert a.dtype == np.int8 and a.shape == (w.height, w.width)
        assert set(np.unique(a)) <= {0, 100}
        again = sp.World.from_array(a, w.resolution, w.origin, name=name)
        assert again.world_hash == w.world_hash  # the same cells, scale and origin
        assert np.array_equal(again.to_array(), a)


def test_from_array_layout_is_nav_msgs():
    # Row 0 is the bottom row: a block in row 0, column 3 sits at y ∈ [0, r), x ∈ [3r, 4r).
    grid = np.zeros((20, 30), dtype=np.int8)
    grid[0, 3] = 100
    grid[5, :] = -1
    w = sp.World.from_array(grid, 0.1, (2.0, -1.0, 0.0))
    assert w.origin == (2.0, -1.0, 0.0)
    a = w.to_array()
    assert a[0, 3] == 100 and a[5, 7] == -1 and a[1, 3] == 0
    free = sp.World.from_array(grid, 0.1, unknown="free")
    assert free.to_array()[5, 7] == 0
    # Booleans block where True; values below the lethal threshold are free.
    assert sp.World.from_array(grid > 50, 0.1).to_array()[0, 3] == 100
    scaled = np.full((10, 10), 60)
    assert (sp.World.from_array(scaled, 0.1, lethal_threshold=50).to_array() == 100).all()
    assert (sp.World.from_array(scaled, 0.1).to_array() == 0).all()


def test_load_map_server_yaml_and_movingai(maps):
    w = sp.World.load(maps / "ros" / "turtlebot3_world.yaml")
    assert w.name == "turtlebot3_world" and math.isclose(w.resolution, 0.05)
    assert w.semantics["mode"] == "trinary"
    m = sp.World.load(maps / "movingai" / "arena.map", resolution=0.1)
    assert m.resolution == 0.1 and m.semantics["mode"] == "movingai"
    assert m.to_array().shape == (m.height, m.width)


def test_load_a_ros2_bag(cli, tmp_path):
    # A bag written by `plan --bag`; its /map is the built-in world's grid.
    bag = tmp_path / "bag"
    cli("plan", "--world", "clutter", "--start", "6.9,1.6", "--goal", "3.2,9.5", "--bag", str(bag))
    w = sp.World.load(bag)
    assert w.semantics["mode"] == "occupancy_grid"
    assert np.array_equal(w.to_array(), sp.World.builtin("clutter").to_array())


def test_robot_and_controllers():
    r = sp.Robot(length=0.6, width=0.4)
    assert (r.length, r.width) == (0.6, 0.4)
    assert math.isclose(r.circumscribed_radius, math.hypot(0.3, 0.2))
    c = r.corners(1.0, 2.0, math.pi / 2)
    assert c.shape == (4, 2)
    # Turned a quarter: the long axis along y.
    assert math.isclose(np.ptp(c[:, 1]), 0.6) and math.isclose(np.ptp(c[:, 0]), 0.4)
    pp = sp.PurePursuit(lookahead_dist=0.4, lookahead_time=0.8, min_lookahead_dist=0.2)
    d = pp.to_dict()
    assert d["steering"] == "pure-pursuit" and d["lookahead"] == 0.4
    assert d["velocity_lookahead_time"] == 0.8 and d["min_lookahead_dist"] == 0.2
    t = sp.Tangent(heading="tangent", dt=0.02)
    assert (t.steering, t.heading, t.to_dict()["dt"]) == ("tangent", "tangent", 0.02)
    assert sp.Controller() == sp.PurePursuit()


def test_paper_and_safety_plans():
    w = sp.World.builtin("paper_office")
    paper = sp.Planner(w).plan((1.0, 3.0), (8.0, 8.0), seed=42)
    assert paper.safety is None and paper.collision_free
    for name in ["raw", "pruned", "smoothed", "control"]:
        a = getattr(paper, name)
        assert a.dtype == np.float64 and a.ndim == 2 and a.shape[1] == 2
    assert np.allclose(paper.raw[0], (1.0, 3.0)) and np.allclose(paper.raw[-1], (8.0, 8.0))
    seg = np.diff(paper.smoothed, axis=0)
    assert math.isclose(paper.length, float(np.hypot(seg[:, 0], seg[:, 1]).sum()), rel_tol=1e-12)
    planner = sp.Planner(w, safety=0.05)
    safe = planner.plan((1.0, 3.0), (8.0, 8.0), seed=5)
    assert safe.safety is not None and safe.safety["met"]
    assert safe.safety["proven_clearance"] >= 0.05
    assert set(safe.timing) >= {"plan", "smooth", "verify", "total"}
    assert planner.safety == 0.05 and planner.robot == sp.Robot()
    opt = sp.Planner(w, optimise=True).plan((1.0, 3.0), (8.0, 8.0), seed=5)
    assert opt.length <= paper.length
    short = sp.Planner(w, shortcut=True, max_iterations=20000).plan((1.0, 3.0), (8.0, 8.0), seed=1)
    assert short.shortcut is not None and short.to_dict()["params"]["max_iterations"] == 20000


def test_simulation_of_plans_and_arrays():
    w = sp.World.builtin("paper_office")
    planner = sp.Planner(w, safety=0.05)
    plan = planner.plan((1.0, 3.0), (8.0, 8.0), seed=5)
    run = planner.simulation().follow(plan)
    assert run.reached_goal and run.contacts == 0 and run.min_clearance >= 0.05
    run.check(min_clearance=0.05, max_contacts=0)
    traj = run.trajectory
    assert traj.shape[1] == 4 and traj.shape[0] == run.to_dict()["steps"] + 1
    assert np.allclose(traj[-1, 1:3], (8.0, 8.0), atol=0.06)
    tel = run.telemetry
    assert set(tel) == {"t", "x", "y", "theta", "vx", "vy", "omega", "speed", "cross_track", "clearance", "in_contact", "progress"}
    assert all(len(v) == traj.shape[0] for v in tel.values())
    assert math.isclose(float(tel["clearance"].min()), run.min_clearance, abs_tol=1e-6)
    sim = sp.Simulation(w, sp.Robot(), sp.Tangent(heading="tangent"))
    polyline = plan.pruned  # the safety pipeline's pruned path: its footprint keeps D_s
    r2 = sim.follow(polyline)
    assert r2.reached_goal and r2.contacts == 0 and r2.to_dict()["path"] == "array"
    legs = np.diff(polyline, axis=0)
    headings = np.append(np.arctan2(legs[:, 1], legs[:, 0]), 0.0)
    r3 = sp.Simulation(w).follow(np.column_stack([polyline, headings]))  # with headings
    assert r3.reached_goal and r3.contacts == 0
    r4 = sim.follow(polyline.tolist())  # any array-like
    assert np.array_equal(r4.trajectory, r2.trajectory)


def test_experiment_records_and_result_set(tmp_path):
    w = sp.World.builtin("clutter")
    seen = []
    recs = sp.experiment(w, trials=6, seed=3, safety=0.05, progress=lambda done, total: seen.append((done, total)), out=tmp_path / "set")
    assert [r["trial"] for r in recs] == list(range(6))
    assert sorted(seen) == [(k, 6) for k in range(1, 7)]
    for name in ["trials.jsonl", "tables.md", "table2.csv", "physics.csv", "experiment.json", "comparison.md"]:
        assert (tmp_path / "set" / name).is_file(), name
    on_disk = records(tmp_path / "set" / "trials.jsonl")
    assert on_disk == recs
    meta = json.loads((tmp_path / "set" / "experiment.json").read_text())
    assert meta["experiment"]["trials"] == 6 and meta["summary"]
    paper = sp.experiment(w, trials=2, simulate=False, pairs=[((6.9, 1.6), (3.2, 9.5)), ((5.6, 4.6), (2.4, 7.1))])
    assert [r["start"] for r in paper] == [[6.9, 1.6], [5.6, 4.6]]
    assert all(not r.get("runs") for r in paper)


def test_help_is_readable():
    for obj in [sp.World, sp.Planner, sp.Plan, sp.Simulation, sp.Run, sp.Robot, sp.Controller, sp.experiment, sp.PurePursuit]:
        assert obj.__doc__ and len(obj.__doc__) > 40, obj
    assert "metres" in (sp.Planner.plan.__doc__ or "")
    assert sp.__version__ == json.loads(sp.Planner(sp.World.builtin("maze")).plan((1, 1), (9, 9)).to_json())["version"]


def test_a_fixed_heading_is_held_from_start_to_goal():
    c = sp.Controller(heading="fixed", fixed_heading=0.3)
    assert c.to_dict()["fixed_heading"] == 0.3 and sp.Controller().to_dict()["fixed_heading"] is None
    with pytest.raises(sp.ParamError, match="fixed_heading"):
        sp.Controller(heading="planned", fixed_heading=0.3)  # only the fixed mode holds one
    w = sp.World.builtin("paper_office")
    path = sp.Planner(w).plan((1.0, 3.0), (1.5, 4.0), seed=1).smoothed
    # Unset: the direction from start to goal; given: that heading. The physics pose says so.
    for given, want in [(None, math.atan2(1.0, 0.5)), (0.3, 0.3)]:
        run = sp.Simulation(w, sp.Robot(), sp.Controller(heading="fixed", fixed_heading=given)).follow(path)
        assert run.reached_goal
        assert np.max(np.abs(run.trajectory[:, 3] - want)) < 1e-3
