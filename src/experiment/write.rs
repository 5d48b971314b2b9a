//! Writing an experiment's result set: tables (Markdown, CSV), the JSON and JSON Lines
//! records, the pairs, and the figures of the shown trial.

use std::path::{Path, PathBuf};

use serde_json::{json, Value};

use super::compare::PipelineAcc;
use super::source::{Next, Trials};
use super::tables::{
    SimAcc, SimTableCsv, SimTableMd, SummaryAcc, Table, Table2Csv, Table2Md, Table3Csv, Table3Md,
};
use super::{
    comparison_md, ExperimentError, ExperimentMeta, Identity, PipelineStats, Setup, Shown,
    SimStats, Stamp, Summary, Trial,
};
use crate::figure::{plan_figure, sim_figure, Drawn};
use crate::footprint::Footprint;
use crate::output::{write_atomic, write_atomic_with};
use crate::pipeline::Prepared;
use crate::robot::Robot;
use crate::stats::Spill;
use crate::track::Controller;

fn json_err(e: serde_json::Error) -> ExperimentError {
    ExperimentError::Config {
        name: "json",
        reason: e.to_string(),
    }
}

/// Markdown table of the physics statistics (clearances in mm, "—" where no run was).
pub fn sim_stats_md(stats: &[SimStats]) -> String {
    sim_stats_md_for(stats, &Footprint::default().describe())
}

/// [`sim_stats_md`] for a robot whose footprint tables name `footprint`
/// ([`Footprint::describe`]).
pub fn sim_stats_md_for(stats: &[SimStats], footprint: &str) -> String {
    use crate::human::{fixed, mm};
    let mut s = String::from("| Path | Runs | Reached | Stalled | Touched (runs with contact) | Mean contacts | Min clearance: min / p5 / median / mean (mm) | Mean time to goal (s) | Start overlaps | Free start: touched | Free start: min clearance min / p5 / median (mm) |\n|---|---:|---:|---:|---:|---:|---|---:|---:|---:|---|\n");
    for st in stats {
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} ({:.1} %) | {} | {} / {} / {} / {} | {} | {} | {} of {} ({:.1} %) | {} / {} / {} |\n",
            st.path,
            st.runs,
            st.reached,
            st.stalled,
            st.touched,
            100.0 * st.touched as f64 / st.runs.max(1) as f64,
            fixed(st.mean_contacts, 2),
            mm(st.min_clearance_min),
            mm(st.min_clearance_p5),
            mm(st.min_clearance_median),
            mm(st.min_clearance_mean),
            fixed(st.mean_time_to_goal, 2),
            st.start_overlaps,
            st.free_start_touched,
            st.free_start_runs,
            100.0 * st.free_start_touched as f64 / st.free_start_runs.max(1) as f64,
            mm(st.free_start_min_clearance_min),
            mm(st.free_start_min_clearance_p5),
            mm(st.free_start_min_clearance_median)
        ));
    }
    s.push_str(&format!("\nStart overlaps: runs whose {footprint} footprint, placed at the start point with the heading of the first leg, already overlaps an obstacle (the paper's inflation only keeps the point 0.14 m away). The free-start columns leave those runs out. — : no run to measure.\n"));
    s
}

/// The journal an unsharded run streams its records into inside `--out`, renamed to
/// `trials.jsonl` of the new result set when the batch completes.
pub const JOURNAL: &str = "trials.partial.jsonl";

/// Every file an experiment's result set may hold (what [`write_results`] and
/// [`write_figures`] write); anything else in the output folder belongs to the user.
pub const RESULT_FILES: &[&str] = &[
    "tables.md",
    "table2.md",
    "table2.csv",
    "table3.md",
    "table3.csv",
    "experiment.json",
    "trials.jsonl",
    // The journal of a run in progress (or killed: `--resume` continues it).
    JOURNAL,
    "pairs.json",
    "physics.md",
    "physics.csv",
    "comparison.md",
    "figure3.png",
    "physics.png",
];

