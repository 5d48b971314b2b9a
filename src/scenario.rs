//! MovingAI benchmark scenarios: each `.scen` problem planned by the pipeline, its lengths
//! set against the scenario's octile optimum and the any-angle length on the same grid,
//! and optionally driven in physics.

use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::experiment::{simulate_plan, strip_trajectory};
use crate::geom::Point;
use crate::map::{MapError, ScenProblem};
use crate::pipeline::{Outcome, PlanReport, Prepared};
use crate::plan::anyangle::theta_star;
use crate::plan::PlanError;
use crate::rng::trial_seed;
use crate::sim::SimReport;
use crate::sim::Simulation;
use crate::stats::quantile;

/// Why a scenario cannot run.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The `.scen` could not be read.
    #[error(transparent)]
    Map(#[from] MapError),
    /// The problems name more than one map.
    #[error("{scen}: problems name several maps ({first} and {other}); give --map")]
    SeveralMaps {
        /// The scenario file.
        scen: PathBuf,
        /// The first map named.
        first: String,
        /// Another.
        other: String,
    },
    /// A problem was made for another map size.
    #[error("{scen}: problem {index} is for a {w} × {h} map, but {map} is {mw} × {mh}")]
    Size {
        /// The scenario file.
        scen: PathBuf,
        /// 0-based problem index.
        index: usize,
        /// The problem's map size.
        w: usize,
        /// The problem's map size.
        h: usize,
        /// The map file.
        map: PathBuf,
        /// The map's size.
        mw: usize,
        /// The map's size.
        mh: usize,
    },
    /// No problem lies in the requested buckets.
    #[error("{scen}: no problem in buckets {lo}..{hi}")]
    Empty {
        /// The scenario file.
        scen: PathBuf,
        /// First bucket.
        lo: u32,
        /// Last bucket.
        hi: u32,
    },
}

/// The map a scenario is for: the file beside the `.scen` named as its problems name it
/// (the directories in that name are the benchmark's, not the user's).
pub fn map_beside(scen: &Path, problems: &[ScenProblem]) -> Result<PathBuf, ScenarioError> {
    let first = problems.first().map(|p| p.map.clone()).unwrap_or_default();
    if let Some(p) = problems.iter().find(|p| p.map != first) {
        return Err(ScenarioError::SeveralMaps {
            scen: scen.to_path_buf(),
            first,
            other: p.map.clone(),
        });
    }
    let name = Path::new(&first.replace('\\', "/"))
        .file_name()
        .map(|s| s.to_os_string())
        .unwrap_or_default();
    Ok(scen.parent().unwrap_or(Path::new(".")).join(name))
}

/// Checks that every problem was made for a map of the size of `map_path`'s grid.
pub fn check_sizes(
    scen: &Path,
    map_path: &Path,
    problems: &[ScenProblem],
    size: [usize; 2],
) -> Result<(), ScenarioError> {
    match problems.iter().position(|p| p.size != size) {
        Some(index) => Err(ScenarioError::Size {
            scen: scen.to_path_buf(),
            index,
            w: problems[index].size[0],
            h: problems[index].size[1],
            map: map_path.to_path_buf(),
            mw: size[0],
            mh: size[1],
        }),
        None => Ok(()),
    }
}

/// One problem's record (a line of `scenario.jsonl`): `problem` (0-based line among the
/// problems), `bucket`, `start` and `goal` (metres, world frame), `optimal` (the `.scen`
/// octile length × resolution), `any_angle` (Theta* on the planning grid, metres; `null`
/// if it finds none), the `plan --json` contract when solved (`raw`, `pruned`,
/// `smoothed`, `params`, `timing_us`, …) or the failure shape (`solved: false`,
/// `termination`, `error`, `failure`), and the physics `runs` when a simulation is given.
#[derive(Clone, Debug)]
pub struct ScenarioRecord {
    /// The plan's report, or why planning failed.
    pub plan: Result<PlanReport, PlanError>,
    /// 0-based index among the problems.
    pub problem: usize,
    /// The `.scen` bucket.
    pub bucket: u64,
    /// Start, metres (world frame).
    pub start: Point,
    /// Goal, metres (world frame).
    pub goal: Point,
    /// Planner seed.
    pub seed: u64,
    /// The `.scen` octile optimum, metres.
    pub optimal: f64,
    /// Theta* length on the planning grid, metres (None if it finds none).
    pub any_angle: Option<f64>,
    /// Physics runs of a solved problem when a simulation is given (no trajectories).
    pub runs: Option<Vec<SimReport>>,
    /// Physics runs that could not run, as `path: error`.
    pub sim_errors: Vec<String>,
}

