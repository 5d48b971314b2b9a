//! Flags shared by several subcommands, converted once into checked library configs.

use std::sync::Arc;

use anyhow::{anyhow, bail, Result};
use clap::Args;

use smoothpath::footprint::Footprint;
use smoothpath::geom::Point;
use smoothpath::inflate::{InflateParams, Shape};
use smoothpath::nav2::Nav2Params;
use smoothpath::params::ParamError;
use smoothpath::pipeline::{PipelineParams, Prepared, DEFAULT_SHORTCUT_ROUNDS};
use smoothpath::plan::RrtParams;
use smoothpath::prune::PruneParams;
use smoothpath::robot::Robot;
use smoothpath::safety::SafetyParams;
use smoothpath::smooth::{MidpointRule, RepairParams, SmoothParams};
use smoothpath::track::{Controller, Harness, HeadingMode, Steering};
use smoothpath::verify::DriveModel;
use smoothpath::world::World;

/// A library parameter error in the words of the command line: the flag that sets the
/// parameter when one does (`--max-speed must be …, got -1`), else the parameter's own
/// name, since pointing at a flag no command has (`--se2-step`) would send the user to
/// `--help` for nothing.
pub fn flag_error(e: ParamError) -> anyhow::Error {
    match flag_for(e.name) {
        Some(flag) => anyhow!("{flag} {}, got {}", e.reason, e.value),
        None => anyhow!(
            "parameter {} (not a flag: set from the other flags or fixed) {}, got {}",
            e.name,
            e.reason,
            e.value
        ),
    }
}

/// The flag of a library parameter, if some subcommand (or the top level) has a long
/// flag of that name with `-` for `_`. Looked up in clap's own command tree, so a renamed
/// or removed flag can never be suggested.
pub fn flag_for(name: &str) -> Option<String> {
    let long = name.replace('_', "-");
    // Built whole: the subcommands' flags are deferred until clap builds them.
    let mut cmd = <super::Cli as clap::CommandFactory>::command();
    cmd.build();
    has_long(&cmd, &long).then(|| format!("--{long}"))
}

/// Whether `cmd` or any of its subcommands has the long flag `long`.
fn has_long(cmd: &clap::Command, long: &str) -> bool {
    cmd.get_arguments().any(|a| a.get_long() == Some(long))
        || cmd.get_subcommands().any(|c| has_long(c, long))
}

/// The flags given on the command line (clap ids), recorded once when the command is
/// parsed: a `--robot` file's setting yields only to a flag the user typed, and clap's
/// defaults look the same as typed values once parsed.
static GIVEN: std::sync::OnceLock<std::collections::BTreeSet<String>> = std::sync::OnceLock::new();

/// Records the flags of `m` (and of its subcommands) that came from the command line.
pub fn record_given(m: &clap::ArgMatches) {
    fn collect(m: &clap::ArgMatches, into: &mut std::collections::BTreeSet<String>) {
        for id in m.ids() {
            if m.value_source(id.as_str()) == Some(clap::parser::ValueSource::CommandLine) {
                into.insert(id.as_str().to_string());
            }
        }
        if let Some((_, sub)) = m.subcommand() {
            collect(sub, into);
        }
    }
    let mut given = std::collections::BTreeSet::new();
    collect(m, &mut given);
    let _ = GIVEN.set(given);
}

/// Whether the flag with clap id `id` was given on the command line.
fn given(id: &str) -> bool {
    GIVEN.get().is_some_and(|g| g.contains(id))
}

