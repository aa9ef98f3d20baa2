//! Plant parameters (SPEC §1.4), their defaults and their validation.
//!
//! Field names are the snake-case forms of the FMU parameter names; validation messages use the
//! FMU names (`V01`, `D_R`, ...) because that is what a user of the FMU sets.

use ehra_nominal::NominalModel;
use serde::{Deserialize, Serialize};

/// Every parameter of the plant, in SI units. `Default` gives the values of SPEC §1.4 (and §2/§3.1
/// for the nominal model used by `zeta4`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlantParams {
    /// Pump displacement `D_p` [m³/rad].
    pub d_p: f64,
    /// Actuator displacement `D_R` [m³/rad].
    pub d_r: f64,
    /// Load inertia `J` [kg·m²].
    pub j: f64,
    /// Effective bulk modulus `beta_e` [Pa].
    pub beta_e: f64,
    /// Lumped cross-port leakage coefficient `k_lk` [m³/(s·Pa)].
    pub k_lk: f64,
    /// Viscous friction `B` [N·m·s/rad].
    pub b: f64,
    /// Coulomb friction `T_c` [N·m].
    pub t_c: f64,
    /// Velocity scale of the tanh regularisation of Coulomb friction `v_c` [rad/s].
    pub v_c: f64,
    /// Payload drum radius `r` [m].
    pub r: f64,
    /// Chamber 1 volume at θ = 0 `V01` [m³].
    pub v01: f64,
    /// Chamber 2 volume at θ = 0 `V02` [m³].
    pub v02: f64,
    /// Tank pressure `P_T` [Pa gauge].
    pub p_t: f64,
    /// Check valve cracking pressure `P_cr` [Pa].
    pub p_cr: f64,
    /// Check valve flow gradient `K_cv` [m³/(s·Pa)].
    pub k_cv: f64,
    /// Relief valve setting `P_set` [Pa gauge].
    pub p_set: f64,
    /// Relief valve flow gradient `K_rv` [m³/(s·Pa)].
    pub k_rv: f64,
    /// End-stop angle `theta_max` [rad]; the stroke is ±theta_max.
    pub theta_max: f64,
    /// Pump speed limit `u_max` [rad/s].
    pub u_max: f64,
    /// Encoder counts per revolution `enc_counts`.
    pub enc_counts: i32,
    /// Encoder noise standard deviation `sigma_theta` [rad].
    pub sigma_theta: f64,
    /// Pressure transducer noise standard deviation `sigma_p` [Pa].
    pub sigma_p: f64,
    /// Seed of the sensor noise generator `seed`.
    pub seed: i32,
    /// Sampling period of the three sensors `sensor_period` [s]: θ_meas, P1_meas and P2_meas are
    /// sampled at t0 + k·sensor_period and held in between, whatever the master's step.
    pub sensor_period: f64,
    /// Initial angle `theta0` [rad].
    pub theta0: f64,
    /// Add the payload mass `|F|/g·r²` to the inertia `payload_inertia`.
    pub payload_inertia: bool,
    /// End-stop stiffness `k_es` [N·m/rad].
    pub k_es: f64,
    /// End-stop damping `c_es` [N·m·s/rad].
    pub c_es: f64,
    /// Width of the C¹ regularisation of the valve characteristics `eps_pos` [Pa].
    pub eps_pos: f64,
    /// Relative tolerance of the internal solver `solver_rel_tol`.
    pub solver_rel_tol: f64,
    /// Absolute tolerance on θ `solver_abs_tol_theta` [rad].
    pub solver_abs_tol_theta: f64,
    /// Absolute tolerance on ω `solver_abs_tol_omega` [rad/s].
    pub solver_abs_tol_omega: f64,
    /// Absolute tolerance on the pressures `solver_abs_tol_p` [Pa].
    pub solver_abs_tol_p: f64,
    /// Largest internal step `solver_max_step` [s].
    pub solver_max_step: f64,
    /// Most internal step attempts per communication step `solver_max_substeps`.
    pub solver_max_substeps: i32,
    /// The internal solver's method `solver`, by its order: 5 = Dormand–Prince 5(4),
    /// 8 = Dormand–Prince 8(5,3) ([`crate::solver::Method`]).
    pub solver: i32,
    /// The controller's nominal model, for the ζ4 output (`J_nom`, `D_R_nom`, `D_p_nom`,
    /// `beta_e_nom`, `V01_nom`, `V02_nom`).
    pub nominal: NominalModel,
}

