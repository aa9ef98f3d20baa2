//! The control laws of SPEC §3.2 and §3.5, each a pure function of its inputs and its own
//! previous state, so that the sampled-data controller can evaluate a sample without
//! committing it.

pub mod differentiator;
pub mod hosmc;
pub mod pid;
pub mod sliding;

/// sgn with sgn(0) = 0 (SPEC §3.5: no boundary layer).
pub fn sgn(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// Saturation at ±u_max.
pub fn saturate(u: f64, u_max: f64) -> f64 {
    u.clamp(-u_max, u_max)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sgn_of_zero_is_zero() {
        assert_eq!(sgn(0.0), 0.0);
        assert_eq!(sgn(-0.0), 0.0);
        assert_eq!(sgn(1e-300), 1.0);
        assert_eq!(sgn(-3.0), -1.0);
    }

    #[test]
    fn saturation_is_symmetric() {
        assert_eq!(saturate(400.0, 314.16), 314.16);
        assert_eq!(saturate(-400.0, 314.16), -314.16);
        assert_eq!(saturate(12.5, 314.16), 12.5);
    }
}
