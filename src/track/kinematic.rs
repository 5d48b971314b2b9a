//! A kinematic model of the holonomic base: the commanded velocity and turn rate are
//! integrated exactly for one period (what rapier does to an unobstructed body whose
//! velocities are set each step), in f64. The tracker runs on it without physics.

use super::{
    drive_with, Command, Controller, Errors, Harness, Outcome, Plant, Route, State, Tracker,
};
use crate::geom::{Point, Vector};
use crate::robot::Robot;

/// The integrator's state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Kinematic {
    state: State,
    dt: f64,
}

impl Kinematic {
    /// At rest at `position` with heading `theta`.
    pub fn new(position: Point, theta: f64, dt: f64) -> Self {
        Kinematic {
            state: State {
                position,
                theta,
                velocity: Vector::zeros(),
                omega: 0.0,
                previous_velocity: Vector::zeros(),
            },
            dt,
        }
    }
}

impl Plant for Kinematic {
    fn state(&self) -> State {
        self.state
    }

    fn step(&mut self, cmd: &Command) {
        self.state.position += cmd.velocity * self.dt;
        self.state.theta = super::wrap_angle(self.state.theta + cmd.omega * self.dt);
        self.state.previous_velocity = self.state.velocity;
        self.state.velocity = cmd.velocity;
        self.state.omega = cmd.omega;
    }
}

/// A predicted run: every pose and the outcome.
#[derive(Clone, Debug, PartialEq)]
pub struct Prediction {
    /// `[t, x, y, θ]` at every step, the start included.
    pub poses: Vec<[f64; 4]>,
    /// Commanded turn rate and velocity of every step (`[vx, vy, ω]`).
    pub commands: Vec<[f64; 3]>,
    /// Largest distance from the centre to the path, metres.
    pub max_tracking_error: f64,
    /// How the run ended.
    pub outcome: Outcome,
}

impl Prediction {
    /// Whether the goal was reached.
    pub fn reached_goal(&self) -> bool {
        matches!(self.outcome, Outcome::Reached(_))
    }
}

/// Why a prediction could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PredictError {
    /// The path has no points, a non-finite one, or is longer than
    /// [`MAX_PATH_LENGTH`] (the run's step budget grows with the length).
    #[error("the path to follow is empty, has a non-finite point or heading, headings that do not match its points, or is longer than 10⁶ m")]
    BadPath,
    /// A parameter is out of range.
    #[error(transparent)]
    Param(#[from] crate::params::ParamError),
}

/// The longest path a prediction drives, metres: its step budget (and memory) grows with
/// the length, so a path of 10³⁰⁰ m must be refused, not driven.
pub const MAX_PATH_LENGTH: f64 = 1e6;

/// Predicts the run of `controller` along `path` on the kinematic model.
pub fn predict(
    path: &[Point],
    robot: &Robot,
    controller: &Controller,
    harness: &Harness,
) -> Result<Prediction, PredictError> {
    predict_route(&Route::new(path), robot, controller, harness)
}

/// [`predict`] along a route that may carry planned headings.
pub fn predict_route(
    route: &Route,
    robot: &Robot,
    controller: &Controller,
    harness: &Harness,
) -> Result<Prediction, PredictError> {
    robot.validate()?;
    controller.validate()?;
    harness.validate()?;
    let path = route.points;
    if path.is_empty()
        || path.iter().any(|p| !(p.x.is_finite() && p.y.is_finite()))
        || route.bad_heading().is_some()
    {
        return Err(PredictError::BadPath);
    }
    let track = route.track();
    if !track.length().is_finite() || track.length() > MAX_PATH_LENGTH {
        return Err(PredictError::BadPath);
    }
    let mut plant = Kinematic::new(
        track.points()[0],
        Tracker::start_heading(controller, &track),
        harness.dt,
    );
    let mut poses = Vec::new();
    let mut max_err = 0.0f64;
    let dt = harness.dt;
    // Only the largest tracking error is kept, so steps that cannot raise it skip its
    // exact search (the same maximum, to the bit).
    let outcome = drive_with(
        &mut plant,
        controller,
        robot,
        harness,
        &track,
        Errors::MaxOnly,
        |_, k, st, err| {
            poses.push([k as f64 * dt, st.position.x, st.position.y, st.theta]);
            max_err = max_err.max(err);
        },
    );
    let commands = poses
        .windows(2)
        .map(|w| {
            [
                (w[1][1] - w[0][1]) / dt,
                (w[1][2] - w[0][2]) / dt,
                super::wrap_angle(w[1][3] - w[0][3]) / dt,
            ]
        })
        .collect();
    Ok(Prediction {
        poses,
        commands,
        max_tracking_error: max_err,
        outcome,
    })
}

#[cfg(test)]
mod tests {
    //! Tracker tests on the kinematic model: no rapier involved.
    use super::*;
    use crate::track::{HeadingMode, Steering};

