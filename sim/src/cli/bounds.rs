//! The bounds of the command line's numeric options, and their parsers: every
//! value is refused at parsing, naming the option (clap adds it) and the limit,
//! before anything is planned or allocated.

use super::args::finite;
use stride_core::model::MAX_APEX_COMPONENT;

pub use stride_sim::limits::{
    MAX_BODY_RADIUS, MAX_DEPTH_WEIGHT, MAX_SLIP_SLOPE, MAX_STEPS, MAX_TOLERANCE,
};

/// A finite number in `[lo, hi]`.
pub fn within(s: &str, lo: f64, hi: f64) -> Result<f64, String> {
    let v = finite(s)?;
    if !(lo..=hi).contains(&v) {
        return Err(format!(
            "'{s}' is out of range: expected a number in [{lo}, {hi}]"
        ));
    }
    Ok(v)
}

/// A finite number in `(0, hi]`.
pub fn positive_up_to(s: &str, hi: f64) -> Result<f64, String> {
    let v = within(s, 0.0, hi)?;
    if v == 0.0 {
        return Err(format!("'{s}': expected a positive number, in (0, {hi}]"));
    }
    Ok(v)
}

/// A tolerance or distance in `[0, MAX_TOLERANCE]`.
pub fn tolerance(s: &str) -> Result<f64, String> {
    within(s, 0.0, MAX_TOLERANCE)
}

/// `--wind-bound`: `[0, MAX_WIND]` m/s², the largest wind a run takes.
pub fn wind_bound(s: &str) -> Result<f64, String> {
    within(s, 0.0, stride_sim::noise::MAX_WIND)
}

/// A gain in `[0, 1]`.
pub fn unit(s: &str) -> Result<f64, String> {
    within(s, 0.0, 1.0)
}

/// A position, height or speed: at most [`MAX_APEX_COMPONENT`] in magnitude.
pub fn coordinate(s: &str) -> Result<f64, String> {
    within(s, -MAX_APEX_COMPONENT, MAX_APEX_COMPONENT)
}

/// `--body-radius`: `[0, MAX_BODY_RADIUS]`.
pub fn body_radius(s: &str) -> Result<f64, String> {
    within(s, 0.0, MAX_BODY_RADIUS)
}

/// `--depth-weight`: at most [`MAX_DEPTH_WEIGHT`] in magnitude.
pub fn depth_weight(s: &str) -> Result<f64, String> {
    within(s, -MAX_DEPTH_WEIGHT, MAX_DEPTH_WEIGHT)
}

/// A whole number in `[lo, hi]`.
pub fn count(s: &str, lo: usize, hi: usize) -> Result<usize, String> {
    let n: usize = s
        .trim()
        .parse()
        .map_err(|_| format!("'{s}' is not a whole number ≥ 0"))?;
    if !(lo..=hi).contains(&n) {
        return Err(format!("'{s}' is out of range: expected {lo}..={hi}"));
    }
    Ok(n)
}

/// `--max-steps`: `1..=MAX_STEPS`.
pub fn steps(s: &str) -> Result<usize, String> {
    count(s, 1, MAX_STEPS)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// Whatever the number, `within` returns it exactly when it is in range,
        /// and otherwise an error that names the range.
        #[test]
        fn within_accepts_exactly_the_range(v in prop::num::f64::ANY, lo in -10.0..0.0f64, hi in 0.0..10.0f64) {
            let s = format!("{v:e}");
            match within(&s, lo, hi) {
                Ok(x) => prop_assert!(x.is_finite() && lo <= x && x <= hi),
                Err(e) => {
                    let parsed: f64 = s.parse().unwrap();
                    prop_assert!(!(lo..=hi).contains(&parsed), "{s} refused: {e}");
                    prop_assert!(e.contains(&s) || e.contains("finite"), "{e}");
                }
            }
        }

        #[test]
        fn counts_outside_the_range_are_refused(n in any::<u64>()) {
            let r = steps(&n.to_string());
            prop_assert_eq!(r.is_ok(), (1..=MAX_STEPS as u64).contains(&n));
        }
    }

    #[test]
    fn extremes_are_refused_and_bounds_accepted() {
        for s in [
            "1e308", "-1e308", "NaN", "inf", "-inf", "1e400", "", "x", "0x10",
        ] {
            assert!(tolerance(s).is_err(), "{s}");
            assert!(coordinate(s).is_err(), "{s}");
        }
        assert_eq!(tolerance("10"), Ok(MAX_TOLERANCE));
        assert!(tolerance("10.000001").is_err());
        assert!(unit("1.5").is_err() && unit("-0.1").is_err());
        assert_eq!(unit("1"), Ok(1.0));
        assert!(positive_up_to("0", 5.0).is_err());
        assert_eq!(coordinate("-1e6"), Ok(-1e6));
        assert!(coordinate("1.0000001e6").is_err());
        assert!(steps("0").is_err() && steps("100001").is_err() && steps("-1").is_err());
        assert_eq!(steps("100000"), Ok(MAX_STEPS));
    }
}
