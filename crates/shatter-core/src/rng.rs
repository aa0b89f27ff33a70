//! Reproducible random numbers (docs/model.md §1.4): one run seed, split into
//! independent named streams, and the few distributions that define the physics,
//! sampled by our own code so that no dependency upgrade changes them
//! (docs/architecture.md, "Dependencies").
//!
//! ```text
//! let streams = Streams::new(seed);
//! let mut geometry = streams.stream("packing");
//! let mut strengths = streams.stream("thresholds");
//! let mut beam_17 = streams.entity_stream("thresholds", 17);
//! ```
//!
//! A stream depends only on the seed and its name (and entity id): adding a
//! stream, or drawing more numbers from one, does not shift any other.

pub use rand_core::RngCore;
use rand_core::SeedableRng;
pub use rand_xoshiro::Xoshiro256PlusPlus;

/// The SplitMix64 increment (2⁶⁴/φ).
const GOLDEN_GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// The SplitMix64 output function (Steele, Lea & Flood 2014): a bijective mix of
/// the 64 bits with full avalanche.
#[inline]
fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// 64-bit FNV-1a hash of the stream name's UTF-8 bytes.
fn fnv1a64(bytes: &[u8]) -> u64 {
    const OFFSET: u64 = 0xCBF2_9CE4_8422_2325;
    const PRIME: u64 = 0x0000_0100_0000_01B3;
    bytes
        .iter()
        .fold(OFFSET, |h, &b| (h ^ u64::from(b)).wrapping_mul(PRIME))
}

/// A Xoshiro256++ generator whose 256-bit state is four outputs of a SplitMix64
/// sequence started at `key` (the seeding Vigna recommends).
fn generator_from_key(key: u64) -> Xoshiro256PlusPlus {
    let mut seed = [0u8; 32];
    let mut state = key;
    for chunk in seed.chunks_exact_mut(8) {
        state = state.wrapping_add(GOLDEN_GAMMA);
        chunk.copy_from_slice(&mix64(state).to_le_bytes());
    }
    Xoshiro256PlusPlus::from_seed(seed)
}

/// The run's seed, from which every named random stream derives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Streams {
    seed: u64,
}

impl Streams {
    pub fn new(seed: u64) -> Self {
        Streams { seed }
    }

    pub fn seed(&self) -> u64 {
        self.seed
    }

    fn key(&self, name: &str) -> u64 {
        mix64(self.seed.wrapping_add(GOLDEN_GAMMA) ^ mix64(fnv1a64(name.as_bytes())))
    }

    /// The stream called `name`, always the same sequence for the same seed.
    pub fn stream(&self, name: &str) -> Xoshiro256PlusPlus {
        generator_from_key(self.key(name))
    }

    /// A stream of its own for entity `id` (a particle, a beam) within the stream
    /// family `name`: what a parallel loop uses so that each entity's numbers do
    /// not depend on the order in which entities are visited.
    pub fn entity_stream(&self, name: &str, id: u64) -> Xoshiro256PlusPlus {
        // The +1 keeps every entity key distinct from the plain stream's key mix.
        let key = mix64(self.key(name) ^ mix64(id.wrapping_add(1).wrapping_mul(GOLDEN_GAMMA)));
        generator_from_key(key)
    }
}

/// A uniform number in [0, 1) from the top 53 bits of one 64-bit output (every
/// value a multiple of 2⁻⁵³).
#[inline]
pub fn uniform01<R: RngCore>(rng: &mut R) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// A Weibull-distributed number with scale λ = `scale` and shape m = `shape`.
///
/// # Model
/// Density p(x) = (m/λ)(x/λ)^(m−1) exp(−(x/λ)^m), CDF F(x) = 1 − exp(−(x/λ)^m),
/// sampled by the inverse CDF x = λ(−ln(1−U))^(1/m), U uniform in [0, 1)
/// (docs/model.md §1.2, the beam thresholds). x has the units of λ.
#[inline]
pub fn weibull<R: RngCore>(rng: &mut R, scale: f64, shape: f64) -> f64 {
    let u = uniform01(rng);
    // ln_1p keeps the digits of small U, i.e. of the weak tail.
    scale * (-(-u).ln_1p()).powf(1.0 / shape)
}

/// A standard normal number (mean 0, variance 1), by the Box–Muller transform
/// of two uniforms (the second normal of the pair is discarded, so that each call
/// uses exactly two outputs).
#[inline]
pub fn normal<R: RngCore>(rng: &mut R) -> f64 {
    // 1 − U lies in (0, 1]: the logarithm stays finite.
    let u1 = 1.0 - uniform01(rng);
    let u2 = uniform01(rng);
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}
