//! MovingAI benchmark scenarios: each `.scen` problem planned by the pipeline, its lengths
//! set against the scenario's octile optimum and the any-angle length on the same grid,
//! and optionally driven in physics.

use std::path::{Path, PathBuf};

use serde_json::{json, Value};

use crate::experiment::{simulate_plan, strip_trajectory};
use crate::map::{MapError, ScenProblem};
use crate::pipeline::{PlanReport, Prepared};
use crate::plan::anyangle::theta_star;
use crate::rng::trial_seed;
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

/// One problem's record: `problem` (0-based line among the problems), `bucket`, `start`
/// and `goal` (metres, world frame), `optimal` (the `.scen` octile length × resolution),
/// `any_angle` (Theta* on the planning grid, metres; `null` if it finds none), `solved`,
/// the `plan --json` contract when solved (`raw`, `pruned`, `smoothed`, `params`,
/// `timing_us`, …) or `error`, and the physics `runs` when a simulation is given.
pub fn run_problem(
    prepared: &Prepared,
    sim: Option<&Simulation>,
    problem: &ScenProblem,
    index: usize,
    seed: u64,
) -> Value {
    let res = prepared.world.resolution();
    let (start, goal) = problem.endpoints(res);
    let plan_seed = trial_seed(seed, index as u64);
    let planned = prepared.plan(start, goal, plan_seed);
    let free = |p| !prepared.inflated.point_blocked(p);
    let any = (free(&start) && free(&goal))
        .then(|| theta_star(&prepared.inflated, start, goal))
        .flatten();
    let mut v = match &planned {
        Ok(p) => serde_json::to_value(PlanReport::new(p, prepared)).unwrap_or(Value::Null),
        Err(e) => json!({"solved": false, "termination": e.termination(),
                         "error": e.to_string(), "failure": e}),
    };
    crate::output::stamp_doc(&mut v, "scenario");
    if let Value::Object(m) = &mut v {
        m.insert("problem".into(), json!(index));
        m.insert("bucket".into(), json!(problem.bucket));
        m.insert("start".into(), json!([start.x, start.y]));
        m.insert("goal".into(), json!([goal.x, goal.y]));
        m.insert("seed".into(), json!(plan_seed));
        m.insert("optimal".into(), json!(problem.optimal * res));
        m.insert("any_angle".into(), json!(any.as_ref().map(|a| a.length)));
        if let (Ok(p), Some(sim)) = (&planned, sim) {
            let (runs, errors) = simulate_plan(sim, p);
            let runs: Vec<_> = runs.into_iter().map(strip_trajectory).collect();
            m.insert("runs".into(), json!(runs));
            if !errors.is_empty() {
                m.insert("sim_errors".into(), json!(errors));
            }
        }
    }
    v
}

fn f(v: &Value, path: &[&str]) -> Option<f64> {
    path.iter().try_fold(v, |v, k| v.get(k))?.as_f64()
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
pub fn summary(records: &[Value], title: &str) -> String {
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
    let mut buckets: Vec<u64> = records
        .iter()
        .filter_map(|r| r["bucket"].as_u64())
        .collect();
    buckets.sort_unstable();
    buckets.dedup();
    // All problems first, then bucket by bucket.
    out += &row("all", &records.iter().collect::<Vec<_>>());
    for b in buckets {
        let rs: Vec<&Value> = records
            .iter()
            .filter(|r| r["bucket"].as_u64() == Some(b))
            .collect();
        out += &row(&b.to_string(), &rs);
    }
    out
}

/// One table row over `rs`: success, length ratios, plan time and physics.
fn row(label: &str, rs: &[&Value]) -> String {
    let solved: Vec<&&Value> = rs.iter().filter(|r| r["solved"] == true).collect();
    let ratio = |num: &[&str], den: &str| -> Vec<f64> {
        solved
            .iter()
            .filter_map(|r| Some(f(r, num)? / f(r, &[den])?))
            .collect()
    };
    let aa: Vec<f64> = rs
        .iter()
        .filter_map(|r| Some(f(r, &["any_angle"])? / f(r, &["optimal"])?))
        .collect();
    let (aa_m, _) = med_p90(aa);
    let (raw_m, raw_p) = med_p90(ratio(&["raw", "length"], "optimal"));
    let (sm_m, sm_p) = med_p90(ratio(&["smoothed", "length"], "optimal"));
    let sa = ratio(&["smoothed", "length"], "any_angle");
    let sa_min = sa.iter().copied().fold(f64::INFINITY, f64::min);
    let (sa_m, sa_p) = med_p90(sa);
    let times: Vec<f64> = solved
        .iter()
        .filter_map(|r| Some(f(r, &["timing_us", "total"])? / 1000.0))
        .collect();
    let (t_m, t_p) = med_p90(times);
    let runs: Vec<&Value> = solved
        .iter()
        .filter_map(|r| r["runs"].as_array())
        .flatten()
        .filter(|run| run["path"] == "smoothed")
        .collect();
    let physics = if runs.is_empty() {
        "not run".to_string()
    } else {
        let reached = runs.iter().filter(|r| r["reached_goal"] == true).count();
        let contacts: u64 = runs.iter().filter_map(|r| r["contacts"].as_u64()).sum();
        let min = runs
            .iter()
            .filter_map(|r| r["min_clearance"].as_f64())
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
