//! `smoothpath experiment`.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::Args;

use smoothpath::experiment::{
    find_map, run_batch, shard_indices, utc_date, write_figures, write_ompl_log, Batch,
    ExperimentConfig, ExperimentError, ExperimentMeta, Identity, Journal, Next, OmplHeader,
    RecordFile, ResultsWriter, Resumed, Setup, Trials, RESULT_FILES,
};
use smoothpath::map::Components;
use smoothpath::output::{resolve_out, Access, Committed, OutLock, ResultSet, Staged};
use smoothpath::pipeline::Prepared;
use smoothpath::sim::Limits;
use smoothpath::verify::DriveModel;
use smoothpath::world::World;

use super::args::{flag_error, BudgetDefaults, Inputs, LimitArgs, PipelineArgs, SimArgs};
use super::hook;
use super::progress::Progress;
use super::setting::{check_args, experiment_config, journal_files, Setting};
use super::LimitsBroken;

/// Flags of `experiment`.
#[derive(Args, Debug)]
pub struct ExperimentArgs {
    /// World: a built-in name, a ROS map_server YAML file, a MovingAI `.map` or a ROS 2
    /// bag (its map on --map-topic).
    #[arg(long, default_value = "paper_office")]
    pub world: String,
    /// Number of random trials (the paper runs 10; 1 to 10 000 000).
    #[arg(long, default_value_t = ExperimentConfig::default().trials, value_parser = parse_trials)]
    pub trials: usize,
    /// Experiment seed; trial k uses a seed mixed from (seed, k).
    #[arg(long, default_value_t = ExperimentConfig::default().seed)]
    pub seed: u64,
    /// Start/goal pairs file `{"pairs": [{"start": [x, y], "goal": [x, y]}, …]}`.
    #[arg(long)]
    pub pairs: Option<PathBuf>,
    /// Minimum start–goal distance of random pairs, metres.
    #[arg(long, default_value_t = ExperimentConfig::default().min_distance, allow_negative_numbers = true)]
    pub min_distance: f64,
    /// Output folder. Default: `results/paper` for the README's main command (no flag
    /// that changes a result), otherwise `runs/WORLD-PIPELINE-seedS-NtrialsN-HASH`, so
    /// an exploratory run never overwrites the committed results.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Worker threads (0 = all cores; at most 4 × the cores).
    #[arg(long, default_value_t = 0, value_parser = parse_threads)]
    pub threads: usize,
    /// Run only shard I of N (0-based; trial k belongs to shard k mod N) and write its
    /// trials as JSON Lines; `smoothpath merge` builds the tables from the pieces.
    #[arg(long, value_parser = parse_shard)]
    pub shard: Option<(usize, usize)>,
    /// Plan only: skip the physics runs.
    #[arg(long)]
    pub no_sim: bool,
    /// Keep every physics step's pose in the trial records (large for many trials).
    #[arg(long)]
    pub trajectories: bool,
    /// With --safety: skip the paper pipeline's side-by-side run of every trial (about
    /// half the time; the tables then show the safety pipeline alone).
    #[arg(long, requires = "safety")]
    pub no_baseline: bool,
    /// Write the shown trial (the one figure3.png draws) as a ROS 2 bag into this folder:
    /// /map, /plan/raw, /plan/pruned, /plan/smoothed and, with physics, its runs (/clock,
    /// /tf, /NAME/odom, /NAME/footprint, /NAME/clearance, /NAME/contacts).
    #[arg(long, conflicts_with = "shard")]
    pub bag: Option<PathBuf>,
    /// Also write the batch as an OMPL benchmark log (`ompl_benchmark_statistics.py
    /// FILE` turns it into Planner Arena's database).
    #[arg(long, value_name = "FILE.log")]
    pub ompl_log: Option<PathBuf>,
    /// Continue an interrupted run: the trials already in the output's journal (or its
    /// finished `trials.jsonl`) are kept if they belong to this same experiment, and only
    /// the rest run; the tables are byte-identical to an uninterrupted run's.
    #[arg(long)]
    pub resume: bool,
    /// Without a terminal, print a progress line (done, rate, ETA) every this many
    /// seconds (0 = never).
    #[arg(long, default_value_t = 10.0, value_parser = parse_seconds)]
    pub progress_every: f64,
    /// Exit 0 even when some physics runs could not run (they are counted in the
    /// tables and each trial's `sim_errors`); without it such a batch fails.
    #[arg(long)]
    pub keep_going: bool,
    #[command(flatten)]
    pub pipeline: PipelineArgs,
    #[command(flatten)]
    pub sim: SimArgs,
    #[command(flatten)]
    pub limits: LimitArgs,
}

