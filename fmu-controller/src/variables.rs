//! The variable table of `ehra_controller.fmu` (SPEC §4): the single source of truth from which
//! the modelDescription.xml and the GUID are rendered. Each variable is declared once, in
//! [`fmi_model::variables!`]: its value reference (the `vr` constant), its table entry and its
//! binding to [`ControllerFmu`] — the field an input or parameter is read from and written to
//! (`set(inputs.theta_meas)`, `set(params.pid.kp)`, `set(controller_index)`), or the output it
//! is read from (`get(outputs.zeta_hat[1])`). The get/set dispatch of `fmu.rs` is generated from
//! those bindings. Start values of parameters are those of [`ControllerParams::DEFAULT`].
//!
//! The choices (`controller`, `timing`, `ref_kind`, `s2_estimator`) are Integer parameters with
//! min/max and their codes in the description, not Enumerations: libcosim exposes no
//! Enumeration variable, so a binding of one in an SSP would silently not be applied there.

use model_description::{
    DefaultExperiment, ModelCapabilities, ModelInfo, STANDARD_LOG_CATEGORIES, ScalarVariable as V,
};

use crate::fmu::ControllerFmu;
use crate::params::ControllerParams;

use vr::*;

/// What the laws actually read at t_k: the angle and (for an external reference) its input.
/// The pressures are read by nothing.
///
/// Dependencies are static in the XML while `timing` is a fixed parameter, so they are declared
/// for the timing with the most: zero delay, where the outputs at a sample instant depend on the
/// inputs of that instant. With the one-sample delay no output depends on a current input; the
/// declaration then only orders a Gauss-Seidel master (plant outputs → controller inputs →
/// controller outputs → plant inputs), which computes the same loop as a Jacobi one. The
/// declaration is a superset of the true dependencies, never a subset, so no master that trusts
/// it can compute a wrong loop.
const FROM_MEASUREMENT_AND_REFERENCE: &[u32] = &[THETA_MEAS, THETA_REF_EXT];
/// The EHGO posterior and the differentiator depend on the angle only (the prior uses u_{k−1}).
const FROM_MEASUREMENT: &[u32] = &[THETA_MEAS];
const FROM_REFERENCE: &[u32] = &[THETA_REF_EXT];
/// u_r,k is a state: fixed by past samples.
const FROM_STATE: &[u32] = &[];

const D: ControllerParams = ControllerParams::DEFAULT;

/// A choice among codes: an Integer parameter with its range and the codes in its description.
const fn code(v: V, start: i32, max: i32, describe: &'static str) -> V {
    v.parameter()
        .start_int(start)
        .range_int(1, max)
        .describe(describe)
}

const fn input(v: V, unit: &'static str, describe: &'static str) -> V {
    v.input().unit(unit).start(0.0).describe(describe)
}

const fn output(v: V, unit: &'static str, deps: &'static [u32], describe: &'static str) -> V {
    v.output().unit(unit).depends_on(deps).describe(describe)
}

const fn param(v: V, start: f64, describe: &'static str) -> V {
    v.parameter().start(start).describe(describe)
}

const fn param_u(v: V, start: f64, unit: &'static str, describe: &'static str) -> V {
    param(v, start, describe).unit(unit)
}

