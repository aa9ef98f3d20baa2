//! The FMI side of the plant: the variable table, get/set dispatch by value reference,
//! initialisation and parameter errors, input checks, outputs before and after initialisation,
//! step failures as fmi2Discard, and bit-exact state snapshots.

use ehra_plant_model::variables::{INFO, vr};
use ehra_plant_model::{PlantFmu, PlantParams, dynamics};
use fmi_model::{Log, Model, OneValue, Severity};
use model_description::{Causality, Dependencies, VarType};

/// What the adapter does right after `new()`: every parameter and input gets its start value.
fn fresh() -> PlantFmu {
    let mut m = PlantFmu::new();
    for v in INFO.variables {
        if !matches!(v.causality, Causality::Parameter | Causality::Input) {
            continue;
        }
        match v.var_type {
            VarType::Real { start: Some(s), .. } => m.set_real(v.value_reference, s).unwrap(),
            VarType::Integer { start: Some(s), .. } => m.set_integer(v.value_reference, s).unwrap(),
            VarType::Boolean { start: Some(s) } => m.set_bool(v.value_reference, s).unwrap(),
            _ => panic!("{} has no start value", v.name),
        }
    }
    m
}

fn initialised() -> PlantFmu {
    let mut m = fresh();
    m.exit_initialization(&mut Log::default()).unwrap();
    m
}

#[test]
fn table_is_valid_fmi_and_renders() {
    model_description::validate(&INFO).unwrap_or_else(|e| panic!("{e:#?}"));
    let xml = model_description::render(&INFO).unwrap();
    for name in [
        "pump_speed_cmd",
        "payload_force",
        "theta_meas",
        "p1_meas",
        "p2_meas",
        "zeta4",
        "q_relief2",
        "D_p",
        "D_R",
        "J",
        "beta_e",
        "k_lk",
        "B",
        "T_c",
        "v_c",
        "r",
        "V01",
        "V02",
        "P_T",
        "P_cr",
        "K_cv",
        "P_set",
        "K_rv",
        "theta_max",
        "u_max",
        "enc_counts",
        "sigma_theta",
        "sigma_p",
        "seed",
        "theta0",
        "payload_inertia",
    ] {
        assert!(
            xml.contains(&format!("name=\"{name}\"")),
            "{name} missing from the XML"
        );
    }
    assert!(INFO.variables.iter().all(|v| !v.description.is_empty()));
}

#[test]
fn output_dependencies_follow_the_interface_contract() {
    for v in INFO.variables.iter().filter(|v| v.causality == Causality::Output) {
        // Inputs feed through to load_torque and zeta4 only; true states and valve flows depend
        // on their own state; the measured outputs are sampled and depend on nothing continuous.
        let expected: &[u32] = match v.value_reference {
            vr::LOAD_TORQUE => &[vr::PAYLOAD_FORCE],
            vr::ZETA4 => &[
                vr::THETA,
                vr::OMEGA,
                vr::P1,
                vr::P2,
                vr::PUMP_SPEED_CMD,
                vr::PAYLOAD_FORCE,
            ],
            vr::THETA => &[vr::THETA],
            vr::OMEGA => &[vr::OMEGA],
            vr::P1 | vr::Q_CHECK1 | vr::Q_RELIEF1 => &[vr::P1],
            vr::P2 | vr::Q_CHECK2 | vr::Q_RELIEF2 => &[vr::P2],
            _ => &[],
        };
        assert_eq!(v.dependencies, Dependencies::On(expected), "{}", v.name);
    }
}

#[test]
fn start_values_are_the_default_parameters() {
    let m = fresh();
    assert_eq!(m.params(), &PlantParams::default());
    assert_eq!(m.get_real(vr::PAYLOAD_FORCE).unwrap(), 50.0);
    assert_eq!(m.get_real(vr::PUMP_SPEED_CMD).unwrap(), 0.0);
    for v in INFO
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Parameter)
    {
        match v.var_type {
            VarType::Real { start, .. } => assert_eq!(m.get_real(v.value_reference).ok(), start),
            VarType::Integer { start, .. } => assert_eq!(m.get_integer(v.value_reference).ok(), start),
            VarType::Boolean { start } => assert_eq!(m.get_bool(v.value_reference).ok(), start),
            _ => unreachable!(),
        }
    }
}

/// Each Real parameter reaches the field that validation names: NaN set through its value
/// reference is reported at exit_initialization under the table's name.
#[test]
fn each_real_parameter_is_validated_under_its_own_name() {
    for v in INFO
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Parameter)
    {
        let mut m = fresh();
        match v.var_type {
            VarType::Real { .. } => m.set_real(v.value_reference, f64::NAN).unwrap(),
            VarType::Integer { .. } if v.name != "seed" => m.set_integer(v.value_reference, 0).unwrap(),
            _ => continue,
        }
        let err = m.exit_initialization(&mut Log::default()).unwrap_err();
        assert_eq!(err.severity, Severity::Error);
        assert!(
            err.message.starts_with(&format!("{} = ", v.name)),
            "{}: {}",
            v.name,
            err.message
        );
        assert!(m.plant().is_none());
    }
}