/// Flags of `merge`.
#[derive(Args, Debug)]
pub struct MergeArgs {
    /// Output folder for the tables.
    #[arg(long)]
    pub out: PathBuf,
    /// JSON Lines files written by `experiment --shard`.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
}

/// Most trials one command runs: records stream to disk, but each trial's scalars (a
/// few KB) are kept until the tables are written.
const MAX_TRIALS: usize = 10_000_000;

fn parse_trials(s: &str) -> std::result::Result<usize, String> {
    let n: usize = s
        .parse()
        .map_err(|_| format!("expected a whole number of trials, got `{s}`"))?;
    if !(1..=MAX_TRIALS).contains(&n) {
        return Err(format!("must be 1 to {MAX_TRIALS}, got {n}"));
    }
    Ok(n)
}

/// Threads beyond a few per core only cost memory and switching.
fn parse_threads(s: &str) -> std::result::Result<usize, String> {
    let n: usize = s
        .parse()
        .map_err(|_| format!("expected a whole number of threads, got `{s}`"))?;
    let max = smoothpath::experiment::max_threads();
    if n > max {
        let per = smoothpath::experiment::MAX_THREADS_PER_CORE;
        return Err(format!(
            "at most {per} × the {} cores = {max}, got {n}",
            max / per
        ));
    }
    Ok(n)
}

/// Longest progress interval, seconds (a day; longer is "never", which is 0).
const MAX_PROGRESS_SECONDS: f64 = 86_400.0;

fn parse_seconds(s: &str) -> std::result::Result<f64, String> {
    match s.parse::<f64>() {
        Ok(x) if x.is_finite() && (0.0..=MAX_PROGRESS_SECONDS).contains(&x) => Ok(x),
        _ => Err(format!(
            "expected 0 to {MAX_PROGRESS_SECONDS} seconds (0 = never), got `{s}`"
        )),
    }
}

fn parse_shard(s: &str) -> std::result::Result<(usize, usize), String> {
    let (i, n) = s
        .split_once('/')
        .ok_or_else(|| format!("expected I/N, got `{s}`"))?;
    let i: usize = i
        .trim()
        .parse()
        .map_err(|_| format!("bad shard index in `{s}`"))?;
    let n: usize = n
        .trim()
        .parse()
        .map_err(|_| format!("bad shard count in `{s}`"))?;
    if n == 0 || i >= n {
        return Err(format!("shard `{s}`: need 0 <= I < N"));
    }
    Ok((i, n))
}

/// The command line as typed, for the record in the outputs, without the flags that
/// cannot change a result (`--resume`, `--progress-every`), so a resumed run's tables
/// are byte-identical to an uninterrupted one's.
pub(super) fn command_line() -> String {
    let mut args = Vec::new();
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        match a.as_str() {
            "--resume" => {}
            "--progress-every" => {
                it.next();
            }
            _ if a.starts_with("--progress-every=") => {}
            _ => args.push(a),
        }
    }
    format!("smoothpath {}", args.join(" "))
}

/// Flags that change no result (only how the run goes or its exit code), with whether
/// they take a value: the README's main command may carry them and still write
/// `results/paper`.
const NEUTRAL_FLAGS: [(&str, bool); 6] = [
    ("--threads", true),
    ("--progress-every", true),
    ("--resume", false),
    ("--keep-going", false),
    ("--require-clearance", true),
    ("--max-contacts", true),
];

