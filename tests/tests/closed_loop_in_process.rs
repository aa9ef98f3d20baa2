//! Closed loop of the controller with the plant model in process (Rust, no FMI), following the
//! SPEC §4 protocol at every communication point t_k: read the plant outputs, set them as
//! controller inputs and compute u_k, set u_k on the plant, step both by Ts.
//!
//! Checks the paper's claims on scenario S1 (SPEC §5/§6): (a) the EHGO-based controllers are
//! several times more accurate than PID and SMC, (b) HOSMC + EHGO chatters far less than
//! SMC + EHGO, and nothing diverges. Run with `--nocapture` to see the metrics table.

use ehra_controller_model::{
    Controller, ControllerInputs, ControllerKind, ControllerParams, GainSet, S2Estimator,
};
use ehra_plant_model::{Plant, PlantParams};

const TS: f64 = 0.01;
const DURATION: f64 = 20.0;
/// Metrics exclude the start transient (SPEC §5).
const METRICS_FROM: f64 = 2.0;

struct Scenario {
    name: &'static str,
    frequency: f64,
    payload: f64,
    gains: GainSet,
}

const S1: Scenario = Scenario {
    name: "S1",
    frequency: 0.1,
    payload: 50.0,
    gains: GainSet::SIMULATION,
};
const S2: Scenario = Scenario {
    name: "S2",
    frequency: 0.2,
    payload: 50.0,
    gains: GainSet::SIMULATION,
};
const S3: Scenario = Scenario {
    name: "S3",
    frequency: 0.1,
    payload: 1000.0,
    gains: GainSet::SIMULATION,
};
const E1: Scenario = Scenario {
    name: "E1",
    frequency: 0.1,
    payload: 0.0,
    gains: GainSet::EXPERIMENT,
};
const E2: Scenario = Scenario {
    name: "E2",
    frequency: 0.1,
    payload: 100.0,
    gains: GainSet::EXPERIMENT,
};

/// SPEC §6 metrics over t ≥ 2 s.
#[derive(Debug, Clone, Copy)]
struct Metrics {
    rms_e: f64,
    max_e: f64,
    /// Σ|u_k − u_{k−1}| per second [rad/s per s].
    tv_u: f64,
    rms_u: f64,
    saturated: f64,
    rms_zeta4_err: f64,
    rms_zeta4: f64,
    rms_omega_err: f64,
    p_min: f64,
    p_max: f64,
    diverged: bool,
}

fn run(s: &Scenario, kind: ControllerKind) -> Metrics {
    let mut params = ControllerParams::with_gains(kind, &s.gains);
    params.reference.frequency = s.frequency;
    run_with(s, params)
}

fn run_with(s: &Scenario, params: ControllerParams) -> Metrics {
    let u_max = params.u_max;
    let mut ctrl = Controller::new(params).unwrap();
    let plant_params = PlantParams::default();
    let theta_max = plant_params.theta_max;
    let mut plant = Plant::new(plant_params, s.payload).unwrap();

    let steps = (DURATION / TS).round() as usize;
    let (mut n, mut sum_e2, mut max_e, mut tv, mut sum_u2, mut sat) = (0usize, 0.0, 0.0f64, 0.0, 0.0, 0usize);
    let (mut sum_z4e, mut sum_z4, mut sum_we) = (0.0, 0.0, 0.0);
    let (mut p_min, mut p_max) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut u_prev: Option<f64> = None;
    let mut diverged = false;
    for k in 0..=steps {
        let t = k as f64 * TS;
        // 1. plant outputs at t_k
        let y = plant.outputs();
        // 2. controller inputs, u_k
        let inputs = ControllerInputs {
            theta_meas: y.theta_meas,
            p1_meas: y.p1_meas,
            p2_meas: y.p2_meas,
            theta_ref_ext: 0.0,
        };
        let out = ctrl.advance(t, &inputs);
        let u = out.pump_speed_cmd;
        // 3. u_k to the plant (ζ4 at t_k depends on it)
        plant.set_pump_speed_cmd(u);
        let truth = plant.outputs();
        let values = [u, out.zeta_hat[3], truth.theta, truth.omega, truth.zeta4];
        if values.iter().any(|v| !v.is_finite()) || truth.theta.abs() > theta_max {
            diverged = true;
            break;
        }
        if t >= METRICS_FROM - 1e-9 {
            let e = out.reference.x - truth.theta;
            n += 1;
            sum_e2 += e * e;
            max_e = max_e.max(e.abs());
            if let Some(up) = u_prev {
                tv += (u - up).abs();
            }
            sum_u2 += u * u;
            if u.abs() >= u_max {
                sat += 1;
            }
            sum_z4e += (out.zeta_hat[3] - truth.zeta4).powi(2);
            sum_z4 += truth.zeta4.powi(2);
            sum_we += (out.zeta_hat[1] - truth.omega).powi(2);
            p_min = p_min.min(truth.p1.min(truth.p2));
            p_max = p_max.max(truth.p1.max(truth.p2));
            u_prev = Some(u);
        }
        // 4. step both (the controller was advanced in step 2)
        if k < steps && plant.step(t, TS).is_err() {
            diverged = true;
            break;
        }
    }
    let n_f = n.max(1) as f64;
    Metrics {
        rms_e: (sum_e2 / n_f).sqrt(),
        max_e,
        tv_u: tv / (DURATION - METRICS_FROM),
        rms_u: (sum_u2 / n_f).sqrt(),
        saturated: sat as f64 / n_f,
        rms_zeta4_err: (sum_z4e / n_f).sqrt(),
        rms_zeta4: (sum_z4 / n_f).sqrt(),
        rms_omega_err: (sum_we / n_f).sqrt(),
        p_min,
        p_max,
        diverged,
    }
}

