//! An experiment as an OMPL benchmark log, the text format `ompl_benchmark_statistics.py`
//! (`ompl.tools.readBenchmarkLog`) reads into the SQLite database Planner Arena plots.
//! Each pipeline is two "planners": its raw RRT-Connect path (`…_raw`) and its final
//! smoothed path, with OMPL's run property names where the meaning is OMPL's (`time`,
//! `solved`, `solution length`, …) and ours beside them (physics, clearance, validity).

use std::io::Write;

use super::source::{Next, Trials};
use super::{ExperimentError, Identity, Trial};
use crate::pipeline::PlanReport;
use crate::sim::SimReport;

/// What the log's header states about the experiment.
#[derive(Clone, Debug)]
pub struct OmplHeader<'a> {
    /// The identity (tool, world, hash, seed, trials, pipeline).
    pub identity: &'a Identity,
    /// Steering of the controller that drove the runs (`pure-pursuit`, `tangent`).
    pub steering: &'a str,
    /// Free text of the setup (the command line, robot and controller).
    pub setup: &'a str,
    /// Wall time of the batch, seconds.
    pub total_seconds: f64,
    /// Time budget of one planner call, seconds (0: none).
    pub time_limit: f64,
    /// The start date as `YYYY-MM-DD HH:MM:SS` (UTC).
    pub date: &'a str,
    /// The host.
    pub host: &'a str,
}

/// One planner of the log: which path of which pipeline.
struct Planner {
    name: String,
    raw: bool,
    /// The paper baseline's runs (each trial's `baseline`), not the main pipeline's.
    baseline: bool,
    runs: usize,
    settings: Vec<(String, String)>,
}

/// What the planners' headers need, from one pass over the trials.
#[derive(Default)]
struct Sets {
    trials: usize,
    baselines: usize,
    first: Option<Trial>,
    first_baseline: Option<Trial>,
    planned: Option<PlanReport>,
    planned_baseline: Option<PlanReport>,
}

impl Sets {
    fn of(trials: &(impl Trials + ?Sized)) -> Result<Sets, ExperimentError> {
        let mut s = Sets::default();
        let note = |first: &mut Option<Trial>, planned: &mut Option<PlanReport>, t: &Trial| {
            if first.is_none() {
                *first = Some(t.clone());
            }
            if planned.is_none() {
                *planned = t.plan.as_ref().ok().cloned();
            }
        };
        trials.each(&mut |t| {
            s.trials += 1;
            note(&mut s.first, &mut s.planned, t);
            if let Some(b) = t.baseline.as_deref() {
                s.baselines += 1;
                note(&mut s.first_baseline, &mut s.planned_baseline, b);
            }
            Ok(Next::More)
        })?;
        Ok(s)
    }
}

/// Run properties, in OMPL's `name TYPE` form.
const PROPERTIES: [&str; 18] = [
    "time REAL",
    "simplification time REAL",
    "solved BOOLEAN",
    "approximate solution BOOLEAN",
    "solution length REAL",
    "solution smoothness REAL",
    "solution clearance REAL",
    "solution segments INTEGER",
    "graph states INTEGER",
    "iterations INTEGER",
    "valid BOOLEAN",
    "max curvature REAL",
    "repair rounds INTEGER",
    "physics contacts INTEGER",
    "physics min clearance REAL",
    "physics reached BOOLEAN",
    "trial INTEGER",
    "seed TEXT",
];

fn real(x: Option<f64>) -> String {
    match x {
        Some(x) if x.is_finite() => format!("{x}"),
        _ => "nan".into(),
    }
}

fn int(x: Option<usize>) -> String {
    x.map_or("nan".into(), |x| x.to_string())
}

fn flag(b: bool) -> &'static str {
    if b {
        "1"
    } else {
        "0"
    }
}

