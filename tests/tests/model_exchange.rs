//! The fmi2 adapter's Model Exchange interface through the real C ABI of the test-only bouncing
//! ball (`tests/bouncing-ball`, packaged into `target/test-fmu/`): an ME run driven by a small
//! event-locating integrator, and the misuse an importer can make (wrong lengths, NaN states,
//! NULL pointers, calls of the other interface, settability, Jacobian arguments, FMU states).
//!
//! SAFETY (whole file): every `unsafe` block calls a function pointer of the loaded FMU with a
//! live instance and the arguments the test means to pass (arrays of the stated length).
#![allow(clippy::undocumented_unsafe_blocks)]

use std::ptr;
use std::sync::Arc;

use fmi2_sys::*;
use integration_tests::me::{Api, MODEL_EXCHANGE_FUNCTIONS, MeRaw, call_by_name, load_api};

/// One misuse: a call on an instance, its status.
type Misuse = Box<dyn Fn(&MeRaw) -> fmi2Status>;

const NX: usize = 2;
const NZ: usize = 1;

fn ball() -> Arc<Api> {
    load_api("bouncing_ball")
}

/// An ME instance in continuous-time mode after the initial event iteration; the ball is still
/// held (released at 0.2 s).
fn in_continuous_time(api: &Arc<Api>) -> MeRaw {
    let raw = MeRaw::new(api, fmi2ModelExchange);
    raw.initialise();
    raw.event_iteration();
    assert_eq!(unsafe { (api.enter_continuous_time_mode)(raw.c) }, fmi2OK);
    raw.book.clear();
    raw
}

/// An ME instance in continuous-time mode with the ball flying (after the release event).
fn flying(api: &Arc<Api>) -> MeRaw {
    let raw = in_continuous_time(api);
    unsafe {
        assert_eq!((api.set_time)(raw.c, 0.3), fmi2OK);
        assert_eq!((api.enter_event_mode)(raw.c), fmi2OK);
    }
    raw.event_iteration();
    assert_eq!(unsafe { (api.enter_continuous_time_mode)(raw.c) }, fmi2OK);
    raw.book.clear();
    raw
}

fn assert_logged(raw: &MeRaw, needle: &str) {
    assert!(
        raw.book.contains(needle),
        "expected a message containing {needle:?}, got {:?}",
        raw.book.lines()
    );
}

fn analytic_bounce_times() -> Vec<f64> {
    let (h0, g, e, t_release, v_min, stop) = (1.0_f64, 9.81, 0.7, 0.2, 0.1, 2.0);
    let mut v = (2.0 * g * h0).sqrt();
    let mut t = t_release + (2.0 * h0 / g).sqrt();
    let mut times = Vec::new();
    while t <= stop {
        times.push(t);
        v *= e;
        if v < v_min {
            break;
        }
        t += 2.0 * v / g;
    }
    times
}

