//! Numbers formatted like C++ streams do by default (`%g` with 6 significant digits), as
//! Xface's writers print them: `0.3`, `-0.0154467`, `69`, `1e-05`; and the fixed-point
//! numbers with trailing zeros trimmed that the rig JSON forms write ([`push_trimmed`]).

use std::fmt::Write as _;

/// Formats `v` like C's `%g` with 6 significant digits.
pub fn format_g6(v: f32) -> String {
    format_g(f64::from(v), 6)
}

/// Formats `v` like `%g` when that reads back as the same `f32` (so typical values look
/// as Xface writes them), and in the shortest exact decimal form otherwise: never loses a
/// value.
pub fn format_exact_g6(v: f32) -> String {
    let g = format_g6(v);
    if g.parse::<f32>().is_ok_and(|back| back == v) {
        g
    } else {
        format!("{v}")
    }
}

/// Formats `v` like C's `%.{precision}g`.
pub fn format_g(v: f64, precision: usize) -> String {
    if v == 0.0 {
        return if v.is_sign_negative() {
            "-0".to_owned()
        } else {
            "0".to_owned()
        };
    }
    if !v.is_finite() {
        return if v.is_nan() {
            "nan".to_owned()
        } else if v > 0.0 {
            "inf".to_owned()
        } else {
            "-inf".to_owned()
        };
    }
    let p = precision.max(1);
    // The exponent after rounding to p significant digits decides the style, as in C.
    let sci = format!("{:.*e}", p - 1, v);
    let (mantissa, exp) = sci.split_once('e').unwrap_or((&sci, "0"));
    let exp: i32 = exp.parse().unwrap_or(0);
    if exp < -4 || exp >= p as i32 {
        let mantissa = trim_zeros(mantissa);
        let sign = if exp < 0 { '-' } else { '+' };
        format!("{mantissa}e{sign}{:02}", exp.unsigned_abs())
    } else {
        let decimals = (p as i32 - 1 - exp).max(0) as usize;
        trim_zeros(&format!("{v:.decimals$}")).to_owned()
    }
}

/// Appends `v` with at most `decimals` decimals and no trailing zeros to `out`, without
/// allocating: `0.25`, `1`, `0` for `-0` (and for anything that rounds to it), `0` for a
/// value that is not finite.
pub fn push_trimmed(out: &mut String, v: f64, decimals: usize) {
    let v = if v.is_finite() { v + 0.0 } else { 0.0 };
    let start = out.len();
    let _ = write!(out, "{v:.decimals$}");
    let kept = trim_zeros(&out[start..]).len();
    out.truncate(start + kept);
    if &out[start..] == "-0" {
        out.truncate(start);
        out.push('0');
    }
}

fn trim_zeros(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_c_printf_g() {
        let cases: [(f64, &str); 14] = [
            (0.3, "0.3"),
            (-0.1, "-0.1"),
            (0.407589, "0.407589"),
            (-0.0154467, "-0.0154467"),
            (69.0, "69"),
            (1e-5, "1e-05"),
            (-659.0, "-659"),
            (35.3143, "35.3143"),
            (123456.0, "123456"),
            (1234567.0, "1.23457e+06"),
            (0.0001, "0.0001"),
            (0.00001234, "1.234e-05"),
            (999999.5, "1e+06"),
            (2.5, "2.5"),
        ];
        for (v, want) in cases {
            assert_eq!(format_g(v, 6), want, "{v}");
        }
        assert_eq!(format_g6(0.407589f32), "0.407589");
        assert_eq!(format_g6(5.66434f32), "5.66434");
        assert_eq!(format_g6(-33.8f32), "-33.8");
        assert_eq!(format_exact_g6(0.3), "0.3");
        assert_eq!(format_exact_g6(1e-5), "1e-05");
        let awkward = 0.12345679f32;
        assert_eq!(format_exact_g6(awkward).parse::<f32>(), Ok(awkward));
    }

    #[test]
    fn trimmed_numbers_drop_trailing_zeros_and_negative_zero() {
        for (v, decimals, want) in [
            (0.25, 6, "0.25"),
            (1.0, 6, "1"),
            (25.0, 6, "25"),
            (100.0, 0, "100"),
            (-0.0, 6, "0"),
            (-0.000_000_1, 6, "0"),
            (-0.5, 6, "-0.5"),
            (1.234_567_89, 6, "1.234568"),
            (f64::NAN, 6, "0"),
            (f64::INFINITY, 6, "0"),
        ] {
            let mut out = String::from("x");
            push_trimmed(&mut out, v, decimals);
            assert_eq!(out, format!("x{want}"), "{v}");
        }
    }
}
