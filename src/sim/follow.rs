//! The harness of a physics run (feature `sim`): observe → command → step → record, the
//! tracker of [`crate::track`] driving the rapier2d body of [`super::PhysicsScene`].

use super::metrics;
use super::{obstacle_rects, PhysicsScene, Route, SimError, SimReport};
use crate::geom::Point;
use crate::map::Rect;
use crate::robot::Robot;
use crate::track::{drive, Controller, Harness, Tracker};
use crate::world::World;

/// A world, a robot and a tracker, ready to follow paths.
#[derive(Clone, Debug)]
pub struct Simulation {
    obstacles: Vec<Rect>,
    /// Lower-left and upper-right map corners: every path point must lie inside.
    bounds: (Point, Point),
    /// The robot.
    pub robot: Robot,
    /// The tracker that drives.
    pub controller: Controller,
    /// Step, stall detection and time limit.
    pub harness: Harness,
}

impl Simulation {
    /// Prepares the obstacle rectangles of `world` (uninflated: occupied and unknown cells,
    /// plus walls along the map edge); the harness takes its defaults.
    pub fn new(world: &World, robot: Robot, controller: Controller) -> Self {
        Simulation {
            // In the map's own frame: cell corners are exact multiples of the resolution
            // whatever the origin (see `follow_with`).
            obstacles: obstacle_rects(&world.obstacles.with_origin(Point::origin())),
            bounds: (world.obstacles.origin(), world.obstacles.max_corner()),
            robot,
            controller,
            harness: Harness::default(),
        }
    }

    /// The same simulation with other harness settings.
    pub fn with_harness(mut self, harness: Harness) -> Self {
        self.harness = harness;
        self
    }

    /// Number of obstacle colliders the scene will hold.
    pub fn obstacle_count(&self) -> usize {
        self.obstacles.len()
    }

    /// Drives the robot along `path` with the configured controller: a plan (`&plan`,
    /// keeping its planned SE(2) headings), a [`Route`], or bare points (`&[Point]`,
    /// `&Vec<Point>`: the heading follows the controller's mode).
    pub fn follow<'a>(&self, path: impl Into<Route<'a>>) -> Result<SimReport, SimError> {
        self.follow_route(&path.into())
    }

    /// [`Simulation::follow`] along a route that may carry planned headings.
    pub fn follow_route(&self, route: &Route) -> Result<SimReport, SimError> {
        self.controller.validate()?;
        self.follow_route_with(route, &self.controller)
    }

    /// Drives the robot along `path` from its first point until it reaches the last, stalls
    /// or runs out of time, with any tracker, measuring contacts and clearance every step.
    pub fn follow_with<T: Tracker + ?Sized>(
        &self,
        path: &[Point],
        tracker: &T,
    ) -> Result<SimReport, SimError> {
        self.follow_route_with(&Route::new(path), tracker)
    }

    /// [`Simulation::follow_with`] along a route that may carry planned headings.
    pub fn follow_route_with<T: Tracker + ?Sized>(
        &self,
        route: &Route,
        tracker: &T,
    ) -> Result<SimReport, SimError> {
        self.robot.validate()?;
        self.harness.validate()?;
        let path = route.points;
        if path.is_empty() {
            return Err(SimError::EmptyPath);
        }
        if let Some(index) = route.bad_heading() {
            return Err(SimError::BadHeading {
                index,
                points: path.len(),
                headings: route.headings.map_or(0, |h| h.len()),
            });
        }
        if let Some((index, p)) = path
            .iter()
            .enumerate()
            .find(|(_, p)| !(p.x.is_finite() && p.y.is_finite()))
        {
            return Err(SimError::NonFinite {
                index,
                x: p.x,
                y: p.y,
            });
        }
        let (lo, hi) = self.bounds;
        if let Some((index, p)) = path
            .iter()
            .enumerate()
            .find(|(_, p)| p.x < lo.x || p.y < lo.y || p.x > hi.x || p.y > hi.y)
        {
            return Err(SimError::OffMap {
                index,
                x: p.x,
                y: p.y,
                lo: [lo.x, lo.y],
                hi: [hi.x, hi.y],
            });
        }
        // Rapier works in f32: a map at a UTM-style origin (10⁷ m) would leave it 1 m of
        // resolution. The scene, the tracker and the metrics run in the map's own frame
        // (origin at its lower-left corner); the report is moved back to the world frame.
        let frame = lo.coords;
        let local = self.to_local(path);
        let local = Route {
            points: &local,
            headings: route.headings,
        };
        let mut report = self.follow_local(&local, tracker);
        report.translate(frame.x, frame.y);
        Ok(report)
    }

    /// The rapier floor of a run along `route`: the same scene and body (built the same
    /// way, in the map's own frame) stepped at `commands`, one per period, with no tracker,
    /// no projection and no clearance: what the physics alone costs. Returns the final
    /// pose, in the world frame (the run's last pose, if the commands were its own). The
    /// route is assumed checked by a run of [`Simulation::follow_route`].
    #[cfg(feature = "batch")]
    pub(crate) fn replay_floor<T: Tracker + ?Sized>(
        &self,
        route: &Route,
        tracker: &T,
        commands: &[crate::track::Command],
    ) -> crate::track::State {
        let local = self.to_local(route.points);
        let track = Route {
            points: &local,
            headings: route.headings,
        }
        .track();
        let mut scene = self.scene_at_start(&track, tracker.start_heading(&track));
        for cmd in commands {
            crate::track::Plant::step(&mut scene, cmd);
        }
        let mut last = scene.state();
        last.position += self.bounds.0.coords;
        last
    }

    /// Points in the map's own frame (origin at its lower-left corner), where the scene,
    /// the tracker and the metrics run.
    fn to_local(&self, points: &[Point]) -> Vec<Point> {
        let frame = self.bounds.0.coords;
        points.iter().map(|p| p - frame).collect()
    }

    /// The scene of a run along `track` (map frame): the obstacles, and the robot at the
    /// track's start with the tracker's start heading.
    fn scene_at_start(&self, track: &crate::track::TrackPath, heading: f64) -> PhysicsScene {
        PhysicsScene::new(
            self.obstacles.clone(),
            &self.robot,
            track.points()[0],
            heading,
            self.harness.dt,
        )
    }

    /// [`Simulation::follow_with`] on a path already in the map frame.
    fn follow_local<T: Tracker + ?Sized>(&self, route: &Route, tracker: &T) -> SimReport {
        let track = route.track();
        let start = track.points()[0];
        let goal = *track.points().last().unwrap_or(&start);
        let dt = self.harness.dt;
        let mut scene = self.scene_at_start(&track, tracker.start_heading(&track));
        let mut m = metrics::Recorder::new(dt);
        // Progress: the centre's projection on the path, searched a little ahead of the
        // last one (a run never jumps more than a step's travel along it).
        let mut s = 0.0f64;
        let reach = 2.0 * self.robot.max_speed * dt + 0.05;
        let outcome = drive(
            &mut scene,
            tracker,
            &self.robot,
            &self.harness,
            &track,
            |scene, step, st, err| {
                // Rapier runs its narrow phase at the start of a step: the manifolds read
                // after step k describe the pose recorded after step k − 1.
                if step > 0 {
                    m.set_contact(step - 1, scene.in_contact());
                }
                s = track
                    .project(&st.position, s, (s + reach).min(track.length()))
                    .0;
                m.record(step, st, scene.clearance(), err, s);
            },
        );
        let last = m.len() - 1;
        scene.refresh_contacts();
        m.set_contact(last, scene.in_contact());
        m.finish(outcome, start, goal, scene.obstacle_count())
    }
}
