//! An independent reference solution of the plant (SPEC §1.1), for the tests and the
//! work–precision study:
//!
//! - [`spec_rhs`] is the SPEC's right-hand side written again from `SPEC.md` §1.1, sharing no
//!   code with the model (`dynamics.rs`, `hydraulics.rs`, `mechanics.rs`): only the parameter
//!   values come from [`PlantParams`]. It uses the platform's `f64` functions, not `libm`;
//! - [`rk4_replay`] integrates it with classical fixed-step RK4, a different method from both of
//!   the plant's embedded Dormand–Prince pairs;
//! - [`Reference::converged`] runs RK4 at three step sizes, h/(n/2), h/n and h/(2n): the finest
//!   one is the reference, and its own error is estimated from the observed convergence
//!   (Richardson): with d₁ the disagreement of the two coarser runs and d₂ that of the two finer
//!   ones, the ratio r = d₁/d₂ is the factor by which each halving shrinks the error (16 for a
//!   fourth-order method in its asymptotic range), and the finest run's error is the rest of the
//!   geometric series, d₂/(r − 1). The ratio used is clamped to [2, 16]: never more optimistic
//!   than RK4's order, and never less than the whole disagreement d₂.
//!
//! So a plant trajectory within `d` of the reference, whose estimated error is `s`, is within
//! `d + s` of the SPEC's exact solution: that sum is what the tests bound. It verifies the
//! model's equations (against [`spec_rhs`]) and its solver (against RK4) at once.
//!
//! The end stops' regime is taken from θ at every evaluation, as the plant's Co-Simulation
//! solver does (beyond ±θ_max is contact). Inputs are held over each communication step.

use ehra_plant_model::PlantParams;

/// `[θ, ω, P1, P2]` in rad, rad/s, Pa, Pa.
pub type State = [f64; 4];

/// Standard gravity for the payload's mass (SPEC: J_eff = J + (F/g)·r²) [m/s²].
const G: f64 = 9.80665;

/// ½·(x + √(x² + ε²)), SPEC §1.1's regularised max(x, 0).
fn pos(x: f64, eps: f64) -> f64 {
    0.5 * (x + (x * x + eps * eps).sqrt())
}

/// SPEC §1.1: ẋ for state `x`, commanded pump speed `u_cmd` (saturated at ±u_max here, SPEC §0)
/// and payload force `force`.
pub fn spec_rhs(x: &State, u_cmd: f64, force: f64, p: &PlantParams) -> State {
    let [theta, omega, p1, p2] = *x;
    let u = u_cmd.max(-p.u_max).min(p.u_max);
    let v1 = p.v01 + p.d_r * theta;
    let v2 = p.v02 - p.d_r * theta;
    let q_p = p.d_p * u - p.k_lk * (p1 - p2);
    let q_c1 = p.k_cv * pos(p.p_t - p.p_cr - p1, p.eps_pos);
    let q_c2 = p.k_cv * pos(p.p_t - p.p_cr - p2, p.eps_pos);
    let q_r1 = p.k_rv * pos(p1 - p.p_set, p.eps_pos);
    let q_r2 = p.k_rv * pos(p2 - p.p_set, p.eps_pos);
    let t_load = force * p.r;
    let j_eff = if p.payload_inertia {
        p.j + force.abs() / G * p.r * p.r
    } else {
        p.j
    };
    let t_es = if theta > p.theta_max {
        -p.k_es * (theta - p.theta_max) - p.c_es * omega
    } else if theta < -p.theta_max {
        -p.k_es * (theta + p.theta_max) - p.c_es * omega
    } else {
        0.0
    };
    let torque = p.d_r * (p1 - p2) - p.b * omega - p.t_c * (omega / p.v_c).tanh() - t_load + t_es;
    [
        omega,
        torque / j_eff,
        p.beta_e / v1 * (q_p + q_c1 - q_r1 - p.d_r * omega),
        p.beta_e / v2 * (-q_p + q_c2 - q_r2 + p.d_r * omega),
    ]
}

/// SPEC §1.1's initial state: θ0, at rest, the pressures that hold the payload.
pub fn initial_state(force: f64, p: &PlantParams) -> State {
    let dp = force * p.r / p.d_r;
    [p.theta0, 0.0, p.p_t + dp.max(0.0), p.p_t + (-dp).max(0.0)]
}