/// A scenario record as written: the outcome flattened, stamped with the tool, version
/// and `smoothpath/scenario/vN` schema (over the plan's own), then the problem's keys.
#[derive(Serialize)]
struct ScenarioOut<'a> {
    #[serde(flatten)]
    outcome: Outcome<'a>,
    tool: String,
    version: &'static str,
    schema: String,
    problem: usize,
    bucket: u64,
    start: [f64; 2],
    goal: [f64; 2],
    seed: u64,
    optimal: f64,
    any_angle: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    runs: Option<&'a [SimReport]>,
    #[serde(skip_serializing_if = "<[_]>::is_empty")]
    sim_errors: &'a [String],
}

impl Serialize for ScenarioRecord {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        ScenarioOut {
            outcome: Outcome::of(&self.plan),
            tool: crate::output::tool(),
            version: env!("CARGO_PKG_VERSION"),
            schema: crate::output::schema("scenario"),
            problem: self.problem,
            bucket: self.bucket,
            start: [self.start.x, self.start.y],
            goal: [self.goal.x, self.goal.y],
            seed: self.seed,
            optimal: self.optimal,
            any_angle: self.any_angle,
            runs: self.runs.as_deref(),
            sim_errors: &self.sim_errors,
        }
        .serialize(s)
    }
}

impl ScenarioRecord {
    /// The record as one line of JSON, keys sorted (through `serde_json`'s map, where the
    /// record's stamp replaces the plan's `tool`, `version` and `schema`).
    pub fn to_line(&self) -> String {
        serde_json::to_value(self)
            .unwrap_or(serde_json::Value::Null)
            .to_string()
    }

    /// The physics run of the smoothed path, when one was driven.
    fn smoothed_runs(&self) -> impl Iterator<Item = &SimReport> {
        self.runs.iter().flatten().filter(|r| r.path == "smoothed")
    }
}

/// Plans one problem (and drives it in `sim`): its [`ScenarioRecord`].
pub fn run_problem(
    prepared: &Prepared,
    sim: Option<&Simulation>,
    problem: &ScenProblem,
    index: usize,
    seed: u64,
) -> ScenarioRecord {
    let res = prepared.world.resolution();
    let (start, goal) = problem.endpoints(res);
    let plan_seed = trial_seed(seed, index as u64);
    let planned = prepared.plan(start, goal, plan_seed);
    let free = |p| !prepared.inflated.point_blocked(p);
    let any = (free(&start) && free(&goal))
        .then(|| theta_star(&prepared.inflated, start, goal))
        .flatten();
    let (mut runs, mut sim_errors) = (None, Vec::new());
    if let (Ok(p), Some(sim)) = (&planned, sim) {
        let (r, errors) = simulate_plan(sim, p);
        runs = Some(r.into_iter().map(strip_trajectory).collect());
        sim_errors = errors;
    }
    ScenarioRecord {
        plan: planned.map(|p| PlanReport::new(&p, prepared)),
        problem: index,
        bucket: problem.bucket.into(),
        start,
        goal,
        seed: plan_seed,
        optimal: problem.optimal * res,
        any_angle: any.as_ref().map(|a| a.length),
        runs,
        sim_errors,
    }
}

