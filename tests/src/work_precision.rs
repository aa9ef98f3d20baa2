//! The work–precision study of the plant's Co-Simulation solver (issue 15 item 7): a fixed input
//! sequence (recorded from a closed-loop run, [`crate::scenario_loop`]) replayed open loop through
//! [`Plant`] at a range of tolerances, each replay compared with a tight reference.
//!
//! **Tolerance scaling.** One knob: the relative tolerance `rel`, with every absolute tolerance
//! `rel · ABS_PER_REL[i]`. The ratios are those of the defaults the plant shipped with (1e-8 with
//! 1e-10 rad, 1e-8 rad/s, 0.1 Pa), so that default is a point of the sweep, and the error norm
//! keeps weighing the components as it did: θ relative above 0.01 rad, ω relative above 1 rad/s,
//! and the pressures absolute below 100 bar (they stay below the 100 bar relief setting, so their
//! tolerance is essentially `rel · 1e7 Pa`, the pressure's nominal scale).
//!
//! **Reference.** Independent of every candidate method and of the model's code: the SPEC's
//! right-hand side written again ([`ehra_reference::spec_rhs`]) under classical fixed-step RK4 at
//! h/`substeps` and h/(2·`substeps`) ([`independent_reference`]); the pair's disagreement bounds
//! the reference's own error, and a replay's error bound is its distance to the finer RK4 plus
//! that disagreement ([`Reference::error_bound`]).
//!
//! **Candidates.** The plant's `solver` parameter: 5 = Dormand–Prince 5(4), 8 = Dormand–Prince
//! 8(5,3) ([`SOLVERS`], [`with_solver`]).

use std::time::{Duration, Instant};

use ehra_plant_model::dynamics::{OMEGA, P1, P2, State, THETA};
use ehra_plant_model::{Plant, PlantParams};

use crate::scenario_loop::InputRecord;
pub use ehra_reference::Reference;

/// The candidate methods, by their `solver` value (order).
pub const SOLVERS: [i32; 2] = [5, 8];

/// `params` with the plant's `solver` set to `order`.
pub fn with_solver(params: &PlantParams, order: i32) -> PlantParams {
    PlantParams {
        solver: order,
        ..params.clone()
    }
}

/// The independent reference of a recorded run: RK4 on the SPEC's right-hand side at
/// `substeps` and `2·substeps` per communication step.
pub fn independent_reference(params: &PlantParams, rec: &InputRecord, substeps: u32) -> Reference {
    Reference::converged(
        params,
        rec.step,
        &rec.pump_speed_cmd,
        &rec.payload_force,
        substeps,
    )
}

/// Absolute tolerances per unit of relative tolerance: θ [rad], ω [rad/s], P [Pa].
pub const ABS_PER_REL: [f64; 3] = [1e-2, 1.0, 1e7];

/// The relative tolerances of the study.
pub const REL_TOLS: [f64; 7] = [1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10];

/// The accuracy the default must keep over every paper scenario (issue 15 item 7).
pub const THETA_BOUND: f64 = 1e-7;
pub const PRESSURE_BOUND: f64 = 10.0;

/// `params` with the solver tolerances of relative tolerance `rel`, scaled as the module says.
pub fn with_rel_tol(params: &PlantParams, rel: f64) -> PlantParams {
    with_scaled_tol(params, rel, ABS_PER_REL)
}

/// `params` with relative tolerance `rel` and absolute tolerances `rel · abs_per_rel` (θ, ω, P).
pub fn with_scaled_tol(params: &PlantParams, rel: f64, abs_per_rel: [f64; 3]) -> PlantParams {
    PlantParams {
        solver_rel_tol: rel,
        solver_abs_tol_theta: rel * abs_per_rel[0],
        solver_abs_tol_omega: rel * abs_per_rel[1],
        solver_abs_tol_p: rel * abs_per_rel[2],
        ..params.clone()
    }
}

/// One open-loop replay: the states at t_1 … t_n and the solver's work.
#[derive(Debug, Clone)]
pub struct Replay {
    pub states: Vec<State>,
    pub rhs_evaluations: u64,
    pub accepted: u64,
    pub rejected: u64,
    /// Wall time of the stepping loop (all steps).
    pub wall: Duration,
}

impl Replay {
    pub fn per_step(&self, count: u64) -> f64 {
        count as f64 / self.states.len().max(1) as f64
    }
    /// Wall time per plant step [ns].
    pub fn ns_per_step(&self) -> f64 {
        self.wall.as_secs_f64() * 1e9 / self.states.len().max(1) as f64
    }
}