/// The values of one run, in [`PROPERTIES`] order.
fn run_values(t: &Trial, raw: bool) -> Vec<String> {
    let p: Option<&PlanReport> = t.plan.as_ref().ok();
    let run: Option<&SimReport> = t
        .runs
        .iter()
        .find(|r| r.path == if raw { "raw" } else { "smoothed" });
    let us = |x: f64| Some(x * 1e-6);
    let (time, simplification) = match p {
        Some(p) if raw => (us(p.timing_us.plan), Some(0.0)),
        Some(p) => (
            us(p.timing_us.plan),
            us(p.timing_us.total - p.timing_us.plan),
        ),
        None => (None, None),
    };
    let m = t.metrics();
    vec![
        real(time),
        real(simplification),
        flag(p.is_some()).into(),
        "0".into(),
        real(p.map(|p| if raw { p.raw.length } else { p.smoothed.length })),
        real(p.map(|p| {
            if raw {
                p.raw.smoothness
            } else {
                p.smoothed.smoothness
            }
        })),
        real(if raw { None } else { m.clearance }),
        int(p.map(|p| {
            if raw {
                p.raw.waypoints.saturating_sub(1)
            } else {
                p.control.count.saturating_sub(1)
            }
        })),
        int(p.map(|p| p.tree_nodes)),
        int(p.map(|p| p.iterations)),
        flag(if raw {
            p.is_some_and(|p| p.safety.is_none())
        } else {
            m.is_path_valid
        })
        .into(),
        real(p.filter(|_| !raw).map(|p| p.smoothed.max_curvature)),
        int(p.filter(|_| !raw).map(|p| p.smoothed.repair_rounds)),
        int(run.map(|r| r.contacts)),
        real(run.map(|r| r.min_clearance)),
        run.map_or("nan", |r| flag(r.reached_goal)).into(),
        t.index.to_string(),
        t.seed.to_string(),
    ]
}

/// The log's head: version, experiment name and properties, host, date, setup, seed,
/// budgets and the number of runs per planner.
fn write_header(w: &mut dyn Write, h: &OmplHeader, runs: usize) -> std::io::Result<()> {
    let id = h.identity;
    let version = id.tool.split_whitespace().last().unwrap_or("0.0.0");
    writeln!(w, "smoothpath version {version}")?;
    let name: String = format!("smoothpath_{}_{}_seed{}", id.world, id.pipeline, id.seed)
        .chars()
        .map(|c| if c.is_whitespace() { '_' } else { c })
        .collect();
    writeln!(w, "Experiment {name}")?;
    let props = [
        ("world TEXT", id.world.clone()),
        ("world_hash TEXT", id.world_hash.clone()),
        ("params_hash TEXT", id.params_hash.clone()),
        ("pipeline TEXT", id.pipeline.clone()),
        ("steering TEXT", h.steering.to_string()),
        ("physics BOOLEAN", flag(id.physics).to_string()),
    ];
    writeln!(w, "{} experiment properties", props.len())?;
    for (k, v) in &props {
        writeln!(w, "{k} = {}", v.replace('\n', " "))?;
    }
    writeln!(w, "Running on {}", one_token(h.host))?;
    writeln!(w, "Starting at {}", h.date)?;
    writeln!(w, "<<<|\n{}\n|>>>", h.setup.trim_end())?;
    writeln!(w, "<<<|\n|>>>")?;
    writeln!(w, "{} is the random seed", id.seed)?;
    writeln!(w, "{} seconds per run", h.time_limit)?;
    writeln!(w, "0 MB per run")?;
    writeln!(w, "{} runs per planner", runs)?;
    writeln!(w, "{} seconds spent to collect the data", h.total_seconds)?;
    writeln!(w, "0 enum types")?;
    Ok(())
}

