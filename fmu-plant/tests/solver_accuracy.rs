//! Issue 2 §4: at the default solver settings, a 20 s run with a prescribed pump speed that
//! opens the check and relief valves stays within 1e-6 rad and 100 Pa of a much finer,
//! independent reference (fixed-step classical RK4), also with the valve gradients ×10.

mod common;

use common::{rk4, square_pump_speed};
use ehra_plant_model::dynamics::{Inputs, P1, P2, THETA};
use ehra_plant_model::{Plant, PlantParams};

const TS: f64 = 0.01;
const STEPS: u32 = 2000;
const FORCE: f64 = 50.0;
/// Reference: RK4 at h = 10 ms / 8000 = 1.25 µs, checked against h = 2.5 µs. The valve
/// characteristics bend over a pressure band of ε = 2 kPa that the pressure crosses in about
/// a microsecond, so RK4 converges slowly there and needs steps this small.
const REF_SUBSTEPS: u32 = 8000;

struct Comparison {
    max_dtheta: f64,
    max_dp: f64,
    max_theta: f64,
    check_volume: f64,
    relief_volume: f64,
    min_p: f64,
    max_p: f64,
    rhs_median: u32,
    rhs_max: u32,
    ref_disagreement: (f64, f64),
}

fn input(k: u32, p: &PlantParams) -> f64 {
    square_pump_speed(f64::from(k) * TS, 1.0, p.u_max, 0.51)
}

fn compare(p: PlantParams, ref_substeps: u32) -> Comparison {
    let mut plant = Plant::new(p.clone(), FORCE).unwrap();
    let mut fine = plant.state();
    let mut finer = plant.state();
    let mut c = Comparison {
        max_dtheta: 0.0,
        max_dp: 0.0,
        max_theta: 0.0,
        check_volume: 0.0,
        relief_volume: 0.0,
        min_p: f64::INFINITY,
        max_p: f64::NEG_INFINITY,
        rhs_median: 0,
        rhs_max: 0,
        ref_disagreement: (0.0, 0.0),
    };
    let mut evals = Vec::new();
    for k in 0..STEPS {
        let u = input(k, &p);
        plant.set_pump_speed_cmd(u);
        let inputs = Inputs::new(u, FORCE, &p);
        rk4(&mut fine, &inputs, &p, TS, ref_substeps / 2);
        rk4(&mut finer, &inputs, &p, TS, ref_substeps);
        plant.step(f64::from(k) * TS, TS).unwrap();
        evals.push(plant.solver_stats().rhs_evaluations);
        let x = plant.state();
        let o = plant.outputs();
        c.max_dtheta = c.max_dtheta.max((x[THETA] - finer[THETA]).abs());
        c.max_dp = c
            .max_dp
            .max((x[P1] - finer[P1]).abs())
            .max((x[P2] - finer[P2]).abs());
        c.ref_disagreement.0 = c.ref_disagreement.0.max((fine[THETA] - finer[THETA]).abs());
        c.ref_disagreement.1 = c
            .ref_disagreement
            .1
            .max((fine[P1] - finer[P1]).abs())
            .max((fine[P2] - finer[P2]).abs());
        c.max_theta = c.max_theta.max(x[THETA].abs());
        c.check_volume += (o.q_check1 + o.q_check2) * TS;
        c.relief_volume += (o.q_relief1 + o.q_relief2) * TS;
        c.min_p = c.min_p.min(x[P1]).min(x[P2]);
        c.max_p = c.max_p.max(x[P1]).max(x[P2]);
    }
    evals.sort_unstable();
    c.rhs_median = evals[evals.len() / 2];
    c.rhs_max = *evals.last().unwrap();
    c
}

fn report(name: &str, c: &Comparison) {
    println!(
        "{name}: max|Δθ| = {:.3e} rad, max|ΔP| = {:.3e} Pa (reference self-check {:.1e} rad, {:.1e} Pa); \
         |θ| ≤ {:.3}, P in [{:.3e}, {:.3e}] Pa, check volume {:.3e} m³, relief volume {:.3e} m³; \
         RHS evaluations per 10 ms: median {}, max {}",
        c.max_dtheta,
        c.max_dp,
        c.ref_disagreement.0,
        c.ref_disagreement.1,
        c.max_theta,
        c.min_p,
        c.max_p,
        c.check_volume,
        c.relief_volume,
        c.rhs_median,
        c.rhs_max
    );
}

fn assert_accurate(c: &Comparison, p: &PlantParams) {
    // The reference must itself be converged well below the tolerances it checks. Its own error
    // is at most about its disagreement with the half-as-fine run, so the solver's true error is
    // bounded by (distance to the reference) + (that disagreement): this sum is what is checked.
    assert!(
        c.ref_disagreement.0 < 3e-7,
        "reference not converged in θ: {:e}",
        c.ref_disagreement.0
    );
    assert!(
        c.ref_disagreement.1 < 10.0,
        "reference not converged in P: {:e}",
        c.ref_disagreement.1
    );
    // The run must exercise the valves and stay inside the stroke (no end-stop contact).
    assert!(
        c.max_theta < p.theta_max,
        "θ reached the end stop: {}",
        c.max_theta
    );
    assert!(
        c.relief_volume > 1e-5,
        "relief valves barely opened: {:e} m³",
        c.relief_volume
    );
    assert!(
        c.check_volume > 1e-5,
        "check valves barely opened: {:e} m³",
        c.check_volume
    );
    assert!(c.max_p > p.p_set && c.min_p < p.p_t - p.p_cr);
    let theta_bound = c.max_dtheta + c.ref_disagreement.0;
    let p_bound = c.max_dp + c.ref_disagreement.1;
    assert!(theta_bound <= 1e-6, "θ error up to {theta_bound:e} rad");
    assert!(p_bound <= 100.0, "pressure error up to {p_bound:e} Pa");
}

#[test]
fn default_settings_match_the_reference() {
    let p = PlantParams::default();
    let c = compare(p.clone(), REF_SUBSTEPS);
    report("default gradients", &c);
    assert_accurate(&c, &p);
}

#[test]
fn tenfold_valve_gradients_stay_stable_and_accurate() {
    let base = PlantParams::default();
    let p = PlantParams {
        k_cv: 10.0 * base.k_cv,
        k_rv: 10.0 * base.k_rv,
        ..base
    };
    let c = compare(p.clone(), REF_SUBSTEPS);
    report("gradients ×10", &c);
    assert_accurate(&c, &p);
}
