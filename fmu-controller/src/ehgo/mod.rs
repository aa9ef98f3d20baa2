//! The extended high-gain observer as the discrete current estimator of SPEC §3.3.
//!
//! At t_k: the prior ζ̂⁻_k is ζ̂_{k−1} propagated over Ts by the model part only,
//! ζ̇ = [ζ2, ζ3, ζ4 + f̂(y_{k−1}, ζ2) + ĝ(y_{k−1})·u_{k−1}, 0], with the measurement y_{k−1} and
//! the saturated input u_{k−1} held over the period; the innovation is ν_k = y_k − ζ̂⁻_{1,k}; the
//! posterior ζ̂_k = ζ̂⁻_k + M·ν_k is what the control law uses at t_k. ζ̂_0 = [y_0, 0, 0, 0].

pub mod gain;

use serde::{Deserialize, Serialize};

use crate::nominal::NominalModel;

/// Largest phase ω·h of one RK4 sub-step, ω = √a(y) being the frequency of the nominal
/// ζ2–ζ3 oscillator. RK4's relative error per sub-step is then ~(ω·h)⁵/120 ≈ 3e-11.
const MAX_PHASE_PER_SUBSTEP: f64 = 0.02;
/// Fewest sub-steps per sample, whatever the stiffness.
const MIN_SUBSTEPS: usize = 4;
/// Cap on sub-steps (reached only with absurd nominal values).
const MAX_SUBSTEPS: usize = 2000;

/// The observer: its gain and model, fixed at initialisation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Ehgo {
    /// Gain M = [M1, M2, M3, M4] in [1, 1/s, 1/s², 1/s³].
    pub m: [f64; 4],
    pub ts: f64,
    pub model: NominalModel,
}

/// One observer update: the prior, the innovation and the posterior.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObserverUpdate {
    pub prior: [f64; 4],
    pub innovation: f64,
    pub posterior: [f64; 4],
}

impl Ehgo {
    pub fn new(alpha0: f64, lambda: &[f64; 4], ts: f64, model: NominalModel) -> Result<Self, String> {
        Ok(Self {
            m: gain::observer_gain(alpha0, lambda, ts)?,
            ts,
            model,
        })
    }

    /// Sub-steps used to propagate over Ts when the held measurement is `y`.
    pub fn substeps(&self, y: f64) -> usize {
        let omega = self.model.stiffness(y).max(0.0).sqrt();
        let n = (self.ts * omega / MAX_PHASE_PER_SUBSTEP).ceil();
        (n as usize).clamp(MIN_SUBSTEPS, MAX_SUBSTEPS)
    }