fmi_model::variables! {
    model: ControllerFmu;
    /// Value references. Inputs 1–9, outputs 10–99, parameters 100–199.
    pub mod vr;
    /// Every variable of the controller FMU.
    pub const VARIABLES;

    real THETA_MEAS = 1, "theta_meas", set(inputs.theta_meas),
        |v| input(v, "rad", "Measured shaft angle y_k (encoder)");
    real P1_MEAS = 2, "p1_meas", set(inputs.p1_meas),
        |v| input(v, "Pa", "Measured chamber 1 pressure (accepted, not used by the laws)");
    real P2_MEAS = 3, "p2_meas", set(inputs.p2_meas),
        |v| input(v, "Pa", "Measured chamber 2 pressure (accepted, not used by the laws)");
    real THETA_REF_EXT = 4, "theta_ref_ext", set(inputs.theta_ref_ext),
        |v| input(v, "rad", "External reference angle (used when ref_kind = External)");
    real PUMP_SPEED_CMD = 10, "pump_speed_cmd", get(outputs.pump_speed_cmd),
        |v| output(v, "rad/s", FROM_MEASUREMENT_AND_REFERENCE, "Pump speed command u_k, saturated at u_max, held until the next sample");
    real THETA_REF = 11, "theta_ref", get(outputs.reference.x),
        |v| output(v, "rad", FROM_REFERENCE, "Reference angle x1d(t_k)");
    real THETA_REF_DOT = 12, "theta_ref_dot", get(outputs.reference.xd),
        |v| output(v, "rad/s", FROM_REFERENCE, "Reference velocity x1d'");
    real THETA_REF_DDOT = 13, "theta_ref_ddot", get(outputs.reference.xdd),
        |v| output(v, "rad/s2", FROM_REFERENCE, "Reference acceleration x1d''");
    real THETA_REF_DDDOT = 14, "theta_ref_dddot", get(outputs.reference.xddd),
        |v| output(v, "rad/s3", FROM_REFERENCE, "Reference jerk x1d'''");
    real ZETA1_HAT = 15, "zeta1_hat", get(outputs.zeta_hat[0]),
        |v| output(v, "rad", FROM_MEASUREMENT, "EHGO estimate of the angle");
    real ZETA2_HAT = 16, "zeta2_hat", get(outputs.zeta_hat[1]),
        |v| output(v, "rad/s", FROM_MEASUREMENT, "EHGO estimate of the angular velocity");
    real ZETA3_HAT = 17, "zeta3_hat", get(outputs.zeta_hat[2]),
        |v| output(v, "rad/s2", FROM_MEASUREMENT, "EHGO estimate of the angular acceleration x34 + d1");
    real ZETA4_HAT = 18, "zeta4_hat", get(outputs.zeta_hat[3]),
        |v| output(v, "rad/s3", FROM_MEASUREMENT, "EHGO estimate of the lumped disturbance");
    real S1 = 19, "s1", get(outputs.s1),
        |v| output(v, "rad/s2", FROM_MEASUREMENT_AND_REFERENCE, "Sliding surface s1 = c0*e1 + c1*e2 + e3 of the active law's states");
    real S2_HAT = 20, "s2_hat", get(outputs.s2_hat),
        |v| output(v, "rad/s3", FROM_MEASUREMENT_AND_REFERENCE, "Estimate of s2 = s1' + k3*s1 by the chosen s2_estimator");
    real U_R = 21, "u_r", get(outputs.u_r),
        |v| output(v, "rad/s3", FROM_STATE, "HOSMC switching state u_r (zero for the other laws)");
    real PUMP_SPEED_UNSAT = 22, "pump_speed_unsat", get(outputs.pump_speed_unsat),
        |v| output(v, "rad/s", FROM_MEASUREMENT_AND_REFERENCE, "Pump speed command before saturation");
    real INNOVATION = 23, "innovation", get(outputs.innovation),
        |v| output(v, "rad", FROM_MEASUREMENT, "EHGO innovation y_k - prior angle estimate");
    real DIFF_VELOCITY = 24, "diff_velocity", get(outputs.diff_velocity),
        |v| output(v, "rad/s", FROM_MEASUREMENT, "Model-free differentiator velocity (the SMC's state)");
    real DIFF_ACCELERATION = 25, "diff_acceleration", get(outputs.diff_acceleration),
        |v| output(v, "rad/s2", FROM_MEASUREMENT, "Model-free differentiator acceleration (the SMC's state)");
    integer CONTROLLER = 100, "controller", set(controller_index),
        |v| code(v, D.kind as i32, 4, "Control law: 1 PID (filtered derivative, conditional-integration anti-windup), 2 SMC (model-free differentiator, no observer), 3 SMC_EHGO (sliding mode with the extended high-gain observer), 4 HOSMC_EHGO (higher-order sliding mode with the EHGO, the paper's proposal)");
    integer TIMING = 109, "timing", set(timing_index),
        |v| code(v, D.timing as i32, 2, "When a command reaches the pump: 1 zero_delay (u_k computed from theta_meas at t_k and output at t_k, the paper's), 2 one_sample_delay (the command output at t_k was computed from theta_meas at t_(k-1) and is held one period: no output depends on a current input, so every master computes the same loop)");
    real TS = 101, "Ts", set(params.ts),
        |v| param_u(v, D.ts, "s", "Sampling period; any communication step is accepted (samples at t0 + k*Ts with the inputs as set for the step that reaches them)");
    integer REF_KIND = 102, "ref_kind", set(ref_kind_index),
        |v| code(v, D.reference.kind as i32, 3, "Reference: 1 Sine (ref_amplitude*sin(2*pi*ref_frequency*t) + ref_offset), 2 Step (septic smooth step from ref_offset by ref_amplitude at ref_step_time over ref_rise_time), 3 External (theta_ref_ext through the filter 1/(ref_filter_tau*s + 1)^4)");
    real REF_AMPLITUDE = 103, "ref_amplitude", set(params.reference.amplitude),
        |v| param_u(v, D.reference.amplitude, "rad", "Sine amplitude, or step height");
    real REF_FREQUENCY = 104, "ref_frequency", set(params.reference.frequency),
        |v| param_u(v, D.reference.frequency, "Hz", "Sine frequency");
    real REF_OFFSET = 105, "ref_offset", set(params.reference.offset),
        |v| param_u(v, D.reference.offset, "rad", "Sine offset, or value before the step");
    real REF_STEP_TIME = 106, "ref_step_time", set(params.reference.step_time),
        |v| param_u(v, D.reference.step_time, "s", "Start of the step rise");
    real REF_RISE_TIME = 107, "ref_rise_time", set(params.reference.rise_time),
        |v| param_u(v, D.reference.rise_time, "s", "Duration of the smooth step rise");
    real REF_FILTER_TAU = 108, "ref_filter_tau", set(params.reference.filter_tau),
        |v| param_u(v, D.reference.filter_tau, "s", "Time constant of the external-reference filter 1/(tau*s + 1)^4");
    real KP = 110, "Kp", set(params.pid.kp),
        |v| param_u(v, D.pid.kp, "1/s", "PID proportional gain [(rad/s)/rad]");
    real KI = 111, "Ki", set(params.pid.ki),
        |v| param_u(v, D.pid.ki, "1/s2", "PID integral gain [(rad/s)/(rad*s)]");
    real KD = 112, "Kd", set(params.pid.kd),
        |v| param_u(v, D.pid.kd, "1", "PID derivative gain [(rad/s)/(rad/s)]");
    real N_D = 113, "N_d", set(params.pid.n_d),
        |v| param_u(v, D.pid.n_d, "1/s", "PID derivative filter bandwidth");
    real C0 = 120, "c0", set(params.surface.c0),
        |v| param_u(v, D.surface.c0, "1/s2", "Surface gain c0 (p^2 + c1 p + c0 Hurwitz)");
    real C1 = 121, "c1", set(params.surface.c1),
        |v| param_u(v, D.surface.c1, "1/s", "Surface gain c1");
    real K3 = 122, "k3", set(params.surface.k3),
        |v| param_u(v, D.surface.k3, "1/s", "Gain k3 of s2 = s1' + k3*s1 and of u_eq");
    real ETA = 123, "eta", set(params.eta),
        |v| param_u(v, D.eta, "rad/s3", "Switching gain eta = eta0 + eta1 + eta2");
    real T_HOSMC = 124, "T_hosmc", set(params.t_hosmc),
        |v| param_u(v, D.t_hosmc, "1/s", "HOSMC rate T of u_r' = -T*u_r + v (the pole of u_r sits at -T; 1/T is its time constant)");
    integer S2_ESTIMATOR = 125, "s2_estimator", set(s2_estimator_index),
        |v| code(v, D.s2_estimator as i32, 2, "HOSMC s2 estimate: 1 Innovation (s2_hat = u_r + (M3/Ts)*innovation), 2 FiniteDifference (s2_hat = (s1_k - s1_(k-1))/Ts + k3*s1_k)");
    real ALPHA0 = 130, "alpha0", set(params.alpha0),
        |v| param_u(v, D.alpha0, "1/s", "EHGO bandwidth (continuous error poles at -alpha0)");
    real LAMBDA1 = 131, "lambda1", set(params.lambda[0]),
        |v| param(v, D.lambda[0], "EHGO polynomial coefficient lambda1");
    real LAMBDA2 = 132, "lambda2", set(params.lambda[1]),
        |v| param(v, D.lambda[1], "EHGO polynomial coefficient lambda2");
    real LAMBDA3 = 133, "lambda3", set(params.lambda[2]),
        |v| param(v, D.lambda[2], "EHGO polynomial coefficient lambda3");
    real LAMBDA4 = 134, "lambda4", set(params.lambda[3]),
        |v| param(v, D.lambda[3], "EHGO polynomial coefficient lambda4");
    real DIFF_TAU = 135, "diff_tau", set(params.diff_tau),
        |v| param_u(v, D.diff_tau, "s", "Time constant of the SMC's model-free differentiator");
    real U_MAX = 140, "u_max", set(params.u_max),
        |v| param_u(v, D.u_max, "rad/s", "Pump speed limit (3000 rpm)");
    real J_NOM = 150, "J_nom", set(params.nominal.j),
        |v| param_u(v, D.nominal.j, "kg.m2", "Nominal load inertia");
    real D_R_NOM = 151, "D_R_nom", set(params.nominal.d_r),
        |v| param_u(v, D.nominal.d_r, "m3/rad", "Nominal actuator displacement");
    real D_P_NOM = 152, "D_p_nom", set(params.nominal.d_p),
        |v| param_u(v, D.nominal.d_p, "m3/rad", "Nominal pump displacement");
    real BETA_E_NOM = 153, "beta_e_nom", set(params.nominal.beta_e),
        |v| param_u(v, D.nominal.beta_e, "Pa", "Nominal effective bulk modulus");
    real V01_NOM = 154, "V01_nom", set(params.nominal.v01),
        |v| param_u(v, D.nominal.v01, "m3", "Nominal chamber 1 volume at theta = 0");
    real V02_NOM = 155, "V02_nom", set(params.nominal.v02),
        |v| param_u(v, D.nominal.v02, "m3", "Nominal chamber 2 volume at theta = 0");
}

