//! The markers drawn on the plot and in the legend: crosses (start, failure),
//! apex circles, the goal's dot and the foot's triangle.

use std::fmt::{self, Write as _};

use super::format::N;
use super::style::{FOOT, INK, PATH};

/// A cross of half-size `r` (px) centred at `(x, y)`.
pub(super) fn cross(out: &mut String, x: f64, y: f64, r: f64, color: &str, w: f64) -> fmt::Result {
    writeln!(
        out,
        r#"<path d="M{} {}L{} {}M{} {}L{} {}" stroke="{color}" stroke-width="{w}" stroke-linecap="round" fill="none"/>"#,
        N(x - r),
        N(y - r),
        N(x + r),
        N(y + r),
        N(x - r),
        N(y + r),
        N(x + r),
        N(y - r)
    )
}

/// An apex: a small white circle with the path's colour.
pub(super) fn apex_circle(out: &mut String, x: f64, y: f64) -> fmt::Result {
    writeln!(
        out,
        r#"<circle class="apex" cx="{}" cy="{}" r="3.2" fill="white" stroke="{PATH}" stroke-width="1.4"/>"#,
        N(x),
        N(y)
    )
}

/// The goal: a black dot.
pub(super) fn goal_dot(out: &mut String, x: f64, y: f64) -> fmt::Result {
    writeln!(
        out,
        r#"<circle class="goal" cx="{}" cy="{}" r="5" fill="black"/>"#,
        N(x),
        N(y)
    )
}

/// A small upward triangle whose top vertex is the foot at `(x, y)`.
pub(super) fn foot_marker(out: &mut String, x: f64, y: f64) -> fmt::Result {
    writeln!(
        out,
        r#"<polygon class="foot" points="{},{} {},{} {},{}" fill="{FOOT}" stroke="{INK}" stroke-width="0.6"/>"#,
        N(x),
        N(y),
        N(x - 4.5),
        N(y + 7.0),
        N(x + 4.5),
        N(y + 7.0)
    )
}
