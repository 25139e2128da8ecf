//! How numbers and text are written into the SVG: pixel coordinates with at
//! most two decimals and never `NaN`, XML-escaped text, tick labels, and the
//! rough width of a label for laying out the legend.

use std::fmt::{self, Write as _};

use super::style::CHAR_W;

/// A pixel coordinate: at most two decimals, trailing zeros trimmed, never `NaN`.
pub(super) struct N(pub(super) f64);

impl fmt::Display for N {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = if self.0.is_finite() { self.0 } else { 0.0 };
        let s = format!("{v:.2}");
        let t = s.trim_end_matches('0').trim_end_matches('.');
        f.write_str(if t == "-0" || t.is_empty() { "0" } else { t })
    }
}

/// XML-escaped text.
pub(super) struct Esc<'a>(pub(super) &'a str);

impl fmt::Display for Esc<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for c in self.0.chars() {
            match c {
                '&' => f.write_str("&amp;")?,
                '<' => f.write_str("&lt;")?,
                '>' => f.write_str("&gt;")?,
                '"' => f.write_str("&quot;")?,
                '\'' => f.write_str("&apos;")?,
                // Control characters other than tab and newlines are not allowed in XML 1.0.
                c if c.is_control() && !matches!(c, '\t' | '\n' | '\r') => {}
                c => f.write_char(c)?,
            }
        }
        Ok(())
    }
}

/// A tick label for `v` with `decimals` decimals, without a "-0".
pub(super) fn tick_label(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        s.trim_start_matches('-').to_string()
    } else {
        s
    }
}

/// Rough width (px) of `s` at 12 px, for laying out the legend and the page.
pub(super) fn text_width(s: &str) -> f64 {
    s.chars().count() as f64 * CHAR_W
}