#[test]
fn non_physical_parameter_is_an_error_with_name_and_value() {
    let mut m = fresh();
    m.set_real(vr::V01, -1e-5).unwrap();
    let err = m.exit_initialization(&mut Log::default()).unwrap_err();
    assert_eq!(err.severity, Severity::Error);
    assert_eq!(err.message, "V01 = -1e-5: must be > 0");
    // Outputs before initialisation report the same problem instead of garbage.
    assert!(m.get_real(vr::P1).unwrap_err().message.contains("V01"));
}

#[test]
fn outputs_before_initialisation_are_the_start_state() {
    let mut m = fresh();
    let p = PlantParams::default();
    // 50 N on a 20 mm drum: 1 N·m held by P1 − P2 = T_L/D_R.
    let p1 = m.get_real(vr::P1).unwrap();
    assert!((p1 - 1.0 / p.d_r).abs() < 1e-6);
    assert_eq!(m.get_real(vr::P2).unwrap(), 0.0);
    assert_eq!(
        m.get_real(vr::P1_MEAS).unwrap(),
        p1,
        "no noise before the first sample"
    );
    assert_eq!(m.get_real(vr::THETA).unwrap(), 0.0);
    assert_eq!(m.get_real(vr::LOAD_TORQUE).unwrap(), 1.0);
    // ζ4 of the start state: the static equilibrium holding 50 N at θ0 with the pump at rest,
    // computed here from the model's own equations, not read back from the FMU. (Seen to fail
    // with the expected state taken as the equilibrium of 0 N instead of the start's 50 N.)
    let x0 = dynamics::static_equilibrium(50.0, &p);
    let z4 = dynamics::zeta4(
        ehra_plant_model::mechanics::Contact::Free,
        &x0,
        &dynamics::Inputs::new(0.0, 50.0, &p),
        &p,
    );
    assert!(z4.is_finite());
    assert_eq!(m.get_real(vr::ZETA4).unwrap().to_bits(), z4.to_bits());
    // and it follows the inputs as set, before initialisation too.
    m.set_real(vr::PUMP_SPEED_CMD, 30.0).unwrap();
    let z4_u = dynamics::zeta4(
        ehra_plant_model::mechanics::Contact::Free,
        &x0,
        &dynamics::Inputs::new(30.0, 50.0, &p),
        &p,
    );
    assert_ne!(z4_u, z4);
    assert_eq!(m.get_real(vr::ZETA4).unwrap().to_bits(), z4_u.to_bits());
}

#[test]
fn input_dependent_outputs_reflect_inputs_set_since_the_last_step() {
    let mut m = initialised();
    m.do_step(0.0, 0.01, &mut Log::default()).unwrap();
    let z_before = m.get_real(vr::ZETA4).unwrap();
    let theta = m.get_real(vr::THETA_MEAS).unwrap();
    m.set_real(vr::PUMP_SPEED_CMD, 100.0).unwrap();
    m.set_real(vr::PAYLOAD_FORCE, 200.0).unwrap();
    assert_eq!(m.get_real(vr::LOAD_TORQUE).unwrap(), 4.0);
    let z_after = m.get_real(vr::ZETA4).unwrap();
    assert_ne!(z_before, z_after, "zeta4 must follow the new inputs");
    assert_eq!(
        z_after,
        m.get_real(vr::ZETA4).unwrap(),
        "reading twice gives the same value"
    );
    // State-only outputs do not change until the next step.
    assert_eq!(m.get_real(vr::THETA_MEAS).unwrap(), theta);
    // Absurd pump speeds are saturated at u_max: same trajectory as u_max itself.
    let mut a = m.clone();
    let mut b = m.clone();
    a.set_real(vr::PUMP_SPEED_CMD, 1e9).unwrap();
    b.set_real(vr::PUMP_SPEED_CMD, PlantParams::default().u_max)
        .unwrap();
    a.do_step(0.01, 0.01, &mut Log::default()).unwrap();
    b.do_step(0.01, 0.01, &mut Log::default()).unwrap();
    assert_eq!(a.get_real(vr::THETA).unwrap(), b.get_real(vr::THETA).unwrap());
    assert_eq!(a.get_real(vr::ZETA4).unwrap(), b.get_real(vr::ZETA4).unwrap());
}

