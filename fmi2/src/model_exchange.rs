//! The Model Exchange functions of an instance (FMI 2.0 §3.2) and `fmi2GetDirectionalDerivative`
//! (both interfaces), in safe Rust: the interface check, the state table, the lengths `nx`/`nz`
//! against the table, non-finite time and states, then one call of [`ContinuousModel`] or
//! [`Jacobian`]. `ffi.rs` has turned the C arrays into slices (a NULL array with a non-zero
//! length is refused there, before anything else, as for get/set).

use fmi2_sys::*;

use crate::instance::Instance;
use crate::lifecycle::allowed;
use crate::model::{ContinuousModel, Jacobian};

/// The Model Exchange functions are `fmi_model::instance::Core`'s (the instance dereferences to
/// it), with the FMI 2.0 names and masks of `allowed::MODEL_EXCHANGE`; here only what has FMI
/// 2.0's shape: the event info, the integrator step's flags.
impl<M: ContinuousModel> Instance<M> {
    /// `fmi2NewDiscreteStates`, after `ffi.rs` refused a NULL `eventInfo`.
    pub fn new_discrete_states(&mut self, event_info: &mut fmi2EventInfo) -> fmi2Status {
        let (update, status) = match self.core.update_discrete_states() {
            Ok(done) => done,
            Err(s) => return s,
        };
        let flag = |b: bool| if b { fmi2True } else { fmi2False };
        *event_info = fmi2EventInfo {
            new_discrete_states_needed: flag(update.needs_update),
            terminate_simulation: flag(update.terminate),
            nominals_of_continuous_states_changed: flag(update.nominals_changed),
            values_of_continuous_states_changed: flag(update.states_changed),
            next_event_time_defined: flag(update.next_event_time.is_some()),
            next_event_time: update.next_event_time.unwrap_or(0.0),
        };
        status
    }

    /// `fmi2CompletedIntegratorStep`, after `ffi.rs` refused NULL out-arguments.
    pub fn completed_integrator_step(
        &mut self,
        enter_event_mode: &mut fmi2Boolean,
        terminate_simulation: &mut fmi2Boolean,
    ) -> fmi2Status {
        let (mut enter, mut terminate) = (false, false);
        let status = self.core.completed_integrator_step(&mut enter, &mut terminate);
        if status == fmi2OK {
            *enter_event_mode = if enter { fmi2True } else { fmi2False };
            *terminate_simulation = if terminate { fmi2True } else { fmi2False };
        }
        status
    }
}

impl<M: Jacobian> Instance<M> {
    /// `fmi2GetDirectionalDerivative` (both interfaces), after `ffi.rs` turned the arrays into
    /// slices: unknowns are outputs or state derivatives, knowns inputs or continuous states.
    pub fn get_directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        sensitivity: &mut [f64],
    ) -> fmi2Status {
        const F: &str = "fmi2GetDirectionalDerivative";
        if let Err(s) = self.enter(F, allowed::GET_DIRECTIONAL_DERIVATIVE) {
            return s;
        }
        if !M::info().capabilities.provides_directional_derivative {
            return self.fail(
                fmi2Error,
                &format!("{F}: not supported by this FMU (providesDirectionalDerivative=false)"),
            );
        }
        for &vr in unknowns {
            if let Err(s) = self.check_unknown(F, vr) {
                return s;
            }
        }
        for (&vr, &dv) in knowns.iter().zip(seed) {
            let var = match self.check_known(F, vr) {
                Ok(v) => v,
                Err(s) => return s,
            };
            if !dv.is_finite() {
                let m = format!("{F}: seed of known '{}' is {dv}, not finite", var.name);
                return self.fail(fmi2Error, &m);
            }
        }
        if unknowns.is_empty() {
            return fmi2OK;
        }
        match self
            .model
            .directional_derivative(unknowns, knowns, seed, sensitivity)
        {
            Ok(()) => fmi2OK,
            Err(e) => self.model_failure(F, e),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn model_exchange_masks_follow_the_standard_table() {
        use crate::lifecycle::LifecycleState::*;
        assert!(allowed::SET_CONTINUOUS_STATES.allows(ContinuousTimeMode));
        assert!(!allowed::SET_CONTINUOUS_STATES.allows(EventMode));
        assert!(allowed::NEW_DISCRETE_STATES.allows(EventMode));
        assert!(!allowed::NEW_DISCRETE_STATES.allows(ContinuousTimeMode));
        assert!(!allowed::GET_DERIVATIVES.allows(InitializationMode));
        assert!(allowed::GET_NOMINALS_OF_CONTINUOUS_STATES.allows(Instantiated));
        assert!(!allowed::SET_NON_REAL.allows(ContinuousTimeMode));
        assert!(allowed::SET_REAL.allows(ContinuousTimeMode));
    }
}
