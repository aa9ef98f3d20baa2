//! The plant's Model Exchange side, at the model API (`ContinuousModel`, `Jacobian`): the end
//! stops as state events with the regime held between them, the sensor clock as time events,
//! and a whole ME run — integrated by a fixed-step RK4 written here, events handled as an
//! importer does — against the Co-Simulation run of the same input history.

use ehra_plant_model::PlantFmu;
use ehra_plant_model::variables::{INFO, vr};
use fmi_model::{ContinuousModel, Jacobian, Log, Model, OneValue};
use model_description::{Causality, VarType};

fn initialised(configure: impl FnOnce(&mut PlantFmu)) -> PlantFmu {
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
    configure(&mut m);
    m.enter_initialization(0.0, None, None).unwrap();
    m.exit_initialization(&mut Log::default()).unwrap();
    m
}

fn derivatives(m: &PlantFmu) -> [f64; 4] {
    let mut dx = [0.0; 4];
    m.derivatives(&mut dx).unwrap();
    dx
}

fn theta_max() -> f64 {
    initialised(|_| {}).get_real(vr::THETA_MAX).unwrap()
}

/// Past +θ_max without an event the regime stays free (smooth right-hand side); the event
/// iteration switches it, and the end stop's torque appears in ω̇. Leaving is the same.
#[test]
fn the_end_stop_regime_changes_only_at_events() {
    let mut m = initialised(|_| {});
    let limit = theta_max();
    let inside = [limit - 1e-3, 0.0, 1e6, 1e6];
    let beyond = [limit + 1e-3, 0.0, 1e6, 1e6];
    m.set_continuous_states(&inside).unwrap();
    let mut z = [0.0; 2];
    m.event_indicators(&mut z).unwrap();
    assert!(z[0] < 0.0 && z[1] > 0.0, "{z:?}");
    let free = derivatives(&m)[1];
    m.set_continuous_states(&beyond).unwrap();
    m.event_indicators(&mut z).unwrap();
    assert!(z[0] > 0.0, "the upper stop's indicator changed sign: {z:?}");
    // No event yet: no stop torque, ω̇ is that of a free shaft at these pressures.
    assert_eq!(derivatives(&m)[1], free);
    m.enter_event_mode().unwrap();
    m.update_discrete_states(&mut Log::default()).unwrap();
    let k_es = m.get_real(vr::K_ES).unwrap();
    let j = m.get_real(vr::J).unwrap();
    let pushed = derivatives(&m)[1];
    assert!(
        (pushed - (free - k_es * 1e-3 / j)).abs() < 1e-9 * pushed.abs(),
        "{pushed} vs {free}"
    );
    // Back inside: the stop's spring continues (it pulls) until the event ends the contact.
    m.set_continuous_states(&inside).unwrap();
    assert!(derivatives(&m)[1] > free);
    m.update_discrete_states(&mut Log::default()).unwrap();
    assert_eq!(derivatives(&m)[1], free);
}

/// The sensor samples are time events at k·sensor_period; an event iteration at a later time
/// takes every sample that is due, so the noise sequence does not depend on the importer.
#[test]
fn sensor_samples_are_time_events() {
    let mut m = initialised(|m| m.set_real(vr::SENSOR_PERIOD, 0.01).unwrap());
    let mut log = Log::default();
    let first = m.update_discrete_states(&mut log).unwrap();
    assert_eq!(first.next_event_time, Some(0.01));
    let p1_meas = |m: &PlantFmu| m.get_real(vr::P1_MEAS).unwrap();
    let at_start = p1_meas(&m);
    m.set_time(0.005).unwrap();
    assert_eq!(
        m.update_discrete_states(&mut log).unwrap().next_event_time,
        Some(0.01)
    );
    assert_eq!(p1_meas(&m), at_start, "no sample before its instant");
    m.set_time(0.01).unwrap();
    assert_eq!(
        m.update_discrete_states(&mut log).unwrap().next_event_time,
        Some(0.02)
    );
    assert_ne!(p1_meas(&m), at_start, "a new noise draw at 10 ms");
    // An importer that steps past two instants gets both draws, the last one shown.
    let mut skipped = m.clone();
    skipped.set_time(0.035).unwrap();
    assert_eq!(
        skipped.update_discrete_states(&mut log).unwrap().next_event_time,
        Some(0.04)
    );
    m.set_time(0.02).unwrap();
    m.update_discrete_states(&mut log).unwrap();
    m.set_time(0.03).unwrap();
    m.update_discrete_states(&mut log).unwrap();
    assert_eq!(p1_meas(&skipped), p1_meas(&m));
}

