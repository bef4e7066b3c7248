//! Shared helpers of the rbd integration tests: models and seeded random states.
#![allow(dead_code, unreachable_pub, missing_docs)]

use nalgebra::DVector;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rbd::{LoadOptions, Model};

pub fn repo(path: &str) -> String {
    format!("{}/../../{path}", env!("CARGO_MANIFEST_DIR"))
}

/// The models the identity tests sweep: a 7-DoF arm, a 9-DoF arm with fingers, branching trees.
pub fn models() -> Vec<(&'static str, Model)> {
    let opts = LoadOptions { strict: false, mimic_as_independent: true };
    [
        "models/lwr4plus.urdf",
        "tests/data/panda.urdf",
        "tests/data/two_arm_torso.urdf",
        "tests/data/baxter.urdf",
    ]
    .into_iter()
    .map(|p| (p, Model::from_urdf_file_with(repo(p), opts).unwrap_or_else(|e| panic!("{p}: {e}"))))
    .collect()
}

#[derive(Debug)]
pub struct States {
    rng: ChaCha8Rng,
}

impl States {
    pub fn new(seed: u64) -> Self {
        Self { rng: ChaCha8Rng::seed_from_u64(seed) }
    }

    /// q within the limits (±π where unlimited).
    pub fn q(&mut self, m: &Model) -> DVector<f64> {
        let (lo, hi) = (m.lower_position_limits(), m.upper_position_limits());
        DVector::from_fn(m.nv(), |i, _| {
            let (a, b) = if lo[i].is_finite() && hi[i].is_finite() { (lo[i], hi[i]) } else { (-3.0, 3.0) };
            self.rng.random_range(a..b)
        })
    }

    /// Uniform in ±s.
    pub fn v(&mut self, n: usize, s: f64) -> DVector<f64> {
        DVector::from_fn(n, |_, _| self.rng.random_range(-s..s))
    }
}

/// max|a − b| / (1 + max|b|), the oracle's relative error.
pub fn rel(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let e = a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    e / (1.0 + b.iter().map(|y| y.abs()).fold(0.0, f64::max))
}
