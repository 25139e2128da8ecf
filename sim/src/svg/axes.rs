//! The grid and the axes: "nice" metre ticks, the same step on both axes where
//! that gives enough `z` ticks, so the grid is square.

use std::fmt::{self, Write as _};

use super::format::{tick_label, N};
use super::frame::Frame;
use super::style::{GRID, INK, LEFT, TOP};

/// A "nice" step (1, 2 or 5 times a power of ten) splitting `range` into about `target` parts.
pub(super) fn nice_step(range: f64, target: f64) -> f64 {
    let raw = (range / target.max(1.0)).max(1e-9);
    let mag = 10f64.powf(raw.log10().floor());
    let f = raw / mag;
    let m = if f < 1.5 {
        1.0
    } else if f < 3.5 {
        2.0
    } else if f < 7.5 {
        5.0
    } else {
        10.0
    };
    m * mag
}

/// Multiples of `step` in `[lo, hi]`.
pub(super) fn ticks(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// Decimals a tick label needs for ticks `step` apart.
pub(super) fn decimals_for(step: f64) -> usize {
    (-step.log10().floor()).clamp(0.0, 6.0) as usize
}

/// The tick steps on both axes: the same step where it gives enough `z` ticks (square grid).
pub(super) fn tick_steps(f: &Frame) -> (f64, f64) {
    let sy = nice_step(f.y1 - f.y0, f.pw / 95.0);
    let sz = if ticks(f.z0, f.z1, sy).len() >= 3 {
        sy
    } else {
        nice_step(f.z1 - f.z0, 4.0)
    };
    (sy, sz)
}

/// The light grid under the plot, at the ticks.
pub(super) fn write_grid(out: &mut String, f: &Frame) -> fmt::Result {
    let (sy, sz) = tick_steps(f);
    writeln!(out, r#"<g class="grid" stroke="{GRID}" stroke-width="1">"#)?;
    for y in ticks(f.y0, f.y1, sy) {
        let x = f.x(y);
        writeln!(
            out,
            r#"<line x1="{}" y1="{}" x2="{}" y2="{}"/>"#,
            N(x),
            N(TOP),
            N(x),
            N(f.bottom())
        )?;
    }
    for z in ticks(f.z0, f.z1, sz) {
        let v = f.v(z);
        writeln!(
            out,
            r#"<line x1="{}" y1="{}" x2="{}" y2="{}"/>"#,
            N(LEFT),
            N(v),
            N(f.right()),
            N(v)
        )?;
    }
    writeln!(out, "</g>")
}

/// The plot's border, the ticks with their labels, and the axis titles.
pub(super) fn write_axes(out: &mut String, f: &Frame) -> fmt::Result {
    let (sy, sz) = tick_steps(f);
    let (dy, dz) = (decimals_for(sy), decimals_for(sz));
    let b = f.bottom();
    writeln!(
        out,
        r#"<rect x="{}" y="{}" width="{}" height="{}" fill="none" stroke="{INK}" stroke-width="1"/>"#,
        N(LEFT),
        N(TOP),
        N(f.pw),
        N(f.ph)
    )?;
    writeln!(
        out,
        r#"<g class="axes" font-size="12" fill="{INK}" stroke="{INK}" stroke-width="1">"#
    )?;
    for y in ticks(f.y0, f.y1, sy) {
        let x = f.x(y);
        writeln!(
            out,
            r#"<line x1="{}" y1="{}" x2="{}" y2="{}"/><text x="{}" y="{}" text-anchor="middle" stroke="none">{}</text>"#,
            N(x),
            N(b),
            N(x),
            N(b + 5.0),
            N(x),
            N(b + 18.0),
            tick_label(y, dy)
        )?;
    }
    for z in ticks(f.z0, f.z1, sz) {
        let v = f.v(z);
        writeln!(
            out,
            r#"<line x1="{}" y1="{}" x2="{}" y2="{}"/><text x="{}" y="{}" text-anchor="end" stroke="none">{}</text>"#,
            N(LEFT - 5.0),
            N(v),
            N(LEFT),
            N(v),
            N(LEFT - 8.0),
            N(v + 4.0),
            tick_label(z, dz)
        )?;
    }
    writeln!(
        out,
        r#"<text x="{}" y="{}" text-anchor="middle" stroke="none" font-size="13">y (m)</text>"#,
        N(LEFT + f.pw / 2.0),
        N(b + 36.0)
    )?;
    let zc = TOP + f.ph / 2.0;
    writeln!(
        out,
        r#"<text x="18" y="{}" text-anchor="middle" stroke="none" font-size="13" transform="rotate(-90 18 {})">z (m)</text>"#,
        N(zc),
        N(zc)
    )?;
    writeln!(out, "</g>")
}
