//! Flags shared by several subcommands, converted once into checked library configs.

use anyhow::{bail, Context, Result};
use clap::Args;

use smoothpath::geom::Point;
use smoothpath::inflate::{InflateParams, Shape};
use smoothpath::pipeline::{PipelineParams, Prepared};
use smoothpath::plan::RrtParams;
use smoothpath::prune::PruneParams;
use smoothpath::safety::SafetyParams;
use smoothpath::sim::{Controller, HeadingMode, Robot, Steering};
use smoothpath::smooth::{MidpointRule, RepairParams, SmoothParams};
use smoothpath::world::World;

/// Parses `X,Y` in metres (negative values allowed).
pub fn parse_point(s: &str) -> std::result::Result<Point, String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 2 {
        return Err(format!("expected X,Y in metres, got `{s}`"));
    }
    let x: f64 = parts[0].parse().map_err(|_| format!("bad x in `{s}`"))?;
    let y: f64 = parts[1].parse().map_err(|_| format!("bad y in `{s}`"))?;
    if !x.is_finite() || !y.is_finite() {
        return Err(format!("non-finite coordinate in `{s}`"));
    }
    Ok(Point::new(x, y))
}

/// Every pipeline parameter, with the paper's defaults.
#[derive(Args, Debug, Clone)]
pub struct PipelineArgs {
    /// Inflation element shape: `square` (paper, side = --robot-width) or `disc`
    /// (radius = --inflation-radius).
    #[arg(
        long,
        value_enum,
        default_value = "square",
        help_heading = "Inflation (Section 2A)"
    )]
    pub inflation: Shape,
    /// Square element side in metres (robot width; 0.3 m = 15 px at 50 px/m, Eq. 3),
    /// rounded up to an odd number of cells.
    #[arg(
        long,
        default_value_t = 0.3,
        allow_negative_numbers = true,
        help_heading = "Inflation (Section 2A)"
    )]
    pub robot_width: f64,
    /// Disc element radius in metres (with --inflation disc).
    #[arg(
        long,
        default_value_t = 0.15,
        allow_negative_numbers = true,
        help_heading = "Inflation (Section 2A)"
    )]
    pub inflation_radius: f64,
    /// RRT-Connect EXTEND step ε in metres (0.4 m = 20 px, Table 1).
    #[arg(
        long,
        default_value_t = 0.4,
        allow_negative_numbers = true,
        help_heading = "RRT-Connect (Table 1)"
    )]
    pub step: f64,
    /// Connection threshold in metres (0.4 m = 20 px, Table 1).
    #[arg(
        long,
        default_value_t = 0.4,
        allow_negative_numbers = true,
        help_heading = "RRT-Connect (Table 1)"
    )]
    pub threshold: f64,
    /// Maximum iterations k (Table 1).
    #[arg(
        long,
        default_value_t = 10_000,
        allow_negative_numbers = true,
        help_heading = "RRT-Connect (Table 1)"
    )]
    pub max_iterations: usize,
    /// reducepoly tolerance in [0, 1], fraction of the path's bounding-box diagonal
    /// (0.03, Section 3).
    #[arg(
        long,
        default_value_t = 0.03,
        allow_negative_numbers = true,
        help_heading = "Pruning (Section 2C)"
    )]
    pub rdp_tolerance: f64,
    /// Plain reducepoly: do not split chords that cross inflated obstacles.
    #[arg(long, help_heading = "Pruning (Section 2C)")]
    pub plain_rdp: bool,
    /// End of the spline parameter interval [0, T] (5, Section 2C).
    #[arg(
        long,
        default_value_t = 5.0,
        allow_negative_numbers = true,
        help_heading = "Smoothing (Section 2C)"
    )]
    pub t_end: f64,
    /// Sampling step of the spline parameter (0.01 → 501 samples, Section 2C).
    #[arg(
        long,
        default_value_t = 0.01,
        allow_negative_numbers = true,
        help_heading = "Smoothing (Section 2C)"
    )]
    pub t_step: f64,
    /// Mid-point rule: `neighbours` (Section 2D: mid-points of both legs at P(i)) or
    /// `eq4` ((P(i−1) + P(i+1)) / 2, as Eq. 4 is printed).
    #[arg(
        long,
        value_enum,
        default_value = "neighbours",
        help_heading = "Repair (Section 2D)"
    )]
    pub repair_rule: MidpointRule,
    /// Mid-point rounds before the raw-waypoint fallback.
    #[arg(
        long,
        default_value_t = 20,
        allow_negative_numbers = true,
        help_heading = "Repair (Section 2D)"
    )]
    pub max_repair_rounds: usize,
    /// Control-point cap of mid-point insertion.
    #[arg(
        long,
        default_value_t = 100,
        allow_negative_numbers = true,
        help_heading = "Repair (Section 2D)"
    )]
    pub max_control_points: usize,
    /// Robot length along its heading, metres (0.5 m, Section 3); the width is
    /// --robot-width.
    #[arg(
        long,
        default_value_t = 0.5,
        allow_negative_numbers = true,
        help_heading = "Beyond the paper"
    )]
    pub robot_length: f64,
    /// Safety pipeline: the footprint must keep this distance D_s (metres) from the true
    /// obstacles (0 = may not touch; suggested 0.05). Replaces the inflation by a disc of
    /// the inscribed radius + D_s + --tracking-tolerance and checks footprints on every
    /// edge and sample. Without it: the paper's pipeline.
    #[arg(long, allow_negative_numbers = true, help_heading = "Beyond the paper")]
    pub safety: Option<f64>,
    /// Tracking tolerance of the controller, metres: planned footprints keep D_s + this.
    #[arg(
        long,
        default_value_t = 0.02,
        allow_negative_numbers = true,
        help_heading = "Beyond the paper"
    )]
    pub tracking_tolerance: f64,
    /// Shortcut the raw path before pruning (string pulling plus random shortcuts from the
    /// trial's seed); the result goes under `shortcut` and pruning starts from it.
    #[arg(long, help_heading = "Beyond the paper")]
    pub shortcut: bool,
    /// Random shortcut attempts of --shortcut.
    #[arg(long, default_value_t = 200, help_heading = "Beyond the paper")]
    pub shortcut_rounds: usize,
}

