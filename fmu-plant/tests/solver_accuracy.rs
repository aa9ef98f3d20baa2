//! At the default solver settings, with each method (`solver` 5 and 8), a 20 s run with a
//! prescribed pump speed that opens the check and relief valves stays within the README's
//! figures of the independent reference (`tests/reference`: the SPEC's right-hand side written
//! again, under fixed-step classical RK4 at 1.25 µs, checked against 2.5 µs), also with the
//! valve gradients ×10. The bound is the distance to the reference plus the reference's own
//! error (its disagreement with the coarser RK4).

mod common;

use common::square_pump_speed;
use ehra_plant_model::dynamics::{P1, P2, THETA};
use ehra_plant_model::{Plant, PlantParams};

#[path = "../../tests/reference/src/lib.rs"]
#[allow(dead_code)]
mod reference;

const TS: f64 = 0.01;
const STEPS: u32 = 2000;
const FORCE: f64 = 50.0;
/// Reference: RK4 at h = 10 ms / 8000 = 1.25 µs, its error estimated from runs at 2.5 µs and
/// 5 µs (`tests/reference`). The valve characteristics bend over a pressure band of ε = 2 kPa
/// that the pressure crosses in about a microsecond, so RK4 converges slowly there and needs
/// steps this small.
const REF_SUBSTEPS: u32 = 8000;

/// The README's figures, per method and case: (solver, θ [rad], P [Pa]), bounds on the error
/// against the SPEC's exact solution (distance to the reference + the reference's estimated
/// error), for the default and the ×10 valve gradients.
const CLAIMS_DEFAULT: [(i32, f64, f64); 2] = [(5, 1.6e-8, 0.012), (8, 6.5e-8, 0.02)];
const CLAIMS_TENFOLD: [(i32, f64, f64); 2] = [(5, 2e-7, 0.012), (8, 2e-7, 0.02)];
/// The reference's own estimated error may be at most this share of a claim: with the default
/// gradients the claims are mostly about the solver; with ×10 gradients RK4 is not yet in its
/// fourth-order range in θ at 1.25 µs (its estimate is then the whole disagreement, 1.5e-7 rad),
/// so there the θ claim is mostly the reference's.
const REFERENCE_SHARE_DEFAULT: f64 = 0.5;
const REFERENCE_SHARE_TENFOLD: f64 = 0.8;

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

fn independent_reference(p: &PlantParams, ref_substeps: u32) -> reference::Reference {
    let pump: Vec<f64> = (0..STEPS).map(|k| input(k, p)).collect();
    let force = vec![FORCE; pump.len()];
    reference::Reference::converged(p, TS, &pump, &force, ref_substeps / 2)
}

fn compare(p: PlantParams, reference: &reference::Reference) -> Comparison {
    let mut plant = Plant::new(p.clone(), FORCE).unwrap();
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
        ref_disagreement: (reference.self_check.theta, reference.self_check.pressure),
    };
    let mut evals = Vec::new();
    for k in 0..STEPS {
        let u = input(k, &p);
        plant.set_pump_speed_cmd(u);
        plant.step(f64::from(k) * TS, TS).unwrap();
        evals.push(plant.solver_stats().rhs_evaluations);
        let x = plant.state();
        let finer = reference.states[k as usize];
        let o = plant.outputs();
        c.max_dtheta = c.max_dtheta.max((x[THETA] - finer[THETA]).abs());
        c.max_dp = c
            .max_dp
            .max((x[P1] - finer[P1]).abs())
            .max((x[P2] - finer[P2]).abs());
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

fn assert_accurate(c: &Comparison, p: &PlantParams, (theta_claim, p_claim): (f64, f64), share: f64) {
    // The reference must itself be converged below the claims it checks. The solver's true error
    // is bounded by (distance to the reference) + (the reference's estimated error): this sum is
    // what is checked.
    assert!(
        c.ref_disagreement.0 <= share * theta_claim,
        "reference not converged in θ: {:e}",
        c.ref_disagreement.0
    );
    assert!(
        c.ref_disagreement.1 <= share * p_claim,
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
    assert!(
        theta_bound <= theta_claim,
        "θ error up to {theta_bound:e} rad (claim {theta_claim:e})"
    );
    assert!(
        p_bound <= p_claim,
        "pressure error up to {p_bound:e} Pa (claim {p_claim:e})"
    );
}

/// Every method against one reference, each held to its claim.
fn check_every_method(name: &str, p: &PlantParams, claims: &[(i32, f64, f64)], share: f64) {
    let r = independent_reference(p, REF_SUBSTEPS);
    for &(solver, theta_claim, p_claim) in claims {
        let ps = PlantParams { solver, ..p.clone() };
        let c = compare(ps.clone(), &r);
        report(&format!("{name}, solver {solver}"), &c);
        assert_accurate(&c, &ps, (theta_claim, p_claim), share);
    }
}

/// Seen to fail with the default tolerance at rel 1e-8 and with the reference's K_rv × 1.01.
#[test]
fn default_settings_match_the_reference() {
    let p = PlantParams::default();
    check_every_method("default gradients", &p, &CLAIMS_DEFAULT, REFERENCE_SHARE_DEFAULT);
}

#[test]
fn tenfold_valve_gradients_stay_stable_and_accurate() {
    let base = PlantParams::default();
    let p = PlantParams {
        k_cv: 10.0 * base.k_cv,
        k_rv: 10.0 * base.k_rv,
        ..base
    };
    check_every_method("gradients ×10", &p, &CLAIMS_TENFOLD, REFERENCE_SHARE_TENFOLD);
}
