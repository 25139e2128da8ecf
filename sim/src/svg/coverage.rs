//! The domain-of-attraction map (like the paper's Figs. 16, 17 and 20): a grid
//! of initial apex positions coloured by the number of steps to the goal, or by
//! failure kind; starts outside every domain are left blank.

use std::collections::BTreeSet;
use std::fmt::{self, Write as _};

use stride_core::terrain::Terrain;

use super::axes::{write_axes, write_grid};
use super::format::N;
use super::frame::{finite2, Bounds, Frame};
use super::ground::write_ground;
use super::legend::{total_height, write_legend, Item, Swatch};
use super::marks::goal_dot;
use super::page::{write_footer, write_header};
use super::style::{ramp, CLIP_ID, FAIL_SHADES, MAX_STEP_SWATCHES, RAMP_ID};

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

/// Renders a domain-of-attraction map as a complete standalone SVG document.
pub fn coverage_svg(p: &CoveragePicture) -> String {
    let mut out = String::new();
    write_coverage(&mut out, p).expect("writing to a String cannot fail");
    out
}

/// Whether a cell is drawn: a finite centre, in some domain.
fn drawn(c: &CoverageCell) -> bool {
    finite2(c.y, c.z) && !matches!(c.outcome, CellOutcome::OutsideDomain)
}

fn write_coverage(out: &mut String, p: &CoveragePicture) -> fmt::Result {
    let (dy, dz) = cell_size(p.cell);
    let mut f = Frame::new(coverage_bounds(p, dy, dz));
    f.fit_text(p.title, p.subtitle);
    let palette = Palette::of(p.cells);
    let items = palette.legend();

    let height = total_height(&f, &items);
    write_header(out, &f, height, p.title, p.subtitle)?;
    if palette.needs_bar() {
        write_ramp(out)?;
    }
    write_grid(out, &f)?;
    writeln!(out, r#"<g clip-path="url(#{CLIP_ID})">"#)?;
    write_cells(out, &f, p.cells, (dy, dz), &palette)?;
    write_ground(out, &f, p.terrain)?;
    if finite2(p.goal[0], p.goal[1]) {
        goal_dot(out, f.x(p.goal[0]), f.v(p.goal[1]))?;
    }
    writeln!(out, "</g>")?;
    write_axes(out, &f)?;
    write_legend(out, &f, &items)?;
    write_footer(out)
}

/// The cell size `(dy, dz)` (m) as drawn: its magnitude, 0 where not finite.
fn cell_size(cell: (f64, f64)) -> (f64, f64) {
    let (dy, dz) = (cell.0.abs(), cell.1.abs());
    (
        if dy.is_finite() { dy } else { 0.0 },
        if dz.is_finite() { dz } else { 0.0 },
    )
}

/// The extent of the terrain, every finite cell and the goal.
fn coverage_bounds(p: &CoveragePicture, dy: f64, dz: f64) -> Bounds {
    let mut b = Bounds::new();
    b.add_terrain(p.terrain);
    for c in p.cells.iter().filter(|c| finite2(c.y, c.z)) {
        b.add(c.y - dy / 2.0, c.z - dz / 2.0);
        b.add(c.y + dy / 2.0, c.z + dz / 2.0);
    }
    b.add(p.goal[0], p.goal[1]);
    b
}

/// How the drawn cells are coloured: steps to the goal on the blue ramp from
/// the fewest to the most, each failure kind its own light red.
struct Palette<'a> {
    /// The distinct step counts of the drawn cells.
    steps: BTreeSet<usize>,
    /// The distinct failure kinds of the drawn cells, sorted.
    kinds: Vec<&'a str>,
    /// The fewest and the most steps (0 when no cell reached the goal).
    lo: usize,
    hi: usize,
}

impl<'a> Palette<'a> {
    fn of(cells: &'a [CoverageCell]) -> Palette<'a> {
        let steps: BTreeSet<usize> = cells
            .iter()
            .filter(|c| drawn(c))
            .filter_map(|c| match c.outcome {
                CellOutcome::Reached { steps } => Some(steps),
                _ => None,
            })
            .collect();
        let kinds: BTreeSet<&str> = cells
            .iter()
            .filter(|c| drawn(c))
            .filter_map(|c| match &c.outcome {
                CellOutcome::Failed { kind } => Some(kind.as_str()),
                _ => None,
            })
            .collect();
        let (lo, hi) = (
            steps.first().copied().unwrap_or(0),
            steps.last().copied().unwrap_or(0),
        );
        Palette {
            steps,
            kinds: kinds.into_iter().collect(),
            lo,
            hi,
        }
    }

    /// Whether the step counts get a colour bar rather than one swatch each.
    fn needs_bar(&self) -> bool {
        self.steps.len() > MAX_STEP_SWATCHES
    }

    fn step_colour(&self, s: usize) -> String {
        if self.hi > self.lo {
            ramp((s - self.lo) as f64 / (self.hi - self.lo) as f64)
        } else {
            ramp(0.5)
        }
    }

    fn kind_colour(&self, k: &str) -> &'static str {
        let i = self.kinds.iter().position(|&q| q == k).unwrap_or(0);
        FAIL_SHADES[i % FAIL_SHADES.len()]
    }

    /// The fill of a cell, `None` for a cell outside every domain.
    fn fill(&self, outcome: &CellOutcome) -> Option<String> {
        match outcome {
            CellOutcome::Reached { steps } => Some(self.step_colour(*steps)),
            CellOutcome::Failed { kind } => Some(self.kind_colour(kind).to_string()),
            CellOutcome::OutsideDomain => None,
        }
    }

    /// The legend: the step counts (or the bar), the failure kinds, the blank
    /// cell and the goal.
    fn legend(&self) -> Vec<Item> {
        let mut items = Vec::new();
        if !self.steps.is_empty() {
            items.push(Item::new(Swatch::Text, "steps to goal:"));
            if self.needs_bar() {
                let (min, max) = (self.lo, self.hi);
                items.push(Item::new(Swatch::Bar { min, max }, ""));
            } else {
                for &s in &self.steps {
                    items.push(Item::new(
                        Swatch::Rect {
                            fill: self.step_colour(s),
                            opacity: 1.0,
                            stroke: "#888888".into(),
                        },
                        s.to_string(),
                    ));
                }
            }
        }
        for k in &self.kinds {
            items.push(Item::new(
                Swatch::Rect {
                    fill: self.kind_colour(k).into(),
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
        items
    }
}

/// The gradient the colour bar is filled with: the ramp in eight steps.
fn write_ramp(out: &mut String) -> fmt::Result {
    write!(out, r#"<defs><linearGradient id="{RAMP_ID}">"#)?;
    for i in 0..=8 {
        let t = i as f64 / 8.0;
        write!(out, r#"<stop offset="{}" stop-color="{}"/>"#, N(t), ramp(t))?;
    }
    writeln!(out, "</linearGradient></defs>")
}

/// One rectangle per drawn cell, `(dy, dz)` (m) in size, at least half a pixel.
fn write_cells(
    out: &mut String,
    f: &Frame,
    cells: &[CoverageCell],
    (dy, dz): (f64, f64),
    palette: &Palette,
) -> fmt::Result {
    writeln!(out, r#"<g class="cells" shape-rendering="crispEdges">"#)?;
    let (w, h) = ((dy * f.s).max(0.5), (dz * f.s).max(0.5));
    for c in cells.iter().filter(|c| drawn(c)) {
        let Some(fill) = palette.fill(&c.outcome) else {
            continue;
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
    writeln!(out, "</g>")
}
