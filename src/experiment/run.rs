//! The batch runner: trials of one shard on a thread pool, in index order, with the one
//! trial the figures show kept as typed values (so nothing is re-planned to draw it).

use std::sync::Mutex;

use super::{run_trial, Evaluator, ExperimentConfig, ExperimentError, Trial};
use crate::map::Components;
use crate::pipeline::{Plan, Prepared};
use crate::sim::SimReport;

/// What a batch runs: the pipeline under test, optionally the paper's pipeline on the
/// same pairs, and what is measured.
#[derive(Clone, Copy)]
pub struct Batch<'a> {
    /// The pipeline whose trials are reported.
    pub main: &'a Prepared<'a>,
    /// The paper's pipeline, run on the same trials for comparison.
    pub baseline: Option<&'a Prepared<'a>>,
    /// Free components of the pair-drawing grid (the paper's).
    pub components: &'a Components,
    /// Trials, seed, pairs.
    pub cfg: &'a ExperimentConfig,
    /// Physics and footprint measurements.
    pub eval: &'a Evaluator,
}

/// The trial drawn in the figures: the first that needed repair, else the first planned.
#[derive(Clone, Debug)]
pub struct Shown {
    /// Trial index.
    pub index: usize,
    /// Its plan.
    pub plan: Plan,
    /// Its physics runs, with trajectories.
    pub runs: Vec<SimReport>,
}

/// The trials of a batch, in index order, and the one to draw.
#[derive(Clone, Debug)]
pub struct BatchResult {
    /// Trials.
    pub trials: Vec<Trial>,
    /// The trial for the figures, if any planned.
    pub shown: Option<Shown>,
}

/// Trial indices of shard `I/N` (trial k belongs to shard k mod N), or all of them.
pub fn shard_indices(count: usize, shard: Option<(usize, usize)>) -> Vec<usize> {
    match shard {
        Some((i, n)) => (0..count).filter(|k| k % n == i).collect(),
        None => (0..count).collect(),
    }
}

fn rank(plan: &Plan, index: usize) -> (bool, usize) {
    (!plan.smoothed.initial_collision, index)
}

impl Batch<'_> {
    fn one(&self, k: usize, shown: &Mutex<Option<Shown>>) -> Result<Trial, ExperimentError> {
        let (mut t, kept) = run_trial(self.main, self.components, self.cfg, k, self.eval)?;
        if let Some(b) = self.baseline {
            t.baseline = Some(Box::new(
                run_trial(b, self.components, self.cfg, k, self.eval)?.0,
            ));
        }
        if let Some((plan, runs)) = kept {
            let mut best = shown.lock().unwrap_or_else(|e| e.into_inner());
            if best
                .as_ref()
                .is_none_or(|s| rank(&plan, k) < rank(&s.plan, s.index))
            {
                *best = Some(Shown {
                    index: k,
                    plan,
                    runs,
                });
            }
        }
        Ok(t)
    }
}

/// Worker threads allowed per core: more only adds scheduling and memory.
pub const MAX_THREADS_PER_CORE: usize = 4;

/// The most worker threads a batch may use on this machine.
pub fn max_threads() -> usize {
    MAX_THREADS_PER_CORE * std::thread::available_parallelism().map_or(1, |c| c.get())
}

/// Runs the trials `indices` on `threads` workers (0 = all cores; sequential without the
/// `parallel` feature; at most [`MAX_THREADS_PER_CORE`] × the cores), calling `progress`
/// after each. Results do not depend on the thread count.
pub fn run_batch(
    batch: &Batch,
    indices: &[usize],
    threads: usize,
    progress: &(dyn Fn() + Sync),
) -> Result<BatchResult, ExperimentError> {
    if threads > max_threads() {
        return Err(ExperimentError::Config {
            name: "threads",
            reason: format!(
                "{threads} is more than {MAX_THREADS_PER_CORE} × the {} cores (0 = all cores)",
                max_threads() / MAX_THREADS_PER_CORE
            ),
        });
    }
    let shown = Mutex::new(None);
    let each = |k: &usize| {
        let t = batch.one(*k, &shown);
        progress();
        t
    };
    #[cfg(feature = "parallel")]
    let trials = {
        use rayon::prelude::*;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| ExperimentError::Threads(e.to_string()))?;
        pool.install(|| indices.par_iter().map(each).collect::<Result<Vec<_>, _>>())?
    };
    #[cfg(not(feature = "parallel"))]
    let trials = {
        let _ = threads;
        indices.iter().map(each).collect::<Result<Vec<_>, _>>()?
    };
    Ok(BatchResult {
        trials,
        shown: shown.into_inner().unwrap_or_else(|e| e.into_inner()),
    })
}
