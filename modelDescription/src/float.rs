//! Doubles written so that they round-trip and read well: Rust's shortest round-trip digits, in a
//! lexical form `xs:double` accepts. Small and large magnitudes use an exponent (`1e-7`, not
//! `0.0000001`; `1.5e9`, not `1500000000`), ordinary ones plain decimals (`0.01`, `-1`, `314.16`).
//! Non-finite values use the XML Schema spellings `INF`, `-INF` and `NaN`.

/// Magnitudes in `[PLAIN_MIN, PLAIN_MAX)` are written without an exponent.
const PLAIN_MIN: f64 = 1e-3;
const PLAIN_MAX: f64 = 1e7;

/// Formats `x` as an `xs:double` literal that parses back to exactly `x`.
pub fn xs_double(x: f64) -> String {
    if x.is_nan() {
        return "NaN".to_owned();
    }
    if x.is_infinite() {
        return if x > 0.0 { "INF" } else { "-INF" }.to_owned();
    }
    let magnitude = x.abs();
    if x == 0.0 || (PLAIN_MIN..PLAIN_MAX).contains(&magnitude) {
        // `{}` prints the shortest digits that round-trip, never with an exponent; `-0` stays `-0`.
        format!("{x}")
    } else {
        // `{:e}` prints the shortest round-trip mantissa: `1e-7`, `1.5e9`, `-4.3831e-6`.
        format!("{x:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::xs_double;

    /// The `xs:double` lexical space (XML Schema 1.0 §3.2.5), checked by hand rather than by regex.
    fn is_xs_double(s: &str) -> bool {
        if matches!(s, "INF" | "-INF" | "NaN") {
            return true;
        }
        let s = s.strip_prefix(['+', '-']).unwrap_or(s);
        let (mantissa, exponent) = match s.find(['e', 'E']) {
            Some(i) => (&s[..i], Some(&s[i + 1..])),
            None => (s, None),
        };
        let (int, frac) = match mantissa.split_once('.') {
            Some((i, f)) => (i, f),
            None => (mantissa, ""),
        };
        let digits = |t: &str| t.bytes().all(|b| b.is_ascii_digit());
        let mantissa_ok = digits(int) && digits(frac) && !(int.is_empty() && frac.is_empty());
        let exponent_ok = exponent.is_none_or(|e| {
            let e = e.strip_prefix(['+', '-']).unwrap_or(e);
            !e.is_empty() && digits(e)
        });
        mantissa_ok && exponent_ok
    }

    fn parse_back(s: &str) -> f64 {
        match s {
            "INF" => f64::INFINITY,
            "-INF" => f64::NEG_INFINITY,
            "NaN" => f64::NAN,
            _ => s.parse().unwrap(),
        }
    }

    #[test]
    fn spellings_from_the_brief() {
        assert_eq!(xs_double(1e-7), "1e-7");
        assert_eq!(xs_double(1.5e9), "1.5e9");
        assert_eq!(xs_double(0.01), "0.01");
        assert_eq!(xs_double(-1.0), "-1");
        assert_eq!(xs_double(0.0), "0");
        assert_eq!(xs_double(f64::INFINITY), "INF");
        assert_eq!(xs_double(f64::NEG_INFINITY), "-INF");
        assert_eq!(xs_double(f64::NAN), "NaN");
        assert_eq!(xs_double(314.16), "314.16");
        assert_eq!(xs_double(4.3831e-6), "4.3831e-6");
        assert_eq!(xs_double(1.6667e-12), "1.6667e-12");
        assert_eq!(xs_double(1e7), "1e7");
        assert_eq!(xs_double(3e4), "30000");
    }

    #[test]
    fn round_trips_bit_for_bit_and_is_lexically_valid() {
        // A deterministic spread over many magnitudes and mantissas, plus the edge cases.
        let mut values = vec![
            f64::MIN_POSITIVE,
            f64::MAX,
            f64::MIN,
            f64::EPSILON,
            5e-324,
            -0.0,
            0.1 + 0.2,
            1.0 / 3.0,
            std::f64::consts::PI,
            9_999_999.999_999_998,
            0.000_999_999_999_999_999_9,
        ];
        let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
        for _ in 0..20_000 {
            // splitmix64: random bit patterns cover every exponent.
            state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^= z >> 31;
            let x = f64::from_bits(z);
            if x.is_finite() {
                values.push(x);
            }
        }
        for x in values {
            let s = xs_double(x);
            assert!(is_xs_double(&s), "{s} is not an xs:double literal");
            assert_eq!(parse_back(&s).to_bits(), x.to_bits(), "{x:?} written as {s}");
        }
    }

    #[test]
    fn the_lexical_checker_itself_rejects_bad_forms() {
        for bad in ["", "1e", "e5", "inf", "Infinity", "1.5e9.0", "--1", "0x10", "1,5"] {
            assert!(!is_xs_double(bad), "{bad:?} accepted");
        }
    }
}
