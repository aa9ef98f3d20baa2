//! The fault FMU ([`fault_fmu::FaultFmu`]) as an FMI 3.0 binary: the same model, the `fmi3`
//! adapter. `cargo xtask fmi3-check` builds it for x86_64-linux, x86_64-windows and
//! aarch64-linux and checks that a panic inside the model becomes `fmi3Error` with the panic's
//! message logged, and that the host can go on with a new instance.

fmi3::export_fmu!(fault_fmu::FaultFmu);