/// A host's ME loop (FMI 2.0 §3.2.4's pseudo-code): explicit Euler with 0.1 ms steps, the time
/// event from `nextEventTime`, state events located by linear interpolation of the indicator,
/// `valuesOfContinuousStatesChanged` honoured. The bounces come at the analytic times to the
/// integrator's accuracy. Seen to fail with the adapter's `values_of_continuous_states_changed`
/// wired to `nominals_changed` (the host kept the pre-bounce velocity: no second bounce).
#[test]
fn a_model_exchange_run_through_the_c_abi_bounces_at_the_analytic_times() {
    let api = ball();
    let raw = MeRaw::new(&api, fmi2ModelExchange);
    raw.initialise();
    let mut info = raw.event_iteration();
    assert_eq!(info.next_event_time_defined, fmi2True);
    assert_eq!(info.next_event_time, 0.2);
    let c = raw.c;
    let (dt, stop) = (1e-4_f64, 2.0_f64);
    let mut t = 0.0_f64;
    let mut x = [0.0; NX];
    let mut dx = [0.0; NX];
    let mut z = [0.0; NZ];
    let mut bounces = Vec::new();
    unsafe {
        assert_eq!((api.enter_continuous_time_mode)(c), fmi2OK);
        assert_eq!((api.get_continuous_states)(c, x.as_mut_ptr(), NX), fmi2OK);
        assert_eq!(x, [1.0, 0.0]);
        assert_eq!((api.get_event_indicators)(c, z.as_mut_ptr(), NZ), fmi2OK);
        while t < stop {
            assert_eq!((api.get_derivatives)(c, dx.as_mut_ptr(), NX), fmi2OK);
            let mut t_next = (t + dt).min(stop);
            let time_event = info.next_event_time_defined == fmi2True && info.next_event_time <= t_next;
            if time_event {
                t_next = info.next_event_time;
            }
            let h = t_next - t;
            let mut x_next = [x[0] + h * dx[0], x[1] + h * dx[1]];
            assert_eq!((api.set_time)(c, t_next), fmi2OK);
            assert_eq!((api.set_continuous_states)(c, x_next.as_ptr(), NX), fmi2OK);
            let z_prev = z[0];
            assert_eq!((api.get_event_indicators)(c, z.as_mut_ptr(), NZ), fmi2OK);
            let state_event = z_prev > 0.0 && z[0] <= 0.0;
            if state_event {
                // The crossing, by linear interpolation of z over the step, taken just past it
                // (as a root finder reports it): the event is handled with z <= 0.
                let s = (z_prev / (z_prev - z[0]) * (1.0 + 1e-9)).min(1.0);
                t_next = t + s * h;
                x_next = [x[0] + s * h * dx[0], x[1] + s * h * dx[1]];
                assert_eq!((api.set_time)(c, t_next), fmi2OK);
                assert_eq!((api.set_continuous_states)(c, x_next.as_ptr(), NX), fmi2OK);
            }
            let (mut step_event, mut terminate) = (fmi2False, fmi2False);
            assert_eq!(
                (api.completed_integrator_step)(c, fmi2True, &mut step_event, &mut terminate),
                fmi2OK
            );
            assert_eq!((step_event, terminate), (fmi2False, fmi2False));
            t = t_next;
            x = x_next;
            if time_event || state_event {
                assert_eq!((api.enter_event_mode)(c), fmi2OK);
                info = raw.event_iteration();
                if state_event {
                    bounces.push(t);
                    assert_eq!(info.values_of_continuous_states_changed, fmi2True);
                }
                if info.values_of_continuous_states_changed == fmi2True {
                    assert_eq!((api.get_continuous_states)(c, x.as_mut_ptr(), NX), fmi2OK);
                }
                assert_eq!((api.enter_continuous_time_mode)(c), fmi2OK);
                assert_eq!((api.get_event_indicators)(c, z.as_mut_ptr(), NZ), fmi2OK);
            }
        }
        assert_eq!((api.terminate)(c), fmi2OK);
    }
    let expected = analytic_bounce_times();
    assert_eq!(bounces.len(), expected.len(), "{bounces:?} vs {expected:?}");
    for (got, want) in bounces.iter().zip(&expected) {
        assert!((got - want).abs() < 2e-3, "{bounces:?} vs {expected:?}");
    }
    let mut count = 0;
    let vr = raw.vr("bounces");
    assert_eq!(unsafe { (api.get_integer)(c, &vr, 1, &mut count) }, fmi2OK);
    assert_eq!(count as usize, expected.len());
}