impl PipelineArgs {
    /// Checks the flags and builds the library parameters.
    pub fn to_params(&self) -> Result<PipelineParams> {
        let positive = |name: &str, v: f64| -> Result<()> {
            if !(v.is_finite() && v > 0.0) {
                bail!("--{name} must be a positive number of metres, got {v}");
            }
            Ok(())
        };
        positive("robot-width", self.robot_width)?;
        positive("inflation-radius", self.inflation_radius)?;
        positive("step", self.step)?;
        positive("threshold", self.threshold)?;
        positive("t-end", self.t_end)?;
        positive("t-step", self.t_step)?;
        if !(0.0..=1.0).contains(&self.rdp_tolerance) {
            bail!(
                "--rdp-tolerance must lie in [0, 1], got {}",
                self.rdp_tolerance
            );
        }
        if self.max_iterations == 0 {
            bail!("--max-iterations must be at least 1");
        }
        if self.max_control_points < 4 {
            bail!(
                "--max-control-points must be at least 4, got {}",
                self.max_control_points
            );
        }
        let samples = (self.t_end / self.t_step).round() as usize + 1;
        if !(2..=10_000_000).contains(&samples) {
            bail!("--t-end / --t-step gives {samples} samples; need 2 to 10^7");
        }
        Ok(PipelineParams {
            inflate: InflateParams {
                shape: self.inflation,
                width: self.robot_width,
                radius: self.inflation_radius,
            },
            rrt: RrtParams {
                step: self.step,
                threshold: self.threshold,
                max_iterations: self.max_iterations,
            },
            prune: PruneParams {
                tolerance: self.rdp_tolerance,
                collision_aware: !self.plain_rdp,
            },
            smooth: SmoothParams {
                t_start: 0.0,
                t_end: self.t_end,
                samples,
            },
            repair: RepairParams {
                rule: self.repair_rule,
                max_rounds: self.max_repair_rounds,
                max_control_points: self.max_control_points,
            },
            shortcut: self.shortcut.then_some(self.shortcut_rounds),
        })
    }

    /// The robot these flags describe (limits at their defaults).
    pub fn robot(&self) -> Robot {
        Robot {
            length: self.robot_length,
            width: self.robot_width,
            ..Robot::default()
        }
    }

    /// Checked safety parameters, if --safety is given.
    pub fn safety_params(&self) -> Result<Option<SafetyParams>> {
        let Some(d) = self.safety else {
            return Ok(None);
        };
        if !(d.is_finite() && d >= 0.0) {
            bail!("--safety must be a non-negative distance in metres, got {d}");
        }
        if !(self.tracking_tolerance.is_finite() && self.tracking_tolerance >= 0.0) {
            bail!(
                "--tracking-tolerance must be non-negative, got {}",
                self.tracking_tolerance
            );
        }
        if !(self.robot_length.is_finite() && self.robot_length > 0.0) {
            bail!("--robot-length must be positive, got {}", self.robot_length);
        }
        Ok(Some(SafetyParams {
            clearance: d,
            tracking_tolerance: self.tracking_tolerance,
            ..SafetyParams::default()
        }))
    }

