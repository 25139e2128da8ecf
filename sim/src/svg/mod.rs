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
//! that no `NaN` ever reaches the output. (No SVG crate: the two figures need a
//! dozen element kinds, and exact control of the numbers keeps the output
//! byte-stable.)
//!
//! The module is a small plotting kit and the two figures drawn with it:
//!
//! | file | holds |
//! |---|---|
//! | `style` | page layout (px), colours, the steps ramp |
//! | `format` | numbers and text as they are written (`N`, `Esc`, tick labels) |
//! | `frame` | the data's extent and the equal-aspect map from metres to pixels |
//! | `page`, `axes`, `ground`, `legend`, `marks` | the parts both figures draw |
//! | `run` | [`RunPicture`] and [`run_svg`] |
//! | `coverage` | [`CoveragePicture`] and [`coverage_svg`] |

mod axes;
mod coverage;
mod format;
mod frame;
mod ground;
mod legend;
mod marks;
mod page;
mod run;
mod style;
#[cfg(test)]
mod tests;

pub use coverage::{coverage_svg, CellOutcome, CoverageCell, CoveragePicture};
pub use run::{run_svg, ApexBox, BoxKind, RunPicture};