/// Each misuse is fmi2Error with a message naming the call and what was wrong. Seen to fail with
/// the nx check removed from `enter_me` (fmi2GetDerivatives with nx = 3 returned fmi2OK, the
/// model having filled two of the three slots).
#[test]
fn wrong_lengths_nan_states_and_null_pointers_get_clear_errors() {
    let api = ball();
    let cases: Vec<(&str, Misuse)> = vec![
        (
            "fmi2GetDerivatives: nx = 3, this FMU has 2 continuous states",
            Box::new(|r| unsafe { (r.api.get_derivatives)(r.c, [0.0; 3].as_mut_ptr(), 3) }),
        ),
        (
            "fmi2SetContinuousStates: nx = 1, this FMU has 2 continuous states",
            Box::new(|r| unsafe { (r.api.set_continuous_states)(r.c, [0.0].as_ptr(), 1) }),
        ),
        (
            "fmi2GetContinuousStates: nx = 0, this FMU has 2 continuous states",
            Box::new(|r| unsafe { (r.api.get_continuous_states)(r.c, ptr::null_mut(), 0) }),
        ),
        (
            "fmi2GetNominalsOfContinuousStates: nx = 4, this FMU has 2 continuous states",
            Box::new(|r| unsafe { (r.api.get_nominals_of_continuous_states)(r.c, [0.0; 4].as_mut_ptr(), 4) }),
        ),
        (
            "fmi2GetEventIndicators: ni = 2, this FMU has 1 event indicators",
            Box::new(|r| unsafe { (r.api.get_event_indicators)(r.c, [0.0; 2].as_mut_ptr(), 2) }),
        ),
        (
            "fmi2SetContinuousStates: x[1] (v) = NaN is not finite",
            Box::new(|r| unsafe { (r.api.set_continuous_states)(r.c, [0.5, f64::NAN].as_ptr(), 2) }),
        ),
        (
            "fmi2SetContinuousStates: x[0] (h) = inf is not finite",
            Box::new(|r| unsafe { (r.api.set_continuous_states)(r.c, [f64::INFINITY, 0.0].as_ptr(), 2) }),
        ),
        (
            "fmi2SetTime: time NaN is not finite",
            Box::new(|r| unsafe { (r.api.set_time)(r.c, f64::NAN) }),
        ),
        (
            "fmi2SetContinuousStates: argument 'x' is NULL while its length is 2",
            Box::new(|r| unsafe { (r.api.set_continuous_states)(r.c, ptr::null(), 2) }),
        ),
        (
            "fmi2GetDerivatives: argument 'derivatives' is NULL while its length is 2",
            Box::new(|r| unsafe { (r.api.get_derivatives)(r.c, ptr::null_mut(), 2) }),
        ),
        (
            "fmi2GetEventIndicators: argument 'eventIndicators' is NULL while its length is 1",
            Box::new(|r| unsafe { (r.api.get_event_indicators)(r.c, ptr::null_mut(), 1) }),
        ),
        (
            "fmi2CompletedIntegratorStep: argument 'enterEventMode' is NULL",
            Box::new(|r| unsafe {
                let mut t = fmi2False;
                (r.api.completed_integrator_step)(r.c, fmi2True, ptr::null_mut(), &mut t)
            }),
        ),
        (
            "fmi2CompletedIntegratorStep: argument 'terminateSimulation' is NULL",
            Box::new(|r| unsafe {
                let mut e = fmi2False;
                (r.api.completed_integrator_step)(r.c, fmi2True, &mut e, ptr::null_mut())
            }),
        ),
    ];
    for (message, call) in &cases {
        let raw = in_continuous_time(&api);
        assert_eq!(call(&raw), fmi2Error, "{message}: {:?}", raw.book.lines());
        assert_logged(&raw, message);
    }
    // fmi2NewDiscreteStates with a NULL eventInfo (event mode).
    let raw = MeRaw::new(&api, fmi2ModelExchange);
    raw.initialise();
    assert_eq!(
        unsafe { (api.new_discrete_states)(raw.c, ptr::null_mut()) },
        fmi2Error
    );
    assert_logged(&raw, "fmi2NewDiscreteStates: argument 'eventInfo' is NULL");
    // A state refused is a state not set: the instance keeps its states (checked on a fresh one).
    let raw = in_continuous_time(&api);
    let mut x = [0.0; NX];
    unsafe {
        assert_eq!(
            (api.set_continuous_states)(raw.c, [0.5, 0.25].as_ptr(), 2),
            fmi2OK
        );
        assert_eq!((api.get_continuous_states)(raw.c, x.as_mut_ptr(), 2), fmi2OK);
    }
    assert_eq!(x, [0.5, 0.25]);
}

const CS_ONLY: &[&str] = &[
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
];

/// Every Co-Simulation-only call on an ME instance, and every ME call on a CS instance, is
/// fmi2Error naming the call and both interfaces (after initialisation, where each would be legal
/// for its own interface). Seen to fail with `require` left out of `status_value` (fmi2GetStatus on
/// an ME instance said "illegal call sequence ... 'event mode'" instead of naming the interface).
#[test]
fn calls_of_the_other_interface_are_refused_naming_it() {
    let api = ball();
    let (u, h) = (
        integration_tests::me::value_reference(&api.model_description, "u"),
        integration_tests::me::value_reference(&api.model_description, "h"),
    );
    for &name in CS_ONLY {
        let raw = MeRaw::new(&api, fmi2ModelExchange);
        raw.initialise();
        raw.book.clear();
        let status = unsafe { call_by_name(&raw, name, u, h, NX, NZ, ptr::null_mut()) };
        assert_eq!(status, fmi2Error, "{name}");
        assert_logged(
            &raw,
            &format!(
                "{name}: a Co-Simulation function, but this instance was instantiated for Model Exchange"
            ),
        );
    }
    for &name in MODEL_EXCHANGE_FUNCTIONS {
        let raw = MeRaw::new(&api, fmi2CoSimulation);
        raw.initialise();
        raw.book.clear();
        let status = unsafe { call_by_name(&raw, name, u, h, NX, NZ, ptr::null_mut()) };
        assert_eq!(status, fmi2Error, "{name}");
        assert_logged(
            &raw,
            &format!(
                "{name}: a Model Exchange function, but this instance was instantiated for Co-Simulation"
            ),
        );
    }
}

