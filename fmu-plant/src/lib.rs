//! EHRA plant model (work in progress).
