//! The legend row under the plot: items (a swatch and a label) laid out in
//! rows that fit the page, and the page height they need.

use std::fmt::{self, Write as _};

use super::format::{text_width, Esc, N};
use super::frame::Frame;
use super::marks::{apex_circle, cross, foot_marker, goal_dot};
use super::style::{BELOW_PLOT, FAIL, INK, LEFT, LEG, LEGEND_ROW, RAMP_ID};

/// What an item's swatch shows.
pub(super) enum Swatch {
    /// A short line in this colour (the body path).
    Line(&'static str),
    /// An apex circle.
    Circle,
    /// The start's cross.
    StartCross,
    /// The goal's dot.
    Dot,
    /// A leg with its foot marker.
    Foot,
    /// The failure's red cross.
    Fail,
    /// A filled rectangle (a box kind, a step count, a failure kind).
    Rect {
        fill: String,
        opacity: f64,
        stroke: String,
    },
    /// A bare label.
    Text,
    /// The steps colour bar, labelled `min` and `max` at its ends.
    Bar { min: usize, max: usize },
}

/// One legend entry.
pub(super) struct Item {
    swatch: Swatch,
    label: String,
}

impl Item {
    /// An item with `swatch` and `label`.
    pub(super) fn new(swatch: Swatch, label: impl Into<String>) -> Item {
        Item {
            swatch,
            label: label.into(),
        }
    }

    /// Width of the item on the page (px).
    fn width(&self) -> f64 {
        match &self.swatch {
            Swatch::Text => text_width(&self.label),
            Swatch::Bar { min, max } => {
                text_width(&min.to_string()) + BAR_W + text_width(&max.to_string()) + 12.0
            }
            _ => SWATCH_W + 6.0 + text_width(&self.label),
        }
    }
}

/// Width of an item's swatch (px).
const SWATCH_W: f64 = 22.0;
/// Length of the steps colour bar (px).
const BAR_W: f64 = 140.0;
/// Space between two items of a row (px).
const ITEM_GAP: f64 = 20.0;

/// Lays the items out in rows within `avail` pixels: `(row, x offset)` per item, and the row count.
fn legend_layout(items: &[Item], avail: f64) -> (Vec<(usize, f64)>, usize) {
    let mut places = Vec::with_capacity(items.len());
    let (mut row, mut x) = (0, 0.0);
    for it in items {
        let w = it.width();
        if x > 0.0 && x + w > avail {
            row += 1;
            x = 0.0;
        }
        places.push((row, x));
        x += w + ITEM_GAP;
    }
    let rows = if items.is_empty() { 0 } else { row + 1 };
    (places, rows)
}

/// Writes the legend rows under the plot of `f`.
pub(super) fn write_legend(out: &mut String, f: &Frame, items: &[Item]) -> fmt::Result {
    let (places, _) = legend_layout(items, f.legend_width());
    writeln!(out, r#"<g class="legend" font-size="12" fill="{INK}">"#)?;
    for (it, &(row, dx)) in items.iter().zip(&places) {
        let x = LEFT + dx;
        let cy = f.bottom() + BELOW_PLOT + 8.0 + row as f64 * LEGEND_ROW;
        write_swatch(out, &it.swatch, x, cy)?;
        write_label(out, it, x, cy)?;
    }
    writeln!(out, "</g>")
}

/// The swatch of an item whose row is centred at `cy` and which starts at `x`.
fn write_swatch(out: &mut String, swatch: &Swatch, x: f64, cy: f64) -> fmt::Result {
    let (sx, sc) = (x + SWATCH_W / 2.0, cy);
    match swatch {
        Swatch::Line(color) => writeln!(
            out,
            r#"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="{color}" stroke-width="2"/>"#,
            N(x),
            N(cy),
            N(x + SWATCH_W),
            N(cy)
        )?,
        Swatch::Circle => apex_circle(out, sx, sc)?,
        Swatch::StartCross => cross(out, sx, sc, 5.0, INK, 2.0)?,
        Swatch::Dot => goal_dot(out, sx, sc)?,
        Swatch::Foot => {
            writeln!(
                out,
                r#"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="{LEG}" stroke-width="1.6"/>"#,
                N(sx),
                N(cy - 8.0),
                N(sx),
                N(cy + 2.0)
            )?;
            foot_marker(out, sx, cy + 2.0)?;
        }
        Swatch::Fail => cross(out, sx, sc, 6.0, FAIL, 2.5)?,
        Swatch::Rect {
            fill,
            opacity,
            stroke,
        } => writeln!(
            out,
            r#"<rect x="{}" y="{}" width="{}" height="12" fill="{fill}" fill-opacity="{opacity}" stroke="{stroke}" stroke-width="1"/>"#,
            N(x + 2.0),
            N(cy - 6.0),
            N(SWATCH_W - 4.0)
        )?,
        Swatch::Text | Swatch::Bar { .. } => {}
    }
    Ok(())
}

/// The label of an item whose row is centred at `cy` and which starts at `x`
/// (for the colour bar: its end labels and the bar itself).
fn write_label(out: &mut String, it: &Item, x: f64, cy: f64) -> fmt::Result {
    let ty = cy + 4.0;
    match &it.swatch {
        Swatch::Text => writeln!(
            out,
            r#"<text x="{}" y="{}">{}</text>"#,
            N(x),
            N(ty),
            Esc(&it.label)
        )?,
        Swatch::Bar { min, max } => {
            let lo = min.to_string();
            let bx = x + text_width(&lo) + 6.0;
            writeln!(out, r#"<text x="{}" y="{}">{lo}</text>"#, N(x), N(ty))?;
            writeln!(
                out,
                r##"<rect x="{}" y="{}" width="{BAR_W}" height="12" fill="url(#{RAMP_ID})" stroke="#888888" stroke-width="0.8"/>"##,
                N(bx),
                N(cy - 6.0)
            )?;
            writeln!(
                out,
                r#"<text x="{}" y="{}">{max}</text>"#,
                N(bx + BAR_W + 6.0),
                N(ty)
            )?;
        }
        _ => writeln!(
            out,
            r#"<text x="{}" y="{}">{}</text>"#,
            N(x + SWATCH_W + 6.0),
            N(ty),
            Esc(&it.label)
        )?,
    }
    Ok(())
}

/// Height of the page: the plot, the axis labels and the legend rows.
pub(super) fn total_height(f: &Frame, items: &[Item]) -> f64 {
    let (_, rows) = legend_layout(items, f.legend_width());
    f.bottom() + BELOW_PLOT + rows as f64 * LEGEND_ROW + 6.0
}