/// `(θ, ω, P1, P2, θ_meas, P1_meas)` at each 10 ms instant of a 3 s run of `pump(k)`, held over
/// the k-th 10 ms interval, with a payload that is released at 1.5 s.
type Trace = Vec<[f64; 6]>;

fn pump(k: usize) -> f64 {
    300.0 * (k as f64 * 0.01 * 2.1).sin()
}

fn force(k: usize) -> f64 {
    if k < 150 { 400.0 } else { 0.0 }
}

fn row(m: &PlantFmu) -> [f64; 6] {
    let get = |vr| m.get_real(vr).unwrap();
    [
        get(vr::THETA),
        get(vr::OMEGA),
        get(vr::P1),
        get(vr::P2),
        get(vr::THETA_MEAS),
        get(vr::P1_MEAS),
    ]
}

fn noisy(m: &mut PlantFmu) {
    m.set_real(vr::SIGMA_THETA, 1e-4).unwrap();
}

fn co_simulation() -> Trace {
    let mut m = initialised(|m| {
        noisy(m);
        // Tight enough to be a reference for the RK4 run below.
        m.set_real(vr::SOLVER_REL_TOL, 1e-12).unwrap();
        m.set_real(vr::SOLVER_ABS_TOL_P, 1e-6).unwrap();
        m.set_real(vr::SOLVER_ABS_TOL_THETA, 1e-13).unwrap();
        m.set_real(vr::SOLVER_ABS_TOL_OMEGA, 1e-12).unwrap();
    });
    (0..300)
        .map(|k| {
            m.set_real(vr::PUMP_SPEED_CMD, pump(k)).unwrap();
            m.set_real(vr::PAYLOAD_FORCE, force(k)).unwrap();
            m.do_step(k as f64 * 0.01, 0.01, &mut Log::default()).unwrap();
            row(&m)
        })
        .collect()
}

/// One classic RK4 step of size `h` from `(t, x)`.
fn rk4(m: &mut PlantFmu, t: f64, x: &[f64; 4], h: f64) -> [f64; 4] {
    let mut f = |t: f64, y: &[f64; 4]| {
        m.set_time(t).unwrap();
        m.set_continuous_states(y).unwrap();
        derivatives(m)
    };
    let k1 = f(t, x);
    let k2 = f(t + h / 2.0, &std::array::from_fn(|j| x[j] + h / 2.0 * k1[j]));
    let k3 = f(t + h / 2.0, &std::array::from_fn(|j| x[j] + h / 2.0 * k2[j]));
    let k4 = f(t + h, &std::array::from_fn(|j| x[j] + h * k3[j]));
    std::array::from_fn(|j| x[j] + h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]))
}

fn indicators(m: &mut PlantFmu, t: f64, x: &[f64; 4]) -> [f64; 2] {
    m.set_time(t).unwrap();
    m.set_continuous_states(x).unwrap();
    let mut z = [0.0; 2];
    m.event_indicators(&mut z).unwrap();
    z
}