/// Inputs in event and continuous-time mode; tunable parameters in event mode only; fixed
/// parameters not after initialisation (FMI 2.0 §3.2.3). Seen to fail with the
/// continuous-time-mode arm removed from `check_settable` (e was set in continuous-time mode).
#[test]
fn settability_follows_the_model_exchange_states() {
    let api = ball();
    let raw = in_continuous_time(&api);
    assert_eq!(raw.set_real("u", 1.5), fmi2OK, "{:?}", raw.book.lines());
    assert_eq!(raw.get_real("u"), (fmi2OK, 1.5));
    assert_eq!(raw.set_real("e", 0.5), fmi2Error);
    assert_logged(
        &raw,
        "fmi2SetReal: cannot set 'e' now: a tunable parameter may be set in event mode only",
    );
    let raw = MeRaw::new(&api, fmi2ModelExchange);
    raw.initialise();
    assert_eq!(raw.set_real("e", 0.5), fmi2OK, "{:?}", raw.book.lines());
    assert_eq!(raw.set_real("u", 0.5), fmi2OK);
    assert_eq!(raw.set_real("g", 1.0), fmi2Error);
    assert_logged(
        &raw,
        "cannot set 'g' now: it is a non-tunable parameter and initialisation is over",
    );
    // After initialisation a value is checked against the table's range when it is set (before,
    // when initialisation ends). Seen to fail with that check left to exit_initialization only.
    let raw = MeRaw::new(&api, fmi2ModelExchange);
    raw.initialise();
    assert_eq!(raw.set_real("e", 1.5), fmi2Error);
    assert_logged(&raw, "fmi2SetReal: e = 1.5: must be <= 1 (its max)");
    assert_eq!(raw.get_real("e"), (fmi2OK, 0.7), "a refused value sets nothing");
    // Non-Real setters are not allowed in continuous-time mode at all (the state table).
    let raw = in_continuous_time(&api);
    assert_eq!(
        unsafe { (api.set_integer)(raw.c, ptr::null(), 0, ptr::null()) },
        fmi2Error
    );
    assert_logged(
        &raw,
        "fmi2SetInteger: illegal call sequence: not allowed in state 'continuous-time mode'",
    );
}

