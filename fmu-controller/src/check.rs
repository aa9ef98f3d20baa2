//! The range checks of parameter validation, each with its one message pattern
//! `NAME = VALUE: must be …` (the FMU reports it as the reason `exit_initialization` failed).

/// `value` must be finite.
pub(crate) fn finite(name: &str, value: f64) -> Result<(), String> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(format!("{name} = {value}: must be finite"))
    }
}

/// `value` must be finite and > 0.
pub(crate) fn positive(name: &str, value: f64) -> Result<(), String> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(format!("{name} = {value}: must be finite and > 0"))
    }
}

/// `value` must be finite and >= 0.
pub(crate) fn non_negative(name: &str, value: f64) -> Result<(), String> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(format!("{name} = {value}: must be finite and >= 0"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_check_names_the_value_and_the_bound() {
        assert_eq!(finite("a", f64::NAN).unwrap_err(), "a = NaN: must be finite");
        finite("a", -1e300).unwrap();
        assert_eq!(positive("b", 0.0).unwrap_err(), "b = 0: must be finite and > 0");
        assert_eq!(
            positive("b", f64::INFINITY).unwrap_err(),
            "b = inf: must be finite and > 0"
        );
        positive("b", 1e-300).unwrap();
        assert_eq!(
            non_negative("c", -0.5).unwrap_err(),
            "c = -0.5: must be finite and >= 0"
        );
        assert_eq!(
            non_negative("c", f64::NAN).unwrap_err(),
            "c = NaN: must be finite and >= 0"
        );
        non_negative("c", 0.0).unwrap();
    }
}
