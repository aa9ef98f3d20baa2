//! PID of SPEC §3.2: u = Kp·e + KI·∫e dt + D, e = x1d − y, D the filtered derivative
//! Kd·N·s/(s + N) discretised by backward Euler:
//! D_k = (D_{k−1} + Kd·N·(e_k − e_{k−1})) / (1 + N·Ts), with e_{−1} = e_0 and D_{−1} = 0
//! (the derivative starts at zero).
//! The integral is backward Euler too (I_k = I_{k−1} + Ts·e_k), with conditional-integration
//! anti-windup: the new integral is kept only if the resulting command is inside ±u_max, or if
//! the error pulls a saturated command back (e·u < 0); otherwise the integral is frozen.

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PidGains {
    /// Proportional gain [1/s] ((rad/s)/rad).
    pub kp: f64,
    /// Integral gain [1/s²].
    pub ki: f64,
    /// Derivative gain [1].
    pub kd: f64,
    /// Derivative filter bandwidth N [1/s].
    pub n_d: f64,
}

/// What the PID remembers from the previous sample.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PidState {
    pub e_prev: f64,
    /// The filtered derivative term D [rad/s].
    pub d: f64,
    /// ∫e dt [rad·s].
    pub integral: f64,
}

/// One PID sample: the unsaturated command and the state to commit.
/// `prev` is `None` at the first sample.
pub fn pid_step(g: &PidGains, ts: f64, u_max: f64, prev: Option<&PidState>, e: f64) -> (f64, PidState) {
    let prev = prev.copied().unwrap_or(PidState {
        e_prev: e,
        d: 0.0,
        integral: 0.0,
    });
    let d = (prev.d + g.kd * g.n_d * (e - prev.e_prev)) / (1.0 + g.n_d * ts);
    let candidate = prev.integral + ts * e;
    let u_candidate = g.kp * e + g.ki * candidate + d;
    let integral = if u_candidate.abs() <= u_max || u_candidate * e < 0.0 {
        candidate
    } else {
        prev.integral
    };
    let u = g.kp * e + g.ki * integral + d;
    (
        u,
        PidState {
            e_prev: e,
            d,
            integral,
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    const G: PidGains = PidGains {
        kp: 200.0,
        ki: 10.0,
        kd: 20.0,
        n_d: 100.0,
    };

    #[test]
    fn matches_a_hand_computation_over_three_samples() {
        let ts = 0.01;
        // k = 0, e = 0.1: D = 0, I = 0.001, u = 20 + 0.01 = 20.01.
        let (u0, s0) = pid_step(&G, ts, 314.16, None, 0.1);
        assert!((u0 - 20.01).abs() < 1e-12, "{u0}");
        assert_eq!(s0.d, 0.0);
        // k = 1, e = 0.12: D = (0 + 2000·0.02)/2 = 20, I = 0.0022, u = 24 + 0.022 + 20 = 44.022.
        let (u1, s1) = pid_step(&G, ts, 314.16, Some(&s0), 0.12);
        assert!((s1.d - 20.0).abs() < 1e-12);
        assert!((u1 - 44.022).abs() < 1e-12, "{u1}");
        // k = 2, e = 0.11: D = (20 + 2000·(−0.01))/2 = 0, I = 0.0033, u = 22 + 0.033 = 22.033.
        let (u2, s2) = pid_step(&G, ts, 314.16, Some(&s1), 0.11);
        assert!(s2.d.abs() < 1e-12);
        assert!((u2 - 22.033).abs() < 1e-12, "{u2}");
    }

    #[test]
    fn integral_freezes_in_saturation_and_resumes_when_error_reverses() {
        let ts = 0.01;
        // e = 2 rad: Kp·e = 400 > u_max; the integral must not wind up.
        let (_, s) = pid_step(&G, ts, 314.16, None, 2.0);
        assert_eq!(s.integral, 0.0);
        let (_, s) = pid_step(&G, ts, 314.16, Some(&s), 2.0);
        assert_eq!(s.integral, 0.0);
        // Start from a wound state saturated positive; a negative error integrates (pulls back).
        let wound = PidState {
            e_prev: -0.5,
            d: 0.0,
            integral: 50.0,
        };
        let (u, s) = pid_step(&G, ts, 314.16, Some(&wound), -0.5);
        assert!((s.integral - 49.995).abs() < 1e-12);
        assert!(u > 314.16, "still saturated: {u}");
    }

    #[test]
    fn derivative_filter_converges_to_kd_times_slope() {
        // A ramp e = 0.5·t: D → Kd·0.5 = 10 (with the filter lag settling).
        let ts = 0.01;
        let g = PidGains { ki: 0.0, ..G };
        let mut state = None;
        let mut u = 0.0;
        for k in 0..200 {
            let e = 0.5 * k as f64 * ts;
            let (uk, s) = pid_step(&g, ts, 1e9, state.as_ref(), e);
            state = Some(s);
            u = uk - g.kp * e;
        }
        assert!((u - 10.0).abs() < 1e-9, "{u}");
    }
}