/// Whether this command line is the README's main command: `experiment` on the paper's
/// world with nothing that changes a result.
fn is_main_command() -> bool {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut it = args.iter().skip_while(|a| *a != "experiment").skip(1);
    let before = args.iter().take_while(|a| *a != "experiment").count();
    if before > 0 {
        return false; // a global map flag
    }
    while let Some(a) = it.next() {
        let (flag, inline) = match a.split_once('=') {
            Some((f, v)) => (f, Some(v)),
            None => (a.as_str(), None),
        };
        if flag == "--world" {
            let v = inline.map(str::to_string).or_else(|| it.next().cloned());
            if v.as_deref() != Some("paper_office") {
                return false;
            }
            continue;
        }
        match NEUTRAL_FLAGS.iter().find(|(f, _)| *f == flag) {
            Some((_, true)) if inline.is_none() => {
                it.next();
            }
            Some(_) => {}
            None => return false,
        }
    }
    true
}

/// `--out` when none is given: the committed `results/paper` for the main command only;
/// any other run gets a folder of its own, named after its world and settings, under
/// `runs/` (ignored by git), so nothing committed is overwritten by accident.
fn default_out(id: &Identity) -> PathBuf {
    if is_main_command() {
        return PathBuf::from("results/paper");
    }
    let world = std::path::Path::new(&id.world)
        .file_stem()
        .map_or_else(|| id.world.clone(), |s| s.to_string_lossy().into_owned());
    let hash: String = id.params_hash.chars().take(8).collect();
    let out = PathBuf::from("runs").join(format!(
        "{world}-{}-seed{}-{}trials-{hash}",
        id.pipeline, id.seed, id.trials
    ));
    eprintln!(
        "--out not given: writing {} (results/paper is only the main command's)",
        out.display()
    );
    out
}

/// Runs `experiment`: the pipelines prepared once, the experiment's identity, one writer
/// per folder, the trials journaled as they finish (resumed ones read back), then a
/// shard's record file or the whole result set.
pub fn run(mut a: ExperimentArgs, inputs: &Inputs) -> Result<()> {
    a.pipeline.budget = BudgetDefaults::reproducible(&a.world);
    let st = Setting::from_args(&a)?;
    let limits = a.limits.limits()?;
    check_args(&a)?;
    let world = inputs.load_world(&a.world)?;
    let cfg = experiment_config(&a, inputs)?;
    // Pairs always come from the paper's planning grid, so both pipelines see the same.
    let paper = Prepared::new(&world, st.params).map_err(flag_error)?;
    let components = Components::new(&paper.inflated);
    let safe = st.safe_pipeline(&world)?;
    let eval = st.evaluator(&world, !a.no_sim);
    let main = safe.as_ref().unwrap_or(&paper);
    let batch = Batch {
        main,
        baseline: safe.as_ref().filter(|_| !a.no_baseline).map(|_| &paper),
        components: &components,
        cfg: &cfg,
        eval: &eval,
    };
    let identity = st.identity(&a, &world, &cfg, batch.baseline.is_some());
    let out_arg = a.out.clone().unwrap_or_else(|| default_out(&identity));
    let indices = shard_indices(cfg.count(), a.shard);
    let (out, _lock) = lock_out(&out_arg, a.shard)?;
    let set = match a.shard {
        None => Some(begin_set(&out, &out_arg)?),
        Some(_) => None,
    };
    let (shard, done_file, journal_file) = journal_files(&out, a.shard);
    let d = &st.drive;
    let setup = Setup::new(&d.robot, &d.controller, &d.harness, st.safety);
    let (mut journal, resumed) = Journal::open(
        &journal_file,
        Some(&done_file),
        &identity,
        shard,
        &setup,
        &indices,
        a.resume,
    )
    .with_context(|| format!("--out {}: the trial journal", out_arg.display()))?;
    report_resume(&a, &journal_file, &resumed, indices.len());
    let journaled = RecordFile::new(&journal_file);
    let mut taken = Taken::resumed(set.as_ref(), &limits, resumed.done, &journaled)?;
    let started = std::time::SystemTime::now();
    let journal_at = (&mut journal, journal_file.as_path());
    run_journaled(&a, &batch, &indices, resumed.done, journal_at, &mut taken)?;
    // The OMPL log is staged now and appears with the result set, or not at all.
    let ompl = match &a.ompl_log {
        Some(path) => Some(stage_ompl(path, &identity, &setup, started, &journaled)?),
        None => None,
    };
    let Some(set) = set else {
        return finish_shard(&a, journal, &done_file, ompl, indices.len());
    };
    let mut meta = ExperimentMeta::new(world.name().into(), command_line(), &identity, Some(setup));
    meta.map = Some(world.semantics.clone());
    seal(journal, &set, &out_arg)?;
    let Taken {
        results, failures, ..
    } = taken;
    let results = results.expect("a result set is written unless sharded");
    let written = results.finish(&meta)?;
    hook::point("tables-written")?;
    let bag = shown_figures(&a, &set, &batch, &world, d, written.shown)?;
    hook::point("figures-written")?;
    commit_set(&a, set, ompl, &out_arg)?;
    hook::point("committed")?;
    if let (Some(dir), Some(b)) = (&a.bag, bag) {
        write_bag(dir, b)?;
    }
    print!(
        "{}",
        super::summary::summary_text(&meta, &written, &out_arg)
    );
    eprintln!("wrote {}", out_arg.display());
    check_sim_errors(&failures.sim_errors, a.keep_going)?;
    check_limits(failures.broken)
}