/// Whether our parameter `param` was set by a flag the user gave (the flags that set it).
fn param_given(param: &str) -> bool {
    match param {
        "footprint" => ["footprint", "robot_radius", "robot_length", "robot_width"]
            .iter()
            .any(|id| given(id)),
        "use_velocity_scaled_lookahead_dist" => given("no_velocity_scaled_lookahead"),
        "max_angular_accel" => given("max_angular_accel") || given("no_max_angular_accel"),
        other => given(other),
    }
}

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
        default_value_t = InflateParams::default().shape,
        help_heading = "Inflation (Section 2A)"
    )]
    pub inflation: Shape,
    /// Square element side in metres (robot width; 0.3 m = 15 px at 50 px/m, Eq. 3),
    /// rounded up to an odd number of cells.
    #[arg(
        long,
        default_value_t = InflateParams::default().width,
        allow_negative_numbers = true,
        help_heading = "Inflation (Section 2A)"
    )]
    pub robot_width: f64,
    /// Disc element radius in metres (with --inflation disc).
    #[arg(
        long,
        default_value_t = InflateParams::default().radius,
        allow_negative_numbers = true,
        help_heading = "Inflation (Section 2A)"
    )]
    pub inflation_radius: f64,
    /// RRT-Connect EXTEND step ε in metres (0.4 m = 20 px, Table 1).
    #[arg(
        long,
        default_value_t = RrtParams::default().step,
        allow_negative_numbers = true,
        help_heading = "RRT-Connect (Table 1)"
    )]
    pub step: f64,
    /// Connection threshold in metres (0.4 m = 20 px, Table 1).
    #[arg(
        long,
        default_value_t = RrtParams::default().threshold,
        allow_negative_numbers = true,
        help_heading = "RRT-Connect (Table 1)"
    )]
    pub threshold: f64,
    /// Maximum iterations k of one RRT-Connect call. Default: 10000 (Table 1) for
    /// `experiment` and `bench` on the built-in worlds, which reproduce the paper;
    /// 1000000 for `plan`, `simulate` and every run on a map file (the paper's k was sized
    /// for its 10 m map; a 50 m SLAM map needs up to ~10⁵).
    #[arg(
        long,
        allow_negative_numbers = true,
        help_heading = "RRT-Connect (Table 1)"
    )]
    pub max_iterations: Option<usize>,
    /// Wall-clock budget of one RRT-Connect call in seconds (OMPL's `solve(time)`);
    /// planning stops at whichever of this and --max-iterations ends first, and `0` means
    /// no time limit. Default: 30 for `plan` and `simulate`; none for `experiment` and
    /// `bench`, whose results then depend on the seed alone.
    #[arg(
        long,
        allow_negative_numbers = true,
        help_heading = "RRT-Connect (Table 1)"
    )]
    pub time_limit: Option<f64>,
    /// The budget defaults of the subcommand (set by it, not a flag).
    #[arg(skip)]
    pub budget: BudgetDefaults,
    /// Most nodes one RRT tree may hold (bounds memory and time on huge maps with tiny
    /// steps; not in the paper).
    #[arg(
        long,
        default_value_t = RrtParams::default().max_nodes,
        help_heading = "RRT-Connect (Table 1)"
    )]
    pub max_nodes: usize,
    /// reducepoly tolerance in [0, 1], fraction of the path's bounding-box diagonal
    /// (0.03, Section 3).
    #[arg(
        long,
        default_value_t = PruneParams::default().tolerance,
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
        default_value_t = SmoothParams::default().t_end,
        allow_negative_numbers = true,
        help_heading = "Smoothing (Section 2C)"
    )]
    pub t_end: f64,
    /// Sampling step of the spline parameter (0.01 → 501 samples, Section 2C).
    #[arg(
        long,
        default_value_t = default_t_step(),
        allow_negative_numbers = true,
        help_heading = "Smoothing (Section 2C)"
    )]
    pub t_step: f64,
    /// Mid-point rule: `neighbours` (Section 2D: mid-points of both legs at P(i)) or
    /// `eq4` ((P(i−1) + P(i+1)) / 2, as Eq. 4 is printed).
    #[arg(
        long,
        default_value_t = RepairParams::default().rule,
        help_heading = "Repair (Section 2D)"
    )]
    pub repair_rule: MidpointRule,
    /// Mid-point rounds before the raw-waypoint fallback.
    #[arg(
        long,
        default_value_t = RepairParams::default().max_rounds,
        allow_negative_numbers = true,
        help_heading = "Repair (Section 2D)"
    )]
    pub max_repair_rounds: usize,
    /// Control-point cap of mid-point insertion.
    #[arg(
        long,
        default_value_t = RepairParams::default().max_control_points,
        allow_negative_numbers = true,
        help_heading = "Repair (Section 2D)"
    )]
    pub max_control_points: usize,
    /// Robot length along its heading, metres (0.5 m, Section 3); the width is
    /// --robot-width.
    #[arg(
        long,
        default_value_t = Footprint::default().extent().0,
        allow_negative_numbers = true,
        help_heading = "Beyond the paper"
    )]
    pub robot_length: f64,
    /// Robot footprint as Nav2 writes it: a simple polygon (convex or not: a non-convex one
    /// is cut into convex parts) in the robot frame, metres,
    /// about the rotation centre (which need not be the centroid), e.g. "[[0.3, 0.2],
    /// [0.3, -0.2], [-0.25, -0.2], [-0.25, 0.2]]". Replaces --robot-length and
    /// --robot-width; the paper's inflation square is then its width across the heading.
    #[arg(
        long,
        help_heading = "Beyond the paper",
        conflicts_with = "robot_radius"
    )]
    pub footprint: Option<String>,
    /// A round robot of this radius, metres (Nav2's robot_radius). Replaces
    /// --robot-length and --robot-width; the paper's inflation square is its diameter.
    #[arg(long, allow_negative_numbers = true, help_heading = "Beyond the paper")]
    pub robot_radius: Option<f64>,
    /// Safety pipeline: the footprint must keep this distance D_s (metres) from the true
    /// obstacles (0 = may not touch; suggested 0.05). Replaces the inflation by a disc of
    /// the inscribed radius + D_s + --tracking-tolerance and checks footprints on every
    /// edge and sample. Without it: the paper's pipeline.
    #[arg(long, allow_negative_numbers = true, help_heading = "Beyond the paper")]
    pub safety: Option<f64>,
    /// Tracking tolerance of the controller, metres: planned footprints keep D_s + this.
    #[arg(
        long,
        default_value_t = SafetyParams::default().tracking_tolerance,
        allow_negative_numbers = true,
        help_heading = "Beyond the paper"
    )]
    pub tracking_tolerance: f64,
    /// Expansions the safety pipeline's SE(2) fallback may spend before it gives up (its
    /// coarse second search twice as many); default 500 000, at most 5 000 000.
    #[arg(long, help_heading = "Beyond the paper")]
    pub se2_max_expansions: Option<usize>,
    /// The SE(2) fallback without its heading windows: an end that keeps the requirement
    /// only between the lattice's headings is refused (the search before issue 26).
    #[arg(long, help_heading = "Beyond the paper")]
    pub no_end_windows: bool,
    /// Shortcut the raw path before pruning (string pulling plus random shortcuts from the
    /// trial's seed); the result goes under `shortcut` and pruning starts from it.
    #[arg(long, help_heading = "Beyond the paper")]
    pub shortcut: bool,
    /// Near-optimal paths (beyond the paper): seed the spline with Theta* any-angle paths on
    /// the planning grid grown by a margin (2 cells; with --safety 1 cell, 2 cells and three
    /// wider margins, each seed judged by the safety checks); when none passes or the best
    /// is over 1.02× the any-angle length, RRT-Connect with shortcuts (and with --safety the
    /// SE(2) search, pulled taut) too, the shortest passing plan kept. Off by default, so
    /// `experiment` reproduces the paper.
    #[arg(long, help_heading = "Beyond the paper")]
    pub optimise: bool,
    /// Random shortcut attempts of --shortcut.
    #[arg(long, default_value_t = DEFAULT_SHORTCUT_ROUNDS, help_heading = "Beyond the paper")]
    pub shortcut_rounds: usize,
    /// A Nav2 parameter file (`nav2_params.yaml`): the costmap's `footprint` /
    /// `robot_radius`, Regulated Pure Pursuit's parameters under their Nav2 names, the
    /// goal checker's tolerance and the velocity smoother's limits (README "Your robot
    /// from a Nav2 file"). Flags given beside it override it.
    #[arg(long, value_name = "FILE.yaml", help_heading = "Beyond the paper")]
    pub robot: Option<std::path::PathBuf>,
    /// The `--robot` file, read and checked once.
    #[arg(skip)]
    pub nav2_file: std::sync::OnceLock<std::result::Result<Option<Arc<Nav2Params>>, String>>,
}

