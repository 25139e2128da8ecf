//! Standalone SVG figures: one run over rough terrain, and domain-of-attraction maps.
//!
//! Both pictures share one layout: a title and subtitle at the top, a plot in
//! the world `(y, z)` plane drawn with an **equal aspect ratio** (one metre in
//! `y` is as long on screen as one metre in `z`), metre ticks on both axes over
//! a light grid, and a legend row under the plot. The ground is drawn as one
//! filled grey polygon per terrain [`Region`](stride_core::terrain::Region)
//! reaching down to the bottom of the plot, with a darker top edge; holes are
//! left empty.
//!
//! * [`run_svg`] draws a [`RunPicture`]: the body path, apexes, footholds with
//!   the leg at touchdown, the goal, an optional failure and optional shaded
//!   [`ApexBox`]es (cross-sections of policy domains and goal regions, like the
//!   paper's Fig. 13).
//! * [`coverage_svg`] draws a [`CoveragePicture`]: a grid of initial apex
//!   positions coloured by the number of steps to the goal, or by failure kind
//!   (like the paper's Figs. 16, 17 and 20).
//!
//! The SVG is written by hand as a string: all text is XML-escaped, pixel
//! coordinates carry at most two decimals, and non-finite inputs are skipped so
//! that no `NaN` ever reaches the output.

use std::collections::BTreeSet;
use std::fmt::{self, Write as _};

use stride_core::terrain::Terrain;

/// Everything a picture of one run needs.
#[derive(Debug, Clone, Copy)]
pub struct RunPicture<'a> {
    /// The terrain the run went over.
    pub terrain: &'a Terrain,
    /// Leg length (m); the leg is drawn at each touchdown from the foot `(y, h)`
    /// to the body at `(y, h + rho0)`. A non-finite or non-positive value draws no legs.
    pub rho0: f64,
    /// Dense body path `(y, z)` (m), flight phases sampled; non-finite points break the line.
    pub path: &'a [[f64; 2]],
    /// Apex states `[y, z, ydot]`; the first is the start (drawn as a ×).
    pub apexes: &'a [[f64; 3]],
    /// `(y, ground height)` of each touchdown.
    pub footholds: &'a [[f64; 2]],
    /// Goal apex `[y, z, ydot]`, drawn as a black dot at `(y, z)`.
    pub goal: [f64; 3],
    /// Failure kind and where it happened `(y, z)`, drawn as a red ✕ with the kind as text.
    pub failure: Option<(&'a str, [f64; 2])>,
    /// Title, at the top.
    pub title: &'a str,
    /// Subtitle under the title, e.g. "reached goal in 14 steps".
    pub subtitle: &'a str,
    /// Optional shaded regions drawn under the path (may be empty).
    pub boxes: &'a [ApexBox],
}

/// A shaded rectangle in the `(y, z)` plane, e.g. a cross-section of a policy's
/// domain ([`BoxKind::Domain`], dark red) or goal region ([`BoxKind::Goal`],
/// light green) like the paper's Fig. 13.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ApexBox {
    /// Horizontal extent `(min, max)` (m); the order does not matter.
    pub y: (f64, f64),
    /// Vertical extent `(min, max)` (m); the order does not matter.
    pub z: (f64, f64),
    /// What the box is, which sets its colour.
    pub kind: BoxKind,
}

/// What an [`ApexBox`] shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BoxKind {
    /// A cross-section of a policy's domain (translucent dark red).
    Domain,
    /// A cross-section of a policy's goal region (translucent light green).
    Goal,
}

/// One cell of a domain-of-attraction map (like the paper's Figs. 16, 17, 20).
#[derive(Debug, Clone, PartialEq)]
pub struct CoverageCell {
    /// Horizontal position of the cell's centre (m).
    pub y: f64,
    /// Vertical position of the cell's centre (m).
    pub z: f64,
    /// What happened to a run started here.
    pub outcome: CellOutcome,
}

/// What happened to a run started from a [`CoverageCell`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum CellOutcome {
    /// The start is outside every policy's domain; the cell is left blank.
    OutsideDomain,
    /// The run reached the goal.
    Reached {
        /// Number of steps it took.
        steps: usize,
    },
    /// The run failed.
    Failed {
        /// Failure kind; each kind gets its own shade of light red.
        kind: String,
    },
}

/// Everything a domain-of-attraction map needs.
#[derive(Debug, Clone, Copy)]
pub struct CoveragePicture<'a> {
    /// The terrain, drawn over the cells.
    pub terrain: &'a Terrain,
    /// A regular grid of cells, each given by its centre.
    pub cells: &'a [CoverageCell],
    /// `(dy, dz)` cell size (m).
    pub cell: (f64, f64),
    /// Goal apex `[y, z, ydot]`, drawn as a black dot at `(y, z)`.
    pub goal: [f64; 3],
    /// Title, at the top.
    pub title: &'a str,
    /// Subtitle under the title.
    pub subtitle: &'a str,
}

/// Renders one run as a complete standalone SVG document.
pub fn run_svg(p: &RunPicture) -> String {
    let mut out = String::new();
    write_run(&mut out, p).expect("writing to a String cannot fail");
    out
}

/// Renders a domain-of-attraction map as a complete standalone SVG document.
pub fn coverage_svg(p: &CoveragePicture) -> String {
    let mut out = String::new();
    write_coverage(&mut out, p).expect("writing to a String cannot fail");
    out
}

