//! The control-oriented nominal model of SPEC §2, ẋ34 = ĝ(x1)·u + f̂(x1, x2) + (lumped rest), and
//! the source values of SPEC §1.4 that more than one crate needs (both FMUs' defaults, the
//! study's limits).
//!
//! ĝ(x1) = (β_e·D_R·D_p/J)·(1/V1 + 1/V2) [s⁻²] and f̂(x1, x2) = −(β_e·D_R²/J)·(1/V1 + 1/V2)·x2
//! [rad/s³], with V1 = V01 + D_R·x1 and V2 = V02 − D_R·x1. Leakage, friction and payload are
//! deliberately absent: they are the lumped uncertainty ζ4 the observer estimates.
//!
//! One definition serves both FMUs: the controller uses it in its laws and its observer, the
//! plant to output the true ζ4 the observer is scored against. It is a crate of its own so that
//! neither model crate depends on the other, and it knows nothing of FMI.
//!
//! ```
//! use ehra_nominal::NominalModel;
//! let m = NominalModel::DEFAULT;
//! assert!((m.g(0.0) - 50.75).abs() < 0.005); // SPEC §2: ĝ = 50.75 s⁻² at θ = 0
//! ```

#![forbid(unsafe_code)]

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

/// Pump displacement D_p: 0.97 cc/rev [m³/rad] (SPEC §1.4).
pub const D_P: f64 = 0.97e-6 / (2.0 * PI);
/// Actuator displacement D_R: 27.54 cc/rev [m³/rad] (SPEC §1.2 item 3, §1.4).
pub const D_R: f64 = 27.54e-6 / (2.0 * PI);
/// Load inertia J [kg·m²].
pub const J: f64 = 1.0;
/// Effective bulk modulus β_e [Pa].
pub const BETA_E: f64 = 1.5e9;
/// Chamber + line volume at θ = 0, each side: 40 cc [m³].
pub const V0: f64 = 40e-6;
/// Pump speed limit: 3000 rpm = 3000·2π/60 = 100π rad/s [rad/s].
pub const U_MAX: f64 = 100.0 * PI;
/// End-stop angle: 135° = 3π/4 rad [rad] (the plant's stops; the study's sanity limit).
pub const THETA_MAX: f64 = 0.75 * PI;

/// The nominal physical values the controller believes in (parameters `*_nom`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct NominalModel {
    /// Load inertia J [kg·m²].
    pub j: f64,
    /// Actuator displacement D_R [m³/rad].
    pub d_r: f64,
    /// Pump displacement D_p [m³/rad].
    pub d_p: f64,
    /// Effective bulk modulus β_e [Pa].
    pub beta_e: f64,
    /// Chamber 1 volume at θ = 0 [m³].
    pub v01: f64,
    /// Chamber 2 volume at θ = 0 [m³].
    pub v02: f64,
}

impl Default for NominalModel {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// A chamber volume never drops below this fraction of its mid-stroke value in the nominal
/// model, so that a wild measurement (beyond the end stops) cannot make ĝ infinite or negative.
const MIN_VOLUME_FRACTION: f64 = 0.01;

impl NominalModel {
    /// The Table 1 values of SPEC §1.4 with V0 = 40 cc and J = 1 kg·m² (SPEC §3.1).
    pub const DEFAULT: Self = Self {
        j: J,
        d_r: D_R,
        d_p: D_P,
        beta_e: BETA_E,
        v01: V0,
        v02: V0,
    };

    /// 1/V1 + 1/V2 at angle `theta` [1/m³].
    fn inverse_volume_sum(&self, theta: f64) -> f64 {
        let v1 = (self.v01 + self.d_r * theta).max(MIN_VOLUME_FRACTION * self.v01);
        let v2 = (self.v02 - self.d_r * theta).max(MIN_VOLUME_FRACTION * self.v02);
        1.0 / v1 + 1.0 / v2
    }

    /// d(1/V1 + 1/V2)/dθ [1/m⁴] (zero for a chamber held at its floor volume).
    fn inverse_volume_sum_slope(&self, theta: f64) -> f64 {
        let v1 = self.v01 + self.d_r * theta;
        let v2 = self.v02 - self.d_r * theta;
        let d1 = if v1 > MIN_VOLUME_FRACTION * self.v01 {
            -self.d_r / (v1 * v1)
        } else {
            0.0
        };
        let d2 = if v2 > MIN_VOLUME_FRACTION * self.v02 {
            self.d_r / (v2 * v2)
        } else {
            0.0
        };
        d1 + d2
    }

    /// dĝ/dθ [s⁻²/rad] (the plant's analytic Jacobian of its ζ4 output needs it).
    pub fn g_slope(&self, theta: f64) -> f64 {
        self.beta_e * self.d_r * self.d_p / self.j * self.inverse_volume_sum_slope(theta)
    }