    /// The prior: `zeta` propagated over Ts by the model part with y and u held (RK4).
    pub fn propagate(&self, zeta: &[f64; 4], y_held: f64, u_held: f64) -> [f64; 4] {
        let a = self.model.stiffness(y_held);
        let b = self.model.g(y_held) * u_held;
        // ζ̇ = F(ζ) with f̂ = −a·ζ2 linear in ζ2 for a held y.
        let rhs = |z: &[f64; 4]| [z[1], z[2], z[3] - a * z[1] + b, 0.0];
        let n = self.substeps(y_held);
        let h = self.ts / n as f64;
        let mut z = *zeta;
        for _ in 0..n {
            let k1 = rhs(&z);
            let k2 = rhs(&axpy(&z, 0.5 * h, &k1));
            let k3 = rhs(&axpy(&z, 0.5 * h, &k2));
            let k4 = rhs(&axpy(&z, h, &k3));
            for i in 0..4 {
                z[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        z
    }

    /// Prior, innovation and posterior at a sample k ≥ 1.
    pub fn update(&self, zeta_prev: &[f64; 4], y_prev: f64, u_prev: f64, y: f64) -> ObserverUpdate {
        let prior = self.propagate(zeta_prev, y_prev, u_prev);
        let innovation = y - prior[0];
        let mut posterior = prior;
        for (p, m) in posterior.iter_mut().zip(&self.m) {
            *p += m * innovation;
        }
        ObserverUpdate {
            prior,
            innovation,
            posterior,
        }
    }

    /// The estimate at the first sample: the measured angle, everything else zero.
    pub fn initial(y0: f64) -> [f64; 4] {
        [y0, 0.0, 0.0, 0.0]
    }
}

fn axpy(x: &[f64; 4], a: f64, y: &[f64; 4]) -> [f64; 4] {
    [x[0] + a * y[0], x[1] + a * y[1], x[2] + a * y[2], x[3] + a * y[3]]
}

#[cfg(test)]
mod tests {
    use super::*;

    const LAMBDA: [f64; 4] = [4.0, 6.0, 4.0, 1.0];

    fn observer() -> Ehgo {
        Ehgo::new(80.0, &LAMBDA, 0.01, NominalModel::default()).unwrap()
    }

    /// Closed-form solution of the model part with a, c = ζ4 + ĝu held:
    /// w = ζ2 − c/a obeys ẅ = −a·w, so w = w0·cos ωt + (ζ3_0/ω)·sin ωt.
    fn exact(z0: &[f64; 4], a: f64, b: f64, t: f64) -> [f64; 4] {
        let c = z0[3] + b;
        let w = a.sqrt();
        let w0 = z0[1] - c / a;
        let (s, co) = (w * t).sin_cos();
        let zeta2 = c / a + w0 * co + z0[2] / w * s;
        let zeta3 = -w0 * w * s + z0[2] * co;
        let zeta1 = z0[0] + c / a * t + w0 / w * s + z0[2] / (w * w) * (1.0 - co);
        [zeta1, zeta2, zeta3, z0[3]]
    }

    #[test]
    fn propagation_matches_the_closed_form_solution() {
        let obs = observer();
        for (z0, y, u) in [
            ([0.1, 0.5, -30.0, 200.0], 0.0, 40.0),
            ([-0.8, -2.0, 100.0, -5000.0], 1.2, -250.0),
            ([0.0, 0.0, 0.0, 0.0], -2.0, 314.16),
        ] {
            let got = obs.propagate(&z0, y, u);
            let a = obs.model.stiffness(y);
            let expect = exact(&z0, a, obs.model.g(y) * u, 0.01);
            for i in 0..4 {
                let scale = 1.0 + expect[i].abs();
                assert!(
                    (got[i] - expect[i]).abs() < 1e-8 * scale,
                    "i={i}: {got:?} vs {expect:?}"
                );
            }
        }
    }

    #[test]
    fn substeps_follow_the_nominal_oscillator_frequency() {
        let obs = observer();
        // √1440.9·0.01/0.02 = 18.98 → 19 sub-steps at mid-stroke.
        assert_eq!(obs.substeps(0.0), 19);
        assert!(obs.substeps(2.3) >= obs.substeps(0.0));
    }

    #[test]
    fn first_innovation_is_zero_and_a_consistent_estimate_stays_put() {
        let obs = observer();
        let z0 = Ehgo::initial(0.25);
        let upd = obs.update(&z0, 0.25, 0.0, 0.25);
        assert_eq!(upd.innovation, 0.0);
        assert_eq!(upd.posterior, z0);
    }

    #[test]
    fn posterior_applies_the_gain_to_the_innovation() {
        let obs = observer();
        let upd = obs.update(&[0.0, 1.0, 0.0, 0.0], 0.0, 0.0, 0.02);
        // The prior moved ζ1 by about ζ2·Ts = 0.01 (less: the stiffness brakes ζ2).
        assert!((upd.prior[0] - 0.01).abs() < 1e-3);
        for i in 0..4 {
            assert!((upd.posterior[i] - upd.prior[i] - obs.m[i] * upd.innovation).abs() < 1e-12);
        }
    }
}