/// Replays `rec` through a fresh [`Plant`] with `params` (started, as the closed loop was, in the
/// static equilibrium of the first payload force). An error names the step that failed.
pub fn replay(params: &PlantParams, rec: &InputRecord) -> Result<Replay, String> {
    let first_force = *rec.payload_force.first().ok_or("empty input record")?;
    let mut plant = Plant::new(params.clone(), first_force)?;
    let mut out = Replay {
        states: Vec::with_capacity(rec.len()),
        rhs_evaluations: 0,
        accepted: 0,
        rejected: 0,
        wall: Duration::ZERO,
    };
    let start = Instant::now();
    for (k, (&u, &f)) in rec.pump_speed_cmd.iter().zip(&rec.payload_force).enumerate() {
        plant.set_pump_speed_cmd(u);
        plant.set_payload_force(f);
        plant.step(k as f64 * rec.step, rec.step).map_err(|e| {
            format!(
                "replay at solver_rel_tol = {:e}, step {k}: {e}",
                params.solver_rel_tol
            )
        })?;
        let s = plant.solver_stats();
        out.rhs_evaluations += u64::from(s.rhs_evaluations);
        out.accepted += u64::from(s.accepted);
        out.rejected += u64::from(s.rejected);
        out.states.push(plant.state());
    }
    out.wall = start.elapsed();
    Ok(out)
}

/// The fastest of `repeat` replays (the states are the same every time; the minimum wall time is
/// the one least disturbed by the rest of the machine).
pub fn replay_timed(params: &PlantParams, rec: &InputRecord, repeat: u32) -> Result<Replay, String> {
    let mut best = replay(params, rec)?;
    for _ in 1..repeat {
        let again = replay(params, rec)?;
        if again.wall < best.wall {
            best = again;
        }
    }
    Ok(best)
}

/// Largest differences between two trajectories over every communication point.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Errors {
    pub theta: f64,
    pub omega: f64,
    /// max over P1 and P2.
    pub pressure: f64,
}

impl From<ehra_reference::Distance> for Errors {
    fn from(d: ehra_reference::Distance) -> Self {
        Errors {
            theta: d.theta,
            omega: d.omega,
            pressure: d.pressure,
        }
    }
}

impl Errors {
    /// The error bound of `states` against an independent reference (distance + its own error).
    pub fn bound(states: &[State], reference: &Reference) -> Errors {
        reference.error_bound(states).into()
    }
    pub fn between(a: &[State], b: &[State]) -> Errors {
        assert_eq!(a.len(), b.len(), "trajectories of different lengths");
        let mut e = Errors::default();
        for (x, y) in a.iter().zip(b) {
            e.theta = e.theta.max((x[THETA] - y[THETA]).abs());
            e.omega = e.omega.max((x[OMEGA] - y[OMEGA]).abs());
            e.pressure = e.pressure.max((x[P1] - y[P1]).abs()).max((x[P2] - y[P2]).abs());
        }
        e
    }
    pub fn plus(self, o: Errors) -> Errors {
        Errors {
            theta: self.theta + o.theta,
            omega: self.omega + o.omega,
            pressure: self.pressure + o.pressure,
        }
    }
    /// How many times over the bounds of the default's accuracy this stays (≥ 1: within).
    pub fn margin(&self) -> f64 {
        (THETA_BOUND / self.theta).min(PRESSURE_BOUND / self.pressure)
    }
}

/// One row of the study: a run replayed at one tolerance.
#[derive(Debug, Clone)]
pub struct Row {
    pub scenario: String,
    pub controller: String,
    /// The plant's `solver` (method order).
    pub solver: i32,
    pub rel_tol: f64,
    pub rhs_per_step: f64,
    pub accepted_per_step: f64,
    pub rejected_per_step: f64,
    pub ns_per_step: f64,
    pub errors: Errors,
}

impl Row {
    /// A replay's row; its errors are bounds against the independent reference.
    pub fn new(
        scenario: &str,
        controller: &str,
        solver: i32,
        rel_tol: f64,
        replay: &Replay,
        reference: &Reference,
    ) -> Row {
        Row {
            scenario: scenario.to_owned(),
            controller: controller.to_owned(),
            solver,
            rel_tol,
            rhs_per_step: replay.per_step(replay.rhs_evaluations),
            accepted_per_step: replay.per_step(replay.accepted),
            rejected_per_step: replay.per_step(replay.rejected),
            ns_per_step: replay.ns_per_step(),
            errors: Errors::bound(&replay.states, reference),
        }
    }
}