pub static INFO: ModelInfo = ModelInfo {
    model_name: "EHRA controller",
    model_identifier: "ehra_controller",
    description: "PID, SMC, SMC + EHGO and HOSMC + EHGO position controllers for the \
                  electro-hydraulic rotary actuator, sampled at Ts, with the extended high-gain \
                  observer's estimates as outputs",
    author: "EHRA FMU toolkit developers",
    version: env!("CARGO_PKG_VERSION"),
    generation_tool: "ehra-controller-model (Rust)",
    variables: VARIABLES,
    enumeration_types: &[],
    real_types: &[],
    log_categories: STANDARD_LOG_CATEGORIES,
    default_experiment: DefaultExperiment {
        start_time: 0.0,
        stop_time: 20.0,
        tolerance: None,
        step_size: 0.01,
    },
    capabilities: ModelCapabilities {
        // Any step is accepted (the samples it reaches run with the inputs held).
        can_handle_variable_communication_step_size: true,
        ..ModelCapabilities::DEFAULT
    },
    model_exchange: None,
};

#[cfg(test)]
mod tests {
    use super::*;
    use model_description::{Causality, Dependencies, VarType};

    #[test]
    fn value_references_and_names_are_unique() {
        for (i, a) in VARIABLES.iter().enumerate() {
            for b in &VARIABLES[i + 1..] {
                assert_ne!(a.value_reference, b.value_reference, "{} / {}", a.name, b.name);
                assert_ne!(a.name, b.name);
            }
        }
    }

