//! What makes two batches the same experiment, so that `merge` never mixes shards of
//! different ones: the world's content, the seed, the trial count and every parameter.

use serde::{Deserialize, Serialize};

use crate::map::OccupancyMap;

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

/// The tool name and version recorded in identities.
pub fn tool() -> String {
    format!("smoothpath {}", env!("CARGO_PKG_VERSION"))
}

/// FNV-1a 64 of `bytes`: small, stable across platforms and versions, enough to tell
/// experiments apart (not a defence against forgery).
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

/// Content hash of a map, hex.
pub fn world_hash(map: &OccupancyMap) -> String {
    let mut bytes = Vec::with_capacity(40 + map.cells.len());
    for v in [map.width as u64, map.height as u64] {
        bytes.extend_from_slice(&v.to_le_bytes());
    }
    for v in [map.resolution, map.origin.x, map.origin.y] {
        bytes.extend_from_slice(&v.to_bits().to_le_bytes());
    }
    bytes.extend(map.cells.iter().map(|c| *c as u8));
    format!("{:016x}", fnv1a(&bytes))
}

/// Hash of parameters given as their `Debug` forms (floats print as the shortest
/// string that reads back exactly, so equal parameters give equal text), hex.
pub fn params_hash(parts: &[&dyn std::fmt::Debug]) -> String {
    let text: Vec<String> = parts.iter().map(|p| format!("{p:?}")).collect();
    format!("{:016x}", fnv1a(text.join("\u{1f}").as_bytes()))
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
