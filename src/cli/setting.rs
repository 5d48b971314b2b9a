//! What one `experiment` invocation asks for, converted and checked once: pipelines,
//! evaluator, identity, batch configuration and where its journal goes.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::{bail, Context, Result};

use smoothpath::collision::FootprintChecker;
use smoothpath::experiment::{
    read_pairs_capped, setup_hash, tool, world_hash, Evaluator, ExperimentConfig, Identity, JOURNAL,
};
use smoothpath::pipeline::{PipelineParams, Prepared};
use smoothpath::safety::SafetyParams;
use smoothpath::sim::Simulation;
use smoothpath::verify::DriveModel;
use smoothpath::world::World;

use super::args::{flag_error, Inputs};
use super::experiment::ExperimentArgs;

/// What one invocation's flags ask for, converted and checked once: the pipeline, the
/// safety requirement and the drive model (robot, controller, harness).
pub(super) struct Setting {
    pub(super) params: PipelineParams,
    pub(super) safety: Option<SafetyParams>,
    pub(super) drive: DriveModel,
}

impl Setting {
    pub(super) fn from_args(a: &ExperimentArgs) -> Result<Self> {
        Ok(Setting {
            params: a.pipeline.to_params()?,
            safety: a.pipeline.safety_params()?,
            drive: a.sim.drive_model(&a.pipeline)?,
        })
    }

    /// The safety pipeline for `world`, with --safety.
    pub(super) fn safe_pipeline(&self, world: &Arc<World>) -> Result<Option<Prepared>> {
        let Some(sp) = self.safety else {
            return Ok(None);
        };
        let p = Prepared::with_safety(world, self.params, self.drive.robot.clone(), sp)
            .and_then(|p| p.verify_with(self.drive.clone()))
            .map_err(flag_error)?;
        Ok(Some(p))
    }

    /// What each trial is measured with: physics (unless `--no-sim`) and the footprint
    /// clearance as planned (against D_s + tolerance with --safety, else 0).
    pub(super) fn evaluator(&self, world: &World, physics: bool) -> Evaluator {
        let d = &self.drive;
        let check = self.safety.unwrap_or(SafetyParams {
            clearance: 0.0,
            tracking_tolerance: 0.0,
            ..SafetyParams::default()
        });
        Evaluator {
            sim: physics.then(|| {
                Simulation::new(world, d.robot.clone(), d.controller).with_harness(d.harness)
            }),
            checker: Some(FootprintChecker::new(
                &world.obstacles,
                d.robot.clone(),
                check.check(),
            )),
        }
    }

    /// The experiment's identity: what every record carries, and what `merge` and
    /// `--resume` check records against.
    pub(super) fn identity(
        &self,
        a: &ExperimentArgs,
        world: &World,
        cfg: &ExperimentConfig,
        baseline: bool,
    ) -> Identity {
        let d = &self.drive;
        Identity {
            tool: tool(),
            world: a.world.clone(),
            world_hash: world_hash(&world.map),
            seed: a.seed,
            trials: cfg.count(),
            params_hash: setup_hash(&self.params, &self.safety, d, cfg),
            pipeline: if self.safety.is_some() {
                "safety"
            } else {
                "paper"
            }
            .into(),
            baseline,
            physics: !a.no_sim,
        }
    }
}

/// The flags only the experiment checks itself (before any file is read).
pub(super) fn check_args(a: &ExperimentArgs) -> Result<()> {
    if a.bag.as_deref().is_some_and(|p| p.as_os_str() == "-") {
        bail!("--bag -: a bag is a folder (metadata.yaml and an MCAP file); give its path");
    }
    if !(a.min_distance.is_finite() && a.min_distance >= 0.0) {
        bail!(
            "--min-distance must be a non-negative number of metres, got {}",
            a.min_distance
        );
    }
    Ok(())
}

/// The batch's configuration: trials, seed, pairs (from `--pairs`, read capped) and
/// what each trial keeps.
pub(super) fn experiment_config(a: &ExperimentArgs, inputs: &Inputs) -> Result<ExperimentConfig> {
    let pairs = match &a.pairs {
        Some(p) => Some(
            read_pairs_capped(p, inputs.max_file_bytes())
                .with_context(|| format!("--pairs {}", p.display()))?,
        ),
        None => None,
    };
    Ok(ExperimentConfig {
        trials: a.trials,
        seed: a.seed,
        pairs,
        min_distance: a.min_distance,
        trajectories: a.trajectories,
        ..ExperimentConfig::default()
    })
}

/// The shard, the file a finished run leaves and the journal it streams into.
pub(super) fn journal_files(
    out: &Path,
    shard: Option<(usize, usize)>,
) -> ((usize, usize), PathBuf, PathBuf) {
    match shard {
        Some((i, n)) => {
            let done = out.join(format!("trials-shard-{i}-of-{n}.jsonl"));
            let journal = out.join(format!(".trials-shard-{i}-of-{n}.partial.jsonl"));
            ((i, n), done, journal)
        }
        None => ((0, 1), out.join("trials.jsonl"), out.join(JOURNAL)),
    }
}