/// The planning budgets a subcommand applies when --max-iterations / --time-limit are
/// not given.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BudgetDefaults {
    /// Iterations of one RRT-Connect call.
    pub max_iterations: usize,
    /// Seconds of one RRT-Connect call.
    pub time_limit: Option<f64>,
}

/// Iterations that solve every feasible query of the shared ROS maps (the largest
/// measured need is ~10⁵ on Willow), with a tenfold reserve.
pub const FIELD_MAX_ITERATIONS: usize = 1_000_000;

/// `plan` and `simulate`'s time limit, seconds.
pub const INTERACTIVE_TIME_LIMIT: f64 = 30.0;

impl Default for BudgetDefaults {
    /// `plan` and `simulate`: the field's budget with a time limit.
    fn default() -> Self {
        BudgetDefaults {
            max_iterations: FIELD_MAX_ITERATIONS,
            time_limit: Some(INTERACTIVE_TIME_LIMIT),
        }
    }
}

impl BudgetDefaults {
    /// `experiment` and `bench` on `--world world`: the paper's k on the built-in worlds,
    /// the field's budget on map files; never a time limit, so the result depends on the
    /// seed alone.
    pub fn reproducible(world: &str) -> Self {
        BudgetDefaults {
            max_iterations: if smoothpath::map::BUILTIN.contains(&world) {
                RrtParams::default().max_iterations
            } else {
                FIELD_MAX_ITERATIONS
            },
            time_limit: None,
        }
    }
}

