//! The ground: one filled grey polygon per terrain region reaching down to the
//! bottom of the plot, with a darker top edge; holes are left empty.

use std::fmt::{self, Write as _};

use stride_core::terrain::Terrain;

use super::format::N;
use super::frame::Frame;
use super::style::{GROUND_FILL, GROUND_SIDE, GROUND_TOP};

/// One grey polygon per region down to the bottom of the plot, then the darker top edges.
pub(super) fn write_ground(out: &mut String, f: &Frame, terrain: &Terrain) -> fmt::Result {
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