/// Streams `meta` (an object) with the records of `records` (a JSON Lines file, one
/// trial a line) as its `trials` array, keys in the order `serde_json` sorts them, one
/// line at a time: a batch of 20 000 trials writes a 440 MB JSON without holding it.
fn write_experiment_json(
    w: &mut dyn std::io::Write,
    meta: &serde_json::Map<String, Value>,
    records: &Path,
) -> std::io::Result<()> {
    use std::io::BufRead;
    let mut keys: Vec<&String> = meta.keys().collect();
    let trials_key = "trials".to_string();
    keys.push(&trials_key);
    keys.sort();
    w.write_all(b"{")?;
    for (k, key) in keys.iter().enumerate() {
        if k > 0 {
            w.write_all(b",")?;
        }
        serde_json::to_writer(&mut *w, key)?;
        w.write_all(b":")?;
        if **key == trials_key {
            w.write_all(b"[")?;
            let lines = std::io::BufReader::new(std::fs::File::open(records)?).lines();
            for (n, line) in lines.enumerate() {
                if n > 0 {
                    w.write_all(b",")?;
                }
                w.write_all(line?.as_bytes())?;
            }
            w.write_all(b"]")?;
        } else {
            serde_json::to_writer(&mut *w, &meta[key.as_str()])?;
        }
    }
    w.write_all(b"}\n")
}

/// The stamp every journaled record carries: the experiment's identity, the shard and
/// the setup, for `merge`.
pub fn stamp(identity: &Identity, shard: (usize, usize), setup: &Setup) -> Stamp {
    Stamp {
        experiment: identity.clone(),
        shard: [shard.0, shard.1],
        setup: Some(setup.clone()),
    }
}

/// A result file written a row at a time into a temporary file beside it, renamed into
/// place by [`Streamed::finish`] (removed when dropped unfinished).
struct Streamed {
    tmp: PathBuf,
    path: PathBuf,
    w: Option<std::io::BufWriter<std::fs::File>>,
}

impl Streamed {
    fn create(out: &Path, name: &str) -> Result<Self, ExperimentError> {
        let path = out.join(name);
        let tmp = out.join(format!(".{name}.tmp{}", std::process::id()));
        let f = std::fs::File::create(&tmp).map_err(|source| ExperimentError::Write {
            path: path.clone(),
            source,
        })?;
        Ok(Streamed {
            tmp,
            path,
            w: Some(std::io::BufWriter::new(f)),
        })
    }

    fn write(&mut self, bytes: &[u8]) -> Result<(), ExperimentError> {
        use std::io::Write;
        let w = self.w.as_mut().expect("written before finish");
        w.write_all(bytes).map_err(|source| ExperimentError::Write {
            path: self.path.clone(),
            source,
        })
    }

    fn finish(mut self) -> Result<(), ExperimentError> {
        let err = |path: &Path| {
            let path = path.to_path_buf();
            move |source| ExperimentError::Write { path, source }
        };
        let w = self.w.take().expect("finished once");
        let f = w
            .into_inner()
            .map_err(|e| err(&self.path)(e.into_error()))?;
        f.sync_all().map_err(err(&self.path))?;
        std::fs::rename(&self.tmp, &self.path).map_err(err(&self.path))
    }
}