/// The default spline sampling step: (t_end − t_start) / (samples − 1).
fn default_t_step() -> f64 {
    let sp = SmoothParams::default();
    (sp.t_end - sp.t_start) / (sp.samples - 1) as f64
}

impl PipelineArgs {
    /// Builds the library parameters; the library checks them.
    pub fn to_params(&self) -> Result<PipelineParams> {
        if !(self.t_step.is_finite() && self.t_step > 0.0) {
            bail!("--t-step must be a positive number, got {}", self.t_step);
        }
        let samples = (self.t_end / self.t_step).round();
        // Parsed and checked once, for the inflation width and the robot alike.
        let shape = self.shape()?;
        let params = PipelineParams {
            inflate: InflateParams {
                shape: self.inflation,
                // The rectangle's is its width (--robot-width), the paper's square.
                width: shape.inflation_width(),
                radius: self.inflation_radius,
            },
            rrt: RrtParams {
                step: self.step,
                threshold: self.threshold,
                max_iterations: self.max_iterations.unwrap_or(self.budget.max_iterations),
                time_limit: match self.time_limit {
                    Some(0.0) => None,
                    Some(t) => Some(t),
                    None => self.budget.time_limit,
                },
                max_nodes: self.max_nodes,
            },
            prune: PruneParams {
                tolerance: self.rdp_tolerance,
                collision_aware: !self.plain_rdp,
            },
            smooth: SmoothParams {
                t_start: 0.0,
                t_end: self.t_end,
                samples: if samples.is_finite() && samples < 1e12 {
                    samples as usize + 1
                } else {
                    usize::MAX
                },
            },
            repair: RepairParams {
                rule: self.repair_rule,
                max_rounds: self.max_repair_rounds,
                max_control_points: self.max_control_points,
            },
            shortcut: self.shortcut.then_some(self.shortcut_rounds),
            optimise: self.optimise,
        };
        params.validate().map_err(flag_error)?;
        Robot::with_footprint(shape)
            .validate()
            .map_err(flag_error)?;
        Ok(params)
    }