pub const CSV_HEADER: &str = "scenario,controller,solver,rel_tol,rhs_per_step,accepted_per_step,rejected_per_step,\
                              ns_per_step,max_abs_theta_error_rad,max_abs_omega_error_rad_s,max_abs_pressure_error_pa";

pub fn csv_line(r: &Row) -> String {
    format!(
        "{},{},{},{:e},{:.3},{:.3},{:.3},{:.1},{:.3e},{:.3e},{:.3e}",
        r.scenario,
        r.controller,
        r.solver,
        r.rel_tol,
        r.rhs_per_step,
        r.accepted_per_step,
        r.rejected_per_step,
        r.ns_per_step,
        r.errors.theta,
        r.errors.omega,
        r.errors.pressure
    )
}

/// The study's summary over the given rows: one line per tolerance with the mean work and the
/// worst errors (and which run they come from).
#[derive(Debug, Clone)]
pub struct Summary {
    pub solver: i32,
    pub rel_tol: f64,
    pub runs: usize,
    pub rhs_per_step_mean: f64,
    pub rhs_per_step_max: f64,
    pub ns_per_step_mean: f64,
    pub worst_theta: (f64, String),
    pub worst_pressure: (f64, String),
}

impl Summary {
    pub fn of(rows: &[Row], solver: i32, rel_tol: f64) -> Option<Summary> {
        let sel: Vec<&Row> = rows
            .iter()
            .filter(|r| r.rel_tol == rel_tol && r.solver == solver)
            .collect();
        if sel.is_empty() {
            return None;
        }
        let n = sel.len() as f64;
        let name = |r: &Row| format!("{} {}", r.scenario, r.controller);
        let worst = |key: fn(&Row) -> f64| {
            let r = sel
                .iter()
                .max_by(|a, b| key(a).total_cmp(&key(b)))
                .expect("not empty");
            (key(r), name(r))
        };
        Some(Summary {
            solver,
            rel_tol,
            runs: sel.len(),
            rhs_per_step_mean: sel.iter().map(|r| r.rhs_per_step).sum::<f64>() / n,
            rhs_per_step_max: sel.iter().map(|r| r.rhs_per_step).fold(0.0, f64::max),
            ns_per_step_mean: sel.iter().map(|r| r.ns_per_step).sum::<f64>() / n,
            worst_theta: worst(|r| r.errors.theta),
            worst_pressure: worst(|r| r.errors.pressure),
        })
    }
    pub fn margin(&self) -> f64 {
        (THETA_BOUND / self.worst_theta.0).min(PRESSURE_BOUND / self.worst_pressure.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_take_the_largest_difference_of_each_kind() {
        let a = [[0.0, 0.0, 1e6, 2e6], [1.0, 2.0, 1e6, 2e6]];
        let b = [[1e-8, -3e-6, 1e6 + 4.0, 2e6], [1.0 - 2e-8, 2.0, 1e6, 2e6 - 7.0]];
        let e = Errors::between(&a, &b);
        assert!((e.theta - 2e-8).abs() < 1e-15 && e.omega == 3e-6, "{e:?}");
        assert_eq!(e.pressure, 7.0);
        assert!((e.margin() - 1.0 / 0.7).abs() < 1e-12, "{}", e.margin());
    }

    /// The plant's default is a point of the study's curve, so the study's row at its relative
    /// tolerance is the default's accuracy. Seen to fail with DEFAULT_ABS_TOL_P = 1.
    #[test]
    fn the_default_lies_on_the_studied_scaling() {
        let d = PlantParams::default();
        let scaled = with_rel_tol(&d, d.solver_rel_tol);
        for (name, a, b) in [
            ("theta", d.solver_abs_tol_theta, scaled.solver_abs_tol_theta),
            ("omega", d.solver_abs_tol_omega, scaled.solver_abs_tol_omega),
            ("p", d.solver_abs_tol_p, scaled.solver_abs_tol_p),
        ] {
            assert!(
                (a - b).abs() <= 1e-12 * b,
                "solver_abs_tol_{name} = {a:e}, scaled {b:e}"
            );
        }
    }

    #[test]
    fn the_tolerance_knob_scales_every_absolute_tolerance() {
        let p = with_rel_tol(&PlantParams::default(), 1e-6);
        assert_eq!(p.solver_rel_tol, 1e-6);
        assert_eq!(
            [p.solver_abs_tol_theta, p.solver_abs_tol_omega, p.solver_abs_tol_p],
            [1e-8, 1e-6, 10.0]
        );
    }
}
