//! EHRA controllers (work in progress).
