//! Deterministic random numbers, the same on every platform (native and wasm32):
//!
//! - [`SplitMix64`] (Steele, Lea, Flood 2014): a tiny 64-bit generator, with uniform
//!   `[0, 1)` draws and standard normals (Box–Muller). It seeds [`Rng`], draws the
//!   convex hull's joggle ([`crate::geometry::hull`]) and the wrench-space search
//!   directions, and drives the randomised tests.
//! - [`Rng`]: xoshiro256** (Blackman and Vigna, 2018) seeded through SplitMix64, the
//!   generator of the planner's pregrasps. Not the toolbox's generator (MATLAB/Octave
//!   `rand`), so the pregrasps cannot match the toolbox's draw for draw.
//! - [`CachedGaussians`]: the normal sequence of one SplitMix64 seed, kept per thread
//!   between calls (the wrench-space support search draws the same normals on every
//!   analysis).

use crate::math::Real;

/// The top 53 bits of `bits` as a number in `[0, 1)` (exact: a multiple of `2^-53`).
fn unit_interval(bits: u64) -> Real {
    (bits >> 11) as Real * (1.0 / (1u64 << 53) as Real)
}

/// SplitMix64 (Steele, Lea, Flood 2014): a tiny, fast, deterministic 64-bit generator.
#[derive(Debug, Clone)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator whose state is `seed`.
    pub fn new(seed: u64) -> Self {
        SplitMix64 { state: seed }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)` (53 bits).
    pub fn next_f64(&mut self) -> Real {
        unit_interval(self.next_u64())
    }

    /// Standard normal (Box–Muller).
    pub fn gaussian(&mut self) -> Real {
        let u1 = 1.0 - self.next_f64();
        let u2 = self.next_f64();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

/// xoshiro256**.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Rng {
    s: [u64; 4],
}

impl Rng {
    /// A generator whose state is four SplitMix64 outputs of `seed`.
    pub fn new(seed: u64) -> Self {
        let mut sm = SplitMix64::new(seed);
        let mut s = [0u64; 4];
        s.iter_mut().for_each(|x| *x = sm.next_u64());
        if s.iter().all(|&x| x == 0) {
            s[0] = 1;
        }
        Rng { s }
    }

    pub fn next_u64(&mut self) -> u64 {
        let result = self.s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = self.s[1] << 17;
        self.s[2] ^= self.s[0];
        self.s[3] ^= self.s[1];
        self.s[1] ^= self.s[2];
        self.s[0] ^= self.s[3];
        self.s[2] ^= t;
        self.s[3] = self.s[3].rotate_left(45);
        result
    }

    /// Uniform in `[0, 1)` with 53 random bits.
    pub fn next_f64(&mut self) -> Real {
        unit_interval(self.next_u64())
    }
}

/// The standard-normal sequence of `SplitMix64::new(seed).gaussian()`, generated once per
/// seed and kept between calls (per thread): the support-function search draws tens of
/// thousands of the same normals on every analysis, and Box-Muller's `ln` and `cos` were
/// half of the wrench-space time. The values, and so the results, are exactly those of
/// drawing them afresh.
pub(crate) struct CachedGaussians {
    kept: KeptGaussians,
    pos: usize,
    /// Values kept at most ([`CachedGaussians::MAX_KEPT`]; smaller in tests).
    cap: usize,
}

/// What the cache holds: the values drawn so far and the generator after them.
struct KeptGaussians {
    seed: u64,
    rng: SplitMix64,
    values: Vec<Real>,
}

thread_local! {
    static GAUSSIANS: std::cell::RefCell<Vec<KeptGaussians>> = const { std::cell::RefCell::new(Vec::new()) };
}

impl CachedGaussians {
    /// Values kept per seed at most (8 bytes each); beyond, they are drawn and dropped.
    const MAX_KEPT: usize = 1 << 18;
    /// Seeds kept at most.
    const MAX_SEEDS: usize = 8;

    pub(crate) fn take(seed: u64) -> CachedGaussians {
        let cached = GAUSSIANS
            .try_with(|c| {
                let mut c = c.try_borrow_mut().ok()?;
                let i = c.iter().position(|g| g.seed == seed)?;
                Some(c.swap_remove(i))
            })
            .ok()
            .flatten();
        let kept = cached.unwrap_or(KeptGaussians { seed, rng: SplitMix64::new(seed), values: Vec::new() });
        CachedGaussians { kept, pos: 0, cap: Self::MAX_KEPT }
    }

    pub(crate) fn next(&mut self) -> Real {
        let k = &mut self.kept;
        if let Some(&v) = k.values.get(self.pos) {
            self.pos += 1;
            return v;
        }
        // Past the kept values (the generator sits at their end until the cap is passed).
        let v = k.rng.gaussian();
        if k.values.len() < self.cap && self.pos == k.values.len() {
            k.values.push(v);
        }
        self.pos += 1;
        v
    }
}

impl Drop for CachedGaussians {
    fn drop(&mut self) {
        if self.pos > self.kept.values.len() {
            // Drawn past the cap: the generator no longer sits at the kept values' end.
            return;
        }
        let kept = KeptGaussians {
            seed: self.kept.seed,
            rng: self.kept.rng.clone(),
            values: std::mem::take(&mut self.kept.values),
        };
        let _ = GAUSSIANS.try_with(|c| {
            if let Ok(mut c) = c.try_borrow_mut() {
                if c.len() < Self::MAX_SEEDS {
                    c.push(kept);
                }
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cached_gaussians_repeat_the_generator_exactly() {
        let mut fresh = SplitMix64::new(42);
        let want: Vec<Real> = (0..1000).map(|_| fresh.gaussian()).collect();
        for round in 0..3 {
            let mut g = CachedGaussians::take(42);
            // Draw a different length each time: the cache extends and is reused.
            let n = 300 + 350 * round;
            let got: Vec<Real> = (0..n).map(|_| g.next()).collect();
            assert_eq!(got, want[..n], "round {round}");
        }
        // Past the cap the sequence goes on from the generator, and the next user starts
        // afresh (the generator no longer sits at the kept values' end).
        for round in 0..2 {
            let mut g = CachedGaussians::take(7);
            g.cap = 100;
            let mut fresh = SplitMix64::new(7);
            for i in 0..400 {
                assert_eq!(g.next(), fresh.gaussian(), "round {round}, draw {i}");
            }
        }
    }

    #[test]
    fn reproducible_and_in_range() {
        let mut a = Rng::new(42);
        let mut b = Rng::new(42);
        let mut c = Rng::new(43);
        let xa: Vec<Real> = (0..100).map(|_| a.next_f64()).collect();
        let xb: Vec<Real> = (0..100).map(|_| b.next_f64()).collect();
        let xc: Vec<Real> = (0..100).map(|_| c.next_f64()).collect();
        assert_eq!(xa, xb);
        assert_ne!(xa, xc);
        assert!(xa.iter().all(|&x| (0.0..1.0).contains(&x)));
        let mean = xa.iter().sum::<Real>() / 100.0;
        assert!((mean - 0.5).abs() < 0.1);
    }
}
