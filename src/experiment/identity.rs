//! What makes two batches the same experiment, so that `merge` never mixes shards of
//! different ones: the world's content, the seed, the trial count and every parameter.

use serde::{Deserialize, Serialize};

/// An experiment's identity, carried by every trial record (`experiment` key).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Identity {
    /// Tool and version that ran it (`smoothpath 0.1.0`).
    pub tool: String,
    /// The world as given (`paper_office`, or the YAML path).
    pub world: String,
    /// FNV-1a 64 of the map's size, resolution, origin and cells (hex).
    pub world_hash: String,
    /// Experiment seed.
    pub seed: u64,
    /// Trials of the whole experiment (all shards together).
    pub trials: usize,
    /// FNV-1a 64 of every planning, safety, robot, controller and batch parameter (hex).
    pub params_hash: String,
    /// `paper` or `safety`.
    pub pipeline: String,
    /// Whether the paper pipeline runs beside the safety pipeline.
    pub baseline: bool,
    /// Whether trials are driven in physics.
    pub physics: bool,
}

impl Identity {
    /// The fields of `self` and `other` that differ, with both values.
    pub fn differences(&self, other: &Identity) -> Vec<(String, String, String)> {
        let (a, b) = (
            serde_json::to_value(self).unwrap_or_default(),
            serde_json::to_value(other).unwrap_or_default(),
        );
        let (Some(a), Some(b)) = (a.as_object(), b.as_object()) else {
            return Vec::new();
        };
        a.iter()
            .filter(|(k, v)| b.get(*k) != Some(v))
            .map(|(k, v)| (k.clone(), v.to_string(), b[k].to_string()))
            .collect()
    }
}

pub use crate::output::tool;

pub use crate::map::{fnv1a, world_hash};

/// Hash of parameters given as their `Debug` forms (floats print as the shortest
/// string that reads back exactly, so equal parameters give equal text), hex.
pub fn params_hash(parts: &[&dyn std::fmt::Debug]) -> String {
    let text: Vec<String> = parts.iter().map(|p| format!("{p:?}")).collect();
    format!("{:016x}", fnv1a(text.join("\u{1f}").as_bytes()))
}

/// The identity's `params_hash` of a batch: every parameter that decides its trials —
/// the pipeline, the safety requirement, the drive model (robot, controller, harness,
/// margin) and the pair draw. One list for every front end (the CLI, the Python
/// package), so a journal written by one resumes and merges with the other's.
pub fn setup_hash(
    params: &crate::pipeline::PipelineParams,
    safety: &Option<crate::safety::SafetyParams>,
    drive: &crate::verify::DriveModel,
    cfg: &super::ExperimentConfig,
) -> String {
    params_hash(&[
        params,
        safety,
        &drive.robot,
        &drive.controller,
        &drive.harness,
        drive,
        &cfg.min_distance,
        &cfg.pair_retries,
        &cfg.trajectories,
        &cfg.pairs,
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_matches_the_published_vectors() {
        // From the FNV reference test suite (Fowler/Noll/Vo, fnv_test.c).
        assert_eq!(fnv1a(b""), 0xcbf29ce484222325);
        assert_eq!(fnv1a(b"a"), 0xaf63dc4c8601ec8c);
        assert_eq!(fnv1a(b"foobar"), 0x85944171f73967e8);
    }
}