/// Classical RK4 from the initial state of `force[0]`, `substeps` equal steps per communication
/// step `step`, inputs `pump[k]`, `force[k]` held over step k; the states at the end of every
/// communication step.
pub fn rk4_replay(p: &PlantParams, step: f64, pump: &[f64], force: &[f64], substeps: u32) -> Vec<State> {
    assert_eq!(pump.len(), force.len(), "input sequences of different lengths");
    let mut x = initial_state(force.first().copied().unwrap_or(0.0), p);
    let dt = step / f64::from(substeps);
    let mut out = Vec::with_capacity(pump.len());
    for (&u, &f) in pump.iter().zip(force) {
        let rhs = |y: &State| spec_rhs(y, u, f, p);
        for _ in 0..substeps {
            let at = |k: &State, s: f64| -> State { std::array::from_fn(|j| x[j] + s * k[j]) };
            let k1 = rhs(&x);
            let k2 = rhs(&at(&k1, 0.5 * dt));
            let k3 = rhs(&at(&k2, 0.5 * dt));
            let k4 = rhs(&at(&k3, dt));
            for j in 0..4 {
                x[j] += dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
            }
        }
        out.push(x);
    }
    out
}

/// Largest differences between two trajectories over every communication point.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Distance {
    pub theta: f64,
    pub omega: f64,
    /// max over P1 and P2.
    pub pressure: f64,
}

impl Distance {
    pub fn between(a: &[State], b: &[State]) -> Distance {
        assert_eq!(a.len(), b.len(), "trajectories of different lengths");
        let mut d = Distance::default();
        for (x, y) in a.iter().zip(b) {
            d.theta = d.theta.max((x[0] - y[0]).abs());
            d.omega = d.omega.max((x[1] - y[1]).abs());
            d.pressure = d.pressure.max((x[2] - y[2]).abs()).max((x[3] - y[3]).abs());
        }
        d
    }
    pub fn plus(self, o: Distance) -> Distance {
        Distance {
            theta: self.theta + o.theta,
            omega: self.omega + o.omega,
            pressure: self.pressure + o.pressure,
        }
    }
}

/// A converged reference: RK4 at `substeps / 2`, `substeps` and `2·substeps`, the finest kept.
#[derive(Debug, Clone)]
pub struct Reference {
    pub states: Vec<State>,
    /// RK4 steps per communication step of the finest run.
    pub substeps: u32,
    /// The disagreement of the two finer runs (d₂), per component.
    pub disagreement: Distance,
    /// The observed convergence ratios d₁/d₂ (θ, ω, P), before clamping.
    pub ratio: [f64; 3],
    /// The finest run's estimated error, d₂/(r − 1) with r clamped to [2, 16] (module doc).
    pub self_check: Distance,
}

/// The rest of the geometric series after `d2`, when each halving divides the error by `ratio`.
fn tail(d2: f64, ratio: f64) -> f64 {
    let r = if ratio.is_finite() {
        ratio.clamp(2.0, 16.0)
    } else {
        2.0
    };
    d2 / (r - 1.0)
}