    /// The footprint these flags describe: --footprint, --robot-radius, or the
    /// --robot-length × --robot-width rectangle.
    pub fn shape(&self) -> Result<Footprint> {
        if let (Some(file), false) = (self.nav2()?, param_given("footprint")) {
            if let Some(f) = &file.footprint {
                return Ok(f.clone());
            }
        }
        if let Some(text) = &self.footprint {
            let pts = smoothpath::footprint::parse_nav2(text)
                .map_err(|e| anyhow!("--footprint {text:?}: {e}"))?;
            return Footprint::polygon(&pts).map_err(flag_error);
        }
        if let Some(r) = self.robot_radius {
            let f = Footprint::circle(r);
            f.validate().map_err(flag_error)?;
            return Ok(f);
        }
        Ok(Footprint::rectangle(self.robot_length, self.robot_width))
    }

    /// The `--robot` Nav2 file, read once; its notes are printed the first time.
    pub fn nav2(&self) -> Result<Option<Arc<Nav2Params>>> {
        let read = self.nav2_file.get_or_init(|| {
            let Some(path) = &self.robot else {
                return Ok(None);
            };
            let file = Nav2Params::read(path).map_err(|e| format!("--robot {e}"))?;
            for note in &file.notes {
                eprintln!("note: --robot {}: {note}", path.display());
            }
            Ok(Some(Arc::new(file)))
        });
        read.clone().map_err(|e| anyhow!(e))
    }

    /// The robot these flags describe (limits at their defaults).
    pub fn robot(&self) -> Result<Robot> {
        Ok(Robot::with_footprint(self.shape()?))
    }

    /// Checked safety parameters, if --safety is given. The safety flags are checked
    /// without it too: `--tracking-tolerance nan` on a paper run is still garbage, and
    /// accepting it would say it was used.
    pub fn safety_params(&self) -> Result<Option<SafetyParams>> {
        let sp = SafetyParams {
            clearance: self.safety.unwrap_or_default(),
            tracking_tolerance: self.tracking_tolerance,
            se2_max_expansions: self.se2_max_expansions,
            end_windows: !self.no_end_windows,
            ..SafetyParams::default()
        };
        sp.validate().map_err(flag_error)?;
        Ok(self.safety.is_some().then_some(sp))
    }

    /// Prepares `world` for the paper's pipeline, or the safety pipeline with --safety
    /// whose plans must survive `drive`'s predicted run.
    pub fn prepare(&self, world: &Arc<World>, drive: DriveModel) -> Result<Prepared> {
        self.config_for(drive)?.prepare(world)
    }

    /// The pipeline these flags and `sim`'s controller flags ask for, converted and
    /// checked once: before any world is read, so a bad flag costs no map load.
    pub fn config(&self, sim: &SimArgs) -> Result<PipelineConfig> {
        self.config_for(sim.drive_model(self)?)
    }

    /// [`PipelineArgs::config`] for a given drive model.
    fn config_for(&self, drive: DriveModel) -> Result<PipelineConfig> {
        Ok(PipelineConfig {
            params: self.to_params()?,
            safety: self.safety_params()?,
            drive,
        })
    }
}

/// Checked pipeline parameters of one invocation: what `--safety` and the pipeline,
/// robot and controller flags ask for.
#[derive(Clone, Debug)]
pub struct PipelineConfig {
    /// The pipeline's stage parameters.
    pub params: PipelineParams,
    /// The safety requirement, with `--safety`.
    pub safety: Option<SafetyParams>,
    /// The robot, controller and harness that drive (and that a safety plan is
    /// verified for).
    pub drive: DriveModel,
}

