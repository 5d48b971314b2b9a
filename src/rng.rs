//! Portable, value-stable randomness: ChaCha8 seeded from an explicit `u64`.
//!
//! The seed is expanded by SplitMix64 (our own code, not `seed_from_u64`, whose
//! expansion belongs to `rand_core`), and floats are made by our own conversion, so a
//! seed gives the same stream bit for bit on every platform and rand release.
//!
//! [`Rng`] implements `rand`'s generator traits, so any `rand` distribution or sequence
//! helper can draw from a trial's stream; the crate itself only uses the raw 64-bit
//! output and the conversions below, whose values `rand` does not promise to keep.

use std::convert::Infallible;

use rand::{Rng as _, SeedableRng, TryRng};
use rand_chacha::ChaCha8Rng;

/// One SplitMix64 step: a fixed, well-mixed bijection of `u64`.
pub fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Seed of trial `k` of an experiment seeded with `seed`.
pub fn trial_seed(seed: u64, k: u64) -> u64 {
    splitmix64(splitmix64(seed) ^ splitmix64(k.wrapping_add(0x5EED)))
}

/// The named streams of one seed ([`Rng::new`]'s `stream`): every random choice of a
/// query or trial draws from one of these, and each lives in a range of its own, so no
/// two stages, attempts or seed grids ever share a stream for any parameter value the
/// pipeline accepts (attempts stay below `ATTEMPTS_PER_ROUND` × `VERIFY_REPLANS` + the
/// SE(2) stages, far under 400; seed grids number under ten).
pub mod stream {
    /// RRT-Connect's draws on attempt `attempt` of a query: 0 for the first (the paper's
    /// single pass), 101, 102, … for re-plans.
    pub fn rrt(attempt: u64) -> u64 {
        if attempt == 0 {
            0
        } else {
            100 + attempt
        }
    }

    /// An experiment trial's start and goal draw (its seed is the trial's).
    pub const PAIRS: u64 = 1;

    /// The shortcut stage's draws on attempt `attempt`: 2, 1002, 2002, …
    pub fn shortcut(attempt: u64) -> u64 {
        2 + 1000 * attempt
    }

    /// The optimisation mode's shortcut of its seed path from seed grid `k`: 500 + k.
    pub fn seed_shortcut(k: u64) -> u64 {
        500 + k
    }

    /// The built-in world generators' draws.
    pub const WORLD: u64 = 7;
}

/// The crate's random number generator.
#[derive(Clone, Debug)]
pub struct Rng(ChaCha8Rng);

impl Rng {
    /// A generator for `seed` on stream `stream` (independent streams of one seed).
    pub fn new(seed: u64, stream: u64) -> Self {
        let mut key = [0u8; 32];
        let mut s = seed;
        for chunk in key.chunks_mut(8) {
            s = splitmix64(s);
            chunk.copy_from_slice(&s.to_le_bytes());
        }
        let mut rng = ChaCha8Rng::from_seed(key);
        rng.set_stream(stream);
        Rng(rng)
    }

    /// Next raw 64 bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0.next_u64()
    }

    /// Uniform in [0, 1) with 53 random bits.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }

    /// Uniform integer in [0, n) (n > 0), by rejection so it is exactly uniform.
    pub fn below(&mut self, n: u64) -> u64 {
        let zone = u64::MAX - (u64::MAX % n);
        loop {
            let x = self.next_u64();
            if x < zone {
                return x % n;
            }
        }
    }
}

impl TryRng for Rng {
    type Error = Infallible;

    fn try_next_u32(&mut self) -> Result<u32, Infallible> {
        Ok(self.0.next_u32())
    }

    fn try_next_u64(&mut self) -> Result<u64, Infallible> {
        Ok(self.0.next_u64())
    }

    fn try_fill_bytes(&mut self, dst: &mut [u8]) -> Result<(), Infallible> {
        self.0.fill_bytes(dst);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_named_streams_never_meet() {
        // Every attempt a query can make (rounds × attempts per round, plus the SE(2)
        // stages' attempt numbers), every seed grid, the pairs and the worlds: all distinct.
        let attempts = (crate::safety::ATTEMPTS_PER_ROUND * 4 + 20) as u64;
        let mut all: Vec<u64> = (0..attempts).map(stream::rrt).collect();
        all.extend((0..attempts).map(stream::shortcut));
        all.extend((0..10).map(stream::seed_shortcut));
        all.extend([stream::PAIRS, stream::WORLD]);
        let n = all.len();
        all.sort_unstable();
        all.dedup();
        assert_eq!(all.len(), n);
    }

    #[test]
    fn stream_is_pinned() {
        // Value stability: a seed's plans are reproducible across releases only while
        // these bits stay. A change to the seed expansion, the ChaCha rounds or stream
        // selection, the float conversion or the rejection sampling fails here.
        // SplitMix64 against Vigna's reference implementation (splitmix64.c, x = 0).
        assert_eq!(splitmix64(0), 0xE220_A839_7B1D_CDAF);
        let mut r = Rng::new(1, 0);
        let raw: Vec<u64> = (0..3).map(|_| r.next_u64()).collect();
        assert_eq!(
            raw,
            [
                0xad5b_90ac_1bdf_06a3,
                0x9359_fe7d_f30c_88ed,
                0xd014_552d_85a9_7e88
            ]
        );
        // Floats: the top 53 bits over 2⁵³, checked on the raw words they come from.
        let mut probe = r.clone();
        let floats: Vec<u64> = (0..3).map(|_| r.next_f64().to_bits()).collect();
        assert_eq!(
            floats,
            [
                0x3fee_a6f9_0129_dd14,
                0x3fd7_8ab7_a869_7984,
                0x3fe0_bb0b_cc62_e070
            ]
        );
        for bits in floats {
            let w = probe.next_u64();
            assert_eq!(
                f64::from_bits(bits),
                (w >> 11) as f64 / 9_007_199_254_740_992.0
            );
        }
        let below: Vec<u64> = (0..3).map(|_| r.below(1000)).collect();
        assert_eq!(below, [657, 502, 905]);
        // Streams and trial seeds.
        assert_eq!(Rng::new(42, 7).next_u64(), 0x203d_8654_e339_1cd0);
        assert_eq!(trial_seed(1, 2), 0xa38b_d799_b6a0_aae5);
        assert_ne!(Rng::new(1, 1).next_u64(), raw[0]);
    }

    #[test]
    fn floats_in_unit_interval() {
        let mut r = Rng::new(7, 0);
        for _ in 0..1000 {
            let x = r.next_f64();
            assert!((0.0..1.0).contains(&x));
        }
    }
}
