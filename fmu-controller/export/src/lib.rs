//! The `ehra_controller` shared library: the four EHRA controllers exported as an FMI 2.0
//! Co-Simulation FMU. Everything below is emitted by the shim; the laws live in
//! `ehra-controller-model`.

fmi2::export_fmu!(ehra_controller_model::ControllerFmu);
