//! The model-free differentiator of the SMC without observer (SPEC §3.5):
//! v̂_k = v̂_{k−1} + a·((y_k − y_{k−1})/Ts − v̂_{k−1}), the same first-order filter again on v̂ for
//! the acceleration â, with a = Ts/(τ + Ts) (τ = `diff_tau`). Both start at zero (y_{−1} = y_0).

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct DiffState {
    pub y_prev: f64,
    /// Velocity estimate v̂ [rad/s].
    pub v: f64,
    /// Acceleration estimate â [rad/s²].
    pub a: f64,
}

/// The filter coefficient a = Ts/(τ + Ts).
pub fn coefficient(ts: f64, tau: f64) -> f64 {
    ts / (tau + ts)
}

/// One sample of the differentiator; `prev` is `None` at the first sample.
pub fn differentiate(coef: f64, ts: f64, prev: Option<&DiffState>, y: f64) -> DiffState {
    match prev {
        None => DiffState {
            y_prev: y,
            v: 0.0,
            a: 0.0,
        },
        Some(p) => {
            let v = p.v + coef * ((y - p.y_prev) / ts - p.v);
            let a = p.a + coef * ((v - p.v) / ts - p.a);
            DiffState { y_prev: y, v, a }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_computation_of_two_samples() {
        let (ts, tau) = (0.01, 0.02);
        let c = coefficient(ts, tau);
        assert!((c - 1.0 / 3.0).abs() < 1e-15);
        let s0 = differentiate(c, ts, None, 0.5);
        assert_eq!((s0.v, s0.a), (0.0, 0.0));
        // y: 0.5 → 0.53: slope 3; v = 1, a = (1/3)·(1/0.01) = 33.33…
        let s1 = differentiate(c, ts, Some(&s0), 0.53);
        assert!((s1.v - 1.0).abs() < 1e-12);
        assert!((s1.a - 100.0 / 3.0).abs() < 1e-9);
        // y: 0.53 → 0.56: v = 1 + (3 − 1)/3 = 5/3; a = 33.33 + ((2/3)/0.01 − 33.33)/3 = 44.44…
        let s2 = differentiate(c, ts, Some(&s1), 0.56);
        assert!((s2.v - 5.0 / 3.0).abs() < 1e-12);
        assert!((s2.a - 400.0 / 9.0).abs() < 1e-9);
    }

    #[test]
    fn a_parabola_gives_its_velocity_and_acceleration_after_settling() {
        // y = t²: v → 2t − lag, a → 2.
        let (ts, tau) = (0.01, 0.02);
        let c = coefficient(ts, tau);
        let mut s = None;
        for k in 0..400 {
            let t = k as f64 * ts;
            s = Some(differentiate(c, ts, s.as_ref(), t * t));
        }
        let s = s.unwrap();
        assert!((s.a - 2.0).abs() < 1e-6, "{}", s.a);
        // Steady lag of the first filter on a ramp: τ, plus half a sample from the backward difference.
        let t = 399.0 * ts;
        assert!((s.v - (2.0 * t - 2.0 * (tau + 0.5 * ts))).abs() < 0.02, "{}", s.v);
    }
}