fn med_p90(mut v: Vec<f64>) -> (String, String) {
    if v.is_empty() {
        return (crate::human::MISSING.into(), crate::human::MISSING.into());
    }
    let m = quantile(&mut v, 0.5);
    let p = quantile(&mut v, 0.9);
    (format!("{m:.3}"), format!("{p:.3}"))
}

/// The Markdown summary of a scenario's records, one row per bucket.
pub fn summary(records: &[ScenarioRecord], title: &str) -> String {
    let mut out = format!(
        "# {title}\n\n`optimal` is the `.scen` octile optimum; `any-angle` is Theta* on the \
planning grid (an upper bound of the true any-angle optimum, measured within 0.3 % on \
average in tests/anyangle.rs). Ratios are median / p90 over the solved problems of a \
bucket; plan time is `timing_us.total`; — : nothing to measure (no problem solved, \
no any-angle path).\n\n\
| bucket | problems | solved | any-angle ÷ optimal | raw ÷ optimal | smoothed ÷ optimal | \
smoothed ÷ any-angle (med / p90 / min) | plan ms (med / p90) | physics: reached / contacts / min clearance (mm) |\n\
|---|---|---|---|---|---|---|---|---|\n"
    );
    let mut buckets: Vec<u64> = records.iter().map(|r| r.bucket).collect();
    buckets.sort_unstable();
    buckets.dedup();
    // All problems first, then bucket by bucket.
    out += &row("all", &records.iter().collect::<Vec<_>>());
    for b in buckets {
        let rs: Vec<&ScenarioRecord> = records.iter().filter(|r| r.bucket == b).collect();
        out += &row(&b.to_string(), &rs);
    }
    out
}

/// One table row over `rs`: success, length ratios, plan time and physics.
fn row(label: &str, rs: &[&ScenarioRecord]) -> String {
    let solved: Vec<(&ScenarioRecord, &PlanReport)> = rs
        .iter()
        .filter_map(|r| Some((*r, r.plan.as_ref().ok()?)))
        .collect();
    let ratio = |num: fn(&PlanReport) -> f64, den: fn(&ScenarioRecord) -> Option<f64>| {
        solved
            .iter()
            .filter_map(|(r, p)| Some(num(p) / den(r)?))
            .collect::<Vec<f64>>()
    };
    let optimal = |r: &ScenarioRecord| Some(r.optimal);
    let any_angle = |r: &ScenarioRecord| r.any_angle;
    let aa: Vec<f64> = rs
        .iter()
        .filter_map(|r| Some(r.any_angle? / r.optimal))
        .collect();
    let (aa_m, _) = med_p90(aa);
    let (raw_m, raw_p) = med_p90(ratio(|p| p.raw.length, optimal));
    let (sm_m, sm_p) = med_p90(ratio(|p| p.smoothed.length, optimal));
    let sa = ratio(|p| p.smoothed.length, any_angle);
    let sa_min = sa.iter().copied().fold(f64::INFINITY, f64::min);
    let (sa_m, sa_p) = med_p90(sa);
    let times: Vec<f64> = solved
        .iter()
        .map(|(_, p)| p.timing_us.total / 1000.0)
        .collect();
    let (t_m, t_p) = med_p90(times);
    let runs: Vec<&SimReport> = solved.iter().flat_map(|(r, _)| r.smoothed_runs()).collect();
    let physics = if runs.is_empty() {
        "not run".to_string()
    } else {
        let reached = runs.iter().filter(|r| r.reached_goal).count();
        let contacts: usize = runs.iter().map(|r| r.contacts).sum();
        let min = runs
            .iter()
            .map(|r| r.min_clearance)
            .fold(f64::INFINITY, f64::min);
        format!(
            "{reached}/{} / {contacts} / {}",
            runs.len(),
            crate::human::mm(min)
        )
    };
    format!(
        "| {label} | {} | {} | {aa_m} | {raw_m} / {raw_p} | {sm_m} / {sm_p} | {sa_m} / {sa_p} / {} | {t_m} / {t_p} | {physics} |\n",
        rs.len(),
        solved.len(),
        crate::human::fixed(sa_min, 3),
    )
}