/// Takes the one writer's lock of the folder `out_arg` names (per shard for shard runs)
/// before anything in it is touched; the folder a symbolic link names is the one written.
fn lock_out(out_arg: &Path, shard: Option<(usize, usize)>) -> Result<(PathBuf, OutLock)> {
    let out = resolve_out(out_arg).with_context(|| format!("--out {}", out_arg.display()))?;
    let access = shard.map_or(Access::Whole, |(i, n)| Access::Shard(i, n));
    let lock =
        OutLock::acquire(&out, access).with_context(|| format!("--out {}", out_arg.display()))?;
    hook::point("locked")?;
    Ok((out, lock))
}

/// Runs the batch's trials from `done` on, each chunk appended to the journal (at its
/// path) and synced before the tables take it, with progress on the terminal.
fn run_journaled(
    a: &ExperimentArgs,
    batch: &Batch,
    indices: &[usize],
    done: usize,
    (journal, journal_file): (&mut Journal, &Path),
    taken: &mut Taken,
) -> Result<()> {
    let progress = Progress::new(indices.len(), done, a.progress_every);
    let mut sink = |chunk: &[smoothpath::experiment::Trial]| {
        let write = |e| smoothpath::experiment::ExperimentError::Write {
            path: journal_file.to_path_buf(),
            source: e,
        };
        for t in chunk {
            journal.append(t).map_err(write)?;
            taken.push(t)?;
        }
        journal.sync().map_err(write)?;
        hook::point("chunk-journaled").map_err(write)
    };
    run_batch(
        batch,
        &indices[done..],
        a.threads,
        &|| progress.tick(),
        &mut sink,
    )?;
    progress.finish();
    hook::point("batch-done")?;
    Ok(())
}

/// Stages the journal as the set's `trials.jsonl`. The journal stays in `--out` as the
/// durable copy of the finished trials until the new set is in place: a kill or a failed
/// write after this loses none of them.
fn seal(journal: Journal, set: &ResultSet, out_arg: &Path) -> Result<()> {
    journal
        .seal(&set.dir().join("trials.jsonl"))
        .with_context(|| format!("--out {}: staging trials.jsonl", out_arg.display()))?;
    hook::point("journal-sealed")?;
    Ok(())
}

/// Writes the shown trial's bag once the result set is in place.
fn write_bag(dir: &Path, bag: smoothpath::ros::Bag) -> Result<()> {
    let mut outs = super::args::Outputs::default();
    super::args::add_bag(&mut outs, dir, bag);
    outs.commit()?;
    eprintln!("wrote {}", dir.display());
    Ok(())
}

/// A shard's end: its record file (and OMPL log) in place, said once both are.
fn finish_shard(
    a: &ExperimentArgs,
    journal: Journal,
    done_file: &Path,
    ompl: Option<Staged>,
    trials: usize,
) -> Result<()> {
    let (i, n) = a.shard.expect("a shard run");
    let log = commit_ompl(ompl, &a.ompl_log)?;
    if let Err(e) = journal.finish(done_file) {
        if let Some(l) = log {
            l.undo();
        }
        return Err(e).with_context(|| format!("writing {}", done_file.display()));
    }
    drop(log);
    if let Some(p) = &a.ompl_log {
        eprintln!("wrote {}", p.display());
    }
    eprintln!(
        "wrote {} ({trials} trials of shard {i}/{n})",
        done_file.display(),
    );
    Ok(())
}