#[test]
fn solver_failure_is_a_discard_naming_the_time() {
    let mut m = fresh();
    m.set_integer(vr::SOLVER_MAX_SUBSTEPS, 2).unwrap();
    m.exit_initialization(&mut Log::default()).unwrap();
    m.set_real(vr::PUMP_SPEED_CMD, 300.0).unwrap();
    let err = m.do_step(0.0, 1.0, &mut Log::default()).unwrap_err();
    assert_eq!(err.severity, Severity::Discard);
    assert!(err.message.contains("solver_max_substeps = 2"), "{}", err.message);
    assert!(err.message.contains("t = 0"), "{}", err.message);
    // Nothing moved: the step can be retried (here with smaller steps, which succeed).
    assert_eq!(m.get_real(vr::THETA).unwrap(), 0.0);
}

/// With each method of the `solver` parameter (5 and 8); the two methods' runs differ, so the
/// parameter reaches the solver.
#[test]
fn serialised_state_continues_bit_for_bit_noise_included() {
    let mut per_method = Vec::new();
    for solver in [5, 8] {
        per_method.push(serialised_state_continues_with(solver));
    }
    assert_ne!(per_method[0], per_method[1]);
}

fn serialised_state_continues_with(solver: i32) -> Vec<u64> {
    let mut m = fresh();
    m.set_real(vr::SIGMA_THETA, 1e-3).unwrap();
    m.set_integer(vr::SOLVER, solver).unwrap();
    m.exit_initialization(&mut Log::default()).unwrap();
    let run = |m: &mut PlantFmu, k0: u32, n: u32| -> Vec<[f64; 5]> {
        (k0..k0 + n)
            .map(|k| {
                let t = f64::from(k) * 0.01;
                m.set_real(vr::PUMP_SPEED_CMD, 200.0 * (3.0 * t).sin()).unwrap();
                m.do_step(t, 0.01, &mut Log::default()).unwrap();
                [vr::THETA_MEAS, vr::P1_MEAS, vr::P2_MEAS, vr::OMEGA, vr::ZETA4]
                    .map(|r| m.get_real(r).unwrap())
            })
            .collect()
    };
    run(&mut m, 0, 50);
    let bytes = postcard::to_allocvec(&m).unwrap();
    let snapshot = m.clone();
    let original = run(&mut m, 50, 100);
    let mut restored: PlantFmu = postcard::from_bytes(&bytes).unwrap();
    let mut cloned = snapshot;
    let from_bytes = run(&mut restored, 50, 100);
    let from_clone = run(&mut cloned, 50, 100);
    let bits = |v: &Vec<[f64; 5]>| v.iter().flatten().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&original), bits(&from_bytes));
    assert_eq!(bits(&original), bits(&from_clone));
    // The noise is really there (so the check covers the generator state).
    assert!(original.windows(2).any(|w| w[0][1] != w[1][1]));
    original.iter().map(|x| x[3].to_bits()).collect()
}

/// The FMU caches its outputs between calls: every kind of change must show in the next read.
#[test]
fn outputs_read_before_a_change_do_not_hide_it() {
    let mut m = fresh();
    let read = |m: &PlantFmu, vr: u32, what: &str, previous: &mut f64| {
        let now = m.get_real(vr).unwrap();
        assert_ne!(now, *previous, "{what} did not reach the outputs");
        *previous = now;
    };
    let mut p1 = m.get_real(vr::P1).unwrap();
    m.set_real(vr::PAYLOAD_FORCE, 100.0).unwrap();
    read(&m, vr::P1, "an input before initialisation", &mut p1);
    m.set_real(vr::D_R, 2.0 * PlantParams::default().d_r).unwrap();
    read(&m, vr::P1, "a Real parameter", &mut p1);
    let mut zeta4 = m.get_real(vr::ZETA4).unwrap();
    m.set_bool(vr::PAYLOAD_INERTIA, true).unwrap();
    read(&m, vr::ZETA4, "a Boolean parameter", &mut zeta4);
    m.set_real(vr::THETA0, 0.3001).unwrap();
    let mut theta_meas = m.get_real(vr::THETA_MEAS).unwrap();
    m.set_integer(vr::ENC_COUNTS, 100).unwrap();
    read(&m, vr::THETA_MEAS, "an Integer parameter", &mut theta_meas);
    m.set_real(vr::SIGMA_P, 1e5).unwrap();
    let mut p1_meas = m.get_real(vr::P1_MEAS).unwrap();
    m.exit_initialization(&mut Log::default()).unwrap();
    read(&m, vr::P1_MEAS, "the first (noisy) sample", &mut p1_meas);
    m.set_real(vr::PUMP_SPEED_CMD, 100.0).unwrap();
    read(&m, vr::ZETA4, "an input after initialisation", &mut zeta4);
    let mut theta = m.get_real(vr::THETA).unwrap();
    m.do_step(0.0, 0.01, &mut Log::default()).unwrap();
    read(&m, vr::THETA, "a step", &mut theta);
    // A non-finite input never reaches the model: the adapter refuses it from the table
    // (tests/tests/hardening_inputs.rs, adapter_contract.rs).
}
