//! The plant's solver on every paper scenario × law over the full 20 s, against the independent
//! reference (the SPEC's right-hand side written again, under classical RK4 at three fine fixed
//! steps, `ehra-reference`): the closed loop's input sequence of each run is recorded in
//! process, replayed open loop through the plant with each method at the default tolerance, and
//! the error bound (distance to the finest RK4 + that run's error estimated from the three) is
//! held to the accuracy the README claims. The reference crate is optimised in test builds; the 28
//! references are computed once, on two threads (about 45 s of CPU for the test).

use std::sync::OnceLock;

use ehra_controller_model::ControllerKind;
use ehra_plant_model::PlantParams;
use integration_tests::scenario_loop::{InputRecord, PAPER_SCENARIOS, ScenarioModels};
use integration_tests::work_precision::{
    Errors, Reference, independent_reference, replay, with_rel_tol, with_solver,
};

/// RK4 steps per 10 ms of the middle reference run (the reference takes twice as many, the
/// convergence check half as many).
const RK4_SUBSTEPS: u32 = 2000;

/// The accuracy claims at the default tolerance, worst over the 28 paper runs, as bounds
/// against the exact solution of the SPEC's equations (reference error included):
/// (solver, θ [rad], P [Pa]). Measured: solver 5 (the default) 1.949e-8 rad, 2.621 Pa, both on S3
/// SMC + EHGO; solver 8 9.64e-8 rad, 44.95 Pa, same run (its error estimate trusts the
/// chattering law's kinks too much: at rel 1e-9 it is less accurate there, see
/// `cargo xtask work-precision`).
const CLAIMS: [(i32, f64, f64); 2] = [(5, 2.0e-8, 2.7), (8, 1.0e-7, 46.0)];

/// The reference's own estimated error must stay well below the claims it judges (measured:
/// at most 5.8e-11 rad, 0.011 Pa).
const REFERENCE_THETA: f64 = 1e-9;
const REFERENCE_PRESSURE: f64 = 0.1;

struct PaperRun {
    name: String,
    params: PlantParams,
    record: InputRecord,
    reference: Reference,
}

fn paper_runs() -> &'static [PaperRun] {
    static RUNS: OnceLock<Vec<PaperRun>> = OnceLock::new();
    RUNS.get_or_init(|| {
        let mut jobs = Vec::new();
        for scenario in PAPER_SCENARIOS {
            let sc = ScenarioModels::load(scenario).unwrap_or_else(|e| panic!("{e}"));
            let params = sc.plant_params().clone();
            for kind in ControllerKind::ALL {
                let record = sc
                    .record_inputs(kind, &params)
                    .unwrap_or_else(|e| panic!("{scenario} {}: {e}", kind.name()));
                jobs.push((format!("{scenario} {}", kind.name()), params.clone(), record));
            }
        }
        // Two threads: the machine this runs on has two cores.
        let (a, b) = jobs.split_at(jobs.len() / 2);
        let refs = |part: &[(String, PlantParams, InputRecord)]| -> Vec<Reference> {
            part.iter()
                .map(|(_, p, r)| independent_reference(p, r, RK4_SUBSTEPS))
                .collect()
        };
        let (ra, rb) = std::thread::scope(|s| {
            let ha = s.spawn(|| refs(a));
            let rb = refs(b);
            (ha.join().expect("reference thread"), rb)
        });
        jobs.into_iter()
            .zip(ra.into_iter().chain(rb))
            .map(|((name, params, record), reference)| PaperRun {
                name,
                params,
                record,
                reference,
            })
            .collect()
    })
}

fn run(name: &str) -> &'static PaperRun {
    paper_runs()
        .iter()
        .find(|r| r.name == name)
        .unwrap_or_else(|| panic!("no run {name}"))
}

/// The replay is the closed loop's plant, bit for bit: same inputs, same solver, same states (so
/// the study measures the solver on the paper's trajectories, not on something near them). Seen
/// to fail by replaying with the pump command of step k + 1 (first difference at step 0).
#[test]
fn the_open_loop_replay_reproduces_the_closed_loop_bit_for_bit() {
    let b = run("S3 SMC_EHGO");
    assert_eq!(b.record.len(), 2000);
    let again = replay(&b.params, &b.record).unwrap();
    for (k, (x, y)) in again.states.iter().zip(&b.record.states).enumerate() {
        assert_eq!(x, y, "step {k}");
    }
    // The run must be the demanding one the study says: the valves work (the chattering command
    // switches the pump at full speed) and the solver takes many sub-steps.
    let switches = b
        .record
        .pump_speed_cmd
        .windows(2)
        .filter(|w| w[0] * w[1] < 0.0)
        .count();
    assert!(switches > 500, "only {switches} sign changes of the pump command");
}

