//! SplitMix64 (Steele, Lea & Flood, "Fast splittable pseudorandom number generators",
//! OOPSLA 2014): the one generator behind the sea's random phases (Section C, irregular
//! seas), the sweep's Monte-Carlo draws and the sweep figures' scatter thinning. It is a
//! Weyl sequence `s_i = seed + (i + 1) gamma` through a bijective finaliser, so the i-th
//! output is a pure function of `(seed, i)` and identical on every platform.

/// The Weyl increment gamma: 2^64 / golden ratio, odd.
pub(crate) const GOLDEN_GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// The finaliser (Stafford's variant 13 of the MurmurHash3 mixer): a bijection on `u64`.
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A SplitMix64 stream.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// The stream seeded with `seed`.
    pub fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    /// The next output.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(GOLDEN_GAMMA);
        mix(self.state)
    }

    /// The i-th output (from 0) of the stream seeded with `seed`, without stepping through
    /// the ones before it.
    pub fn nth(seed: u64, i: u64) -> u64 {
        mix(seed.wrapping_add(i.wrapping_add(1).wrapping_mul(GOLDEN_GAMMA)))
    }

    /// The first output of the stream seeded with `z`: a 64-bit hash of `z`.
    pub fn hash(z: u64) -> u64 {
        Self::nth(z, 0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // Reference outputs of the published generator (its C reference code), computed
    // independently with Python's arbitrary-precision integers.
    const SEED_1234567: [u64; 5] =
        [6457827717110365317, 3203168211198807973, 9817491932198370423, 4593380528125082431, 16408922859458223821];
    const SEED_0: [u64; 3] = [0xE220_A839_7B1D_CDAF, 0x6E78_9E6A_A1B9_65F4, 0x06C4_5D18_8009_454F];

    #[test]
    fn matches_the_reference_outputs() {
        for (seed, expected) in [(1234567, &SEED_1234567[..]), (0, &SEED_0[..])] {
            let mut g = SplitMix64::new(seed);
            for (i, &e) in expected.iter().enumerate() {
                assert_eq!(g.next_u64(), e, "seed {seed}, output {i}");
                assert_eq!(SplitMix64::nth(seed, i as u64), e, "seed {seed}, nth {i}");
            }
        }
        assert_eq!(SplitMix64::hash(1234567), SEED_1234567[0]);
    }
}