/// Model Exchange driven as an importer drives it: inputs set at the time events, classic RK4
/// at a fixed 20 µs step between them (stable and far more accurate than needed: the fastest
/// mode, with a relief valve open, is about −1e4 s⁻¹), state events located by bisection of the
/// step to 1e-12 s, an event iteration at each event. Returns the trace and the state events.
fn model_exchange() -> (Trace, Vec<f64>) {
    let mut m = initialised(noisy);
    let mut log = Log::default();
    let mut next = m
        .update_discrete_states(&mut log)
        .unwrap()
        .next_event_time
        .unwrap();
    let mut x = [0.0; 4];
    m.continuous_states(&mut x).unwrap();
    let (mut trace, mut events) = (Vec::new(), Vec::new());
    let mut t = 0.0;
    for k in 0..300 {
        m.set_real(vr::PUMP_SPEED_CMD, pump(k)).unwrap();
        m.set_real(vr::PAYLOAD_FORCE, force(k)).unwrap();
        while next - t > 1e-13 {
            let h = (next - t).min(2e-5);
            let z0 = indicators(&mut m, t, &x);
            let mut x1 = rk4(&mut m, t, &x, h);
            let z1 = indicators(&mut m, t + h, &x1);
            let crossed = |z: [f64; 2]| (0..2).any(|i| (z0[i] > 0.0) != (z[i] > 0.0));
            let mut step = h;
            if crossed(z1) {
                let (mut lo, mut hi) = (0.0, h);
                while hi - lo > 1e-12 {
                    let mid = 0.5 * (lo + hi);
                    let xm = rk4(&mut m, t, &x, mid);
                    if crossed(indicators(&mut m, t + mid, &xm)) {
                        hi = mid
                    } else {
                        lo = mid
                    }
                }
                step = hi;
                x1 = rk4(&mut m, t, &x, hi);
            }
            t += step;
            x = x1;
            if crossed(z1) {
                m.set_time(t).unwrap();
                m.set_continuous_states(&x).unwrap();
                m.enter_event_mode().unwrap();
                m.update_discrete_states(&mut log).unwrap();
                events.push(t);
            }
        }
        t = next;
        m.set_time(next).unwrap();
        m.set_continuous_states(&x).unwrap();
        m.enter_event_mode().unwrap();
        next = m
            .update_discrete_states(&mut log)
            .unwrap()
            .next_event_time
            .unwrap();
        trace.push(row(&m));
    }
    (trace, events)
}

/// Seen to fail with the state events not located (the regime switched only at the next time
/// event): θ_meas then differs at 0.92 s, inside the upper stop.
#[test]
fn model_exchange_reproduces_co_simulation() {
    let cs = co_simulation();
    let (me, events) = model_exchange();
    // The pump drives the shaft into the upper stop and out again.
    assert!(events.len() >= 2, "state events at {events:?}");
    let mut max = [0.0_f64; 4];
    for (k, (a, b)) in cs.iter().zip(&me).enumerate() {
        for j in 0..4 {
            max[j] = max[j].max((a[j] - b[j]).abs());
        }
        assert_eq!(a[4], b[4], "θ_meas at t = {}", (k + 1) as f64 * 0.01);
        assert!(
            (a[5] - b[5]).abs() < 1.0,
            "P1_meas at t = {}: {} vs {}",
            (k + 1) as f64 * 0.01,
            a[5],
            b[5]
        );
    }
    assert!(max[0] < 1e-8 && max[1] < 1e-6, "θ, ω differ by {max:?}");
    assert!(max[2] < 1.0 && max[3] < 1.0, "pressures differ by {max:?}");
    // The run moved: the payload release and the pump swing the shaft by more than a radian.
    let swing = cs.iter().map(|r| r[0]).fold(f64::NEG_INFINITY, f64::max)
        - cs.iter().map(|r| r[0]).fold(f64::INFINITY, f64::min);
    assert!(swing > 0.5, "θ range {swing}");
}