impl Reference {
    /// `substeps` is rounded up to an even number (the coarsest run takes half as many).
    pub fn converged(p: &PlantParams, step: f64, pump: &[f64], force: &[f64], substeps: u32) -> Reference {
        let n = substeps.max(2).next_multiple_of(2);
        let coarsest = rk4_replay(p, step, pump, force, n / 2);
        let coarse = rk4_replay(p, step, pump, force, n);
        let fine = rk4_replay(p, step, pump, force, 2 * n);
        let d1 = Distance::between(&coarsest, &coarse);
        let d2 = Distance::between(&coarse, &fine);
        let ratio = [
            d1.theta / d2.theta,
            d1.omega / d2.omega,
            d1.pressure / d2.pressure,
        ];
        Reference {
            self_check: Distance {
                theta: tail(d2.theta, ratio[0]),
                omega: tail(d2.omega, ratio[1]),
                pressure: tail(d2.pressure, ratio[2]),
            },
            disagreement: d2,
            ratio,
            states: fine,
            substeps: 2 * n,
        }
    }
    /// A bound on the distance of `states` to the SPEC's exact solution: the distance to the
    /// reference plus the reference's own error bound.
    pub fn error_bound(&self, states: &[State]) -> Distance {
        Distance::between(states, &self.states).plus(self.self_check)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// RK4 is fourth order on the plant on a gentle stretch (5 rad/s against 50 N for 0.2 s):
    /// halving the step divides the error by about 16.
    #[test]
    fn rk4_converges_at_fourth_order_on_a_smooth_stretch() {
        let p = PlantParams::default();
        let (pump, force) = (vec![5.0; 20], vec![50.0; 20]);
        let run = |n| rk4_replay(&p, 0.01, &pump, &force, n);
        let (a, b, c) = (run(80), run(160), run(2560));
        let ea = Distance::between(&a, &c).pressure;
        let eb = Distance::between(&b, &c).pressure;
        assert!((12.0..20.0).contains(&(ea / eb)), "{ea:e} / {eb:e}");
    }

    /// The reference's error estimate is honest: on 0.2 s at full pump speed against 50 N (a
    /// check valve opens) and at 30 rad/s against 500 N, the finest run's true error (against
    /// RK4 at 32× finer steps) stays within [`Reference::self_check`], which is itself at most
    /// the plain disagreement. Seen to fail with the ratio clamped to [2, 1000] instead of 16.
    #[test]
    fn the_error_estimate_covers_the_true_error() {
        let p = PlantParams::default();
        for (u, f, n) in [(p.u_max, 50.0, 100), (30.0, 500.0, 40), (5.0, 50.0, 20)] {
            let (pump, force) = (vec![u; 20], vec![f; 20]);
            let r = Reference::converged(&p, 0.01, &pump, &force, n);
            let exact = rk4_replay(&p, 0.01, &pump, &force, 64 * n);
            let truth = Distance::between(&r.states, &exact);
            let est = r.self_check;
            println!(
                "u {u}, F {f}: true error {truth:?}, estimate {est:?}, ratios {:?}",
                r.ratio
            );
            assert!(truth.theta <= est.theta && truth.omega <= est.omega && truth.pressure <= est.pressure);
            let d = r.disagreement;
            assert!(est.theta <= d.theta && est.omega <= d.omega && est.pressure <= d.pressure);
        }
    }

    /// The model's right-hand side (`ehra_plant_model::dynamics::rhs`, the one its solvers
    /// integrate) equals the SPEC's written again here, at 20 000 pseudo-random points that
    /// cover every regime: both valves of each kind shut, opening and open (pressures from −1 bar
    /// to 120 bar), both end stops and free travel, the pump saturated and not, positive and
    /// negative payloads, with and without Coulomb friction and payload inertia, default and ×10
    /// valve gradients. This verifies the model's equations against an independent reading of
    /// SPEC §1.1 (the RK4 reference then verifies the solver). Seen to fail with K_cv × 1.01 in
    /// `spec_rhs` and with the sign of the check-valve flow of chamber 2 flipped in the model's
    /// `hydraulics.rs`.
    #[test]
    fn the_models_right_hand_side_is_the_specs() {
        use ehra_plant_model::dynamics::{Inputs, rhs};
        let base = PlantParams::default();
        let variants = [
            base.clone(),
            PlantParams {
                t_c: 1.0,
                payload_inertia: true,
                ..base.clone()
            },
            PlantParams {
                k_cv: 10.0 * base.k_cv,
                k_rv: 10.0 * base.k_rv,
                ..base.clone()
            },
        ];
        // A small linear congruential generator: reproducible, no dependency.
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut uniform = |lo: f64, hi: f64| {
            seed = seed
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            lo + (hi - lo) * ((seed >> 11) as f64 / (1u64 << 53) as f64)
        };
        let mut regimes = [0usize; 6];
        for p in &variants {
            for _ in 0..20_000 / variants.len() {
                let x = [
                    uniform(-1.05, 1.05) * p.theta_max * 1.0005,
                    uniform(-6.0, 6.0),
                    uniform(-1e5, 1.2e7),
                    uniform(-1e5, 1.2e7),
                ];
                let (u, f) = (uniform(-400.0, 400.0), uniform(-300.0, 1200.0));
                let model = rhs(&x, &Inputs::new(u, f, p), p);
                let spec = spec_rhs(&x, u, f, p);
                let floors = [0.0, 1e-9, 1e-3, 1e-3];
                for i in 0..4 {
                    let tol = 1e-12 * (model[i].abs() + spec[i].abs()) + floors[i];
                    assert!(
                        (model[i] - spec[i]).abs() <= tol,
                        "x = {x:?}, u = {u}, F = {f}: component {i}: model {} vs SPEC {}",
                        model[i],
                        spec[i]
                    );
                }
                regimes[0] += usize::from(x[2] < p.p_t - p.p_cr || x[3] < p.p_t - p.p_cr);
                regimes[1] += usize::from(x[2] > p.p_set || x[3] > p.p_set);
                regimes[2] += usize::from(x[0].abs() > p.theta_max);
                regimes[3] += usize::from(u.abs() > p.u_max);
                regimes[4] += usize::from(f < 0.0);
                regimes[5] += usize::from((x[2] - p.p_set).abs() < 3.0 * p.eps_pos);
            }
        }
        // Every regime was visited (the last: within a few ε of the relief setting, where the
        // regularisation bends).
        assert!(regimes.iter().all(|&n| n >= 10), "regime counts {regimes:?}");
    }

    #[test]
    fn the_initial_state_holds_the_payload() {
        let p = PlantParams::default();
        for f in [-200.0, 0.0, 50.0, 1000.0] {
            let dx = spec_rhs(&initial_state(f, &p), 0.0, f, &p);
            assert_eq!(dx[0], 0.0);
            assert!(dx[1].abs() < 1e-12, "{f}: {dx:?}");
        }
    }
}
