//! The paper's closed loop S1 (sine 0.1 Hz, 10 ms) through the C ABI of the packaged `.so`
//! (dlopen), with the plant's and the controller's calls separable so that each can be timed
//! alone (`benches/fmu_step.rs`, `src/bin/step_worst_case.rs`). Restarts (reset + initialise)
//! every [`STEPS`] steps, i.e. after each 20 s run.

use fmi2_sys::*;

use crate::raw::{Raw, load};

/// The communication step in s.
pub const H: f64 = 0.01;
/// Steps of one run (20 s).
pub const STEPS: usize = 2000;

/// A closed loop whose plant or controller calls can be timed separately.
pub struct Loop {
    pub plant: Raw,
    pub controller: Raw,
    /// plant.theta_meas, controller.theta_meas, controller.pump_speed_cmd, plant.pump_speed_cmd
    vr: [u32; 4],
    law: i32,
    /// The step within the current run.
    pub k: usize,
}

impl Loop {
    /// The loop with control law `law` (1 PID … 4 HOSMC + EHGO), initialised.
    pub fn new(law: i32) -> Self {
        let plant = Raw::new(&load("ehra_plant"));
        let controller = Raw::new(&load("ehra_controller"));
        plant.initialise();
        controller.initialise_with(&[], &[("controller", law)], &[]);
        let vr = [
            plant.vr("theta_meas"),
            controller.vr("theta_meas"),
            controller.vr("pump_speed_cmd"),
            plant.vr("pump_speed_cmd"),
        ];
        Self {
            plant,
            controller,
            vr,
            law,
            k: 0,
        }
    }

    /// After [`STEPS`] steps: reset and initialise both FMUs again (a new 20 s run).
    pub fn restart_if_done(&mut self) {
        if self.k == STEPS {
            assert_eq!(self.plant.reset(), fmi2OK);
            assert_eq!(self.controller.reset(), fmi2OK);
            self.plant.initialise();
            self.controller
                .initialise_with(&[], &[("controller", self.law)], &[]);
            self.k = 0;
        }
    }

    /// Controller sample: set y, get u, step. Returns u.
    pub fn controller_sample(&mut self) -> f64 {
        let (c, lib) = (self.controller.c, self.controller.lib());
        let mut y = 0.0;
        let mut u = 0.0;
        // SAFETY: live instances, one value reference and one value each.
        unsafe {
            (self.plant.lib().get_real)(self.plant.c, &self.vr[0], 1, &mut y);
            (lib.set_real)(c, &self.vr[1], 1, &y);
            (lib.get_real)(c, &self.vr[2], 1, &mut u);
            assert_eq!((lib.do_step)(c, self.k as f64 * H, H, fmi2True), fmi2OK);
        }
        u
    }

    /// The controller's command to the plant.
    pub fn plant_input(&mut self, u: f64) {
        // SAFETY: live instance, one value reference and one value.
        let s = unsafe { (self.plant.lib().set_real)(self.plant.c, &self.vr[3], 1, &u) };
        assert_eq!(s, fmi2OK);
    }

    /// One 10 ms fmi2DoStep of the plant.
    pub fn plant_step(&mut self) {
        // SAFETY: live instance.
        let s = unsafe { (self.plant.lib().do_step)(self.plant.c, self.k as f64 * H, H, fmi2True) };
        assert_eq!(s, fmi2OK);
    }
}