impl PipelineConfig {
    /// Prepares `world` for the paper's pipeline, or the safety pipeline whose plans must
    /// survive the drive model's predicted run.
    pub fn prepare(&self, world: &Arc<World>) -> Result<Prepared> {
        match self.safety {
            Some(sp) => Prepared::for_drive(world, self.params, self.drive.clone(), sp),
            None => Prepared::new(world, self.params),
        }
        .map_err(flag_error)
    }
}

pub use super::io::{add_bag, bag_name, write_output, Inputs, Outputs};

/// Robot and controller flags of the physics validation.
#[derive(Args, Debug, Clone)]
pub struct SimArgs {
    /// Speed limit, m/s.
    #[arg(
        long,
        default_value_t = Robot::default().max_speed,
        allow_negative_numbers = true,
        help_heading = "Physics robot"
    )]
    pub max_speed: f64,
    /// Acceleration limit, m/s².
    #[arg(
        long,
        default_value_t = Robot::default().max_accel,
        allow_negative_numbers = true,
        help_heading = "Physics robot"
    )]
    pub max_accel: f64,
    /// Turn-rate limit, rad/s.
    #[arg(
        long,
        default_value_t = Robot::default().max_turn_rate,
        allow_negative_numbers = true,
        help_heading = "Physics robot"
    )]
    pub max_turn_rate: f64,
    /// Angular acceleration limit, rad/s² (Nav2 RPP's `max_angular_accel`, and its
    /// default): the turn rate changes by at most this × dt a step, in the prediction
    /// and physics alike.
    #[arg(
        long,
        default_value_t = smoothpath::nav2::NAV2_MAX_ANGULAR_ACCEL,
        allow_negative_numbers = true,
        help_heading = "Physics robot"
    )]
    pub max_angular_accel: f64,
    /// No angular acceleration limit: the turn rate may jump within a step (the tracker
    /// before the limit existed).
    #[arg(
        long,
        conflicts_with = "max_angular_accel",
        help_heading = "Physics robot"
    )]
    pub no_max_angular_accel: bool,
    /// Heading mode: `planned` (the headings an SE(2) plan carries, turning in place at its
    /// vertices, so the base may translate sideways; on any other path as `tangent`),
    /// `tangent` (long axis turns toward the direction of travel) or `fixed` (keeps the
    /// direction of the first leg).
    #[arg(
        long,
        default_value_t = Controller::default().heading,
        help_heading = "Physics robot"
    )]
    pub heading: HeadingMode,
    /// With `--heading fixed`: the heading the safety pipeline plans at and the robot
    /// holds, radians in the map frame (default: the direction from start to goal).
    #[arg(long, allow_negative_numbers = true, help_heading = "Physics robot")]
    pub fixed_heading: Option<f64>,
    /// Steering law: `tangent` (feed-forward along the path plus lateral correction) or
    /// `pure-pursuit` (head for the lookahead point).
    #[arg(
        long,
        default_value_t = Controller::default().steering,
        help_heading = "Physics controller"
    )]
    pub steering: Steering,
    /// Lookahead distance L, metres (Nav2 `lookahead_dist`): pure pursuit's when it is not
    /// velocity-scaled, and the tangent law's progress window.
    #[arg(
        long,
        visible_alias = "lookahead-dist",
        default_value_t = Controller::default().lookahead,
        allow_negative_numbers = true,
        help_heading = "Physics controller"
    )]
    pub lookahead: f64,
    /// Extra lookahead per m/s of speed, seconds, added to L (L + v·t, the flag's meaning
    /// before Nav2's velocity scaling; see --velocity-lookahead-time for clamp(v·t, min, max)).
    #[arg(
        long,
        default_value_t = Controller::default().lookahead_time,
        allow_negative_numbers = true,
        help_heading = "Physics controller"
    )]
    pub lookahead_time: f64,
    /// Goal tolerance, metres.
    #[arg(
        long,
        default_value_t = Controller::default().goal_tolerance,
        allow_negative_numbers = true,
        help_heading = "Physics controller"
    )]
    pub goal_tolerance: f64,
    /// Nav2 `lookahead_time`: pure pursuit's lookahead is clamp(v · this, min, max), s.
    #[arg(long, default_value_t = Controller::default().velocity_lookahead_time, allow_negative_numbers = true, help_heading = "Physics controller")]
    pub velocity_lookahead_time: f64,
    /// Nav2 `min_lookahead_dist`, metres.
    #[arg(long, default_value_t = Controller::default().min_lookahead_dist, allow_negative_numbers = true, help_heading = "Physics controller")]
    pub min_lookahead_dist: f64,
    /// Nav2 `max_lookahead_dist`, metres.
    #[arg(long, default_value_t = Controller::default().max_lookahead_dist, allow_negative_numbers = true, help_heading = "Physics controller")]
    pub max_lookahead_dist: f64,
    /// Pure pursuit with the fixed --lookahead instead of the velocity-scaled one (Nav2
    /// `use_velocity_scaled_lookahead_dist: false`).
    #[arg(long, help_heading = "Physics controller")]
    pub no_velocity_scaled_lookahead: bool,
    /// Nav2 `regulated_linear_scaling_min_radius`, metres.
    #[arg(long, default_value_t = Controller::default().regulated_linear_scaling_min_radius, allow_negative_numbers = true, help_heading = "Physics controller")]
    pub regulated_linear_scaling_min_radius: f64,
    /// Nav2 `regulated_linear_scaling_min_speed`, m/s.
    #[arg(long, default_value_t = Controller::default().regulated_linear_scaling_min_speed, allow_negative_numbers = true, help_heading = "Physics controller")]
    pub regulated_linear_scaling_min_speed: f64,
    /// Nav2 `approach_velocity_scaling_dist`, metres.
    #[arg(long, default_value_t = Controller::default().approach_velocity_scaling_dist, allow_negative_numbers = true, help_heading = "Physics controller")]
    pub approach_velocity_scaling_dist: f64,
    /// Nav2 `min_approach_linear_velocity`, m/s.
    #[arg(long, default_value_t = Controller::default().min_approach_linear_velocity, allow_negative_numbers = true, help_heading = "Physics controller")]
    pub min_approach_linear_velocity: f64,
    /// Time constant of the speed command's filter, seconds: the commanded speed moves
    /// toward what the regulations ask at (target − speed) / this per second, with a jerk
    /// of at most --max-accel / this, and brakes at a constant deceleration to each limit
    /// ahead (under the step-by-step law's limit), so the command follows the regulation
    /// instead of toggling at the full acceleration each step
    /// (`results/command_smoothness.md` measures both laws).
    #[arg(
        long,
        default_value_t = smoothpath::track::DEFAULT_SMOOTHING_TIME,
        allow_negative_numbers = true,
        help_heading = "Physics controller"
    )]
    pub speed_smoothing_time: f64,
    /// The step-by-step speed law instead of the filter: each step commands the most the
    /// regulations allow within the acceleration limit (the tracker before the filter
    /// existed; its command toggles where a regulation depends on the speed).
    #[arg(
        long,
        conflicts_with = "speed_smoothing_time",
        help_heading = "Physics controller"
    )]
    pub step_speed_law: bool,
    /// Safety plans: clearance beyond D_s the controller's predicted run must prove,
    /// covering the kinematic-vs-physics gap, metres.
    #[arg(
        long,
        default_value_t = DriveModel::new(Robot::default()).margin,
        allow_negative_numbers = true,
        help_heading = "Physics controller"
    )]
    pub prediction_margin: f64,
    /// Simulation time step, seconds.
    #[arg(
        long,
        default_value_t = Harness::default().dt,
        allow_negative_numbers = true,
        help_heading = "Physics controller"
    )]
    pub dt: f64,
}

