//! How the commands write a float in their CSV and text: its shortest exact form
//! ([`format_float`]). Below every command and table that prints one (`parakin swing`'s
//! CSV, the workspace maps' CSV and labels), and knowing none of them.

/// A float for the CSV: its shortest exact form, in exponent notation when that is shorter
/// (|v| < 1e-5 or ≥ 1e16); −0 as 0.
pub fn format_float(v: f64) -> String {
    let v = v + 0.0;
    if v != 0.0 && v.is_finite() && !(1e-5..1e16).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floats_are_short_and_exact() {
        for v in [
            0.0,
            -0.0,
            0.3,
            -23.76268695735409,
            2.0410779985789222e-17,
            1e-5,
            9.9e-6,
            1e300,
        ] {
            let text = format_float(v);
            assert_eq!(text.parse::<f64>().ok(), Some(v + 0.0), "{v} as {text}");
            assert!(!text.starts_with("-0") || v != 0.0, "{text}");
        }
        assert_eq!(format_float(-0.0), "0");
        assert_eq!(
            format_float(2.0410779985789222e-17),
            "2.0410779985789222e-17"
        );
        assert_eq!(format_float(16.0), "16");
    }
}
