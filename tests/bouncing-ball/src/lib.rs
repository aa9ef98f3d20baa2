//! A test-only FMU with both interfaces, for the `fmi2` adapter's Model Exchange tests: a ball
//! held at height `h0` until `t_release` (a **time event**), then falling under gravity `g` plus
//! the input acceleration `u`, bouncing at the floor (a **state event**, event indicator `h`)
//! with restitution `e`, and resting once a bounce is slower than `v_min`.
//!
//! ```text
//! der(h) = v,  der(v) = -g + u      (released and not resting; else both 0)
//! at h = 0 with v < 0:  v := -e·v   (v := 0 and rest when -e·v < v_min)
//! ```
//! Continuous states: `h`, `v` (in this order); one event indicator. The Jacobian is analytic:
//! ∂der(h)/∂v = 1 and ∂der(v)/∂u = 1 while the ball flies, ∂h/∂h = 1 for the output `h`.
//! Co-Simulation steps the same equations exactly (the flight is a parabola), so both interfaces
//! give the same bounce times: `t_1 = t_release + sqrt(2·h0/g)`, then
//! `t_{k+1} = t_k + 2·e^k·v_1/g` with `v_1 = sqrt(2·g·h0)` (for `u = 0`).
//!
//! Exported by `export/` with `fmi2::export_fmu!(BouncingBall, model_exchange)` (a crate of its
//! own, so that linking this one beside another model never duplicates `fmi2*` symbols);
//! `cargo xtask package` writes
//! `target/test-fmu/bouncing_ball.fmu` (not shipped).

use fmi_model::{
    ContinuousModel, DiscreteStatesUpdate, Jacobian, Log, Model, ModelError, ModelResult, StepOutcome,
};
use model_description::{
    DefaultExperiment, Initial, ModelCapabilities, ModelExchangeInfo, ModelInfo, STANDARD_LOG_CATEGORIES,
    ScalarVariable as V,
};
use serde::{Deserialize, Serialize};

/// Value references.
pub mod vr {
    pub const H: u32 = 1;
    pub const DER_H: u32 = 2;
    pub const V: u32 = 3;
    pub const DER_V: u32 = 4;
    pub const G: u32 = 5;
    pub const E: u32 = 6;
    pub const T_RELEASE: u32 = 7;
    pub const U: u32 = 8;
    pub const H0: u32 = 9;
    pub const V_MIN: u32 = 10;
    pub const BOUNCES: u32 = 11;
}

static VARIABLES: &[V] = &[
    V::real("h", vr::H)
        .output()
        .unit("m")
        .describe("Height of the ball above the floor (continuous state 0)"),
    V::real("der(h)", vr::DER_H)
        .unit("m/s")
        .derivative_of(vr::H)
        .depends_on(&[vr::V])
        .describe("Vertical velocity: der(h)"),
    V::real("v", vr::V)
        .initial(Initial::Exact)
        .start(0.0)
        .unit("m/s")
        .describe("Vertical velocity (continuous state 1)"),
    V::real("der(v)", vr::DER_V)
        .unit("m/s2")
        .derivative_of(vr::V)
        .depends_on(&[vr::U])
        .describe("Vertical acceleration: der(v)"),
    V::real("g", vr::G)
        .parameter()
        .start(9.81)
        .unit("m/s2")
        .min(0.0)
        .describe("Gravity"),
    V::real("e", vr::E)
        .tunable_parameter()
        .start(0.7)
        .min(0.0)
        .max(1.0)
        .describe("Coefficient of restitution (changed at events only)"),
    V::real("t_release", vr::T_RELEASE)
        .parameter()
        .start(0.2)
        .unit("s")
        .describe("The ball is held at h0 until this time (a time event)"),
    V::real("u", vr::U)
        .input()
        .start(0.0)
        .unit("m/s2")
        .describe("Extra vertical acceleration"),
    V::real("h0", vr::H0)
        .parameter()
        .start(1.0)
        .unit("m")
        .min(0.0)
        .describe("Height at which the ball is held"),
    V::real("v_min", vr::V_MIN)
        .parameter()
        .start(0.1)
        .unit("m/s")
        .min(0.0)
        .describe("A bounce slower than this leaves the ball resting on the floor"),
    V::integer("bounces", vr::BOUNCES)
        .output()
        .depends_on(&[])
        .describe("Number of bounces so far"),
];