/// The shown trial's figures in the staged set (and its bag, with `--bag`, to write
/// once the set is in place).
fn shown_figures(
    a: &ExperimentArgs,
    set: &ResultSet,
    batch: &Batch,
    world: &World,
    d: &DriveModel,
    shown: Option<usize>,
) -> Result<Option<smoothpath::ros::Bag>> {
    let mut bag = None;
    if let Some(index) = shown {
        if let Some(shown) = batch.shown_at(index)? {
            write_figures(
                set.dir(),
                batch.main,
                &d.robot,
                &d.controller,
                &shown,
                a.seed,
            )?;
            if let Some(dir) = &a.bag {
                bag = Some(shown_bag(world, &d.robot, &shown, dir)?);
            }
        }
    }
    if a.bag.is_some() && bag.is_none() {
        eprintln!("warning: --bag: no trial was planned, so there is no shown trial to write");
    }
    Ok(bag)
}

/// Puts the result set and the OMPL log in place together: a failed commit takes the
/// log back.
fn commit_set(
    a: &ExperimentArgs,
    set: ResultSet,
    ompl: Option<Staged>,
    out_arg: &Path,
) -> Result<()> {
    let log = commit_ompl(ompl, &a.ompl_log)?;
    if let Err(e) = set.commit() {
        if let Some(l) = log {
            l.undo();
        }
        return Err(e)
            .with_context(|| format!("--out {}: committing the result set", out_arg.display()));
    }
    drop(log);
    if let Some(p) = &a.ompl_log {
        eprintln!("wrote {}", p.display());
    }
    Ok(())
}

/// The bag of the shown trial: its plan's paths and its physics runs, in the world frame.
fn shown_bag(
    world: &smoothpath::world::World,
    robot: &smoothpath::robot::Robot,
    shown: &smoothpath::experiment::Shown,
    dir: &std::path::Path,
) -> Result<smoothpath::ros::Bag> {
    let paths = smoothpath::ros::bag::PlannedPath::of_plan(world, &shown.plan);
    let mut runs = shown.runs.clone();
    runs.iter_mut().for_each(|r| r.turn_to_world(&world.frame));
    let name = super::args::bag_name(dir);
    Ok(smoothpath::ros::bag::simulation_bag(
        &name, world, robot, &paths, &runs,
    )?)
}

/// Puts the staged OMPL log in place, keeping the file it replaces until the result
/// set is in place too ("wrote" is said once both are).
fn commit_ompl(staged: Option<Staged>, path: &Option<PathBuf>) -> Result<Option<Committed>> {
    let Some(staged) = staged else {
        return Ok(None);
    };
    let shown = path.as_deref().unwrap_or(std::path::Path::new("-"));
    let done = staged
        .commit_keeping()
        .with_context(|| format!("--ompl-log {}", shown.display()))?;
    Ok(Some(done))
}

/// Stages the OMPL benchmark log of the batch for `path`.
fn stage_ompl(
    path: &std::path::Path,
    identity: &Identity,
    setup: &Setup,
    started: std::time::SystemTime,
    trials: &RecordFile,
) -> Result<Staged> {
    let since =
        |t: std::time::SystemTime| t.duration_since(std::time::UNIX_EPOCH).unwrap_or_default();
    let host = std::fs::read_to_string("/etc/hostname")
        .ok()
        .or_else(|| std::env::var("HOSTNAME").ok())
        .unwrap_or_default();
    let steering = setup.controller.controller.steering.to_string();
    let text = format!("{}\n{}", command_line(), serde_json::to_value(setup)?);
    let header = OmplHeader {
        identity,
        steering: &steering,
        setup: &text,
        total_seconds: started.elapsed().map_or(0.0, |d| d.as_secs_f64()),
        time_limit: find_map(trials, |t| t.plan.as_ref().ok()?.params.time_limit)?.unwrap_or(0.0),
        date: &utc_date(since(started).as_secs()),
        host: host.trim(),
    };
    let mut staged = Staged::new();
    staged
        .add_with(path, |w| write_ompl_log(w, &header, trials))
        .with_context(|| format!("--ompl-log {}", path.display()))?;
    Ok(staged)
}