    /// da/dθ of [`NominalModel::stiffness`] [s⁻²/rad].
    pub fn stiffness_slope(&self, theta: f64) -> f64 {
        self.beta_e * self.d_r * self.d_r / self.j * self.inverse_volume_sum_slope(theta)
    }

    /// ĝ(θ) [s⁻²]: the gain from pump speed to ẋ34.
    pub fn g(&self, theta: f64) -> f64 {
        self.beta_e * self.d_r * self.d_p / self.j * self.inverse_volume_sum(theta)
    }

    /// The stiffness coefficient a(θ) = β_e·D_R²/J·(1/V1 + 1/V2) [s⁻²], so that f̂ = −a·x2.
    pub fn stiffness(&self, theta: f64) -> f64 {
        self.beta_e * self.d_r * self.d_r / self.j * self.inverse_volume_sum(theta)
    }

    /// f̂(θ, ω) [rad/s³].
    pub fn f(&self, theta: f64, omega: f64) -> f64 {
        -self.stiffness(theta) * omega
    }

    /// Each value with the name of its FMU parameter (`J_nom`, ...), for validation messages.
    pub fn named_values(&self) -> [(&'static str, f64); 6] {
        [
            ("J_nom", self.j),
            ("D_R_nom", self.d_r),
            ("D_p_nom", self.d_p),
            ("beta_e_nom", self.beta_e),
            ("V01_nom", self.v01),
            ("V02_nom", self.v02),
        ]
    }

    /// Checks that every value is finite and positive; the error names the parameter
    /// (`NAME = VALUE: must be finite and > 0`).
    pub fn validate(&self) -> Result<(), String> {
        for (name, value) in self.named_values() {
            if !(value.is_finite() && value > 0.0) {
                return Err(format!("{name} = {value}: must be finite and > 0"));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nominal_values_at_mid_stroke_match_spec() {
        let m = NominalModel::default();
        // SPEC §2: ĝ = 50.75 s⁻², f̂ = −1440.9·x2 at θ = 0.
        assert!((m.g(0.0) - 50.75).abs() < 0.005, "{}", m.g(0.0));
        assert!((m.f(0.0, 1.0) + 1440.9).abs() < 0.05, "{}", m.f(0.0, 1.0));
        assert_eq!(m.f(0.0, 0.0), 0.0);
    }

    #[test]
    fn source_values_convert_exactly() {
        // 27.54 cc/rev = 27.54e-6 m³ per 2π rad; 3000 rpm = 100π rad/s.
        assert_eq!(D_R, 27.54e-6 / (2.0 * PI));
        assert_eq!(D_P, 0.97e-6 / (2.0 * PI));
        assert_eq!(U_MAX, 100.0 * PI);
        assert_eq!(THETA_MAX, 135f64.to_radians());
        // The rounded figures SPEC §1.4 prints.
        assert!((D_R - 4.3831e-6).abs() < 5e-11 && (D_P - 1.5438e-7).abs() < 5e-12);
        assert!((U_MAX - 314.16).abs() < 5e-3);
    }

    #[test]
    fn gain_grows_away_from_mid_stroke_symmetrically() {
        let m = NominalModel::default();
        // By hand at θ = 1 rad: V1 = 40 cc + D_R·1 rad, V2 = 40 cc − D_R·1 rad, D_R = 27.54 cc/2π.
        let d_r = 27.54e-6 / (2.0 * PI);
        let inv = 1.0 / (40e-6 + d_r) + 1.0 / (40e-6 - d_r);
        let expect = 1.5e9 * d_r * (0.97e-6 / (2.0 * PI)) * inv;
        assert!((m.g(1.0) - expect).abs() < 1e-9 * expect);
        assert!((m.g(1.0) - m.g(-1.0)).abs() < 1e-12);
        assert!(m.g(1.0) > m.g(0.0));
    }

    #[test]
    fn volumes_are_floored_far_beyond_the_stops() {
        let m = NominalModel::default();
        let g = m.g(-100.0);
        assert!(g.is_finite() && g > 0.0);
    }

    #[test]
    fn validation_names_the_bad_parameter() {
        let m = NominalModel {
            beta_e: -1.0,
            ..NominalModel::default()
        };
        let err = m.validate().unwrap_err();
        assert!(err.contains("beta_e_nom") && err.contains("-1"), "{err}");
        let m = NominalModel {
            v02: f64::NAN,
            ..NominalModel::default()
        };
        assert!(m.validate().unwrap_err().contains("V02_nom"));
    }
}

// The README's Rust examples, compiled and run as doc tests (`cargo test --doc`), so none rots.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeExamples;
