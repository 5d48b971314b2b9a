//! The two figures the commands draw: the paper's Figure 3 for a plan, and the physics
//! runs over the map.

use super::*;

/// The paper's Figure 3 for one plan: trees, raw, pruned, the first smoothing (only
/// when it collided and was repaired) and the final path, start and goal.
pub fn plan_figure<'a>(
    map: &'a OccupancyMap,
    inflated: &'a Grid,
    plan: &Plan,
    title: impl Into<String>,
) -> Figure<'a> {
    let raw = &plan.raw.points;
    let mut f = Figure::new(map, Some(inflated), title);
    f.tree(&plan.raw.trees[0], colour::START_TREE, "start tree");
    f.tree(&plan.raw.trees[1], colour::GOAL_TREE, "goal tree");
    f.path(raw, colour::RAW, 2, "raw (RRT-Connect)");
    f.path(&plan.pruned.points, colour::PRUNED, 2, "pruned (RDP)");
    if plan.smoothed.initial_collision {
        f.dashed(
            &plan.smoothed.first_samples,
            colour::FIRST_SMOOTHING,
            "first smoothing (collided)",
        );
    }
    f.path(
        &plan.smoothed.samples,
        colour::SMOOTHED,
        WIDTH,
        "smoothed (B-spline)",
    );
    if let (Some(s), Some(g)) = (raw.first(), raw.last()) {
        f.dot(*s, (255, 255, 255), 6, "start");
        f.dot(*g, (0, 0, 0), 6, "goal");
    }
    f.key("inflation margin", Key::Box((250, 222, 185), true));
    f
}

/// A planned path drawn under the driven runs.
pub struct Drawn<'p> {
    /// Points, metres.
    pub points: &'p [Point],
    /// Legend label (`raw path`, …).
    pub label: String,
}

/// Physics runs over their planned paths, each run in its own colour throughout: its
/// driven track, its planned path dashed, its footprints every `every` seconds (thin), its
/// minimum-clearance pose (thick, labelled with the value) and where it ended; footprints
/// in contact are filled red whatever the run.
pub fn sim_figure<'a>(
    map: &'a OccupancyMap,
    robot: &crate::robot::Robot,
    paths: &[Drawn],
    runs: &[&crate::sim::SimReport],
    every: f64,
    title: impl Into<String>,
) -> Figure<'a> {
    let mut f = Figure::new(map, None, title);
    for (k, run) in runs.iter().enumerate() {
        let c = colour::RUNS[k % colour::RUNS.len()];
        if let Some(p) = paths.get(k) {
            f.dashed(p.points, c, &p.label);
        }
        let Some(traj) = &run.trajectory else {
            continue;
        };
        let stride = ((every / run.dt).round() as usize).max(1);
        for (i, s) in traj.iter().enumerate() {
            let outline = || robot.footprint.outline(s[1], s[2], s[3]);
            if run.contact_flags.get(i).copied().unwrap_or(false) {
                f.footprint(outline(), colour::CONTACT, true, "footprint in contact");
            } else if i % stride == 0 {
                f.footprint(
                    outline(),
                    c,
                    false,
                    &format!("{}: footprint every {every} s", run.path),
                );
            }
        }
        let centres: Vec<Point> = traj.iter().map(|s| Point::new(s[1], s[2])).collect();
        let plural = if run.contacts == 1 { "" } else { "s" };
        let how = if run.reached_goal {
            "reached the goal"
        } else {
            "stopped at the dot"
        };
        let label = format!("{}: {} contact{plural}, {how}", run.path, run.contacts);
        // Earlier runs wider, so a run that a later one retraces still shows.
        let w = WIDTH + 2 * (runs.len() - 1 - k) as u32;
        f.path(&centres, c, w, &label);
        if let Some(end) = centres.last() {
            // Under the track's own legend entry (the label says where it ended).
            f.dot(*end, c, 5, &label);
        }
        let p = run.min_clearance_pose;
        f.pose(
            robot.footprint.outline(p[0], p[1], p[2]),
            c,
            &format!(
                "{}: min clearance {} mm here",
                run.path,
                crate::human::mm(run.min_clearance)
            ),
        );
    }
    f
}
