//! Export of the plant FMU (work in progress).