/// The full 4×4 state Jacobian through directional derivatives (one seed per state) equals the
/// adjoint derivatives (one seed per derivative) transposed, and knowns outside the states and
/// inputs are refused by name.
#[test]
fn directional_and_adjoint_derivatives_agree() {
    let m = initialised(|m| m.set_real(vr::PUMP_SPEED_CMD, 120.0).unwrap());
    let ders = [vr::DER_THETA, vr::DER_OMEGA, vr::DER_P1, vr::DER_P2];
    let states = [vr::THETA, vr::OMEGA, vr::P1, vr::P2];
    let mut forward = [[0.0; 4]; 4];
    for (j, &s) in states.iter().enumerate() {
        let mut column = [0.0; 4];
        m.directional_derivative(&ders, &[s], &[1.0], &mut column)
            .unwrap();
        for i in 0..4 {
            forward[i][j] = column[i];
        }
    }
    for (i, &d) in ders.iter().enumerate() {
        let mut row = [0.0; 4];
        m.adjoint_derivative(&[d], &states, &[1.0], &mut row).unwrap();
        assert_eq!(row, forward[i], "row {i}");
    }
    assert_eq!(forward[0], [0.0, 1.0, 0.0, 0.0], "θ̇ = ω");
    // The Jacobian is cached per point: a new state (or input) gives the new point's values,
    // those of a fresh instance there. Seen to fail with the cache not emptied by
    // set_continuous_states.
    let mut moved = m.clone();
    let x = [1.2, -0.4, 9.99e6, 2e5];
    moved.set_real(vr::PUMP_SPEED_CMD, -60.0).unwrap();
    // Evaluated (and cached) at the old state, then the state moves.
    moved
        .directional_derivative(&ders, &[vr::P1], &[1.0], &mut [0.0; 4])
        .unwrap();
    moved.set_continuous_states(&x).unwrap();
    let mut fresh = initialised(|m| m.set_real(vr::PUMP_SPEED_CMD, -60.0).unwrap());
    fresh.set_continuous_states(&x).unwrap();
    let (mut a, mut b) = ([0.0; 4], [0.0; 4]);
    moved
        .directional_derivative(&ders, &[vr::P1, vr::PUMP_SPEED_CMD], &[1.0, 1.0], &mut a)
        .unwrap();
    fresh
        .directional_derivative(&ders, &[vr::P1, vr::PUMP_SPEED_CMD], &[1.0, 1.0], &mut b)
        .unwrap();
    assert_eq!(a, b);
    let mut before = [0.0; 4];
    m.directional_derivative(&ders, &[vr::P1, vr::PUMP_SPEED_CMD], &[1.0, 1.0], &mut before)
        .unwrap();
    assert_ne!(a, before, "the Jacobian moved with the state");
    let err = m
        .directional_derivative(&ders, &[vr::K_ES], &[1.0], &mut [0.0; 4])
        .unwrap_err();
    assert!(
        err.message
            .contains("value reference 124 is not a continuous state or input"),
        "{err}"
    );
}

/// The table's state derivatives and FMI 3.0 event-indicator variables read what
/// `ContinuousModel` gives, through their `get(…)` bindings. Seen to fail with the bindings of
/// `der(omega)` and `der(p1)` swapped in `src/variables.rs`, and with the event indicators'
/// indices swapped.
#[test]
fn derivative_and_event_indicator_variables_are_bound_to_the_model() {
    let mut m = initialised(|_| {});
    m.set_continuous_states(&[0.3, 0.2, 2e6, 1e6]).unwrap();
    let dx = derivatives(&m);
    let der = [vr::DER_THETA, vr::DER_OMEGA, vr::DER_P1, vr::DER_P2];
    let mut read = [0.0; 4];
    m.get_float64(&der, &mut read).unwrap();
    assert_eq!(read, dx);
    let mut z = [0.0; 2];
    m.event_indicators(&mut z).unwrap();
    let mut read = [0.0; 2];
    m.get_float64(&[vr::EI_UPPER_STOP, vr::EI_LOWER_STOP], &mut read)
        .unwrap();
    assert_eq!(read, z);
    assert_ne!(z[0], z[1]);
}