    /// Prepares `world` for the paper's pipeline, or the safety pipeline with --safety.
    pub fn prepare<'w>(&self, world: &'w World) -> Result<Prepared<'w>> {
        let params = self.to_params()?;
        Ok(match self.safety_params()? {
            Some(sp) => Prepared::with_safety(world, params, self.robot(), sp),
            None => Prepared::new(world, params),
        })
    }
}

/// Loads `--world` (a built-in name or a YAML / MovingAI path).
pub fn load_world(arg: &str) -> Result<World> {
    World::resolve(arg).with_context(|| format!("--world {arg}"))
}

/// Writes text or bytes to a file through a temporary file, or to stdout for `-`.
pub fn write_output(target: &std::path::Path, bytes: &[u8]) -> Result<()> {
    if target.as_os_str() == "-" {
        use std::io::Write;
        let mut out = std::io::stdout().lock();
        out.write_all(bytes)?;
        out.flush()?;
        return Ok(());
    }
    smoothpath::output::write_atomic(target, bytes)
        .with_context(|| format!("writing {}", target.display()))
}

/// Robot and controller flags of the physics validation.
#[derive(Args, Debug, Clone)]
pub struct SimArgs {
    /// Speed limit, m/s.
    #[arg(
        long,
        default_value_t = 0.5,
        allow_negative_numbers = true,
        help_heading = "Physics robot"
    )]
    pub max_speed: f64,
    /// Acceleration limit, m/s².
    #[arg(
        long,
        default_value_t = 1.0,
        allow_negative_numbers = true,
        help_heading = "Physics robot"
    )]
    pub max_accel: f64,
    /// Turn-rate limit, rad/s.
    #[arg(
        long,
        default_value_t = 2.0,
        allow_negative_numbers = true,
        help_heading = "Physics robot"
    )]
    pub max_turn_rate: f64,
    /// Heading mode: `tangent` (long axis turns toward the direction of travel) or `fixed`
    /// (keeps the direction of the first leg).
    #[arg(
        long,
        value_enum,
        default_value = "tangent",
        help_heading = "Physics robot"
    )]
    pub heading: HeadingMode,
    /// Steering law: `tangent` (feed-forward along the path plus lateral correction) or
    /// `pure-pursuit` (head for the lookahead point).
    #[arg(
        long,
        value_enum,
        default_value = "tangent",
        help_heading = "Physics controller"
    )]
    pub steering: Steering,
    /// Lookahead distance L, metres.
    #[arg(
        long,
        default_value_t = 0.5,
        allow_negative_numbers = true,
        help_heading = "Physics controller"
    )]
    pub lookahead: f64,
    /// Extra lookahead per m/s of speed, seconds (0 = fixed --lookahead).
    #[arg(
        long,
        default_value_t = 0.0,
        allow_negative_numbers = true,
        help_heading = "Physics controller"
    )]
    pub lookahead_time: f64,
    /// Goal tolerance, metres.
    #[arg(
        long,
        default_value_t = 0.05,
        allow_negative_numbers = true,
        help_heading = "Physics controller"
    )]
    pub goal_tolerance: f64,
    /// Simulation time step, seconds.
    #[arg(
        long,
        default_value_t = 0.01,
        allow_negative_numbers = true,
        help_heading = "Physics controller"
    )]
    pub dt: f64,
}

impl SimArgs {
    /// Checks the flags and builds the robot and controller.
    pub fn to_config(&self, pipeline: &PipelineArgs) -> Result<(Robot, Controller)> {
        for (flag, v) in [
            ("max-speed", self.max_speed),
            ("max-accel", self.max_accel),
            ("max-turn-rate", self.max_turn_rate),
            ("lookahead", self.lookahead),
            ("goal-tolerance", self.goal_tolerance),
            ("dt", self.dt),
        ] {
            if !(v.is_finite() && v > 0.0) {
                bail!("--{flag} must be positive, got {v}");
            }
        }
        if !(self.lookahead_time.is_finite() && self.lookahead_time >= 0.0) {
            bail!(
                "--lookahead-time must be non-negative, got {}",
                self.lookahead_time
            );
        }
        if self.dt > 0.1 {
            bail!("--dt must be at most 0.1 s, got {}", self.dt);
        }
        let robot = Robot {
            length: pipeline.robot_length,
            width: pipeline.robot_width,
            max_speed: self.max_speed,
            max_accel: self.max_accel,
            max_turn_rate: self.max_turn_rate,
            heading: self.heading,
        };
        let controller = Controller {
            steering: self.steering,
            lookahead: self.lookahead,
            lookahead_time: self.lookahead_time,
            goal_tolerance: self.goal_tolerance,
            dt: self.dt,
            ..Controller::default()
        };
        Ok((robot, controller))
    }
}
