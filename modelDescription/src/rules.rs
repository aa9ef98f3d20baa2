//! The FMI 2.0 rules for causality × variability × initial (standard §2.2.7, the two tables
//! after the definition of `initial`). Both validation and rendering use them, so what is
//! rendered is always what was validated.

use crate::{Causality, Initial, Variability};

/// The cells of the standard's causality × variability table: which `initial` values a legal
/// combination allows and which one is the default. `None` means the combination is illegal.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct InitialRule {
    /// The default when `initial` is not given; `None`: the attribute must not be given.
    pub default: Option<Initial>,
    pub allowed: &'static [Initial],
}

const EXACT_ONLY: InitialRule = InitialRule {
    default: Some(Initial::Exact),
    allowed: &[Initial::Exact],
};
const CALCULATED_OR_APPROX: InitialRule = InitialRule {
    default: Some(Initial::Calculated),
    allowed: &[Initial::Approx, Initial::Calculated],
};
const ANY_INITIAL: InitialRule = InitialRule {
    default: Some(Initial::Calculated),
    allowed: &[Initial::Exact, Initial::Approx, Initial::Calculated],
};
const NO_INITIAL: InitialRule = InitialRule {
    default: None,
    allowed: &[],
};

/// The rule for a combination, or `None` if the combination itself is illegal.
pub(crate) fn initial_rule(causality: Causality, variability: Variability) -> Option<InitialRule> {
    use Causality as C;
    use Variability as V;
    match (variability, causality) {
        // Case (A) of the standard: constants are outputs or locals with initial = exact.
        (V::Constant, C::Output | C::Local) => Some(EXACT_ONLY),
        // Case (B): independent parameters are set from outside: exact.
        (V::Fixed | V::Tunable, C::Parameter) => Some(EXACT_ONLY),
        // Case (C): calculated parameters and parameter-like locals.
        (V::Fixed | V::Tunable, C::CalculatedParameter | C::Local) => Some(CALCULATED_OR_APPROX),
        // Case (D): inputs carry no initial attribute (they always have a start).
        (V::Discrete | V::Continuous, C::Input) => Some(NO_INITIAL),
        // Case (E): outputs and locals that change in time.
        (V::Discrete | V::Continuous, C::Output | C::Local) => Some(ANY_INITIAL),
        // Case (F): the independent variable (time), continuous only.
        (V::Continuous, C::Independent) => Some(NO_INITIAL),
        _ => None,
    }
}

/// The effective `initial` of a variable: the given one, else the standard's default.
pub(crate) fn effective_initial(
    causality: Causality,
    variability: Variability,
    initial: Option<Initial>,
) -> Option<Initial> {
    initial.or_else(|| initial_rule(causality, variability).and_then(|r| r.default))
}

pub(crate) fn causality_name(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::CalculatedParameter => "calculatedParameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
        Causality::Independent => "independent",
    }
}

pub(crate) fn variability_name(v: Variability) -> &'static str {
    match v {
        Variability::Constant => "constant",
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Discrete => "discrete",
        Variability::Continuous => "continuous",
    }
}

pub(crate) fn initial_name(i: Initial) -> &'static str {
    match i {
        Initial::Exact => "exact",
        Initial::Approx => "approx",
        Initial::Calculated => "calculated",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const CAUSALITIES: [Causality; 6] = [
        Causality::Parameter,
        Causality::CalculatedParameter,
        Causality::Input,
        Causality::Output,
        Causality::Local,
        Causality::Independent,
    ];
    const VARIABILITIES: [Variability; 5] = [
        Variability::Constant,
        Variability::Fixed,
        Variability::Tunable,
        Variability::Discrete,
        Variability::Continuous,
    ];

    /// The standard's causality × variability table, transcribed independently of the match above:
    /// rows are variabilities (constant, fixed, tunable, discrete, continuous), columns causalities
    /// (parameter, calculatedParameter, input, output, local, independent); '-' is illegal.
    const TABLE: [&str; 5] = ["---AA-", "BC--C-", "BC--C-", "--DEE-", "--DEEF"];

    #[test]
    fn legal_combinations_match_the_standard_table() {
        for (row, v) in VARIABILITIES.iter().enumerate() {
            for (col, c) in CAUSALITIES.iter().enumerate() {
                let cell = TABLE[row].as_bytes()[col];
                let rule = initial_rule(*c, *v);
                let expected = match cell {
                    b'-' => None,
                    b'A' | b'B' => Some(EXACT_ONLY),
                    b'C' => Some(CALCULATED_OR_APPROX),
                    b'D' | b'F' => Some(NO_INITIAL),
                    b'E' => Some(ANY_INITIAL),
                    _ => unreachable!(),
                };
                assert_eq!(
                    rule,
                    expected,
                    "{} × {}",
                    causality_name(*c),
                    variability_name(*v)
                );
            }
        }
    }

    #[test]
    fn defaults_are_allowed_values() {
        for v in VARIABILITIES {
            for c in CAUSALITIES {
                if let Some(rule) = initial_rule(c, v)
                    && let Some(d) = rule.default
                {
                    assert!(rule.allowed.contains(&d));
                }
            }
        }
    }

    #[test]
    fn output_defaults_to_calculated_and_parameter_to_exact() {
        assert_eq!(
            effective_initial(Causality::Output, Variability::Continuous, None),
            Some(Initial::Calculated)
        );
        assert_eq!(
            effective_initial(Causality::Parameter, Variability::Fixed, None),
            Some(Initial::Exact)
        );
        assert_eq!(
            effective_initial(Causality::Input, Variability::Continuous, None),
            None
        );
        assert_eq!(
            effective_initial(Causality::Output, Variability::Continuous, Some(Initial::Exact)),
            Some(Initial::Exact)
        );
    }
}