impl Default for PlantParams {
    fn default() -> Self {
        Self::DEFAULT
    }
}

impl PlantParams {
    /// The defaults as a constant, so the FMU variable table can use them as start values. Each
    /// is the exact conversion of its source value (SPEC §1.4), not a rounding of it.
    pub const DEFAULT: Self = Self {
        d_p: ehra_nominal::D_P,
        d_r: ehra_nominal::D_R,
        j: ehra_nominal::J,
        beta_e: ehra_nominal::BETA_E,
        // 0.01 l/min/bar: l → m³, min → s, bar → Pa.
        k_lk: 0.01e-3 / 60.0 / 1e5,
        b: 10.0,
        t_c: 0.0,
        v_c: 1e-3,
        r: 0.02,
        v01: ehra_nominal::V0,
        v02: ehra_nominal::V0,
        p_t: 0.0,
        p_cr: 3e4,
        // 2 l/min/bar
        k_cv: 2e-3 / 60.0 / 1e5,
        p_set: 1e7,
        // 1 l/min/bar
        k_rv: 1e-3 / 60.0 / 1e5,
        theta_max: ehra_nominal::THETA_MAX,
        u_max: ehra_nominal::U_MAX,
        enc_counts: 20000,
        sigma_theta: 0.0,
        sigma_p: 5e3,
        seed: 1,
        // The paper's sampling time Ts = 10 ms (SPEC §3).
        sensor_period: 0.01,
        theta0: 0.0,
        payload_inertia: false,
        k_es: 1e5,
        c_es: 200.0,
        eps_pos: 2e3,
        solver_rel_tol: DEFAULT_REL_TOL,
        solver_abs_tol_theta: DEFAULT_ABS_TOL_THETA,
        solver_abs_tol_omega: DEFAULT_ABS_TOL_OMEGA,
        solver_abs_tol_p: DEFAULT_ABS_TOL_P,
        solver_max_step: DEFAULT_MAX_STEP,
        solver_max_substeps: DEFAULT_MAX_SUBSTEPS,
        solver: DEFAULT_SOLVER,
        nominal: NominalModel::DEFAULT,
    };
}

/// Default solver settings: the loosest relative tolerance of the work–precision study
/// (`cargo xtask work-precision`, issue 15 item 7; absolute tolerances rel × (1e-2 rad, 1 rad/s,
/// 1e7 Pa)) that keeps every paper scenario within 1e-7 rad and 10 Pa of a tight reference with
/// margin (S3 with SMC + EHGO binds: 1.9e-8 rad, 2.6 Pa); 1e-8 gave 1.3e-7 rad, 13.5 Pa there.
/// A 20 s run that opens every valve also stays within 1e-6 rad and 100 Pa (tests/solver_accuracy.rs).
pub const DEFAULT_REL_TOL: f64 = 1e-9;
pub const DEFAULT_ABS_TOL_THETA: f64 = 1e-11;
pub const DEFAULT_ABS_TOL_OMEGA: f64 = 1e-9;
pub const DEFAULT_ABS_TOL_P: f64 = 0.01;
pub const DEFAULT_MAX_STEP: f64 = 5e-3;
/// Shortest sensor sampling period [s]: a million samples a second is beyond any encoder or
/// transducer this model stands for, and shorter periods would make a step a sampling loop.
pub const MIN_SENSOR_PERIOD: f64 = 1e-6;
pub const DEFAULT_MAX_SUBSTEPS: i32 = 100_000;
/// The default method (`solver`): Dormand–Prince 5(4).
pub const DEFAULT_SOLVER: i32 = 5;

