//! Shared helpers of the integration tests: a seeded random source and an independent
//! implementation of the model (the paper's geometric formulation) to check the library against.
#![allow(dead_code, unreachable_pub)]

pub mod reference;

use nalgebra::{DVector, SVector};
use snakepf::RobotParams;

/// The `robot` section of the paper's scenario as TOML (after a blank first line): with it
/// alone, a document is the paper's scenario.
pub const PAPER_ROBOT_TOML: &str = r#"
[robot]
n_links = 4
link_mass = 0.5
half_length = 0.1
link_inertia = 0.0016
ct = 2.0
cn = 20.0
"#;

/// SplitMix64: tiny, seeded, reproducible.
#[derive(Debug, Clone)]
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }
    pub fn vector<const D: usize>(&mut self, lo: f64, hi: f64) -> SVector<f64, D> {
        SVector::<f64, D>::from_fn(|_, _| self.uniform(lo, hi))
    }
}

/// A robot of `n` links with randomised (valid) physical parameters.
pub fn random_params(rng: &mut Rng, n: usize) -> RobotParams {
    RobotParams {
        n_links: n,
        link_mass: rng.uniform(0.2, 2.0),
        half_length: rng.uniform(0.05, 0.3),
        link_inertia: rng.uniform(0.0005, 0.02),
        ct: rng.uniform(0.5, 3.0),
        cn: rng.uniform(5.0, 30.0),
        ..RobotParams::paper()
    }
}

/// Largest `|a_i − b_i|` over the largest `|b_i|` (with a floor of 1e-300 for zeros).
pub fn rel_err<'a>(
    a: impl IntoIterator<Item = &'a f64>,
    b: impl IntoIterator<Item = &'a f64>,
) -> f64 {
    let (mut diff, mut scale) = (0.0f64, 1e-300f64);
    for (x, y) in a.into_iter().zip(b) {
        diff = diff.max((x - y).abs());
        scale = scale.max(y.abs());
    }
    diff / scale
}

/// A random state: joint angles in ±π (folded shapes included), any heading and position.
pub fn random_state<const D: usize>(rng: &mut Rng) -> (SVector<f64, D>, SVector<f64, D>) {
    let mut q = rng.vector::<D>(-core::f64::consts::PI, core::f64::consts::PI);
    q[D - 2] = rng.uniform(-10.0, 10.0);
    q[D - 1] = rng.uniform(-10.0, 10.0);
    (q, rng.vector::<D>(-2.0, 2.0))
}

/// A fixed-size vector as a dynamic one, for the reference formulation.
pub fn to_dyn<const D: usize>(v: &SVector<f64, D>) -> DVector<f64> {
    DVector::from_column_slice(v.as_slice())
}