impl SimArgs {
    /// Builds the robot, the tracker and the harness; the library checks them.
    pub fn to_config(&self, pipeline: &PipelineArgs) -> Result<(Robot, Controller, Harness)> {
        let robot = Robot {
            footprint: pipeline.shape()?,
            max_speed: self.max_speed,
            max_accel: self.max_accel,
            max_turn_rate: self.max_turn_rate,
            max_angular_accel: (!self.no_max_angular_accel).then_some(self.max_angular_accel),
        };
        let controller = Controller {
            steering: self.steering,
            heading: self.heading,
            lookahead: self.lookahead,
            lookahead_time: self.lookahead_time,
            goal_tolerance: self.goal_tolerance,
            use_velocity_scaled_lookahead_dist: !self.no_velocity_scaled_lookahead,
            velocity_lookahead_time: self.velocity_lookahead_time,
            min_lookahead_dist: self.min_lookahead_dist,
            max_lookahead_dist: self.max_lookahead_dist,
            regulated_linear_scaling_min_radius: self.regulated_linear_scaling_min_radius,
            regulated_linear_scaling_min_speed: self.regulated_linear_scaling_min_speed,
            approach_velocity_scaling_dist: self.approach_velocity_scaling_dist,
            min_approach_linear_velocity: self.min_approach_linear_velocity,
            fixed_heading: self.fixed_heading,
            speed_smoothing_time: (!self.step_speed_law).then_some(self.speed_smoothing_time),
            ..Controller::default()
        };
        let (mut robot, mut controller) = (robot, controller);
        if let Some(file) = pipeline.nav2()? {
            file.apply(&mut robot, &mut controller, param_given);
        }
        let harness = Harness {
            dt: self.dt,
            ..Harness::default()
        };
        robot.validate().map_err(flag_error)?;
        controller.validate().map_err(flag_error)?;
        harness.validate().map_err(flag_error)?;
        Ok((robot, controller, harness))
    }