impl Drop for Streamed {
    fn drop(&mut self) {
        if self.w.is_some() {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// One streamed table: its file and how its rows are made.
struct TableFile {
    file: Streamed,
    table: &'static dyn Table,
    row: String,
}

impl TableFile {
    fn create(out: &Path, name: &str, table: &'static dyn Table) -> Result<Self, ExperimentError> {
        let mut file = Streamed::create(out, name)?;
        file.write(table.head().as_bytes())?;
        Ok(TableFile {
            file,
            table,
            row: String::new(),
        })
    }

    fn push(&mut self, t: &Trial) -> Result<(), ExperimentError> {
        self.row.clear();
        self.table.row(&mut self.row, t);
        self.file.write(self.row.as_bytes())
    }

    fn finish(mut self, footprint: &str) -> Result<(), ExperimentError> {
        self.file.write(self.table.foot(footprint).as_bytes())?;
        self.file.finish()
    }
}

/// `pairs.json` a pair at a time: the document serialised with an empty `pairs` array,
/// the pairs streamed into it.
struct PairsFile {
    file: Streamed,
    tail: String,
    first: bool,
}

impl PairsFile {
    fn create(out: &Path) -> Result<Self, ExperimentError> {
        let mut doc = json!({"pairs": []});
        crate::output::stamp_doc(&mut doc, "pairs");
        let text = doc.to_string();
        let at = text.find("\"pairs\":[]").expect("the key was just set") + "\"pairs\":[".len();
        let mut file = Streamed::create(out, "pairs.json")?;
        file.write(&text.as_bytes()[..at])?;
        Ok(PairsFile {
            file,
            tail: format!("{}\n", &text[at..]),
            first: true,
        })
    }

    fn push(&mut self, t: &Trial) -> Result<(), ExperimentError> {
        let pair = json!({"trial": t.index, "seed": t.seed, "start": [t.start.x, t.start.y], "goal": [t.goal.x, t.goal.y]});
        let sep = if std::mem::take(&mut self.first) {
            ""
        } else {
            ","
        };
        self.file.write(format!("{sep}{pair}").as_bytes())
    }

    fn finish(mut self) -> Result<(), ExperimentError> {
        let tail = std::mem::take(&mut self.tail);
        self.file.write(tail.as_bytes())?;
        self.file.finish()
    }
}

/// A result set written as its trials arrive, in index order: each trial's rows go to
/// the table files at once and its figures into running totals (order statistics in
/// [`Spill`]s), so a batch of any size is written in bounded memory — during the batch
/// itself, with no second reading of the records. [`ResultsWriter::finish`] adds the
/// summaries, `tables.md` and `experiment.json` (from `trials.jsonl`, which must then be
/// in `out`).
pub struct ResultsWriter {
    out: PathBuf,
    summary: SummaryAcc,
    sim: SimAcc,
    has_runs: bool,
    /// The first safety plan's report: whether (and at which D_s) the tables compare.
    safety: Option<crate::safety::SafetyReport>,
    paper: PipelineAcc,
    main: PipelineAcc,
    optimum: Spill,
    shown: Option<(bool, usize)>,
    tables: Vec<TableFile>,
    pairs: PairsFile,
}

impl ResultsWriter {
    /// Starts the table files in `out`.
    pub fn begin(out: &Path) -> Result<Self, ExperimentError> {
        Ok(ResultsWriter {
            out: out.to_path_buf(),
            summary: SummaryAcc::default(),
            sim: SimAcc::default(),
            has_runs: false,
            safety: None,
            paper: PipelineAcc::new("paper"),
            main: PipelineAcc::new("safety"),
            optimum: Spill::new(),
            shown: None,
            tables: vec![
                TableFile::create(out, "table2.md", &Table2Md)?,
                TableFile::create(out, "table2.csv", &Table2Csv)?,
                TableFile::create(out, "table3.md", &Table3Md)?,
                TableFile::create(out, "table3.csv", &Table3Csv)?,
                TableFile::create(out, "physics.md", &SimTableMd)?,
                TableFile::create(out, "physics.csv", &SimTableCsv)?,
            ],
            pairs: PairsFile::create(out)?,
        })
    }

    /// Adds the next trial (full or compacted).
    pub fn push(&mut self, t: &Trial) -> Result<(), ExperimentError> {
        self.summary.push(t);
        self.sim.push(t)?;
        self.has_runs |= !t.runs.is_empty();
        self.main.push(t)?;
        if let Some(b) = t.baseline.as_deref() {
            self.paper.push(b)?;
        }
        if let Ok(p) = &t.plan {
            if self.safety.is_none() {
                self.safety = p.safety.clone();
            }
            if let Some(a) = t.any_angle {
                let r = p.smoothed.length / a;
                self.optimum.push(r).map_err(ExperimentError::Spill)?;
            }
            let key = (!p.smoothed.initial_collision, t.index);
            self.shown = Some(self.shown.map_or(key, |s| s.min(key)));
        }
        for table in &mut self.tables {
            table.push(t)?;
        }
        self.pairs.push(t)
    }

    /// Writes the rest of the set: `meta` (an object) is the head of `experiment.json`.
    pub fn finish(mut self, meta: &ExperimentMeta) -> Result<Written, ExperimentError> {
        let out = self.out.clone();
        let s = self.summary.finish();
        let stats = self.sim.finish()?;
        let cmp = match &self.safety {
            Some(sf) => {
                let (d, tol) = (sf.clearance, sf.tracking_tolerance);
                // Without a baseline (`--no-baseline`) the safety row stands alone.
                let mut rows = Vec::new();
                if self.paper.trials() > 0 {
                    rows.push(self.paper.finish(d, tol)?);
                }
                rows.push(self.main.finish(d, tol)?);
                Some((rows, d, tol))
            }
            None => None,
        };
        let has_runs = self.has_runs;
        self.pairs.finish()?;
        let footprint = footprint_of(meta);
        for table in self.tables.drain(..) {
            if table.table.physics() && !has_runs {
                continue; // dropped: its temporary file is removed
            }
            table.finish(&footprint)?;
        }
        let head = tables_head(meta, cmp.as_ref());
        let tail = tables_tail(&s, &mut self.optimum, &stats, has_runs, &footprint)?;
        write_tables_md(&out, &head, &tail, has_runs)?;
        if let Some((rows, d, tol)) = &cmp {
            let path = out.join("comparison.md");
            write_atomic(&path, comparison_md(rows, *d, *tol).as_bytes())
                .map_err(|source| ExperimentError::Write { path, source })?;
        }
        let mut json = serde_json::to_value(meta).map_err(json_err)?;
        json["summary"] = serde_json::to_value(&s).map_err(json_err)?;
        if has_runs {
            json["sim_summary"] = serde_json::to_value(&stats).map_err(json_err)?;
        }
        if let Some((rows, _, _)) = &cmp {
            json["comparison"] = serde_json::to_value(rows).map_err(json_err)?;
        }
        let Value::Object(json) = json else {
            return Err(json_err(serde::ser::Error::custom("meta is not an object")));
        };
        let path = out.join("experiment.json");
        let records = out.join("trials.jsonl");
        write_atomic_with(&path, |w| write_experiment_json(w, &json, &records))
            .map_err(|source| ExperimentError::Write { path, source })?;
        Ok(Written {
            tables: out.join("tables.md"),
            shown: self.shown.map(|(_, i)| i),
            summary: s,
            sim: if has_runs { stats } else { Vec::new() },
            comparison: cmp,
        })
    }
}

/// What [`write_results`] wrote.
#[derive(Clone, Debug, PartialEq)]
pub struct Written {
    /// `tables.md`, everything in one Markdown file (what `experiment` prints).
    pub tables: PathBuf,
    /// The trial the figures draw: the first whose smoothing needed repair, else the
    /// first planned (None when nothing was planned).
    pub shown: Option<usize>,
    /// The summary of Tables 2 and 3.
    pub summary: Summary,
    /// The physics statistics per path kind (empty without physics runs).
    pub sim: Vec<SimStats>,
    /// With the safety pipeline: the comparison rows (the paper's first when it ran),
    /// D_s and the tracking tolerance.
    pub comparison: Option<(Vec<PipelineStats>, f64, f64)>,
}

/// Writes every table and the JSON of `trials` into `out`, whose `trials.jsonl` (the
/// trials' full records, in order) is already in place: one pass through a
/// [`ResultsWriter`], so the trials are never held (compacted trials suffice).
pub fn write_results(
    out: &Path,
    meta: &ExperimentMeta,
    trials: &(impl Trials + ?Sized),
) -> Result<Written, ExperimentError> {
    let mut w = ResultsWriter::begin(out)?;
    trials.each(&mut |t| w.push(t).map(|()| Next::More))?;
    w.finish(meta)
}

/// How the tables name the robot's footprint (the default rectangle when the setup is
/// not recorded).
fn footprint_of(meta: &ExperimentMeta) -> String {
    meta.setup
        .as_ref()
        .map_or_else(Footprint::default, |s| s.robot.robot.footprint.clone())
        .describe()
}

/// `tables.md` up to Table 2: the title, command, controller and the comparison.
fn tables_head(meta: &ExperimentMeta, cmp: Option<&(Vec<PipelineStats>, f64, f64)>) -> String {
    let mut md = format!(
        "# Experiment on `{}`\n\nCommand: `{}`\n\n",
        meta.world, meta.command
    );
    if let Some(s) = &meta.setup {
        let c = &s.controller.controller;
        md.push_str(&format!(
            "Controller: steering `{}`, heading `{}`.\n\n",
            c.steering, c.heading
        ));
    }
    if let Some((rows, d, tol)) = cmp {
        let title = if rows.len() > 1 {
            "Paper pipeline vs safety pipeline"
        } else {
            "Safety pipeline"
        };
        md.push_str(&format!(
            "## {title} (D_s = {} m, tracking tolerance {} m)\n\n{}\nSuccess: planned and collision-free on the inflated grid (paper), planned and every footprint pose keeping D_s + tolerance (safety). Clearances are the {} footprint's distance to the true obstacles; planned = at the headings the tracker holds, physics = driven in rapier2d. The remaining tables are the safety pipeline's.\n\n",
            crate::human::coord(*d),
            crate::human::coord(*tol),
            comparison_md(rows, *d, *tol),
            footprint_of(meta),
        ));
    }
    md.push_str("## Table 2: path length before and after optimization\n\n");
    md
}

/// `tables.md` from the summary on (the physics table itself is copied after it).
fn tables_tail(
    s: &Summary,
    optimum: &mut Spill,
    stats: &[SimStats],
    has_runs: bool,
    footprint: &str,
) -> Result<String, ExperimentError> {
    let r = |x: f64| crate::human::fixed(x, 3);
    let mut md = format!(
        "\n## Summary\n\n{} trials, {} planned, {} collision-free, {} repaired; after/before length ratio mean {} (min {}, max {}).\n",
        s.trials,
        s.planned,
        s.collision_free,
        s.repaired,
        r(s.mean_ratio),
        r(s.min_ratio),
        r(s.max_ratio)
    );
    if !optimum.is_empty() {
        let q = optimum
            .summarise(&[0.5, 0.9, 1.0])
            .map_err(ExperimentError::Spill)?;
        md.push_str(&format!(
            "\nSmoothed length ÷ any-angle length (Theta* on the planning grid, `--optimise`): median {:.4}, p90 {:.4}, max {:.4} over {} trials.\n",
            q.quantiles[0], q.quantiles[1], q.quantiles[2], q.len
        ));
    }
    if s.sim_errors > 0 {
        md.push_str(&format!(
            "\n**{} physics runs could not run** (each trial's `sim_errors` in the JSON records says why).\n",
            s.sim_errors
        ));
    }
    if has_runs {
        md.push_str(&format!(
            "\n## Physics: raw and smoothed paths driven by the robot in rapier2d\n\n{}\n",
            sim_stats_md_for(stats, footprint)
        ));
    }
    Ok(md)
}

/// Assembles `tables.md` from its parts and the table files already in `out`.
fn write_tables_md(
    out: &Path,
    head: &str,
    tail: &str,
    has_runs: bool,
) -> Result<(), ExperimentError> {
    let path = out.join("tables.md");
    let copy = |w: &mut dyn std::io::Write, name: &str| -> std::io::Result<()> {
        let mut f = std::fs::File::open(out.join(name))?;
        std::io::copy(&mut f, w).map(|_| ())
    };
    write_atomic_with(&path, |w| {
        w.write_all(head.as_bytes())?;
        copy(w, "table2.md")?;
        w.write_all(b"\n## Table 3: effect of path pruning\n\n")?;
        copy(w, "table3.md")?;
        w.write_all(tail.as_bytes())?;
        if has_runs {
            copy(w, "physics.md")?;
        }
        Ok(())
    })
    .map_err(|source| ExperimentError::Write { path, source })
}

/// Figure 3 (the shown trial's plan) and its physics runs into `out`.
pub fn write_figures(
    out: &Path,
    prepared: &Prepared,
    robot: &Robot,
    controller: &Controller,
    shown: &Shown,
    seed: u64,
) -> Result<(), ExperimentError> {
    let save = |name: &str, fig: crate::figure::Figure| {
        let path = out.join(name);
        fig.save(&path)
            .map_err(|source| ExperimentError::Write { path, source })
    };
    let world: &crate::world::World = &prepared.world;
    let title = format!(
        "{}, {}: trial {} (seed {})",
        world.name(),
        prepared.describe(),
        shown.index,
        crate::rng::trial_seed(seed, shown.index as u64)
    );
    save(
        "figure3.png",
        plan_figure(&world.map, &prepared.inflated, &shown.plan, &title),
    )?;
    if !shown.runs.is_empty() {
        let paths = [
            Drawn {
                points: &shown.plan.raw.points,
                label: "raw path (planned)".into(),
            },
            Drawn {
                points: &shown.plan.smoothed.samples,
                label: "smoothed path (planned)".into(),
            },
        ];
        let runs: Vec<_> = shown.runs.iter().collect();
        save(
            "physics.png",
            sim_figure(
                &world.map,
                robot,
                &paths,
                &runs,
                1.0,
                format!("{title}, driven in rapier2d by {}", controller.describe()),
            ),
        )?;
    }
    Ok(())
}
