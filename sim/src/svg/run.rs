//! The picture of one run (like the paper's Figs. 13, 19 and 21): the body path,
//! apexes, footholds with the leg at touchdown, the goal, an optional failure and
//! optional shaded cross-sections of policy domains and goal regions.

use std::fmt::{self, Write as _};

use stride_core::terrain::Terrain;

use super::axes::{write_axes, write_grid};
use super::format::{text_width, Esc, N};
use super::frame::{finite2, Bounds, Frame};
use super::ground::write_ground;
use super::legend::{total_height, write_legend, Item, Swatch};
use super::marks::{apex_circle, cross, foot_marker, goal_dot};
use super::page::{write_footer, write_header};
use super::style::{CLIP_ID, DOMAIN, FAIL, GOAL_EDGE, GOAL_FILL, INK, LEG, PATH, TOP};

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

/// Renders one run as a complete standalone SVG document.
pub fn run_svg(p: &RunPicture) -> String {
    let mut out = String::new();
    write_run(&mut out, p).expect("writing to a String cannot fail");
    out
}

/// The extent of everything drawn; boxes widen it only vertically.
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

/// The legend: the marks always drawn, then failure and box kinds when present.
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

/// The shaded boxes: domains first, then goal regions on top.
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
    write_legs(out, &f, p.footholds, p.rho0)?;
    write_path(out, &f, p.path)?;
    for q in p.footholds.iter().filter(|q| finite2(q[0], q[1])) {
        foot_marker(out, f.x(q[0]), f.v(q[1]))?;
    }
    write_apexes(out, &f, p.apexes)?;
    if finite2(p.goal[0], p.goal[1]) {
        goal_dot(out, f.x(p.goal[0]), f.v(p.goal[1]))?;
    }
    writeln!(out, "</g>")?;

    if let Some((kind, at)) = p.failure.filter(|(_, at)| finite2(at[0], at[1])) {
        write_failure(out, &f, kind, at)?;
    }
    write_axes(out, &f)?;
    write_legend(out, &f, &items)?;
    write_footer(out)
}

/// The leg at each touchdown, from the foot up to the body `rho0` above it;
/// nothing when `rho0` is not a positive length.
fn write_legs(out: &mut String, f: &Frame, footholds: &[[f64; 2]], rho0: f64) -> fmt::Result {
    if !(rho0.is_finite() && rho0 > 0.0) {
        return Ok(());
    }
    writeln!(
        out,
        r#"<g class="legs" stroke="{LEG}" stroke-width="1.6" stroke-linecap="round">"#
    )?;
    for q in footholds.iter().filter(|q| finite2(q[0], q[1])) {
        writeln!(
            out,
            r#"<line x1="{}" y1="{}" x2="{}" y2="{}"/>"#,
            N(f.x(q[0])),
            N(f.v(q[1])),
            N(f.x(q[0])),
            N(f.v(q[1] + rho0))
        )?;
    }
    writeln!(out, "</g>")
}

/// The apexes as circles, the first (the start) as a cross drawn over them.
fn write_apexes(out: &mut String, f: &Frame, apexes: &[[f64; 3]]) -> fmt::Result {
    let mut apexes = apexes.iter().filter(|a| finite2(a[0], a[1]));
    let start = apexes.next();
    for a in apexes {
        apex_circle(out, f.x(a[0]), f.v(a[1]))?;
    }
    if let Some(a) = start {
        cross(out, f.x(a[0]), f.v(a[1]), 5.0, INK, 2.0)?;
    }
    Ok(())
}

/// A red cross where the run failed, with the failure's kind beside it (on the
/// left where it would run past the plot's right edge).
fn write_failure(out: &mut String, f: &Frame, kind: &str, at: [f64; 2]) -> fmt::Result {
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
    )
}