pub static INFO: ModelInfo = ModelInfo {
    model_name: "bouncing ball (Model Exchange test FMU)",
    model_identifier: "bouncing_ball",
    description: "a ball released at a time event, bouncing at state events (test only)",
    author: "EHRA FMU toolkit developers",
    version: env!("CARGO_PKG_VERSION"),
    generation_tool: "bouncing-ball-fmu (Rust, test only)",
    variables: VARIABLES,
    enumeration_types: &[],
    real_types: &[],
    log_categories: STANDARD_LOG_CATEGORIES,
    default_experiment: DefaultExperiment {
        start_time: 0.0,
        stop_time: 2.0,
        tolerance: Some(1e-8),
        step_size: 0.01,
    },
    capabilities: ModelCapabilities {
        provides_directional_derivative: true,
        ..ModelCapabilities::DEFAULT
    },
    model_exchange: Some(ModelExchangeInfo {
        number_of_event_indicators: 1,
        completed_integrator_step_not_needed: true,
    }),
};

/// The ball: one value is one instance's whole state.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct BouncingBall {
    time: f64,
    h: f64,
    v: f64,
    g: f64,
    e: f64,
    t_release: f64,
    u: f64,
    h0: f64,
    v_min: f64,
    /// Discrete states, changed at events only.
    released: bool,
    resting: bool,
    bounces: i32,
}

/// Times closer than this count as equal (a time event reached by the importer's rounding).
const TIME_EPS: f64 = 1e-12;

impl BouncingBall {
    /// The ball flies: the right-hand side is the parabola's.
    fn flying(&self) -> bool {
        self.released && !self.resting
    }

    fn acceleration(&self) -> f64 {
        -self.g + self.u
    }

    /// The bounce at the floor: `v := -e·v`, or rest when that is slower than `v_min`.
    fn bounce(&mut self, log: Option<&mut Log>) {
        self.h = 0.0;
        let up = -self.e * self.v;
        self.bounces += 1;
        if up < self.v_min {
            self.v = 0.0;
            self.resting = true;
        } else {
            self.v = up;
        }
        if let Some(log) = log {
            log.event(format!(
                "bounce {} at t = {} (v = {})",
                self.bounces, self.time, self.v
            ));
        }
    }

    pub fn get_real(&self, vr: u32) -> ModelResult<f64> {
        let flying = if self.flying() { 1.0 } else { 0.0 };
        Ok(match vr {
            vr::H => self.h,
            vr::DER_H => flying * self.v,
            vr::V => self.v,
            vr::DER_V => flying * self.acceleration(),
            vr::G => self.g,
            vr::E => self.e,
            vr::T_RELEASE => self.t_release,
            vr::U => self.u,
            vr::H0 => self.h0,
            vr::V_MIN => self.v_min,
            _ => return Err(ModelError::error(format!("no Real with value reference {vr}"))),
        })
    }

    pub fn set_real(&mut self, vr: u32, value: f64) -> ModelResult {
        match vr {
            vr::G => self.g = value,
            vr::E => self.e = value,
            vr::T_RELEASE => self.t_release = value,
            vr::U => self.u = value,
            vr::H0 => {
                // Before initialisation ends (the adapter allows no later set): h follows h0.
                self.h0 = value;
                self.h = value;
            }
            vr::V_MIN => self.v_min = value,
            _ => return Err(ModelError::error(format!("Real {vr} cannot be set"))),
        }
        Ok(())
    }

    pub fn get_integer(&self, vr: u32) -> ModelResult<i32> {
        match vr {
            vr::BOUNCES => Ok(self.bounces),
            _ => Err(ModelError::error(format!("no Integer with value reference {vr}"))),
        }
    }

    pub fn set_integer(&mut self, vr: u32, _value: i32) -> ModelResult {
        Err(ModelError::error(format!("Integer {vr} cannot be set")))
    }

