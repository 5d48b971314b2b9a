//! The batch runner: trials of one shard on a thread pool, streamed in index order, and
//! the one trial the figures show.

use super::{run_trial, Evaluator, ExperimentConfig, ExperimentError, Trial};
use crate::map::Components;
use crate::pipeline::{Plan, Prepared};
use crate::sim::SimReport;

/// What a batch runs: the pipeline under test, optionally the paper's pipeline on the
/// same pairs, and what is measured.
#[derive(Clone, Copy)]
pub struct Batch<'a> {
    /// The pipeline whose trials are reported.
    pub main: &'a Prepared,
    /// The paper's pipeline, run on the same trials for comparison.
    pub baseline: Option<&'a Prepared>,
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

/// Trial indices of shard `I/N` (trial k belongs to shard k mod N), or all of them.
pub fn shard_indices(count: usize, shard: Option<(usize, usize)>) -> Vec<usize> {
    match shard {
        Some((i, n)) => (0..count).filter(|k| k % n == i).collect(),
        None => (0..count).collect(),
    }
}

/// Trials run between two hand-overs to the sink: enough to keep both cores busy, few
/// enough that a kill loses little and memory holds only one chunk of full records.
pub const CHUNK: usize = 64;

impl Batch<'_> {
    fn one(&self, k: usize) -> Result<Trial, ExperimentError> {
        let (mut t, _) = run_trial(self.main, self.components, self.cfg, k, self.eval)?;
        if let Some(b) = self.baseline {
            t.baseline = Some(Box::new(
                run_trial(b, self.components, self.cfg, k, self.eval)?.0,
            ));
        }
        Ok(t)
    }

    /// The trial the figures draw (`write_results` names it: the first whose smoothing
    /// needed repair, else the first planned), run again for its typed plan and full
    /// physics runs: trials are deterministic, so this is the same run, also after a
    /// resume.
    pub fn shown_at(&self, index: usize) -> Result<Option<Shown>, ExperimentError> {
        let (_, kept) = run_trial(self.main, self.components, self.cfg, index, self.eval)?;
        Ok(kept.map(|(plan, runs)| Shown { index, plan, runs }))
    }
}
/// Worker threads allowed per core: more only adds scheduling and memory.
pub const MAX_THREADS_PER_CORE: usize = 4;

/// The most worker threads a batch may use on this machine.
pub fn max_threads() -> usize {
    MAX_THREADS_PER_CORE * std::thread::available_parallelism().map_or(1, |c| c.get())
}

/// Runs the trials `indices` on `threads` workers (0 = all cores; sequential without the
/// `parallel` feature; at most [`MAX_THREADS_PER_CORE`] × the cores), [`CHUNK`] at a
/// time, calling `progress` after each trial and handing each chunk's full records to
/// `sink` in trial order. Nothing is kept: memory holds one chunk whatever the count
/// (the sink writes the records; the tables read them back). Results do not depend on
/// the thread count.
pub fn run_batch(
    batch: &Batch,
    indices: &[usize],
    threads: usize,
    progress: &(dyn Fn() + Sync),
    sink: &mut dyn FnMut(&[Trial]) -> Result<(), ExperimentError>,
) -> Result<(), ExperimentError> {
    if threads > max_threads() {
        return Err(ExperimentError::Config {
            name: "threads",
            reason: format!(
                "{threads} is more than {MAX_THREADS_PER_CORE} × the {} cores (0 = all cores)",
                max_threads() / MAX_THREADS_PER_CORE
            ),
        });
    }
    let each = |k: &usize| {
        let t = batch.one(*k);
        progress();
        t
    };
    #[cfg(feature = "parallel")]
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| ExperimentError::Threads(e.to_string()))?;
    #[cfg(not(feature = "parallel"))]
    let _ = threads;
    for chunk in indices.chunks(CHUNK) {
        #[cfg(feature = "parallel")]
        let trials = {
            use rayon::prelude::*;
            pool.install(|| chunk.par_iter().map(each).collect::<Result<Vec<_>, _>>())?
        };
        #[cfg(not(feature = "parallel"))]
        let trials = chunk.iter().map(each).collect::<Result<Vec<_>, _>>()?;
        sink(&trials)?;
    }
    Ok(())
}