// ---------------------------------------------------------------------------
// Styling

const WIDTH: f64 = 1200.0;
const LEFT: f64 = 66.0;
const RIGHT: f64 = 24.0;
const TOP: f64 = 64.0;
/// Below the plot: tick labels and axis title, before the legend rows.
const BELOW_PLOT: f64 = 52.0;
const LEGEND_ROW: f64 = 22.0;
const MIN_PLOT_H: f64 = 100.0;
const MAX_PLOT_H: f64 = 760.0;
const FONT: &str = "Helvetica, Arial, sans-serif";
/// Rough advance of a 12 px sans-serif character, for laying out the legend.
const CHAR_W: f64 = 6.6;

const INK: &str = "#222222";
const GRID: &str = "#e8e8e8";
const GROUND_FILL: &str = "#d0d0d0";
const GROUND_SIDE: &str = "#a8a8a8";
const GROUND_TOP: &str = "#4a4a4a";
const PATH: &str = "#1f5fbf";
const LEG: &str = "#5a5a5a";
const FOOT: &str = "#e07b00";
const FAIL: &str = "#d62728";
const DOMAIN: &str = "#8b0000";
const GOAL_FILL: &str = "#7ccf7c";
const GOAL_EDGE: &str = "#2e8b57";
const CLIP_ID: &str = "stride-plot";
const RAMP_ID: &str = "stride-steps";
/// Light to dark blue (ColorBrewer "Blues"), for steps to the goal.
const RAMP: [[u8; 3]; 5] = [
    [0xde, 0xeb, 0xf7],
    [0x9e, 0xca, 0xe1],
    [0x42, 0x92, 0xc6],
    [0x08, 0x51, 0x9c],
    [0x08, 0x30, 0x6b],
];
/// Light reds, one per failure kind (cycled).
const FAIL_SHADES: [&str; 6] = [
    "#f4a3a3", "#f9c9a9", "#e890b8", "#fbd5d5", "#f08c6e", "#d8a1a1",
];
/// Distinct step counts up to this many get one legend swatch each; more get a bar.
const MAX_STEP_SWATCHES: usize = 12;

// ---------------------------------------------------------------------------
// Formatting helpers

/// A pixel coordinate: at most two decimals, trailing zeros trimmed, never `NaN`.
struct N(f64);

impl fmt::Display for N {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = if self.0.is_finite() { self.0 } else { 0.0 };
        let s = format!("{v:.2}");
        let t = s.trim_end_matches('0').trim_end_matches('.');
        f.write_str(if t == "-0" || t.is_empty() { "0" } else { t })
    }
}

/// XML-escaped text.
struct Esc<'a>(&'a str);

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

fn finite2(y: f64, z: f64) -> bool {
    y.is_finite() && z.is_finite()
}