/// Says on stderr what a resume kept, or that a journal of an interrupted run is being
/// discarded.
fn report_resume(a: &ExperimentArgs, journal: &std::path::Path, r: &Resumed, total: usize) {
    if a.resume {
        let torn = if r.torn > 0 {
            format!(" (a torn last line of {} bytes dropped)", r.torn)
        } else {
            String::new()
        };
        eprintln!(
            "resuming: {} of {total} trials already in {}{torn}",
            r.done,
            journal.display()
        );
    }
}

/// Where each finished trial goes besides the journal: the result set's tables (none
/// for a shard) and the failures that decide the exit code.
struct Taken<'a> {
    results: Option<ResultsWriter>,
    failures: Failures,
    limits: &'a Limits,
}

impl<'a> Taken<'a> {
    /// The tables' writer for the staged `set` (none for a shard), fed first the `done`
    /// trials a resumed journal already holds. The tables are written as the trials
    /// arrive: nothing of a trial is held once it is journaled.
    fn resumed(
        set: Option<&ResultSet>,
        limits: &'a Limits,
        done: usize,
        journaled: &RecordFile,
    ) -> Result<Self> {
        let mut taken = Taken {
            results: match set {
                Some(set) => Some(ResultsWriter::begin(set.dir())?),
                None => None,
            },
            failures: Failures::default(),
            limits,
        };
        if done > 0 {
            journaled.each(&mut |t| taken.push(t).map(|()| Next::More))?;
        }
        Ok(taken)
    }

    fn push(&mut self, t: &smoothpath::experiment::Trial) -> Result<(), ExperimentError> {
        self.failures.push(t, self.limits);
        match &mut self.results {
            Some(r) => r.push(t),
            None => Ok(()),
        }
    }
}

/// What fails a finished batch: physics runs that could not run, and the broken limits
/// of the smoothed runs the main pipeline reports as successes (raw runs are the
/// comparison, not the product).
#[derive(Default)]
struct Failures {
    sim_errors: Vec<String>,
    broken: Vec<String>,
}

impl Failures {
    fn push(&mut self, t: &smoothpath::experiment::Trial, limits: &Limits) {
        let errors = t
            .sim_errors
            .iter()
            .map(|e| format!("trial {}: {e}", t.index));
        self.sim_errors.extend(errors);
        let success = t.plan.as_ref().is_ok_and(|p| {
            p.safety
                .as_ref()
                .map_or(p.smoothed.collision_free, |s| s.met)
        });
        if success {
            for r in t.runs.iter().filter(|r| r.path == "smoothed") {
                let mut r = r.clone();
                r.path = format!("trial {} smoothed", t.index);
                self.broken
                    .extend(r.violations(limits).into_iter().map(|v| v.to_string()));
            }
        }
    }
}

/// Broken limits fail the command with exit 3 (after the results are written).
fn check_limits(broken: Vec<String>) -> Result<()> {
    if broken.is_empty() {
        Ok(())
    } else {
        Err(LimitsBroken(broken).into())
    }
}

/// A physics run that could not run fails the command (after the results are written)
/// unless `--keep-going` was given.
fn check_sim_errors(failed: &[String], keep_going: bool) -> Result<()> {
    if failed.is_empty() || keep_going {
        return Ok(());
    }
    bail!(
        "{} physics runs could not run (first: {}); the results were written; pass --keep-going to accept them",
        failed.len(),
        failed[0]
    )
}

/// Stages the result set of `out` (before the batch runs, so a bad `--out` fails fast);
/// `shown` is the folder as the user gave it.
pub(super) fn begin_set(out: &std::path::Path, shown: &std::path::Path) -> Result<ResultSet> {
    ResultSet::begin(out, RESULT_FILES).with_context(|| format!("--out {}", shown.display()))
}
