//! The plot's geometry: the extent of the data, and the map from world metres
//! to pixels with an equal aspect ratio.

use stride_core::terrain::Terrain;

use super::format::text_width;
use super::style::{LEFT, MAX_PLOT_H, MIN_PLOT_H, RIGHT, TOP, WIDTH};

/// Whether a point `(y, z)` can be drawn: non-finite points are skipped.
pub(super) fn finite2(y: f64, z: f64) -> bool {
    y.is_finite() && z.is_finite()
}

/// Extent of finite data in `(y, z)`.
#[derive(Debug, Clone, Copy)]
pub(super) struct Bounds {
    pub(super) y: (f64, f64),
    pub(super) z: (f64, f64),
}

impl Bounds {
    pub(super) fn new() -> Bounds {
        Bounds {
            y: (f64::INFINITY, f64::NEG_INFINITY),
            z: (f64::INFINITY, f64::NEG_INFINITY),
        }
    }

    pub(super) fn add(&mut self, y: f64, z: f64) {
        if finite2(y, z) {
            self.add_y(y);
            self.add_z(z);
        }
    }

    pub(super) fn add_y(&mut self, y: f64) {
        if y.is_finite() {
            self.y = (self.y.0.min(y), self.y.1.max(y));
        }
    }

    pub(super) fn add_z(&mut self, z: f64) {
        if z.is_finite() {
            self.z = (self.z.0.min(z), self.z.1.max(z));
        }
    }

    pub(super) fn add_terrain(&mut self, terrain: &Terrain) {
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
pub(super) struct Frame {
    pub(super) y0: f64,
    pub(super) y1: f64,
    pub(super) z0: f64,
    pub(super) z1: f64,
    /// Pixels per metre.
    pub(super) s: f64,
    pub(super) pw: f64,
    pub(super) ph: f64,
    pub(super) width: f64,
}

impl Frame {
    /// A frame around `b`, with a margin, more of it below (where the ground is).
    pub(super) fn new(b: Bounds) -> Frame {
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
    pub(super) fn fit_text(&mut self, title: &str, subtitle: &str) {
        let need = LEFT + (text_width(title) * 1.5).max(text_width(subtitle) * 1.1) + RIGHT;
        self.width = self.width.max(need.min(2.0 * WIDTH));
    }

    /// Width available to the legend rows.
    pub(super) fn legend_width(&self) -> f64 {
        self.width - LEFT - RIGHT
    }

    pub(super) fn x(&self, y: f64) -> f64 {
        LEFT + (y - self.y0) * self.s
    }

    pub(super) fn v(&self, z: f64) -> f64 {
        TOP + (self.z1 - z) * self.s
    }

    pub(super) fn bottom(&self) -> f64 {
        TOP + self.ph
    }

    pub(super) fn right(&self) -> f64 {
        LEFT + self.pw
    }
}