    /// The first time `s` in `(0, dt]` at which the parabola `h + v·s + a·s²/2` reaches the
    /// floor moving down, if any.
    fn impact_within(&self, dt: f64) -> Option<f64> {
        let (h, v, a) = (self.h, self.v, self.acceleration());
        let downward_root = |s: f64| (s > TIME_EPS && s <= dt && v + a * s < 0.0).then_some(s);
        if a == 0.0 {
            return if v < 0.0 { downward_root(-h / v) } else { None };
        }
        let disc = v * v - 2.0 * a * h;
        if disc < 0.0 {
            return None;
        }
        // The two roots, computed without cancellation.
        let q = -0.5 * (v + v.signum() * disc.sqrt());
        let mut roots = [q / (0.5 * a), if q != 0.0 { h / q } else { 0.0 }];
        roots.sort_by(f64::total_cmp);
        roots.into_iter().find_map(downward_root)
    }

    /// Co-Simulation: the exact motion from `self.time` to `t_end`, events included.
    fn advance_to(&mut self, t_end: f64, log: &mut Log) {
        loop {
            if !self.released {
                if self.t_release <= t_end + TIME_EPS {
                    self.time = self.time.max(self.t_release);
                    self.released = true;
                    log.event(format!("released at t = {}", self.time));
                    continue;
                }
                self.time = t_end;
                return;
            }
            if self.resting {
                self.time = t_end;
                return;
            }
            let a = self.acceleration();
            let dt = t_end - self.time;
            if let Some(s) = self.impact_within(dt) {
                self.v += a * s;
                self.time += s;
                self.bounce(Some(log));
                continue;
            }
            self.h += self.v * dt + 0.5 * a * dt * dt;
            self.v += a * dt;
            self.time = t_end;
            return;
        }
    }
}

impl Model for BouncingBall {
    fn info() -> &'static ModelInfo {
        &INFO
    }

    fn new() -> Self {
        Self {
            time: 0.0,
            h: 1.0,
            v: 0.0,
            g: 9.81,
            e: 0.7,
            t_release: 0.2,
            u: 0.0,
            h0: 1.0,
            v_min: 0.1,
            released: false,
            resting: false,
            bounces: 0,
        }
    }

    fmi_model::scalar_accessors! {
        Float64 => get_real, set_real;
        Int32 => get_integer, set_integer;
    }

    fn enter_initialization(&mut self, start: f64, _stop: Option<f64>, _tol: Option<f64>) -> ModelResult {
        self.time = start;
        Ok(())
    }

    fn exit_initialization(&mut self, _log: &mut Log) -> ModelResult {
        if self.g.is_nan() || self.g <= 0.0 {
            return Err(ModelError::error(format!("g = {} must be positive", self.g)));
        }
        self.h = self.h0;
        self.v = 0.0;
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, log: &mut Log) -> ModelResult<StepOutcome> {
        self.time = t;
        self.advance_to(t + h, log);
        Ok(StepOutcome::completed(t + h))
    }
}

impl ContinuousModel for BouncingBall {
    fn set_time(&mut self, time: f64) -> ModelResult {
        self.time = time;
        Ok(())
    }
    fn set_continuous_states(&mut self, x: &[f64]) -> ModelResult {
        self.h = x[0];
        self.v = x[1];
        Ok(())
    }
    fn continuous_states(&self, x: &mut [f64]) -> ModelResult {
        x.copy_from_slice(&[self.h, self.v]);
        Ok(())
    }
    fn derivatives(&self, dx: &mut [f64]) -> ModelResult {
        dx[0] = self.get_real(vr::DER_H)?;
        dx[1] = self.get_real(vr::DER_V)?;
        Ok(())
    }
    fn nominals_of_continuous_states(&self, nominals: &mut [f64]) -> ModelResult {
        nominals.copy_from_slice(&[1.0, 1.0]);
        Ok(())
    }
    fn event_indicators(&self, z: &mut [f64]) -> ModelResult {
        // While held or resting nothing can cross: a constant positive indicator.
        z[0] = if self.flying() { self.h } else { 1.0 };
        Ok(())
    }
    fn update_discrete_states(&mut self, log: &mut Log) -> ModelResult<DiscreteStatesUpdate> {
        let mut update = DiscreteStatesUpdate::default();
        if !self.released && self.time >= self.t_release - TIME_EPS {
            self.released = true;
            log.event(format!("released at t = {}", self.time));
        }
        if self.flying() && self.h <= 0.0 && self.v < 0.0 {
            self.bounce(Some(log));
            update.states_changed = true;
        }
        if !self.released {
            update.next_event_time = Some(self.t_release);
        }
        Ok(update)
    }
}