    fn run(path: &[Point], c: &Controller) -> Prediction {
        predict(path, &Robot::default(), c, &Harness::default()).unwrap()
    }

    fn law(steering: Steering) -> Controller {
        Controller {
            steering,
            ..Controller::default()
        }
    }

    /// The prediction keeps only the largest tracking error and skips steps that cannot
    /// raise it: the maximum is the one every step's exact error gives, to the bit, and
    /// so are the poses, on wiggly paths under every steering law and heading mode.
    #[test]
    fn the_max_only_error_is_the_exact_maximum() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
        let harness = Harness::default();
        let robot = Robot::default();
        let mut skipped_somewhere = false;
        for case in 0..24 {
            let mut pts = vec![Point::new(0.0, 0.0)];
            let mut a = 0.0f64;
            for _ in 0..rng.random_range(3..12) {
                a += rng.random_range(-1.2..1.2);
                let q = *pts.last().unwrap();
                pts.push(q + Vector::new(a.cos(), a.sin()) * rng.random_range(0.05..0.8));
            }
            let c = Controller {
                steering: [Steering::PurePursuit, Steering::Tangent][case % 2],
                heading: [HeadingMode::Tangent, HeadingMode::Fixed][(case / 2) % 2],
                ..Controller::default()
            };
            let got = predict(&pts, &robot, &c, &harness).unwrap();
            let track = Route::new(&pts).track();
            let mut plant = Kinematic::new(pts[0], Tracker::start_heading(&c, &track), harness.dt);
            let (mut exact, mut poses, mut below) = (0.0f64, 0usize, 0usize);
            crate::track::drive(&mut plant, &c, &robot, &harness, &track, |_, k, st, err| {
                let q = got.poses[k];
                assert_eq!([q[1], q[2], q[3]], [st.position.x, st.position.y, st.theta]);
                below += usize::from(k > 0 && err < exact);
                exact = exact.max(err);
                poses += 1;
            });
            assert_eq!(poses, got.poses.len(), "case {case}");
            assert_eq!(
                got.max_tracking_error.to_bits(),
                exact.to_bits(),
                "case {case}"
            );
            skipped_somewhere |= below > 0;
        }
        assert!(
            skipped_somewhere,
            "no step below the running maximum: nothing tested"
        );
    }

    #[test]
    fn straight_line_has_no_deviation_under_both_laws() {
        let path = [Point::new(0.0, 0.0), Point::new(3.0, 0.0)];
        for s in [Steering::PurePursuit, Steering::Tangent] {
            let r = run(&path, &law(s));
            assert!(r.reached_goal(), "{s:?}");
            assert!(
                r.max_tracking_error < 1e-9,
                "{s:?}: {}",
                r.max_tracking_error
            );
            assert!(r
                .poses
                .iter()
                .all(|q| q[2].abs() < 1e-9 && q[3].abs() < 1e-9));
            let end = r.poses.last().unwrap();
            assert!((end[1] - 3.0).abs() <= Controller::default().goal_tolerance);
        }
    }

    #[test]
    fn pure_pursuit_cuts_a_circle_by_the_tangent_point_geometry() {
        // Holonomic pursuit of a carrot at Euclidean distance L on a circle of radius R
        // settles on the concentric circle where the carrot direction is tangent:
        // r = sqrt(R² − L²), a cut of R − r ≈ L² / 2R inward.
        let (radius, l) = (2.0, 0.5);
        let path: Vec<Point> = (0..=4000)
            .map(|k| {
                let a = k as f64 / 4000.0 * 1.5 * std::f64::consts::PI;
                Point::new(radius * a.cos(), radius * a.sin())
            })
            .collect();
        let c = Controller {
            use_velocity_scaled_lookahead_dist: false,
            lookahead: l,
            ..law(Steering::PurePursuit)
        };
        let r = run(&path, &c);
        assert!(r.reached_goal());
        let expect = radius - (radius * radius - l * l).sqrt();
        // Steady state: the middle third of the run.
        let n = r.poses.len();
        for q in &r.poses[n / 3..2 * n / 3] {
            let cut = radius - q[1].hypot(q[2]);
            assert!((cut - expect).abs() < 2e-3, "cut {cut} vs {expect}");
        }
    }

    #[test]
    fn right_angle_respects_turn_rate_and_acceleration() {
        let path = [
            Point::new(0.0, 0.0),
            Point::new(2.0, 0.0),
            Point::new(2.0, 2.0),
        ];
        let robot = Robot::default();
        let h = Harness::default();
        for (s, heading) in [
            (Steering::PurePursuit, HeadingMode::Tangent),
            (Steering::Tangent, HeadingMode::Tangent),
            (Steering::PurePursuit, HeadingMode::Fixed),
        ] {
            let c = Controller { heading, ..law(s) };
            let r = run(&path, &c);
            assert!(r.reached_goal(), "{s:?} {heading:?}");
            for w in r.commands.windows(2) {
                assert!(w[1][2].abs() <= robot.max_turn_rate + 1e-9);
                let dv = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
                assert!(dv <= robot.max_accel * h.dt + 1e-9, "dv {dv}");
            }
            let end = r.poses.last().unwrap();
            // A fixed heading: the direction from start to goal.
            let want = if heading == HeadingMode::Fixed {
                std::f64::consts::FRAC_PI_4
            } else {
                std::f64::consts::FRAC_PI_2
            };
            assert!(
                (end[3] - want).abs() < 0.05,
                "{s:?} {heading:?}: heading {}",
                end[3]
            );
        }
    }

    #[test]
    fn goal_approach_brakes_in_time_and_stops_at_the_goal() {
        let path = [Point::new(0.0, 0.0), Point::new(1.5, 0.0)];
        let robot = Robot::default();
        let h = Harness::default();
        let c = Controller::default();
        let r = run(&path, &c);
        assert!(r.reached_goal());
        for (q, v) in r.poses.iter().zip(&r.commands) {
            let d = (1.5 - q[1]).max(0.0);
            let speed = v[0].hypot(v[1]);
            assert!(speed <= (2.0 * robot.max_accel * d).sqrt() + robot.max_accel * h.dt + 1e-9);
            assert!(q[1] <= 1.5 + 1e-9, "overshoot to {}", q[1]);
        }
        assert!((1.5 - r.poses.last().unwrap()[1]) <= c.goal_tolerance);
    }

    fn run_planned(path: &[Point], headings: &[f64], steering: Steering) -> Prediction {
        let route = Route::with_headings(path, headings);
        predict_route(
            &route,
            &Robot::default(),
            &law(steering),
            &Harness::default(),
        )
        .unwrap()
    }

    #[test]
    fn planned_headings_translate_sideways_without_turning() {
        // Along x with the long axis along y: a holonomic base moving sideways.
        let half_pi = std::f64::consts::FRAC_PI_2;
        let path = [Point::new(0.0, 0.0), Point::new(2.0, 0.0)];
        for s in [Steering::PurePursuit, Steering::Tangent] {
            let r = run_planned(&path, &[half_pi, half_pi], s);
            assert!(r.reached_goal(), "{s:?}");
            assert!(r.max_tracking_error < 1e-9, "{s:?}");
            assert!(r.poses.iter().all(|q| (q[3] - half_pi).abs() < 1e-12));
        }
    }

    #[test]
    fn planned_headings_stop_at_each_vertex_and_turn_there_in_place() {
        // A right angle driven sideways (heading 0 throughout), then a turn in place by
        // 90° on a straight line: the robot passes within 5 mm of both vertices (it
        // turns 3 mm before a vertex, then brakes from creep speed; the tangent law
        // under the default speed filter within 12 mm, 9.8 mm measured)
        // — pure pursuit without planned headings cuts the corner by centimetres — and
        // while the body turns it stays there.
        let half_pi = std::f64::consts::FRAC_PI_2;
        let path = [
            Point::new(0.0, 0.0),
            Point::new(1.0, 0.0),
            Point::new(1.0, 1.0),
            Point::new(1.0, 2.0),
        ];
        let headings = [0.0, 0.0, half_pi, half_pi];
        let near = |r: &Prediction, v: Point| {
            r.poses
                .iter()
                .map(|q| (q[1] - v.x).hypot(q[2] - v.y))
                .fold(f64::INFINITY, f64::min)
        };
        for (s, tol) in [(Steering::PurePursuit, 5e-3), (Steering::Tangent, 12e-3)] {
            let r = run_planned(&path, &headings, s);
            assert!(r.reached_goal(), "{s:?}");
            assert!(near(&r, path[1]) < tol, "{s:?}: {}", near(&r, path[1]));
            assert!(near(&r, path[2]) < tol, "{s:?}: {}", near(&r, path[2]));
            for q in &r.poses {
                // Mid-turn: within 5 mm of the turning vertex; off it, the planned heading.
                if q[3] > 0.05 && q[3] < half_pi - 0.05 {
                    let d = (q[1] - 1.0).hypot(q[2] - 1.0);
                    assert!(d < tol, "{s:?}: turning {d} m from the vertex");
                }
                if q[2] < 0.99 {
                    assert!(
                        q[3].abs() < 1e-12,
                        "{s:?}: heading {} before the turn",
                        q[3]
                    );
                }
            }
            let end = r.poses.last().unwrap();
            assert!((end[3] - half_pi).abs() < 0.05);
        }
        let cut = near(&run(&path, &law(Steering::PurePursuit)), path[1]);
        assert!(cut > 0.02, "pure pursuit without headings cuts by {cut}");
    }
}
