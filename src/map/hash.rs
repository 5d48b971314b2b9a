//! Content hashes: which map a record was made on, stable across platforms.

use super::OccupancyMap;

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