impl BouncingBall {
    /// ∂unknown/∂known at the current discrete state (the model's Jacobian, entry by entry).
    fn partial(&self, unknown: u32, known: u32) -> ModelResult<f64> {
        let flying = if self.flying() { 1.0 } else { 0.0 };
        let is_unknown = matches!(unknown, vr::H | vr::DER_H | vr::DER_V);
        let is_known = matches!(known, vr::H | vr::V | vr::U);
        if !is_unknown || !is_known {
            return Err(ModelError::error(format!(
                "no partial derivative of value reference {unknown} by {known}"
            )));
        }
        Ok(match (unknown, known) {
            (vr::H, vr::H) => 1.0,
            (vr::DER_H, vr::V) | (vr::DER_V, vr::U) => flying,
            _ => 0.0,
        })
    }
}

impl Jacobian for BouncingBall {
    fn directional_derivative(
        &self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> ModelResult {
        for (out, &u) in sensitivity.iter_mut().zip(unknowns) {
            let mut sum = 0.0;
            for (&k, &dk) in knowns.iter().zip(seed) {
                sum += self.partial(u, k)? * dk;
            }
            *out = sum;
        }
        Ok(())
    }
    fn adjoint_derivative(
        &self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> ModelResult {
        for (out, &k) in sensitivity.iter_mut().zip(knowns) {
            let mut sum = 0.0;
            for (&u, &du) in unknowns.iter().zip(seed) {
                sum += du * self.partial(u, k)?;
            }
            *out = sum;
        }
        Ok(())
    }
}

/// The rendered `modelDescription.xml` (with its GUID).
pub fn model_description_xml() -> String {
    model_description::render(&INFO).expect("the bouncing ball's table is valid (unit-tested)")
}

/// The analytic bounce times up to `stop` for the default parameters' kind of run (`u = 0`):
/// the oracle the tests compare both interfaces with.
pub fn analytic_bounce_times(h0: f64, g: f64, e: f64, t_release: f64, v_min: f64, stop: f64) -> Vec<f64> {
    let v1 = (2.0 * g * h0).sqrt();
    let mut t = t_release + (2.0 * h0 / g).sqrt();
    let mut speed = v1;
    let mut times = Vec::new();
    while t <= stop {
        times.push(t);
        speed *= e;
        if speed < v_min {
            break;
        }
        t += 2.0 * speed / g;
    }
    times
}

#[cfg(test)]
mod tests {
    use super::*;
    use model_description::Causality;

    #[test]
    fn the_table_is_valid_and_offers_model_exchange() {
        let xml = model_description_xml();
        assert!(
            xml.contains("<ModelExchange modelIdentifier=\"bouncing_ball\""),
            "{xml}"
        );
        assert!(xml.contains("numberOfEventIndicators=\"1\""));
        assert!(xml.contains("providesDirectionalDerivative=\"true\""));
        assert_eq!(
            VARIABLES
                .iter()
                .filter(|v| v.causality == Causality::Output)
                .count(),
            2
        );
    }

    /// Co-Simulation in 10 ms steps meets the analytic bounce times to rounding. Seen to fail
    /// with the bounce's `-e·v` written `-v` (bounces at 0.652 and 1.555 s instead of 0.652, 1.284, 1.726 s).
    #[test]
    fn co_simulation_bounces_at_the_analytic_times() {
        let mut ball = BouncingBall::new();
        ball.enter_initialization(0.0, Some(2.0), None).unwrap();
        ball.exit_initialization(&mut Log::default()).unwrap();
        let mut log = Log::default();
        for k in 0..200 {
            ball.do_step(k as f64 * 0.01, 0.01, &mut log).unwrap();
        }
        let times: Vec<f64> = log
            .entries()
            .iter()
            .filter_map(|e| e.message.strip_prefix("bounce "))
            .map(|m| {
                m.split(" at t = ")
                    .nth(1)
                    .unwrap()
                    .split(' ')
                    .next()
                    .unwrap()
                    .parse()
                    .unwrap()
            })
            .collect();
        let expected = analytic_bounce_times(1.0, 9.81, 0.7, 0.2, 0.1, 2.0);
        assert_eq!(times.len(), expected.len(), "{times:?} vs {expected:?}");
        assert_eq!(expected.len(), 3);
        for (t, x) in times.iter().zip(&expected) {
            assert!((t - x).abs() < 1e-9, "{t} vs {x}");
        }
    }
}