    #[test]
    fn spec_interface_names_exist_with_the_right_causality() {
        let inputs = ["theta_meas", "p1_meas", "p2_meas", "theta_ref_ext"];
        let outputs = [
            "pump_speed_cmd",
            "theta_ref",
            "zeta1_hat",
            "zeta2_hat",
            "zeta3_hat",
            "zeta4_hat",
            "s1",
            "s2_hat",
            "u_r",
        ];
        let params = [
            "controller",
            "timing",
            "Ts",
            "ref_amplitude",
            "ref_frequency",
            "ref_offset",
            "ref_kind",
            "Kp",
            "Ki",
            "Kd",
            "N_d",
            "c0",
            "c1",
            "k3",
            "eta",
            "T_hosmc",
            "alpha0",
            "lambda1",
            "lambda2",
            "lambda3",
            "lambda4",
            "diff_tau",
            "u_max",
            "J_nom",
            "D_R_nom",
            "D_p_nom",
            "beta_e_nom",
            "V01_nom",
            "V02_nom",
        ];
        for (names, causality) in [
            (&inputs[..], Causality::Input),
            (&outputs[..], Causality::Output),
            (&params[..], Causality::Parameter),
        ] {
            for name in names {
                let v = INFO.by_name(name).unwrap_or_else(|| panic!("{name} missing"));
                assert_eq!(v.causality, causality, "{name}");
            }
        }
    }