/// Writes the OMPL benchmark log of `trials` (compacted trials suffice; they are read
/// once for the headers and once per planner, never held).
pub fn write_ompl_log(
    w: &mut dyn Write,
    h: &OmplHeader,
    trials: &(impl Trials + ?Sized),
) -> std::io::Result<()> {
    let id = h.identity;
    let reading = |e: ExperimentError| std::io::Error::other(e.to_string());
    let sets = Sets::of(trials).map_err(reading)?;
    write_header(w, h, sets.trials)?;
    let planners = planners(id, h.steering, &sets);
    writeln!(w, "{} planners", planners.len())?;
    for pl in &planners {
        writeln!(w, "{}", pl.name)?;
        writeln!(w, "{} common properties", pl.settings.len())?;
        for (k, v) in &pl.settings {
            writeln!(w, "{k} = {v}")?;
        }
        writeln!(w, "{} properties for each run", PROPERTIES.len())?;
        for p in PROPERTIES {
            writeln!(w, "{p}")?;
        }
        writeln!(w, "{} runs", pl.runs)?;
        let mut failed: Option<std::io::Error> = None;
        let mut rows = |t: &Trial| {
            let t = if pl.baseline {
                match t.baseline.as_deref() {
                    Some(b) => b,
                    None => return Ok(Next::More),
                }
            } else {
                t
            };
            let mut line = String::new();
            for v in run_values(t, pl.raw) {
                line.push_str(&v);
                line.push_str("; ");
            }
            line.push('\n');
            Ok(match w.write_all(line.as_bytes()) {
                Ok(()) => Next::More,
                Err(e) => {
                    failed = Some(e);
                    Next::Stop
                }
            })
        };
        trials.each(&mut rows).map_err(reading)?;
        if let Some(e) = failed {
            return Err(e);
        }
        writeln!(w, ".")?;
    }
    Ok(())
}

fn one_token(s: &str) -> String {
    let s: String = s.split_whitespace().collect::<Vec<_>>().join("_");
    if s.is_empty() {
        "UNKNOWN".into()
    } else {
        s
    }
}

/// The main pipeline's two planners and, when it ran, the paper baseline's two.
fn planners(id: &Identity, steering: &str, sets: &Sets) -> Vec<Planner> {
    let variant = |p: &str, t: Option<&Trial>| {
        let mut name = format!("smoothpath_{p}");
        if let Some(r) = t.and_then(|t| t.plan.as_ref().ok()) {
            if r.shortcut.is_some() {
                name.push_str("_shortcut");
            }
            if r.params.optimise {
                name.push_str("_optimise");
            }
        }
        format!("{name}_{steering}")
    };
    let mut out = Vec::new();
    let main = (
        id.pipeline.as_str(),
        false,
        sets.trials,
        &sets.first,
        &sets.planned,
    );
    let base = (
        "paper",
        true,
        sets.baselines,
        &sets.first_baseline,
        &sets.planned_baseline,
    );
    for (pipeline, baseline, runs, first, planned) in [main, base] {
        if runs == 0 {
            continue;
        }
        let name = variant(pipeline, first.as_ref());
        let settings = settings(planned.as_ref());
        out.push(Planner {
            name: format!("{name}_raw"),
            raw: true,
            baseline,
            runs,
            settings: settings.clone(),
        });
        out.push(Planner {
            name,
            raw: false,
            baseline,
            runs,
            settings,
        });
    }
    out
}

/// A planner's settings, from its first planned trial.
fn settings(p: Option<&PlanReport>) -> Vec<(String, String)> {
    let Some(p) = p else {
        return Vec::new();
    };
    let q = &p.params;
    let mut s = vec![
        ("step".to_string(), q.step.to_string()),
        ("threshold".into(), q.threshold.to_string()),
        ("max_iterations".into(), q.max_iterations.to_string()),
        ("rdp_tolerance".into(), q.rdp_tolerance.to_string()),
        ("samples".into(), q.samples.to_string()),
        ("max_repair_rounds".into(), q.max_repair_rounds.to_string()),
    ];
    if let Some(sf) = &p.safety {
        s.push(("clearance".into(), sf.clearance.to_string()));
        s.push((
            "tracking_tolerance".into(),
            sf.tracking_tolerance.to_string(),
        ));
    }
    s
}

/// `YYYY-MM-DD HH:MM:SS` (UTC) of a time given as seconds since the Unix epoch.
pub fn utc_date(secs: u64) -> String {
    let (days, rem) = (secs / 86_400, secs % 86_400);
    // Howard Hinnant's civil-from-days.
    let z = days as i64 + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02} {:02}:{:02}:{:02}",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

#[cfg(test)]
mod tests {
    use super::utc_date;

    #[test]
    fn dates_match_known_epochs() {
        assert_eq!(utc_date(0), "1970-01-01 00:00:00");
        // 2000-03-01 (after a leap day of a century leap year), from `date -u -d @951868800`.
        assert_eq!(utc_date(951_868_800), "2000-03-01 00:00:00");
        assert_eq!(utc_date(1_798_000_000), "2026-12-23 04:26:40");
    }
}