/// A tick label for `v` with `decimals` decimals, without a "-0".
fn tick_label(v: f64, decimals: usize) -> String {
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

/// A "nice" step (1, 2 or 5 times a power of ten) splitting `range` into about `target` parts.
fn nice_step(range: f64, target: f64) -> f64 {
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
fn ticks(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

fn decimals_for(step: f64) -> usize {
    (-step.log10().floor()).clamp(0.0, 6.0) as usize
}

fn text_width(s: &str) -> f64 {
    s.chars().count() as f64 * CHAR_W
}

/// Blue ramp colour at `t` in `[0, 1]`.
fn ramp(t: f64) -> String {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.5
    };
    let x = t * (RAMP.len() - 1) as f64;
    let i = (x.floor() as usize).min(RAMP.len() - 2);
    let u = x - i as f64;
    let (a, b) = (RAMP[i], RAMP[i + 1]);
    let c = |k: usize| (a[k] as f64 + (b[k] as f64 - a[k] as f64) * u).round() as u8;
    format!("#{:02x}{:02x}{:02x}", c(0), c(1), c(2))
}

// ---------------------------------------------------------------------------
// Geometry

/// Extent of finite data in `(y, z)`.
#[derive(Debug, Clone, Copy)]
struct Bounds {
    y: (f64, f64),
    z: (f64, f64),
}

impl Bounds {
    fn new() -> Bounds {
        Bounds {
            y: (f64::INFINITY, f64::NEG_INFINITY),
            z: (f64::INFINITY, f64::NEG_INFINITY),
        }
    }

    fn add(&mut self, y: f64, z: f64) {
        if finite2(y, z) {
            self.add_y(y);
            self.add_z(z);
        }
    }

    fn add_y(&mut self, y: f64) {
        if y.is_finite() {
            self.y = (self.y.0.min(y), self.y.1.max(y));
        }
    }

    fn add_z(&mut self, z: f64) {
        if z.is_finite() {
            self.z = (self.z.0.min(z), self.z.1.max(z));
        }
    }

    fn add_terrain(&mut self, terrain: &Terrain) {
        let (a, b) = terrain.span();
        self.add_y(a);
        self.add_y(b);
        for r in terrain.regions() {
            self.add_z(r.height);
        }
    }
}

/// Maps world metres to pixels, with equal scale on both axes.
#[derive(Debug, Clone, Copy)]
struct Frame {
    y0: f64,
    y1: f64,
    z0: f64,
    z1: f64,
    /// Pixels per metre.
    s: f64,
    pw: f64,
    ph: f64,
    width: f64,
}

impl Frame {
    /// A frame around `b`, with a margin, more of it below (where the ground is).
    fn new(b: Bounds) -> Frame {
        let (mut y0, mut y1) = if b.y.0 <= b.y.1 { b.y } else { (0.0, 1.0) };
        let (mut z0, mut z1) = if b.z.0 <= b.z.1 { b.z } else { (0.0, 1.0) };
        if y1 - y0 < 1e-6 {
            y0 -= 0.5;
            y1 += 0.5;
        }
        if z1 - z0 < 1e-6 {
            z1 += 0.5;
        }
        let (yr, zr) = (y1 - y0, z1 - z0);
        let pad_y = 0.015 * yr + 0.05;
        y0 -= pad_y;
        y1 += pad_y;
        z0 -= (0.15 * zr).max(0.1);
        z1 += (0.08 * zr).max(0.06);
        let pw_max = WIDTH - LEFT - RIGHT;
        let mut s = pw_max / (y1 - y0);
        let mut ph = s * (z1 - z0);
        if ph < MIN_PLOT_H {
            // More sky rather than a squashed strip.
            z1 = z0 + MIN_PLOT_H / s;
            ph = MIN_PLOT_H;
        } else if ph > MAX_PLOT_H {
            s = MAX_PLOT_H / (z1 - z0);
            ph = MAX_PLOT_H;
        }
        let pw = s * (y1 - y0);
        Frame {
            y0,
            y1,
            z0,
            z1,
            s,
            pw,
            ph,
            width: (LEFT + pw + RIGHT).max(600.0),
        }
    }

    /// Widens the page (not the plot) so that a title and subtitle fit.
    fn fit_text(&mut self, title: &str, subtitle: &str) {
        let need = LEFT + (text_width(title) * 1.5).max(text_width(subtitle) * 1.1) + RIGHT;
        self.width = self.width.max(need.min(2.0 * WIDTH));
    }

    /// Width available to the legend rows.
    fn legend_width(&self) -> f64 {
        self.width - LEFT - RIGHT
    }

    fn x(&self, y: f64) -> f64 {
        LEFT + (y - self.y0) * self.s
    }

    fn v(&self, z: f64) -> f64 {
        TOP + (self.z1 - z) * self.s
    }

    fn bottom(&self) -> f64 {
        TOP + self.ph
    }

    fn right(&self) -> f64 {
        LEFT + self.pw
    }
}

// ---------------------------------------------------------------------------
// Legend

enum Swatch {
    Line(&'static str),
    Circle,
    StartCross,
    Dot,
    Foot,
    Fail,
    Rect {
        fill: String,
        opacity: f64,
        stroke: String,
    },
    /// A bare label.
    Text,
    /// The steps colour bar, labelled `min` and `max` at its ends.
    Bar {
        min: usize,
        max: usize,
    },
}

struct Item {
    swatch: Swatch,
    label: String,
}

impl Item {
    fn new(swatch: Swatch, label: impl Into<String>) -> Item {
        Item {
            swatch,
            label: label.into(),
        }
    }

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

const SWATCH_W: f64 = 22.0;
const BAR_W: f64 = 140.0;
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

fn write_legend(out: &mut String, f: &Frame, items: &[Item]) -> fmt::Result {
    let (places, _) = legend_layout(items, f.legend_width());
    writeln!(out, r#"<g class="legend" font-size="12" fill="{INK}">"#)?;
    for (it, &(row, dx)) in items.iter().zip(&places) {
        let x = LEFT + dx;
        let cy = f.bottom() + BELOW_PLOT + 8.0 + row as f64 * LEGEND_ROW;
        let ty = cy + 4.0;
        let (sx, sc) = (x + SWATCH_W / 2.0, cy);
        match &it.swatch {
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
    }
    writeln!(out, "</g>")
}

// ---------------------------------------------------------------------------
// Markers

fn cross(out: &mut String, x: f64, y: f64, r: f64, color: &str, w: f64) -> fmt::Result {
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

fn apex_circle(out: &mut String, x: f64, y: f64) -> fmt::Result {
    writeln!(
        out,
        r#"<circle class="apex" cx="{}" cy="{}" r="3.2" fill="white" stroke="{PATH}" stroke-width="1.4"/>"#,
        N(x),
        N(y)
    )
}

fn goal_dot(out: &mut String, x: f64, y: f64) -> fmt::Result {
    writeln!(
        out,
        r#"<circle class="goal" cx="{}" cy="{}" r="5" fill="black"/>"#,
        N(x),
        N(y)
    )
}

/// A small upward triangle whose top vertex is the foot at `(x, y)`.
fn foot_marker(out: &mut String, x: f64, y: f64) -> fmt::Result {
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

// ---------------------------------------------------------------------------
// Shared parts of both pictures

fn write_header(
    out: &mut String,
    f: &Frame,
    height: f64,
    title: &str,
    subtitle: &str,
) -> fmt::Result {
    writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="{FONT}">"#,
        w = N(f.width.ceil()),
        h = N(height.ceil())
    )?;
    writeln!(out, "<title>{}</title>", Esc(title))?;
    writeln!(
        out,
        r#"<defs><clipPath id="{CLIP_ID}"><rect x="{}" y="{}" width="{}" height="{}"/></clipPath></defs>"#,
        N(LEFT),
        N(TOP),
        N(f.pw),
        N(f.ph)
    )?;
    writeln!(out, r#"<rect width="100%" height="100%" fill="white"/>"#)?;
    writeln!(
        out,
        r#"<text class="title" x="{}" y="26" font-size="18" font-weight="bold" fill="{INK}">{}</text>"#,
        N(LEFT),
        Esc(title)
    )?;
    writeln!(
        out,
        r##"<text class="subtitle" x="{}" y="47" font-size="13" fill="#555555">{}</text>"##,
        N(LEFT),
        Esc(subtitle)
    )
}

/// The tick steps on both axes: the same step where it gives enough `z` ticks (square grid).
fn tick_steps(f: &Frame) -> (f64, f64) {
    let sy = nice_step(f.y1 - f.y0, f.pw / 95.0);
    let sz = if ticks(f.z0, f.z1, sy).len() >= 3 {
        sy
    } else {
        nice_step(f.z1 - f.z0, 4.0)
    };
    (sy, sz)
}

fn write_grid(out: &mut String, f: &Frame) -> fmt::Result {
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

fn write_axes(out: &mut String, f: &Frame) -> fmt::Result {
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

/// One grey polygon per region down to the bottom of the plot, then the darker top edges.
fn write_ground(out: &mut String, f: &Frame, terrain: &Terrain) -> fmt::Result {
    let bottom = f.bottom() + 1.0;
    writeln!(
        out,
        r#"<g class="terrain" fill="{GROUND_FILL}" stroke="{GROUND_SIDE}" stroke-width="0.8">"#
    )?;
    for r in terrain.regions() {
        let (a, b, h) = (f.x(r.from), f.x(r.to), f.v(r.height));
        writeln!(
            out,
            r#"<polygon class="ground" points="{},{} {},{} {},{} {},{}"/>"#,
            N(a),
            N(h),
            N(b),
            N(h),
            N(b),
            N(bottom),
            N(a),
            N(bottom)
        )?;
    }
    writeln!(out, "</g>")?;
    writeln!(
        out,
        r#"<g class="ground-top" stroke="{GROUND_TOP}" stroke-width="2" stroke-linecap="square">"#
    )?;
    for r in terrain.regions() {
        let h = f.v(r.height);
        writeln!(
            out,
            r#"<line x1="{}" y1="{}" x2="{}" y2="{}"/>"#,
            N(f.x(r.from)),
            N(h),
            N(f.x(r.to)),
            N(h)
        )?;
    }
    writeln!(out, "</g>")
}

fn write_footer(out: &mut String) -> fmt::Result {
    out.push_str("</svg>\n");
    Ok(())
}

fn total_height(f: &Frame, items: &[Item]) -> f64 {
    let (_, rows) = legend_layout(items, f.legend_width());
    f.bottom() + BELOW_PLOT + rows as f64 * LEGEND_ROW + 6.0
}

// ---------------------------------------------------------------------------
// Run picture

fn run_bounds(p: &RunPicture) -> Bounds {
    let mut b = Bounds::new();
    b.add_terrain(p.terrain);
    for q in p.path {
        b.add(q[0], q[1]);
    }
    for a in p.apexes {
        b.add(a[0], a[1]);
    }
    let leg = p.rho0.is_finite() && p.rho0 > 0.0;
    for q in p.footholds {
        b.add(q[0], q[1]);
        if leg {
            b.add(q[0], q[1] + p.rho0);
        }
    }
    b.add(p.goal[0], p.goal[1]);
    if let Some((_, at)) = p.failure {
        b.add(at[0], at[1]);
    }
    // Boxes widen the view upwards and downwards only; wide domains are clipped at the sides.
    for bx in p
        .boxes
        .iter()
        .filter(|bx| bx.y.0.is_finite() && bx.y.1.is_finite())
    {
        b.add_z(bx.z.0);
        b.add_z(bx.z.1);
    }
    b
}

fn run_legend(p: &RunPicture) -> Vec<Item> {
    let mut items = vec![
        Item::new(Swatch::Line(PATH), "body path"),
        Item::new(Swatch::StartCross, "start"),
        Item::new(Swatch::Circle, "apex"),
        Item::new(Swatch::Foot, "foothold and leg at touchdown"),
        Item::new(Swatch::Dot, "goal"),
    ];
    if p.failure.is_some() {
        items.push(Item::new(Swatch::Fail, "failure"));
    }
    if p.boxes.iter().any(|b| b.kind == BoxKind::Domain) {
        items.push(Item::new(
            Swatch::Rect {
                fill: DOMAIN.into(),
                opacity: 0.2,
                stroke: DOMAIN.into(),
            },
            "policy domain",
        ));
    }
    if p.boxes.iter().any(|b| b.kind == BoxKind::Goal) {
        items.push(Item::new(
            Swatch::Rect {
                fill: GOAL_FILL.into(),
                opacity: 0.4,
                stroke: GOAL_EDGE.into(),
            },
            "goal region",
        ));
    }
    items
}

fn write_boxes(out: &mut String, f: &Frame, boxes: &[ApexBox]) -> fmt::Result {
    if boxes.is_empty() {
        return Ok(());
    }
    writeln!(out, r#"<g class="boxes" stroke-width="0.8">"#)?;
    // Domains first, so the (smaller) goal regions show on top.
    for kind in [BoxKind::Domain, BoxKind::Goal] {
        for b in boxes.iter().filter(|b| b.kind == kind) {
            let (ya, yb, za, zb) = (b.y.0, b.y.1, b.z.0, b.z.1);
            if ![ya, yb, za, zb].iter().all(|v| v.is_finite()) {
                continue;
            }
            let (x0, x1) = (f.x(ya.min(yb)), f.x(ya.max(yb)));
            let (v0, v1) = (f.v(za.max(zb)), f.v(za.min(zb)));
            let (fill, op, stroke) = match kind {
                BoxKind::Domain => (DOMAIN, 0.2, DOMAIN),
                BoxKind::Goal => (GOAL_FILL, 0.4, GOAL_EDGE),
            };
            writeln!(
                out,
                r#"<rect class="box" x="{}" y="{}" width="{}" height="{}" fill="{fill}" fill-opacity="{op}" stroke="{stroke}" stroke-opacity="0.7"/>"#,
                N(x0),
                N(v0),
                N((x1 - x0).max(0.5)),
                N((v1 - v0).max(0.5))
            )?;
        }
    }
    writeln!(out, "</g>")
}

/// The path as polylines, broken at non-finite points, dropping points under 0.3 px apart.
fn write_path(out: &mut String, f: &Frame, path: &[[f64; 2]]) -> fmt::Result {
    let mut pieces: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    // The newest point, if it was dropped as too close to the last kept one.
    let mut tail: Option<(f64, f64)> = None;
    let mut finish = |cur: &mut Vec<(f64, f64)>, tail: &mut Option<(f64, f64)>| {
        cur.extend(tail.take());
        if !cur.is_empty() {
            pieces.push(std::mem::take(cur));
        }
    };
    for q in path {
        if !finite2(q[0], q[1]) {
            finish(&mut cur, &mut tail);
            continue;
        }
        let pt = (f.x(q[0]), f.v(q[1]));
        match cur.last() {
            Some(last) if (last.0 - pt.0).hypot(last.1 - pt.1) < 0.3 => tail = Some(pt),
            _ => {
                cur.push(pt);
                tail = None;
            }
        }
    }
    finish(&mut cur, &mut tail);
    writeln!(
        out,
        r#"<g class="path" fill="none" stroke="{PATH}" stroke-width="1.4" stroke-linejoin="round" stroke-linecap="round">"#
    )?;
    for piece in pieces.iter().filter(|p| !p.is_empty()) {
        out.push_str("<polyline points=\"");
        for (i, (x, v)) in piece.iter().enumerate() {
            if i > 0 {
                out.push(' ');
            }
            write!(out, "{},{}", N(*x), N(*v))?;
        }
        if piece.len() == 1 {
            // A lone point still shows as a dot with the round caps.
            write!(out, " {},{}", N(piece[0].0), N(piece[0].1))?;
        }
        out.push_str("\"/>\n");
    }
    writeln!(out, "</g>")
}

fn write_run(out: &mut String, p: &RunPicture) -> fmt::Result {
    let mut f = Frame::new(run_bounds(p));
    f.fit_text(p.title, p.subtitle);
    let items = run_legend(p);
    let height = total_height(&f, &items);
    write_header(out, &f, height, p.title, p.subtitle)?;
    write_grid(out, &f)?;

    writeln!(out, r#"<g clip-path="url(#{CLIP_ID})">"#)?;
    write_boxes(out, &f, p.boxes)?;
    write_ground(out, &f, p.terrain)?;
    // Legs under the path, feet on top of the ground.
    if p.rho0.is_finite() && p.rho0 > 0.0 {
        writeln!(
            out,
            r#"<g class="legs" stroke="{LEG}" stroke-width="1.6" stroke-linecap="round">"#
        )?;
        for q in p.footholds.iter().filter(|q| finite2(q[0], q[1])) {
            writeln!(
                out,
                r#"<line x1="{}" y1="{}" x2="{}" y2="{}"/>"#,
                N(f.x(q[0])),
                N(f.v(q[1])),
                N(f.x(q[0])),
                N(f.v(q[1] + p.rho0))
            )?;
        }
        writeln!(out, "</g>")?;
    }
    write_path(out, &f, p.path)?;
    for q in p.footholds.iter().filter(|q| finite2(q[0], q[1])) {
        foot_marker(out, f.x(q[0]), f.v(q[1]))?;
    }
    let mut apexes = p.apexes.iter().filter(|a| finite2(a[0], a[1]));
    let start = apexes.next();
    for a in apexes {
        apex_circle(out, f.x(a[0]), f.v(a[1]))?;
    }
    if let Some(a) = start {
        cross(out, f.x(a[0]), f.v(a[1]), 5.0, INK, 2.0)?;
    }
    if finite2(p.goal[0], p.goal[1]) {
        goal_dot(out, f.x(p.goal[0]), f.v(p.goal[1]))?;
    }
    writeln!(out, "</g>")?;

    if let Some((kind, at)) = p.failure.filter(|(_, at)| finite2(at[0], at[1])) {
        let (x, v) = (f.x(at[0]), f.v(at[1]));
        cross(out, x, v, 7.0, FAIL, 2.5)?;
        let ty = (v - 11.0).max(TOP + 14.0);
        let (tx, anchor) = if x + 12.0 + text_width(kind) > f.right() {
            (x - 11.0, "end")
        } else {
            (x + 11.0, "start")
        };
        writeln!(
            out,
            r#"<text class="failure" x="{}" y="{}" text-anchor="{anchor}" font-size="13" font-weight="bold" fill="{FAIL}" stroke="white" stroke-width="3" paint-order="stroke">{}</text>"#,
            N(tx),
            N(ty),
            Esc(kind)
        )?;
    }
    write_axes(out, &f)?;
    write_legend(out, &f, &items)?;
    write_footer(out)
}

// ---------------------------------------------------------------------------
// Coverage picture

fn drawn(c: &CoverageCell) -> bool {
    finite2(c.y, c.z) && !matches!(c.outcome, CellOutcome::OutsideDomain)
}

fn write_coverage(out: &mut String, p: &CoveragePicture) -> fmt::Result {
    let (dy, dz) = (p.cell.0.abs(), p.cell.1.abs());
    let (dy, dz) = (
        if dy.is_finite() { dy } else { 0.0 },
        if dz.is_finite() { dz } else { 0.0 },
    );
    let mut b = Bounds::new();
    b.add_terrain(p.terrain);
    for c in p.cells.iter().filter(|c| finite2(c.y, c.z)) {
        b.add(c.y - dy / 2.0, c.z - dz / 2.0);
        b.add(c.y + dy / 2.0, c.z + dz / 2.0);
    }
    b.add(p.goal[0], p.goal[1]);
    let mut f = Frame::new(b);
    f.fit_text(p.title, p.subtitle);

    let steps: BTreeSet<usize> = p
        .cells
        .iter()
        .filter(|c| drawn(c))
        .filter_map(|c| match c.outcome {
            CellOutcome::Reached { steps } => Some(steps),
            _ => None,
        })
        .collect();
    let kinds: BTreeSet<&str> = p
        .cells
        .iter()
        .filter(|c| drawn(c))
        .filter_map(|c| match &c.outcome {
            CellOutcome::Failed { kind } => Some(kind.as_str()),
            _ => None,
        })
        .collect();
    let kinds: Vec<&str> = kinds.into_iter().collect();
    let (lo, hi) = (
        steps.first().copied().unwrap_or(0),
        steps.last().copied().unwrap_or(0),
    );
    let step_colour = |s: usize| {
        if hi > lo {
            ramp((s - lo) as f64 / (hi - lo) as f64)
        } else {
            ramp(0.5)
        }
    };
    let kind_colour = |k: &str| {
        let i = kinds.iter().position(|&q| q == k).unwrap_or(0);
        FAIL_SHADES[i % FAIL_SHADES.len()]
    };

    let mut items = Vec::new();
    if !steps.is_empty() {
        items.push(Item::new(Swatch::Text, "steps to goal:"));
        if steps.len() <= MAX_STEP_SWATCHES {
            for &s in &steps {
                items.push(Item::new(
                    Swatch::Rect {
                        fill: step_colour(s),
                        opacity: 1.0,
                        stroke: "#888888".into(),
                    },
                    s.to_string(),
                ));
            }
        } else {
            items.push(Item::new(Swatch::Bar { min: lo, max: hi }, ""));
        }
    }
    for k in &kinds {
        items.push(Item::new(
            Swatch::Rect {
                fill: kind_colour(k).into(),
                opacity: 1.0,
                stroke: "#b05050".into(),
            },
            format!("failed: {k}"),
        ));
    }
    items.push(Item::new(
        Swatch::Rect {
            fill: "white".into(),
            opacity: 1.0,
            stroke: "#888888".into(),
        },
        "outside domain",
    ));
    items.push(Item::new(Swatch::Dot, "goal"));

    let height = total_height(&f, &items);
    write_header(out, &f, height, p.title, p.subtitle)?;
    if steps.len() > MAX_STEP_SWATCHES {
        write!(out, r#"<defs><linearGradient id="{RAMP_ID}">"#)?;
        for i in 0..=8 {
            let t = i as f64 / 8.0;
            write!(out, r#"<stop offset="{}" stop-color="{}"/>"#, N(t), ramp(t))?;
        }
        writeln!(out, "</linearGradient></defs>")?;
    }
    write_grid(out, &f)?;
    writeln!(out, r#"<g clip-path="url(#{CLIP_ID})">"#)?;
    writeln!(out, r#"<g class="cells" shape-rendering="crispEdges">"#)?;
    let (w, h) = ((dy * f.s).max(0.5), (dz * f.s).max(0.5));
    for c in p.cells.iter().filter(|c| drawn(c)) {
        let fill = match &c.outcome {
            CellOutcome::Reached { steps } => step_colour(*steps),
            CellOutcome::Failed { kind } => kind_colour(kind).to_string(),
            CellOutcome::OutsideDomain => continue,
        };
        writeln!(
            out,
            r#"<rect class="cell" x="{}" y="{}" width="{}" height="{}" fill="{fill}"/>"#,
            N(f.x(c.y - dy / 2.0)),
            N(f.v(c.z + dz / 2.0)),
            N(w),
            N(h)
        )?;
    }
    writeln!(out, "</g>")?;
    write_ground(out, &f, p.terrain)?;
    if finite2(p.goal[0], p.goal[1]) {
        goal_dot(out, f.x(p.goal[0]), f.v(p.goal[1]))?;
    }
    writeln!(out, "</g>")?;
    write_axes(out, &f)?;
    write_legend(out, &f, &items)?;
    write_footer(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use stride_core::terrain::Region;

    fn terrain() -> Terrain {
        Terrain::new(vec![
            Region {
                from: 0.0,
                to: 1.0,
                height: 0.0,
            },
            Region {
                from: 1.5,
                to: 3.0,
                height: 0.3,
            },
        ])
        .expect("valid terrain")
    }

    /// Checks that every opened tag is closed, in order; returns the number of elements.
    fn check_tags(svg: &str) -> Result<usize, String> {
        let mut stack: Vec<&str> = Vec::new();
        let mut count = 0;
        let mut rest = svg;
        while let Some(i) = rest.find('<') {
            rest = &rest[i + 1..];
            let end = rest.find('>').ok_or("unterminated tag")?;
            let tag = &rest[..end];
            rest = &rest[end + 1..];
            if tag.starts_with('?') || tag.starts_with('!') {
                continue;
            }
            if let Some(name) = tag.strip_prefix('/') {
                match stack.pop() {
                    Some(open) if open == name.trim() => {}
                    other => return Err(format!("</{name}> closes {other:?}")),
                }
                continue;
            }
            let name = tag
                .split(|c: char| c.is_whitespace() || c == '/')
                .next()
                .unwrap_or("");
            if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric()) {
                return Err(format!("bad tag <{tag}>"));
            }
            if tag.contains('"') && !tag.matches('"').count().is_multiple_of(2) {
                return Err(format!("unbalanced quotes in <{tag}>"));
            }
            count += 1;
            if !tag.ends_with('/') {
                stack.push(name);
            }
        }
        if stack.is_empty() {
            Ok(count)
        } else {
            Err(format!("unclosed: {stack:?}"))
        }
    }

    fn assert_document(svg: &str) {
        let t = svg.trim();
        assert!(
            t.starts_with("<svg"),
            "starts with {:?}",
            &t[..20.min(t.len())]
        );
        assert!(t.ends_with("</svg>"));
        assert!(t.contains(r#"xmlns="http://www.w3.org/2000/svg""#));
        let n = check_tags(t).unwrap_or_else(|e| panic!("malformed: {e}"));
        assert!(n > 10);
        assert!(
            !t.contains("NaN") && !t.contains("inf"),
            "non-finite number in output"
        );
    }

    fn run_picture<'a>(
        terrain: &'a Terrain,
        path: &'a [[f64; 2]],
        title: &'a str,
    ) -> RunPicture<'a> {
        RunPicture {
            terrain,
            rho0: 0.2,
            path,
            apexes: &[[0.2, 0.45, 1.0], [1.7, 0.7, 1.0]],
            footholds: &[[0.8, 0.0], [2.2, 0.3]],
            goal: [2.6, 0.7, 1.0],
            failure: None,
            title,
            subtitle: "reached goal in 2 steps",
            boxes: &[],
        }
    }

    #[test]
    fn run_is_a_complete_document_with_one_polygon_per_region() {
        let t = terrain();
        let path: Vec<[f64; 2]> = (0..=100)
            .map(|i| {
                let y = 0.2 + 2.4 * i as f64 / 100.0;
                [y, 0.45 + 0.1 * (y * 3.0).sin()]
            })
            .collect();
        let boxes = [
            ApexBox {
                y: (1.4, 2.0),
                z: (0.6, 0.8),
                kind: BoxKind::Domain,
            },
            ApexBox {
                y: (1.6, 1.8),
                z: (0.65, 0.75),
                kind: BoxKind::Goal,
            },
        ];
        let mut p = run_picture(&t, &path, "run");
        p.boxes = &boxes;
        p.failure = Some(("fell into a hole", [1.2, -0.1]));
        let svg = run_svg(&p);
        assert_document(&svg);
        assert_eq!(svg.matches(r#"class="ground""#).count(), t.regions().len());
        assert_eq!(
            svg.matches(r#"class="foot""#).count(),
            3,
            "two and the legend's"
        );
        assert_eq!(svg.matches(r#"class="box""#).count(), 2);
        assert_eq!(svg.matches(r#"class="goal""#).count(), 2, "plot and legend");
        assert_eq!(svg.matches("<polyline").count(), 1);
        assert!(svg.contains(">fell into a hole</text>"));
        assert!(svg.contains(r#"width="1200""#));
    }

    #[test]
    fn text_is_escaped() {
        let t = terrain();
        let mut p = run_picture(&t, &[], r#"a <&> "b" 'c'"#);
        p.failure = Some(("<kind & co>", [0.5, 0.2]));
        let svg = run_svg(&p);
        assert_document(&svg);
        assert!(svg.contains("a &lt;&amp;&gt; &quot;b&quot; &apos;c&apos;"));
        assert!(svg.contains("&lt;kind &amp; co&gt;"));
        assert!(!svg.contains("<&>"));
        assert!(!svg.contains("<kind"));

        let cells = [CoverageCell {
            y: 0.5,
            z: 0.5,
            outcome: CellOutcome::Failed { kind: "a<b".into() },
        }];
        let c = CoveragePicture {
            terrain: &t,
            cells: &cells,
            cell: (0.1, 0.1),
            goal: [2.5, 0.7, 1.0],
            title: "<&>",
            subtitle: "x & y",
        };
        let svg = coverage_svg(&c);
        assert_document(&svg);
        assert!(svg.contains(">&lt;&amp;&gt;</text>"));
        assert!(svg.contains("failed: a&lt;b"));
        assert!(svg.contains("x &amp; y"));
        assert!(!svg.contains("<&>"));
    }

    #[test]
    fn non_finite_points_are_skipped() {
        let t = terrain();
        let path = [
            [0.2, 0.4],
            [0.3, 0.45],
            [f64::NAN, 0.5],
            [0.4, f64::INFINITY],
            [0.5, 0.45],
            [0.6, 0.4],
        ];
        let mut p = run_picture(&t, &path, "nan");
        p.apexes = &[[f64::NAN, 0.4, 1.0], [0.3, 0.45, 1.0]];
        p.footholds = &[[f64::NAN, 0.0], [0.8, 0.0]];
        p.goal = [f64::NAN, 0.5, 1.0];
        p.failure = Some(("somewhere", [f64::INFINITY, 0.1]));
        p.boxes = &[ApexBox {
            y: (0.0, f64::NAN),
            z: (0.0, 1.0),
            kind: BoxKind::Domain,
        }];
        let svg = run_svg(&p);
        assert_document(&svg);
        // The path is broken in two at the bad points.
        assert_eq!(svg.matches("<polyline").count(), 2);
        assert_eq!(
            svg.matches(r#"class="foot""#).count(),
            2,
            "one and the legend's"
        );
        assert_eq!(svg.matches(r#"class="box""#).count(), 0);
        assert_eq!(svg.matches(r#"class="goal""#).count(), 1, "legend only");
        assert!(!svg.contains("somewhere"));

        // All-NaN data still yields a valid picture of the terrain.
        let path = [[f64::NAN, f64::NAN]];
        let mut p = run_picture(&t, &path, "nan");
        p.rho0 = f64::NAN;
        let svg = run_svg(&p);
        assert_document(&svg);
        assert!(!svg.contains("<polyline"));
    }

    #[test]
    fn coverage_draws_only_cells_in_the_domain() {
        let t = terrain();
        let mut cells = Vec::new();
        for i in 0..20 {
            for j in 0..5 {
                let (y, z) = (0.05 + 0.1 * i as f64, 0.45 + 0.1 * j as f64);
                let outcome = match (i + j) % 4 {
                    0 => CellOutcome::OutsideDomain,
                    1 => CellOutcome::Failed {
                        kind: if i < 10 { "hole" } else { "stumble" }.into(),
                    },
                    _ => CellOutcome::Reached { steps: 1 + i / 2 },
                };
                cells.push(CoverageCell { y, z, outcome });
            }
        }
        cells.push(CoverageCell {
            y: f64::NAN,
            z: 0.5,
            outcome: CellOutcome::Reached { steps: 3 },
        });
        let drawn = cells
            .iter()
            .filter(|c| c.y.is_finite() && !matches!(c.outcome, CellOutcome::OutsideDomain))
            .count();
        let p = CoveragePicture {
            terrain: &t,
            cells: &cells,
            cell: (0.1, 0.1),
            goal: [2.5, 0.7, 1.0],
            title: "coverage",
            subtitle: "",
        };
        let svg = coverage_svg(&p);
        assert_document(&svg);
        assert_eq!(svg.matches(r#"class="cell""#).count(), drawn);
        assert_eq!(svg.matches(r#"class="ground""#).count(), 2);
        assert!(svg.contains("failed: hole") && svg.contains("failed: stumble"));
        // 10 distinct step counts: one swatch each, no colour bar.
        assert!(!svg.contains("linearGradient"));

        let only_outside: Vec<CoverageCell> = cells
            .iter()
            .map(|c| CoverageCell {
                outcome: CellOutcome::OutsideDomain,
                ..c.clone()
            })
            .collect();
        let svg = coverage_svg(&CoveragePicture {
            cells: &only_outside,
            ..p
        });
        assert_document(&svg);
        assert_eq!(svg.matches(r#"class="cell""#).count(), 0);
    }

    #[test]
    fn many_step_counts_get_a_colour_bar() {
        let t = terrain();
        let cells: Vec<CoverageCell> = (0..30)
            .map(|i| CoverageCell {
                y: 0.05 + 0.1 * i as f64,
                z: 0.6,
                outcome: CellOutcome::Reached { steps: i },
            })
            .collect();
        let svg = coverage_svg(&CoveragePicture {
            terrain: &t,
            cells: &cells,
            cell: (0.1, 0.1),
            goal: [2.5, 0.7, 1.0],
            title: "bar",
            subtitle: "",
        });
        assert_document(&svg);
        assert!(svg.contains("<linearGradient"));
        assert_eq!(svg.matches(r#"class="cell""#).count(), 30);
    }

    #[test]
    fn equal_aspect_and_number_format() {
        let b = Bounds {
            y: (0.0, 10.0),
            z: (0.0, 2.0),
        };
        let f = Frame::new(b);
        // One metre is as long in y as in z.
        let sy = f.x(1.0) - f.x(0.0);
        let sz = f.v(0.0) - f.v(1.0);
        assert!((sy - sz).abs() < 1e-9);
        assert!((f.width - WIDTH).abs() < 1e-9);
        assert_eq!(N(1.0).to_string(), "1");
        assert_eq!(N(1.256).to_string(), "1.26");
        assert_eq!(N(-0.001).to_string(), "0");
        assert_eq!(N(f64::NAN).to_string(), "0");
        assert_eq!(tick_label(-0.0001, 1), "0.0");
        assert_eq!(nice_step(10.0, 10.0), 1.0);
        assert_eq!(nice_step(3.0, 10.0), 0.2);
        assert_eq!(ramp(0.0), "#deebf7");
        assert_eq!(ramp(1.0), "#08306b");
    }
}