    #[test]
    fn pump_command_depends_on_the_angle_and_reference_input_only() {
        let v = INFO.by_name("pump_speed_cmd").unwrap();
        assert_eq!(v.dependencies, Dependencies::On(&[THETA_MEAS, THETA_REF_EXT]));
        for v in VARIABLES.iter().filter(|v| v.causality == Causality::Output) {
            let Dependencies::On(deps) = v.dependencies else {
                panic!("{} has unknown dependencies", v.name)
            };
            for d in deps {
                let dep = VARIABLES.iter().find(|x| x.value_reference == *d).unwrap();
                assert_eq!(
                    dep.causality,
                    Causality::Input,
                    "{} depends on {}",
                    v.name,
                    dep.name
                );
            }
        }
    }

    /// Every code a choice parameter accepts decodes, and its description names each code: the
    /// codes live in the description, which is all libcosim, fmpy or a user sees of them.
    #[test]
    fn choices_are_integers_whose_range_and_description_cover_their_codes() {
        use crate::params::{ControllerKind, Timing};
        use crate::{ReferenceKind, S2Estimator};
        type Decode = fn(i32) -> bool;
        let choices: [(&str, Decode, i32); 4] = [
            ("controller", |i| ControllerKind::from_index(i).is_some(), 4),
            ("timing", |i| Timing::from_index(i).is_some(), 2),
            ("ref_kind", |i| ReferenceKind::from_index(i).is_some(), 1),
            ("s2_estimator", |i| S2Estimator::from_index(i).is_some(), 2),
        ];
        for (name, decodes, default) in choices {
            let v = INFO.by_name(name).unwrap();
            let VarType::Integer {
                start,
                min: Some(lo),
                max: Some(hi),
            } = v.var_type
            else {
                panic!("{name} is not an Integer with min and max: {:?}", v.var_type)
            };
            assert_eq!(start, Some(default), "{name}");
            assert!(
                !decodes(lo - 1) && !decodes(hi + 1),
                "{name}: a code outside min..max decodes"
            );
            for code in lo..=hi {
                assert!(decodes(code), "{name} = {code}");
                assert!(
                    v.description.contains(&format!("{code} ")),
                    "{name}: code {code} undescribed"
                );
            }
        }
        // The names the logs and the decoder's messages use are the ones the description gives.
        let controller = INFO.by_name("controller").unwrap().description;
        for kind in ControllerKind::ALL {
            assert!(
                controller.contains(&format!("{} {}", kind as i32, kind.name())),
                "{kind:?}"
            );
        }
        let timing = INFO.by_name("timing").unwrap().description;
        for t in [Timing::ZeroDelay, Timing::OneSampleDelay] {
            assert!(timing.contains(&format!("{} {}", t as i32, t.name())), "{t:?}");
        }
        assert!(INFO.enumeration_types.is_empty());
        assert!(
            VARIABLES
                .iter()
                .all(|v| !matches!(v.var_type, VarType::Enumeration { .. }))
        );
    }

    #[test]
    fn every_unit_is_known_to_the_renderer() {
        for v in VARIABLES {
            if let VarType::Real { unit: Some(u), .. } = v.var_type {
                assert!(model_description::units::lookup(u).is_some(), "{}: {u}", v.name);
            }
        }
    }

    #[test]
    fn inputs_and_parameters_have_start_values() {
        for v in VARIABLES.iter().filter(|v| v.causality != Causality::Output) {
            let has_start = match v.var_type {
                VarType::Real { start, .. } => start.is_some(),
                VarType::Integer { start, .. } => start.is_some(),
                _ => false,
            };
            assert!(has_start, "{}", v.name);
        }
    }
}

#[cfg(test)]
mod render_tests {
    use super::INFO;

    #[test]
    fn the_table_passes_the_model_description_rules_and_renders() {
        model_description::validate(&INFO).unwrap();
        let xml = model_description::render(&INFO).unwrap();
        assert!(xml.contains("name=\"pump_speed_cmd\""));
        assert!(xml.contains("name=\"timing\""));
    }
}
