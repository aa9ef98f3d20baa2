//! Sensors (SPEC §1.3): a quadrature encoder with quantisation and optional noise, and two
//! pressure transducers with Gaussian noise, drawn from a seeded PRNG.
//!
//! Reproducibility: every sample draws exactly three standard-normal numbers, in the order
//! θ, P1, P2, whatever the σ values (a σ of zero multiplies its draw by zero). The stream
//! position therefore depends only on the number of communication points, so a run is
//! reproducible bit for bit from its seed, and switching one sensor's noise on or off does not
//! change the noise sequence of the others. The generator (xoshiro256++) is plain data and is
//! part of the FMU state.

use rand_distr::{Distribution, StandardNormal};
use rand_xoshiro::Xoshiro256PlusPlus;
use rand_xoshiro::rand_core::SeedableRng;
use serde::{Deserialize, Serialize};

use crate::dynamics::{P1, P2, State, THETA};
use crate::params::PlantParams;

/// Measured values at one communication point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Measurements {
    pub theta: f64,
    pub p1: f64,
    pub p2: f64,
}

/// Quantisation step of the encoder, `2π / enc_counts` [rad].
pub fn encoder_step(p: &PlantParams) -> f64 {
    std::f64::consts::TAU / f64::from(p.enc_counts.max(1))
}

/// `q·round(x/q)`: the encoder reading for a (noisy) angle `x`.
pub fn quantise(x: f64, q: f64) -> f64 {
    q * (x / q).round()
}

/// Noise-free readings (quantised angle, exact pressures): used before initialisation.
pub fn ideal(x: &State, p: &PlantParams) -> Measurements {
    Measurements {
        theta: quantise(x[THETA], encoder_step(p)),
        p1: x[P1],
        p2: x[P2],
    }
}

/// The sensor set with its noise generator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sensors {
    rng: Xoshiro256PlusPlus,
}

impl Sensors {
    /// A generator seeded from the `seed` parameter (every i32 is a distinct seed).
    pub fn new(seed: i32) -> Self {
        Self {
            rng: Xoshiro256PlusPlus::seed_from_u64(u64::from(seed as u32)),
        }
    }

    /// One sample of all three sensors (three draws, see the module note).
    pub fn sample(&mut self, x: &State, p: &PlantParams) -> Measurements {
        let n_theta: f64 = StandardNormal.sample(&mut self.rng);
        let n_p1: f64 = StandardNormal.sample(&mut self.rng);
        let n_p2: f64 = StandardNormal.sample(&mut self.rng);
        Measurements {
            theta: quantise(x[THETA] + p.sigma_theta * n_theta, encoder_step(p)),
            p1: x[P1] + p.sigma_p * n_p1,
            p2: x[P2] + p.sigma_p * n_p2,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantisation_step_is_exact() {
        let p = PlantParams {
            sigma_p: 0.0,
            ..PlantParams::default()
        };
        let q = encoder_step(&p);
        assert_eq!(q, 2.0 * std::f64::consts::PI / 20000.0);
        let mut s = Sensors::new(7);
        for k in -50..50 {
            let theta = 0.37 * f64::from(k) * q + 1e-3;
            let m = s.sample(&[theta, 0.0, 1e5, 2e5], &p);
            let counts = m.theta / q;
            assert!(
                (counts - counts.round()).abs() < 1e-9,
                "not on the grid: {counts}"
            );
            assert!((m.theta - theta).abs() <= q / 2.0 + 1e-15);
            assert_eq!((m.p1, m.p2), (1e5, 2e5), "σ_P = 0 gives exact pressures");
        }
        // Half a count rounds away from zero; just below rounds down.
        assert_eq!(quantise(2.5 * q, q), 3.0 * q);
        assert_eq!(quantise(2.49 * q, q), 2.0 * q);
    }

    #[test]
    fn noise_has_the_requested_statistics() {
        let p = PlantParams {
            sigma_theta: 1e-3,
            enc_counts: 1 << 30,
            ..PlantParams::default()
        };
        let mut s = Sensors::new(42);
        let n = 200_000;
        let x = [0.5, 0.0, 3e6, 1e6];
        let (mut sum, mut sq, mut sum_t, mut sq_t, mut cross) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for _ in 0..n {
            let m = s.sample(&x, &p);
            let (e1, e2, et) = (m.p1 - x[P1], m.p2 - x[P2], m.theta - x[THETA]);
            sum += e1;
            sq += e1 * e1;
            sum_t += et;
            sq_t += et * et;
            cross += e1 * e2;
        }
        let nf = f64::from(n);
        let (mean, sd) = (sum / nf, (sq / nf).sqrt());
        // Standard error of the mean is σ/√n ≈ 11 Pa; of the σ estimate ≈ σ/√(2n) ≈ 8 Pa.
        assert!(mean.abs() < 60.0, "mean {mean}");
        assert!((sd - p.sigma_p).abs() < 50.0, "σ {sd}");
        assert!((sum_t / nf).abs() < 1.2e-5);
        assert!(((sq_t / nf).sqrt() - 1e-3).abs() < 1e-5);
        // P1 and P2 noise are independent.
        assert!((cross / nf).abs() < 5.0 * p.sigma_p * p.sigma_p / nf.sqrt());
    }

    #[test]
    fn same_seed_same_sequence_and_draws_do_not_depend_on_sigma() {
        let base = PlantParams::default();
        let x = [0.1, 0.0, 1e6, 1e6];
        let mut a = Sensors::new(3);
        let mut b = Sensors::new(3);
        let mut c = Sensors::new(4);
        let quiet_theta = PlantParams {
            sigma_theta: 0.0,
            ..base.clone()
        };
        let noisy_theta = PlantParams {
            sigma_theta: 1e-2,
            ..base.clone()
        };
        let mut differs = false;
        for _ in 0..100 {
            let ma = a.sample(&x, &quiet_theta);
            let mb = b.sample(&x, &noisy_theta);
            let mc = c.sample(&x, &quiet_theta);
            assert_eq!((ma.p1, ma.p2), (mb.p1, mb.p2));
            differs |= ma.p1 != mc.p1;
        }
        assert!(differs, "different seeds must give different noise");
        // A clone continues the same stream.
        let mut d = a.clone();
        assert_eq!(a.sample(&x, &base), d.sample(&x, &base));
    }
}