fn run_all(s: &Scenario) -> [Metrics; 4] {
    let m = ControllerKind::ALL.map(|k| run(s, k));
    println!(
        "{:<3} {:<11} {:>9} {:>9} {:>10} {:>8} {:>6} {:>10} {:>10} {:>9} {:>7} {:>7}",
        "id",
        "controller",
        "rms_e",
        "max_e",
        "TV(u)",
        "u_rms",
        "sat",
        "rms_z4err",
        "rms_z4",
        "rms_werr",
        "pmin",
        "pmax"
    );
    for (k, m) in ControllerKind::ALL.iter().zip(&m) {
        println!(
            "{:<3} {:<11} {:>7.3}mr {:>7.3}mr {:>10.1} {:>8.2} {:>6.3} {:>10.1} {:>10.1} {:>9.4} {:>6.1}b {:>6.1}b{}",
            s.name,
            k.name(),
            m.rms_e * 1e3,
            m.max_e * 1e3,
            m.tv_u,
            m.rms_u,
            m.saturated,
            m.rms_zeta4_err,
            m.rms_zeta4,
            m.rms_omega_err,
            m.p_min * 1e-5,
            m.p_max * 1e-5,
            if m.diverged { "  DIVERGED" } else { "" }
        );
    }
    m
}

/// Claims (a) and (b) of SPEC §6, and no divergence.
fn check_claims(s: &Scenario, m: &[Metrics; 4]) {
    let [pid, smc, smc_ehgo, hosmc] = m;
    for (k, m) in ControllerKind::ALL.iter().zip(m) {
        assert!(!m.diverged, "{} {}: diverged", s.name, k.name());
    }
    let baseline = pid.rms_e.min(smc.rms_e);
    for (name, m) in [("SMC_EHGO", smc_ehgo), ("HOSMC_EHGO", hosmc)] {
        assert!(
            3.0 * m.rms_e <= baseline,
            "{} (a): {name} RMS error {:.3} mrad is not 3x below min(PID, SMC) = {:.3} mrad",
            s.name,
            m.rms_e * 1e3,
            baseline * 1e3
        );
    }
    assert!(
        5.0 * hosmc.tv_u <= smc_ehgo.tv_u,
        "{} (b): TV(u) of HOSMC_EHGO {:.0} is not 5x below SMC_EHGO {:.0}",
        s.name,
        hosmc.tv_u,
        smc_ehgo.tv_u
    );
}

#[test]
fn s1_ehgo_controllers_are_more_accurate_and_hosmc_chatters_less() {
    let m = run_all(&S1);
    check_claims(&S1, &m);
    // SPEC §6 orders of magnitude: EHGO-based a few mrad RMS (well under 10).
    for m in &m[2..] {
        assert!(m.rms_e < 10e-3, "{:.3} mrad", m.rms_e * 1e3);
    }
}

#[test]
fn other_scenarios_do_not_diverge_and_keep_the_ranking() {
    for s in [&S2, &S3, &E1, &E2] {
        let m = run_all(s);
        for (k, m) in ControllerKind::ALL.iter().zip(&m) {
            assert!(!m.diverged, "{} {}: diverged", s.name, k.name());
        }
        // (d): in S2 the EHGO-based ones stay best.
        let best_classic = m[0].rms_e.min(m[1].rms_e);
        assert!(
            m[2].rms_e < best_classic && m[3].rms_e < best_classic,
            "{}",
            s.name
        );
    }
}

#[test]
fn s1_hosmc_with_the_finite_difference_s2_estimate_works_too() {
    let mut params = ControllerParams::with_gains(ControllerKind::HosmcEhgo, &S1.gains);
    params.s2_estimator = S2Estimator::FiniteDifference;
    let fd = run_with(&S1, params);
    let innovation = run(&S1, ControllerKind::HosmcEhgo);
    println!(
        "S1 HOSMC_EHGO s2 by finite difference: rms_e {:.3} mrad, max_e {:.3} mrad, TV(u) {:.1}; \
         by innovation: rms_e {:.3} mrad, TV(u) {:.1}",
        fd.rms_e * 1e3,
        fd.max_e * 1e3,
        fd.tv_u,
        innovation.rms_e * 1e3,
        innovation.tv_u
    );
    assert!(!fd.diverged);
    assert!(fd.rms_e < 10e-3, "{:.3} mrad", fd.rms_e * 1e3);
}

#[test]
fn the_scenario_experiment_gain_file_matches_the_controller_gain_set() {
    // scenarios/gains/experiment.ssv is what E1/E2 apply to the FMU; it must be
    // GainSet::EXPERIMENT wherever it differs from the defaults (the simulation set).
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios/gains/experiment.ssv");
    let Ok(text) = std::fs::read_to_string(path) else {
        panic!("cannot read {path}");
    };
    let value_of = |name: &str| -> Option<f64> {
        let at = text.find(&format!("name=\"{name}\""))?;
        let rest = &text[at..];
        let v = rest.find("value=\"")? + 7;
        let end = rest[v..].find('"')? + v;
        rest[v..end].parse().ok()
    };
    let sim: std::collections::HashMap<_, _> = GainSet::SIMULATION.parameters().into_iter().collect();
    for (name, value) in GainSet::EXPERIMENT.parameters() {
        match value_of(name) {
            Some(v) => assert_eq!(v, value, "{name} in {path}"),
            None => assert_eq!(
                sim[name], value,
                "{name} missing from {path} but differs from the default"
            ),
        }
    }
}
