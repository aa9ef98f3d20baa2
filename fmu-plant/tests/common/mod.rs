//! Helpers shared by the integration tests: an independent fixed-step classical RK4 reference
//! integrator and prescribed input signals.

#![allow(dead_code)]

use ehra_plant_model::PlantParams;
use ehra_plant_model::dynamics::{Inputs, State, rhs};

/// Classical RK4 with a fixed step `dt`, a different method from the plant's adaptive
/// Dormand–Prince, used as the reference solution.
pub fn rk4(x: &mut State, inputs: &Inputs, p: &PlantParams, h: f64, substeps: u32) {
    let dt = h / f64::from(substeps);
    let f = |y: &State| rhs(y, inputs, p);
    for _ in 0..substeps {
        let k1 = f(x);
        let k2 = f(&std::array::from_fn(|i| x[i] + 0.5 * dt * k1[i]));
        let k3 = f(&std::array::from_fn(|i| x[i] + 0.5 * dt * k2[i]));
        let k4 = f(&std::array::from_fn(|i| x[i] + dt * k3[i]));
        for i in 0..4 {
            x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
}

/// A square wave of full pump speed ±u_max. The positive part lasts `duty` of each period and
/// is centred on t = 0 (so θ swings around its start); a duty above ½ compensates the
/// payload's sinking.
pub fn square_pump_speed(t: f64, period: f64, u_max: f64, duty: f64) -> f64 {
    let phase = (t / period).rem_euclid(1.0);
    if phase < duty / 2.0 || phase >= 1.0 - duty / 2.0 {
        u_max
    } else {
        -u_max
    }
}