pub(crate) use model_description::checks::fmt_value;

/// Collects the first violated condition in the one wording of rejected values,
/// `NAME = VALUE: must ...` (`model_description::checks`).
struct Checker(Result<(), String>);

impl Checker {
    fn check(&mut self, name: &str, value: f64, ok: bool, requirement: &str) {
        if self.0.is_ok() && !ok {
            self.0 = Err(model_description::value_error(
                name,
                &fmt_value(value),
                requirement,
            ));
        }
    }
    fn finite(&mut self, name: &str, value: f64) {
        self.check(name, value, value.is_finite(), "must be finite");
    }
    fn positive(&mut self, name: &str, value: f64) {
        self.finite(name, value);
        self.check(name, value, value > 0.0, "must be > 0");
    }
    fn non_negative(&mut self, name: &str, value: f64) {
        self.finite(name, value);
        self.check(name, value, value >= 0.0, "must be >= 0");
    }
    fn int_at_least(&mut self, name: &str, value: i32, min: i32) {
        if self.0.is_ok() && value < min {
            self.0 = Err(model_description::value_error(
                name,
                &value,
                &format!("must be >= {min}"),
            ));
        }
    }
}

impl PlantParams {
    /// Checks that every parameter is physical. The error names the first offending parameter
    /// and its value, e.g. `V01 = -1e-5: must be > 0`.
    pub fn validate(&self) -> Result<(), String> {
        let mut c = Checker(Ok(()));
        c.positive("D_p", self.d_p);
        c.positive("D_R", self.d_r);
        c.positive("J", self.j);
        c.positive("beta_e", self.beta_e);
        c.non_negative("k_lk", self.k_lk);
        c.non_negative("B", self.b);
        c.non_negative("T_c", self.t_c);
        c.positive("v_c", self.v_c);
        c.non_negative("r", self.r);
        c.positive("V01", self.v01);
        c.positive("V02", self.v02);
        c.finite("P_T", self.p_t);
        c.non_negative("P_cr", self.p_cr);
        c.non_negative("K_cv", self.k_cv);
        c.finite("P_set", self.p_set);
        c.check(
            "P_set",
            self.p_set,
            self.p_set > self.p_t,
            "must be above the tank pressure P_T",
        );
        c.non_negative("K_rv", self.k_rv);
        c.positive("theta_max", self.theta_max);
        c.positive("u_max", self.u_max);
        c.int_at_least("enc_counts", self.enc_counts, 1);
        c.non_negative("sigma_theta", self.sigma_theta);
        c.non_negative("sigma_p", self.sigma_p);
        c.positive("sensor_period", self.sensor_period);
        c.check(
            "sensor_period",
            self.sensor_period,
            self.sensor_period >= MIN_SENSOR_PERIOD,
            "must be >= 1e-6 s",
        );
        c.finite("theta0", self.theta0);
        c.check(
            "theta0",
            self.theta0,
            self.theta0.abs() <= self.theta_max,
            &format!("must lie within ±theta_max = ±{}", self.theta_max),
        );
        // Both chambers must keep a positive volume over the whole stroke (end-stop penetration
        // is of order stall torque / k_es, far below 1e-2 rad with sensible k_es).
        let swept = self.d_r * self.theta_max;
        c.check(
            "V01",
            self.v01,
            self.v01 > swept,
            &format!(
                "must exceed D_R·theta_max = {} so chamber 1 keeps a positive volume",
                fmt_value(swept)
            ),
        );
        c.check(
            "V02",
            self.v02,
            self.v02 > swept,
            &format!(
                "must exceed D_R·theta_max = {} so chamber 2 keeps a positive volume",
                fmt_value(swept)
            ),
        );
        c.non_negative("k_es", self.k_es);
        c.non_negative("c_es", self.c_es);
        c.positive("eps_pos", self.eps_pos);
        c.positive("solver_rel_tol", self.solver_rel_tol);
        c.check(
            "solver_rel_tol",
            self.solver_rel_tol,
            (1e-14..=0.1).contains(&self.solver_rel_tol),
            "must lie in [1e-14, 0.1]",
        );
        c.positive("solver_abs_tol_theta", self.solver_abs_tol_theta);
        c.positive("solver_abs_tol_omega", self.solver_abs_tol_omega);
        c.positive("solver_abs_tol_p", self.solver_abs_tol_p);
        c.positive("solver_max_step", self.solver_max_step);
        c.int_at_least("solver_max_substeps", self.solver_max_substeps, 1);
        if c.0.is_ok() && crate::solver::Method::from_order(self.solver).is_none() {
            c.0 = Err(model_description::value_error(
                "solver",
                &self.solver,
                "must be 5 (Dormand-Prince 5(4)) or 8 (Dormand-Prince 8(5,3))",
            ));
        }
        let n = &self.nominal;
        for (name, value) in n.named_values() {
            c.positive(name, value);
        }
        let swept_nom = n.d_r * self.theta_max;
        c.check(
            "V01_nom",
            n.v01,
            n.v01 > swept_nom,
            &format!("must exceed D_R_nom·theta_max = {}", fmt_value(swept_nom)),
        );
        c.check(
            "V02_nom",
            n.v02,
            n.v02 > swept_nom,
            &format!("must exceed D_R_nom·theta_max = {}", fmt_value(swept_nom)),
        );
        c.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// SPEC §1.4: every default is its source value converted exactly; the printed SI figures
    /// are the roundings.
    #[test]
    fn defaults_are_the_source_values_converted_exactly() {
        let p = PlantParams::DEFAULT;
        let per_rev = |v: f64| v * 2.0 * PI * 1e6; // m³/rad → cc/rev
        let l_min_bar = |v: f64| v * 60.0 * 1e5 * 1e3; // m³/(s·Pa) → l/min/bar
        let close = |a: f64, b: f64| (a - b).abs() <= 4.0 * f64::EPSILON * b.abs();
        assert!(close(per_rev(p.d_r), 27.54) && close(per_rev(p.d_p), 0.97));
        assert!(close(l_min_bar(p.k_lk), 0.01) && close(l_min_bar(p.k_cv), 2.0));
        assert!(close(l_min_bar(p.k_rv), 1.0));
        assert!(close(p.theta_max.to_degrees(), 135.0));
        assert!(close(p.u_max * 60.0 / (2.0 * PI), 3000.0));
        for (exact, printed, digits) in [
            (p.d_r, 4.3831e-6, 5),
            (p.d_p, 1.5438e-7, 5),
            (p.k_lk, 1.6667e-12, 5),
            (p.k_cv, 3.333e-10, 4),
            (p.k_rv, 1.667e-10, 4),
            (p.theta_max, 2.3562, 5),
            (p.u_max, 314.16, 5),
        ] {
            let rel = 0.5 * 10f64.powi(1 - digits);
            assert!((exact - printed).abs() <= rel * printed, "{exact} vs {printed}");
        }
        // The plant's nominal model is the controller's, and the pump limit is one fact.
        assert_eq!(p.nominal, ehra_nominal::NominalModel::DEFAULT);
        assert_eq!((p.d_r, p.u_max), (p.nominal.d_r, ehra_nominal::U_MAX));
    }

    fn rejects(mutate: impl FnOnce(&mut PlantParams), expect: &str) {
        let mut p = PlantParams::default();
        mutate(&mut p);
        let err = p.validate().expect_err(expect);
        assert!(
            err.starts_with(expect),
            "message {err:?} should start with {expect:?}"
        );
    }

    #[test]
    fn defaults_are_valid() {
        PlantParams::default().validate().unwrap();
    }

    #[test]
    fn each_bad_value_is_named_with_its_value() {
        rejects(|p| p.v01 = -1e-5, "V01 = -1e-5: must be > 0");
        rejects(|p| p.v02 = 0.0, "V02 = 0: must be > 0");
        rejects(|p| p.v01 = 5e-6, "V01 = 5e-6: must exceed D_R·theta_max");
        rejects(|p| p.j = 0.0, "J = 0: must be > 0");
        rejects(|p| p.j = f64::NAN, "J = NaN: must be finite");
        rejects(|p| p.beta_e = -1.0, "beta_e = -1: must be > 0");
        rejects(|p| p.beta_e = f64::INFINITY, "beta_e = inf: must be finite");
        rejects(|p| p.d_p = 0.0, "D_p = 0: must be > 0");
        rejects(|p| p.d_r = -4e-6, "D_R = -4e-6: must be > 0");
        rejects(|p| p.k_lk = -1e-12, "k_lk = -1e-12: must be >= 0");
        rejects(|p| p.b = -10.0, "B = -10: must be >= 0");
        rejects(|p| p.t_c = -1.0, "T_c = -1: must be >= 0");
        rejects(|p| p.v_c = 0.0, "v_c = 0: must be > 0");
        rejects(|p| p.r = -0.02, "r = -0.02: must be >= 0");
        rejects(|p| p.p_t = f64::NEG_INFINITY, "P_T = -inf: must be finite");
        rejects(|p| p.p_cr = -3e4, "P_cr = -30000: must be >= 0");
        rejects(|p| p.k_cv = -1e-10, "K_cv = -1e-10: must be >= 0");
        rejects(|p| p.p_set = -1.0, "P_set = -1: must be above the tank pressure");
        rejects(|p| p.k_rv = -1e-10, "K_rv = -1e-10: must be >= 0");
        rejects(|p| p.theta_max = 0.0, "theta_max = 0: must be > 0");
        rejects(|p| p.u_max = -1.0, "u_max = -1: must be > 0");
        rejects(|p| p.enc_counts = 0, "enc_counts = 0: must be >= 1");
        rejects(|p| p.sigma_theta = -1e-3, "sigma_theta = -0.001: must be >= 0");
        rejects(|p| p.sigma_p = f64::NAN, "sigma_p = NaN: must be finite");
        rejects(|p| p.theta0 = 3.0, "theta0 = 3: must lie within ±theta_max");
        rejects(|p| p.k_es = -1.0, "k_es = -1: must be >= 0");
        rejects(|p| p.c_es = -1.0, "c_es = -1: must be >= 0");
        rejects(|p| p.eps_pos = 0.0, "eps_pos = 0: must be > 0");
        rejects(|p| p.solver_rel_tol = 0.0, "solver_rel_tol = 0: must be > 0");
        rejects(|p| p.solver_rel_tol = 0.5, "solver_rel_tol = 0.5: must lie in");
        rejects(|p| p.solver_abs_tol_theta = 0.0, "solver_abs_tol_theta = 0:");
        rejects(|p| p.solver_abs_tol_omega = -1.0, "solver_abs_tol_omega = -1:");
        rejects(|p| p.solver_abs_tol_p = f64::NAN, "solver_abs_tol_p = NaN:");
        rejects(|p| p.solver_max_step = 0.0, "solver_max_step = 0: must be > 0");
        rejects(
            |p| p.solver_max_substeps = 0,
            "solver_max_substeps = 0: must be >= 1",
        );
        rejects(
            |p| p.solver = 6,
            "solver = 6: must be 5 (Dormand-Prince 5(4)) or 8",
        );
        rejects(|p| p.nominal.j = 0.0, "J_nom = 0: must be > 0");
        rejects(|p| p.nominal.d_r = -1.0, "D_R_nom = -1: must be > 0");
        rejects(|p| p.nominal.d_p = 0.0, "D_p_nom = 0: must be > 0");
        rejects(|p| p.nominal.beta_e = 0.0, "beta_e_nom = 0: must be > 0");
        rejects(|p| p.nominal.v01 = 0.0, "V01_nom = 0: must be > 0");
        rejects(
            |p| p.nominal.v02 = 1e-6,
            "V02_nom = 1e-6: must exceed D_R_nom·theta_max",
        );
    }
}
