//! Export of the controller FMU (work in progress).
