//! Content hashes: which map a record was made on, stable across platforms.

use super::{Cell, OccupancyMap};

/// FNV-1a 64 of `bytes`: small, stable across platforms and versions, enough to tell
/// experiments apart (not a defence against forgery).
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ b as u64).wrapping_mul(FNV_PRIME)
    })
}

/// FNV-1a's prime.
const FNV_PRIME: u64 = 0x0100_0000_01b3;

/// Content hash of a map, hex: FNV-1a 64 of its size, resolution and origin (little-endian
/// bits) and then one byte per cell (free 0, occupied 1, unknown 2).
pub fn world_hash(map: &OccupancyMap) -> String {
    let mut head = Vec::with_capacity(40);
    for v in [map.width as u64, map.height as u64] {
        head.extend_from_slice(&v.to_le_bytes());
    }
    for v in [map.resolution, map.origin.x, map.origin.y] {
        head.extend_from_slice(&v.to_bits().to_le_bytes());
    }
    format!("{:016x}", fnv1a_cells(fnv1a(&head), &map.cells))
}

/// FNV-1a continued from `h` over the cells' bytes, without the byte-at-a-time chain
/// over free space: a zero byte only multiplies by the prime, so eight free cells are
/// one multiplication by prime⁸ (the same hash; a cold `plan` hashed its map one serial
/// multiply per cell, then one search per run of free cells: 0.2 ms on a 500² map).
fn fnv1a_cells(mut h: u64, cells: &[Cell]) -> u64 {
    let p8 = prime_pow(8);
    let mut groups = cells.chunks_exact(8);
    for group in groups.by_ref() {
        let group: &[Cell; 8] = group.try_into().expect("eight cells");
        if super::grid::cell_word(group) == 0 {
            h = h.wrapping_mul(p8);
        } else {
            for c in group {
                h = (h ^ *c as u64).wrapping_mul(FNV_PRIME);
            }
        }
    }
    for c in groups.remainder() {
        h = (h ^ *c as u64).wrapping_mul(FNV_PRIME);
    }
    h
}

/// FNV_PRIME^n mod 2^64, by squaring.
fn prime_pow(mut n: u64) -> u64 {
    let (mut base, mut acc) = (FNV_PRIME, 1u64);
    while n > 0 {
        if n & 1 == 1 {
            acc = acc.wrapping_mul(base);
        }
        base = base.wrapping_mul(base);
        n >>= 1;
    }
    acc
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::Point;

    /// The hash as FNV-1a defines it: every byte of the record, one after another.
    fn by_definition(map: &OccupancyMap) -> String {
        let mut bytes = Vec::new();
        for v in [map.width as u64, map.height as u64] {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
        for v in [map.resolution, map.origin.x, map.origin.y] {
            bytes.extend_from_slice(&v.to_bits().to_le_bytes());
        }
        bytes.extend(map.cells.iter().map(|c| *c as u8));
        format!("{:016x}", fnv1a(&bytes))
    }

    #[test]
    fn run_skipping_hash_is_fnv1a_of_the_bytes() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        // The published FNV-1a 64 test vector: "a" → af63dc4c8601ec8c.
        assert_eq!(fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
        for case in 0..200 {
            let (w, h) = (rng.random_range(1..90), rng.random_range(1..90));
            let free_run = rng.random_range(0.0..1.0);
            let mut cells = Vec::with_capacity(w * h);
            let mut c = Cell::Free;
            for _ in 0..w * h {
                // Runs of random length, free space the longest.
                if rng.random_range(0.0..1.0) > free_run {
                    c = [Cell::Free, Cell::Occupied, Cell::Unknown][rng.random_range(0..3)];
                }
                cells.push(c);
            }
            let map = OccupancyMap {
                name: format!("case{case}"),
                width: w,
                height: h,
                resolution: rng.random_range(0.01..0.2),
                origin: Point::new(rng.random_range(-50.0..50.0), -3.25),
                cells,
            };
            assert_eq!(world_hash(&map), by_definition(&map), "case {case}");
        }
        assert_eq!(prime_pow(0), 1);
        assert_eq!(
            prime_pow(3),
            FNV_PRIME.wrapping_mul(FNV_PRIME).wrapping_mul(FNV_PRIME)
        );
    }
}
