//! What to tell a person whose start or goal the planner refused: what the point is in
//! (a wall, unknown space, only the margin the planner keeps), how far the nearest
//! obstacle is, and the nearest point the planner would take.

use smoothpath::collision::{obstacle_rects, ObstacleIndex};
use smoothpath::figure::Figure;
use smoothpath::geom::Point;
use smoothpath::map::{Cell, Grid};
use smoothpath::pipeline::Prepared;
use smoothpath::plan::PlanError;
use smoothpath::world::World;

/// The diagnosis of a refused start or goal (None for any other planning error).
pub fn of_error(world: &World, planning: &Grid, e: &PlanError) -> Option<String> {
    match e {
        PlanError::StartBlocked(p) => Some(blocked(world, planning, "start", *p)),
        PlanError::GoalBlocked(p) => Some(blocked(world, planning, "goal", *p)),
        _ => None,
    }
}

/// The diagnosis of `p` (map frame), refused as a `what` (`start`, `goal`), on the
/// planning grid `planning`; points in it are printed in the world frame.
pub fn blocked(world: &World, planning: &Grid, what: &str, p: Point) -> String {
    let map = &world.map;
    let res = map.resolution;
    let cell = map.cell_at(&p);
    let place = match cell {
        None => return format!("the {what} is outside the map"),
        Some(Cell::Occupied) => "in an obstacle (an occupied cell)".to_string(),
        Some(Cell::Unknown) => {
            "in unknown space (unknown cells block; `--unknown free` lets the planner through)"
                .to_string()
        }
        Some(Cell::Free) => {
            let index = ObstacleIndex::build(obstacle_rects(&world.obstacles));
            let reach = res * (map.width + map.height) as f64;
            match index.nearest_point(&p, reach) {
                Some((d, _)) => format!(
                    "in a free cell but within the margin the planner keeps from obstacles: the nearest obstacle is {} m away",
                    smoothpath::human::coord(d)
                ),
                None => "in a free cell the planning grid blocks".to_string(),
            }
        }
    };
    let nearest = match nearest_free(planning, p) {
        Some(q) => {
            let w = world.frame.to_world(q);
            format!(
                "; nearest valid {what}: ({:.2}, {:.2}), {:.2} m away",
                w.x,
                w.y,
                (q - p).norm()
            )
        }
        None => format!("; no point of the planning grid is free for a {what}"),
    };
    format!("the {what} is {place}{nearest}")
}

/// The centre of the free cell of `grid` nearest to `p` (rings of cells searched outwards
/// until no closer centre can remain), if any.
fn nearest_free(grid: &Grid, p: Point) -> Option<Point> {
    let (pi, pj) = grid.cell_of(&p);
    let res = grid.resolution();
    let reach = (grid.width() + grid.height()) as i64;
    let mut best: Option<(f64, Point)> = None;
    let visit = |best: &mut Option<(f64, Point)>, i: i64, j: i64| {
        if !grid.blocked_at(i, j) {
            let c = grid.cell_center(i, j);
            let d = (c - p).norm();
            if best.is_none_or(|(b, _)| d < b) {
                *best = Some((d, c));
            }
        }
    };
    for r in 0..=reach {
        // Every centre of ring r is at least (r − 1) cells from p.
        if best.is_some_and(|(d, _)| d < (r as f64 - 1.0) * res) {
            break;
        }
        if r == 0 {
            visit(&mut best, pi, pj);
            continue;
        }
        for i in pi - r..=pi + r {
            visit(&mut best, i, pj - r);
            visit(&mut best, i, pj + r);
        }
        for j in pj - r + 1..pj + r {
            visit(&mut best, pi - r, j);
            visit(&mut best, pi + r, j);
        }
    }
    best.map(|(_, c)| c)
}

/// Writes `png` with the failed query drawn ([`failure_figure`]) and says so.
pub fn write_failure_png(
    png: &std::path::Path,
    whole_map: bool,
    (world, prepared): (&World, &Prepared),
    ends: (Point, Point),
    e: &PlanError,
) -> anyhow::Result<()> {
    let fig = failure_figure(world, prepared, ends, e).whole_map(whole_map);
    super::args::write_output(png, &fig.png_bytes()?)?;
    eprintln!("wrote {} (the failed query)", png.display());
    Ok(())
}

/// The map a failed query is drawn on (`--png` of a failed `plan` or `simulate`): the
/// planning margin, the start and goal (map frame), a red cross on each end the planner
/// refused, and the reason in the title.
pub fn failure_figure<'a>(
    world: &'a World,
    prepared: &'a Prepared,
    (start, goal): (Point, Point),
    e: &PlanError,
) -> Figure<'a> {
    let refused = match e {
        PlanError::StartBlocked(_) | PlanError::StartOutside(_) | PlanError::StartNoPose { .. } => {
            [true, false]
        }
        PlanError::GoalBlocked(_) | PlanError::GoalOutside(_) | PlanError::GoalNoPose { .. } => {
            [false, true]
        }
        _ => [false, false],
    };
    let title = format!(
        "{}: {}, no path: {}",
        world.name(),
        prepared.describe(),
        short_reason(e)
    );
    let mut f = Figure::new(&world.map, Some(&prepared.inflated), title);
    f.dot(start, (255, 255, 255), 6, "start");
    f.dot(goal, (0, 0, 0), 6, "goal");
    let size = 0.15_f64.max(4.0 * world.resolution());
    for (k, (p, what)) in [(start, "start"), (goal, "goal")].into_iter().enumerate() {
        if refused[k] {
            f.cross(
                p,
                (220, 0, 0),
                size,
                &format!("{what} refused (see the message)"),
            );
            let grid_refused = matches!(e, PlanError::StartBlocked(_) | PlanError::GoalBlocked(_));
            if let Some(q) = nearest_free(&prepared.inflated, p).filter(|_| grid_refused) {
                f.dot(q, (0, 158, 115), 5, &format!("nearest valid {what}"));
            }
        }
    }
    f.swatch((250, 222, 185), "inflation margin");
    f
}

/// A failure in a few words, for a figure's title (the message says the rest).
fn short_reason(e: &PlanError) -> &'static str {
    match e {
        PlanError::StartOutside(_) => "the start is outside the map",
        PlanError::GoalOutside(_) => "the goal is outside the map",
        PlanError::StartBlocked(_) => "the start is blocked",
        PlanError::GoalBlocked(_) => "the goal is blocked",
        PlanError::StartNoPose { .. } => "the footprint fits the start at no heading",
        PlanError::GoalNoPose { .. } => "the footprint fits the goal at no heading",
        PlanError::NoPath(_) | PlanError::TimeLimit { .. } | PlanError::NodeBudget(_) => {
            "the planning budget ran out"
        }
        PlanError::Se2Budget(_) | PlanError::Se2Exhausted(_) => "the SE(2) search found none",
        PlanError::NoSeedPath { .. } => "the seed grid connects no path",
        PlanError::Unsafe { .. } => "no path keeps the safety distance",
        PlanError::Param { .. } => "a parameter is out of range",
    }
}