    /// The controller a safety plan is verified for: the one these flags drive with.
    pub fn drive_model(&self, pipeline: &PipelineArgs) -> Result<DriveModel> {
        let (robot, controller, harness) = self.to_config(pipeline)?;
        let model = DriveModel {
            robot,
            controller,
            harness,
            margin: self.prediction_margin,
        };
        model.validate().map_err(flag_error)?;
        Ok(model)
    }
}

/// CI-friendly assertions on physics runs: `--require-clearance D`, `--max-contacts N`.
#[derive(Args, Debug, Clone)]
pub struct LimitArgs {
    /// Fail (exit 3) if any run's minimum footprint clearance is below this, metres.
    #[arg(long, allow_negative_numbers = true, help_heading = "Assertions")]
    pub require_clearance: Option<f64>,
    /// Fail (exit 3) if any run has more contact starts than this.
    #[arg(long, help_heading = "Assertions")]
    pub max_contacts: Option<usize>,
}

impl LimitArgs {
    /// The library's limits.
    pub fn limits(&self) -> Result<smoothpath::sim::Limits> {
        if let Some(d) = self.require_clearance {
            if !d.is_finite() {
                bail!("--require-clearance must be a finite distance, got {d}");
            }
        }
        Ok(smoothpath::sim::Limits {
            min_clearance: self.require_clearance,
            max_contacts: self.max_contacts,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parameters_map_to_flags_only_where_one_exists() {
        assert_eq!(flag_for("max_speed").as_deref(), Some("--max-speed"));
        assert_eq!(flag_for("robot_width").as_deref(), Some("--robot-width"));
        // A global flag, declared on the top level only.
        assert_eq!(flag_for("max_cells").as_deref(), Some("--max-cells"));
        // Parameters no command sets.
        for name in [
            "se2_step",
            "heading_window",
            "creep_speed",
            "replans",
            "control",
        ] {
            assert_eq!(flag_for(name), None, "{name}");
        }
        let e = flag_error(ParamError::new("se2_step", -1.0, "must be positive"));
        assert_eq!(
            e.to_string(),
            "parameter se2_step (not a flag: set from the other flags or fixed) must be \
             positive, got -1"
        );
        let e = flag_error(ParamError::new("max_speed", -1.0, "must be positive"));
        assert_eq!(e.to_string(), "--max-speed must be positive, got -1");
    }
}
