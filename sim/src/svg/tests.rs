//! The figures as documents: well formed, escaped, free of non-finite numbers,
//! with what each input asks for drawn and nothing else.

use super::axes::nice_step;
use super::format::{tick_label, N};
use super::frame::{Bounds, Frame};
use super::style::{ramp, WIDTH};
use super::*;
use stride_core::terrain::Terrain;

fn terrain() -> Terrain {
    Terrain::builder()
        .flat(0.0..1.0, 0.0)
        .flat(1.5..3.0, 0.3)
        .build()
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

fn run_picture<'a>(terrain: &'a Terrain, path: &'a [[f64; 2]], title: &'a str) -> RunPicture<'a> {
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