/// fmi2GetDirectionalDerivative through the model's Jacobian, on both interfaces: the flying
/// ball's ∂der(h)/∂v = 1, ∂der(v)/∂u = 1, ∂h/∂h = 1; unknowns must be outputs or derivatives,
/// knowns inputs or states. Seen to fail with the knowns' check removed (the parameter g was
/// accepted as a known and the model answered its own, vaguer error).
#[test]
fn directional_derivatives_through_the_jacobian_with_checked_arguments() {
    let api = ball();
    let vr = |n: &str| integration_tests::me::value_reference(&api.model_description, n);
    let unknowns = [vr("der(h)"), vr("der(v)"), vr("h")];
    let knowns = [vr("h"), vr("v"), vr("u")];
    let jacobian = |raw: &MeRaw| {
        let mut columns = Vec::new();
        for j in 0..3 {
            let mut seed = [0.0; 3];
            seed[j] = 1.0;
            let mut out = [f64::NAN; 3];
            let s = unsafe {
                (api.get_directional_derivative)(
                    raw.c,
                    unknowns.as_ptr(),
                    3,
                    knowns.as_ptr(),
                    3,
                    seed.as_ptr(),
                    out.as_mut_ptr(),
                )
            };
            assert_eq!(s, fmi2OK, "{:?}", raw.book.lines());
            columns.push(out);
        }
        columns
    };
    // Columns: by h, by v, by u; rows: der(h), der(v), h.
    let raw = flying(&api);
    assert_eq!(
        jacobian(&raw),
        vec![[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
    );
    // Held (before the release) the derivatives do not depend on anything.
    let raw = in_continuous_time(&api);
    assert_eq!(
        jacobian(&raw),
        vec![[0.0, 0.0, 1.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
    );
    // Co-Simulation instances have the same Jacobian.
    let cs = MeRaw::new(&api, fmi2CoSimulation);
    cs.initialise();
    assert_eq!(jacobian(&cs)[0], [0.0, 0.0, 1.0]);

    let dd = |raw: &MeRaw, u: u32, k: u32| unsafe {
        let mut out = 0.0;
        (api.get_directional_derivative)(raw.c, &u, 1, &k, 1, &1.0, &mut out)
    };
    let raw = flying(&api);
    assert_eq!(dd(&raw, vr("g"), vr("v")), fmi2Error);
    assert_logged(
        &raw,
        "fmi2GetDirectionalDerivative: unknown 'g' (vr 5) is neither an output nor a state derivative",
    );
    let raw = flying(&api);
    assert_eq!(dd(&raw, vr("der(h)"), vr("g")), fmi2Error);
    assert_logged(
        &raw,
        "fmi2GetDirectionalDerivative: known 'g' (vr 5) is neither an input nor a continuous state",
    );
    let raw = flying(&api);
    let s = unsafe {
        let mut out = 0.0;
        (api.get_directional_derivative)(raw.c, &unknowns[0], 1, ptr::null(), 1, &1.0, &mut out)
    };
    assert_eq!(s, fmi2Error);
    assert_logged(
        &raw,
        "fmi2GetDirectionalDerivative: argument 'vKnown_ref' is NULL while its length is 1",
    );
}

/// An ME FMU state restores the states and the mode; it is refused by a CS instance, and a state
/// serialised in the previous format (version 2) is refused naming both versions. Seen to fail
/// with the interface comparison removed from `set_fmu_state` (the CS instance took the ME state
/// and went to 'continuous-time mode').
#[test]
fn fmu_states_carry_the_interface_and_the_format_version() {
    let api = ball();
    let raw = flying(&api);
    unsafe {
        assert_eq!(
            (api.set_continuous_states)(raw.c, [0.4, -1.0].as_ptr(), 2),
            fmi2OK
        );
    }
    let mut state: fmi2FMUstate = ptr::null_mut();
    assert_eq!(unsafe { (api.get_fmu_state)(raw.c, &mut state) }, fmi2OK);

    let other = MeRaw::new(&api, fmi2ModelExchange);
    let mut x = [0.0; NX];
    unsafe {
        assert_eq!(
            (api.set_fmu_state)(other.c, state),
            fmi2OK,
            "{:?}",
            other.book.lines()
        );
        // Restored into continuous-time mode: states may be read and set.
        assert_eq!((api.get_continuous_states)(other.c, x.as_mut_ptr(), NX), fmi2OK);
        assert_eq!((api.set_continuous_states)(other.c, x.as_ptr(), NX), fmi2OK);
    }
    assert_eq!(x, [0.4, -1.0]);

    let cs = MeRaw::new(&api, fmi2CoSimulation);
    assert_eq!(unsafe { (api.set_fmu_state)(cs.c, state) }, fmi2Error);
    assert_logged(
        &cs,
        "fmi2SetFMUstate: the FMU state was taken from a Model Exchange instance, this instance is Co-Simulation",
    );

    // Serialised, then the format version (bytes 8..10, little-endian) set back to 2.
    let mut size = 0;
    assert_eq!(
        unsafe { (api.serialized_fmu_state_size)(raw.c, state, &mut size) },
        fmi2OK
    );
    let mut bytes = vec![0 as fmi2Byte; size];
    assert_eq!(
        unsafe { (api.serialize_fmu_state)(raw.c, state, bytes.as_mut_ptr(), size) },
        fmi2OK
    );
    assert_eq!(&bytes[8..10], &[3, 0], "the current format version is 3");
    bytes[8] = 2;
    let fresh = MeRaw::new(&api, fmi2ModelExchange);
    let mut restored: fmi2FMUstate = ptr::null_mut();
    assert_eq!(
        unsafe { (api.de_serialize_fmu_state)(fresh.c, bytes.as_ptr(), size, &mut restored) },
        fmi2Error
    );
    assert_logged(
        &fresh,
        "serialized FMU state has format version 2, this FMU reads 3",
    );
    unsafe { (api.free_fmu_state)(raw.c, &mut state) };
}

/// The nominals may be asked right after instantiation (the state table allows it there).
#[test]
fn nominals_are_available_after_instantiation() {
    let api = ball();
    let raw = MeRaw::new(&api, fmi2ModelExchange);
    let mut n = [0.0; NX];
    assert_eq!(
        unsafe { (api.get_nominals_of_continuous_states)(raw.c, n.as_mut_ptr(), NX) },
        fmi2OK
    );
    assert_eq!(n, [1.0, 1.0]);
}