/// Every run's reference is converged: the error of RK4 at h/4000, estimated from its
/// convergence at h/1000, h/2000, h/4000, is far below the claims it judges, over the whole
/// 20 s. Seen to fail with RK4_SUBSTEPS = 250.
#[test]
fn the_independent_reference_is_converged_on_every_paper_run() {
    let mut worst = Errors::default();
    for r in paper_runs() {
        let c = r.reference.self_check;
        assert!(
            c.theta <= REFERENCE_THETA,
            "{}: RK4 self-check {:e} rad",
            r.name,
            c.theta
        );
        assert!(
            c.pressure <= REFERENCE_PRESSURE,
            "{}: RK4 self-check {:e} Pa",
            r.name,
            c.pressure
        );
        worst.theta = worst.theta.max(c.theta);
        worst.pressure = worst.pressure.max(c.pressure);
    }
    println!(
        "reference self-check over {} runs: ≤ {:.2e} rad, ≤ {:.2e} Pa",
        paper_runs().len(),
        worst.theta,
        worst.pressure
    );
}

/// The README's accuracy claim, for each method at its default tolerance: every paper scenario ×
/// law over the full 20 s stays within the claimed θ and pressure errors of the SPEC's exact
/// solution (distance to the reference plus its self-check). Seen to fail with the default
/// tolerance at rel 1e-8 (S3 SMC + EHGO: see the assertion message) and with K_cv of the
/// reference's right-hand side off by 1 % (its valves then disagree with the model's).
#[test]
fn every_paper_run_stays_within_the_claimed_accuracy_at_the_default_tolerance() {
    let mut failures = Vec::new();
    for (solver, theta_claim, p_claim) in CLAIMS {
        let mut worst = (Errors::default(), String::new(), String::new());
        for r in paper_runs() {
            let params = with_solver(&r.params, solver);
            let states = replay(&params, &r.record)
                .unwrap_or_else(|e| panic!("{}: {e}", r.name))
                .states;
            let e = Errors::bound(&states, &r.reference);
            if e.theta > worst.0.theta {
                worst.0.theta = e.theta;
                worst.1 = r.name.clone();
            }
            if e.pressure > worst.0.pressure {
                worst.0.pressure = e.pressure;
                worst.2 = r.name.clone();
            }
            if e.theta > theta_claim || e.pressure > p_claim {
                failures.push(format!(
                    "solver {solver}, {}: {:.3e} rad, {:.3e} Pa",
                    r.name, e.theta, e.pressure
                ));
            }
        }
        println!(
            "solver {solver} at the default tolerance: worst |Δθ| ≤ {:.3e} rad ({}), |ΔP| ≤ {:.3e} Pa ({})",
            worst.0.theta, worst.1, worst.0.pressure, worst.2
        );
    }
    assert!(failures.is_empty(), "beyond the claims:\n{}", failures.join("\n"));
}

/// A looser tolerance is measurably less accurate on the binding run (the study's trend holds;
/// the errors are not dominated by something the tolerance does not control, such as the
/// reference): at least 5× with solver 5, at least 2× with solver 8 (3.2× in θ, 3.4× in P:
/// its estimate follows the tolerance less closely at the law's kinks). Seen to fail with both
/// replays at the same tolerance.
#[test]
fn a_hundredfold_looser_tolerance_is_measurably_less_accurate() {
    let b = run("S3 SMC_EHGO");
    for (solver, factor) in [(5, 5.0), (8, 2.0)] {
        let at = |rel: f64| {
            let p = with_solver(&with_rel_tol(&b.params, rel), solver);
            let r = replay(&p, &b.record).unwrap();
            Errors::bound(&r.states, &b.reference)
        };
        let default = b.params.solver_rel_tol;
        let (tight, loose) = (at(default), at(100.0 * default));
        println!("S3 SMC_EHGO solver {solver} at rel {default:e}: {tight:?}; at 100x: {loose:?}");
        assert!(loose.pressure > factor * tight.pressure, "{loose:?} vs {tight:?}");
        assert!(loose.theta > factor * tight.theta, "{loose:?} vs {tight:?}");
    }
}
