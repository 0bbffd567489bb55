//! Numbers as a user reads them in messages: short, and for a limit,
//! rounded the safe way.

/// A number as a user would write it in a message: `1e-300` rather than
/// 300 digits, `0.25` as it is.
pub fn number(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-4..1e15).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// `v` rounded *up* to `digits` significant digits, in exponent form: a
/// smallest allowed value that is itself allowed.
pub(crate) fn number_up(v: f64, digits: i32) -> String {
    if !(v.is_finite() && v > 0.0) {
        return number(v);
    }
    let scale = 10f64.powi(v.log10().floor() as i32 - (digits - 1));
    let up = (v / scale).ceil() * scale;
    format!("{up:.prec$e}", prec = (digits - 1) as usize)
}

/// A count for a progress line: `950`, `12.3 k`, `4.56 M`.
pub fn count(n: u64) -> String {
    let v = n as f64;
    if v >= 1e6 {
        format!("{:.2} M", v / 1e6)
    } else if v >= 1e4 {
        format!("{:.1} k", v / 1e3)
    } else {
        n.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_as_written() {
        assert_eq!(number(0.25), "0.25");
        assert_eq!(number(1e-300), "1e-300");
        assert_eq!(number(0.0), "0");
        assert_eq!(number_up(0.123449, 4), "1.235e-1");
        assert_eq!(number_up(0.0, 4), "0");
    }
}
