//! Numbers as a person reads them, in every table, summary and message (machine files —
//! JSON, CSV — keep full precision in SI units).
//!
//! Each figure is rounded to what it means: clearances in millimetres to 0.1 mm (the
//! exactness of the footprint clearance is far finer, the robot's sensors far coarser),
//! times in milliseconds, coordinates to the millimetre. A value that was not measured
//! (NaN, ±inf: no successful trial, no prediction) is shown as [`MISSING`], never as
//! `NaN`, `inf` or `-0.0000`, and a table that can hold one says so in a footnote.

/// What a table cell shows for a value that was not measured.
pub const MISSING: &str = "—";

/// `x` with `digits` decimals, [`MISSING`] when not finite, never `-0.0…`.
pub fn fixed(x: f64, digits: usize) -> String {
    if !x.is_finite() {
        return MISSING.to_string();
    }
    let s = format!("{x:.digits$}");
    match s.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => s,
    }
}

/// A length in metres shown in millimetres with one decimal (`0.0561` → `56.1`).
pub fn mm(metres: f64) -> String {
    fixed(metres * 1e3, 1)
}

/// A time in microseconds shown in milliseconds with one decimal (`21975` → `22.0`).
pub fn ms(micros: f64) -> String {
    fixed(micros / 1e3, 1)
}

/// A coordinate in metres to the millimetre with trailing zeros dropped
/// (`6.5291987399687965` → `6.529`, `-3.2` → `-3.2`, `0.07500000000000001` → `0.075`).
pub fn coord(x: f64) -> String {
    let s = fixed(x, 3);
    if s == MISSING || !s.contains('.') {
        return s;
    }
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

/// A point `(x, y)` in metres, each coordinate by [`coord`].
pub fn point(x: f64, y: f64) -> String {
    format!("({}, {})", coord(x), coord(y))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_nan_inf_or_negative_zero() {
        assert_eq!(fixed(f64::NAN, 4), "—");
        assert_eq!(fixed(f64::INFINITY, 1), "—");
        assert_eq!(fixed(-0.00001, 4), "0.0000");
        assert_eq!(fixed(-0.0, 2), "0.00");
        assert_eq!(fixed(-0.0051, 2), "-0.01");
        assert_eq!(mm(-0.00001), "0.0");
        assert_eq!(mm(0.0561), "56.1");
        assert_eq!(ms(21975.0), "22.0");
        assert_eq!(ms(1011635.0), "1011.6");
    }

    #[test]
    fn coordinates_to_the_millimetre() {
        assert_eq!(coord(6.5291987399687965), "6.529");
        assert_eq!(coord(-9.512548685263676), "-9.513");
        assert_eq!(coord(0.07500000000000001), "0.075");
        assert_eq!(coord(-3.2), "-3.2");
        assert_eq!(coord(2.0), "2");
        assert_eq!(coord(-0.0001), "0");
        assert_eq!(point(1.5, -0.25), "(1.5, -0.25)");
    }
}
