//! The grid of start apexes of a sweep, bounded before anything is allocated.

use serde::{Deserialize, Serialize};
use stride_core::model::Apex;
use stride_core::plan::Plan;
use thiserror::Error;

/// Most grid points of one sweep: 2000 × 2000, the `--n` box's own limit. Testing
/// that many against the `rough-10m` deployment took 1.1 s and 126 MB (release
/// build, a box below the domain so nothing ran); the default global grid on
/// `rough-10m` has 10 395 points (4 714 in the domain).
pub const MAX_GRID_POINTS: usize = 4_000_000;

/// Why a grid cannot be swept.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum GridError {
    /// More points than [`MAX_GRID_POINTS`] (the terrain's span and heights set the
    /// global grid's size).
    #[error(
        "the start grid would have {ny} × {nz} = {points:.0} points, more than the limit of \
         {max}: use a coarser --spacing or a --y/--z/--n box"
    )]
    TooLarge {
        /// Points along `y` (as a real number: it may not fit an integer).
        ny: f64,
        /// Points along `z`.
        nz: f64,
        /// Their product.
        points: f64,
        /// [`MAX_GRID_POINTS`].
        max: usize,
    },
    /// A range, spacing or count that is NaN, infinite, empty or not positive.
    #[error("bad start grid: {0}")]
    Invalid(String),
}

/// Which apex states to start from, all at one speed `ẏ0`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Grid {
    /// A regular grid over a box in `(y, z)`, `n = (ny, nz)` points.
    Box {
        /// `y` range, m.
        y: (f64, f64),
        /// Apex height range (world), m.
        z: (f64, f64),
        /// Points along `y` and `z`.
        n: (usize, usize),
    },
    /// A regular grid of spacing `(dy, dz)` over the whole course, from the lowest
    /// virtual ground to the highest apex any template allows: the global domain.
    Global {
        /// Spacing along `y`, m.
        dy: f64,
        /// Spacing along `z`, m.
        dz: f64,
    },
}

/// The axes of a grid: first value, step, count, along `y` and `z`.
struct Axes {
    y: (f64, f64, usize),
    z: (f64, f64, usize),
}

impl Grid {
    /// The axes on `plan`, refused before allocating if the grid is malformed or
    /// has more than [`MAX_GRID_POINTS`] points.
    fn axes(&self, plan: &Plan) -> Result<Axes, GridError> {
        let bad = |what: String| Err(GridError::Invalid(what));
        let (y, z, ny, nz) = match *self {
            Grid::Box { y, z, n } => {
                for (name, (a, b)) in [("y", y), ("z", z)] {
                    if !(a.is_finite() && b.is_finite() && a <= b) {
                        return bad(format!("the {name} range {a},{b} must be finite, lo ≤ hi"));
                    }
                }
                if n.0 == 0 || n.1 == 0 {
                    return bad(format!("{} × {} points: both must be ≥ 1", n.0, n.1));
                }
                let step = |(a, b): (f64, f64), n: usize| {
                    if n <= 1 {
                        0.05
                    } else {
                        (b - a) / (n - 1) as f64
                    }
                };
                (
                    (y.0, step(y, n.0)),
                    (z.0, step(z, n.1)),
                    n.0 as f64,
                    n.1 as f64,
                )
            }
            Grid::Global { dy, dz } => {
                if !(dy.is_finite() && dz.is_finite() && dy > 0.0 && dz > 0.0) {
                    return bad(format!("spacing {dy},{dz} must be finite and positive"));
                }
                let (y0, y1) = plan.terrain.span();
                let hs = plan.terrain.regions().iter().map(|r| r.height);
                let (hmin, hmax) = hs.fold((f64::MAX, f64::MIN), |(a, b), h| (a.min(h), b.max(h)));
                let rho0 = plan.config.policy.params.rho0;
                let zmax_rel = plan
                    .regions
                    .iter()
                    .map(|r| r.domain_box.z.hi - rho0)
                    .fold(0.0, f64::max);
                let (z0, z1) = (hmin + rho0, hmax + rho0 + zmax_rel);
                (
                    (y0, dy),
                    (z0, dz),
                    ((y1 - y0) / dy).floor() + 1.0,
                    ((z1 - z0) / dz).floor() + 1.0,
                )
            }
        };
        let points = ny * nz;
        // Compared as reals: the counts of a huge terrain need not fit a usize.
        if !(points.is_finite() && points <= MAX_GRID_POINTS as f64) {
            return Err(GridError::TooLarge {
                ny,
                nz,
                points,
                max: MAX_GRID_POINTS,
            });
        }
        Ok(Axes {
            y: (y.0, y.1, ny as usize),
            z: (z.0, z.1, nz as usize),
        })
    }

    /// The grid's points at speed `ydot`, `y`-major, and the cell size.
    pub fn points(&self, plan: &Plan, ydot: f64) -> Result<(Vec<Apex>, (f64, f64)), GridError> {
        let a = self.axes(plan)?;
        let coords = |(first, step, n): (f64, f64, usize), hi: Option<f64>| -> Vec<f64> {
            (0..n)
                .map(|i| match hi {
                    Some(b) if n > 1 => first + (b - first) * i as f64 / (n - 1) as f64,
                    _ => first + step * i as f64,
                })
                .collect()
        };
        let (yhi, zhi) = match *self {
            Grid::Box { y, z, .. } => (Some(y.1), Some(z.1)),
            Grid::Global { .. } => (None, None),
        };
        let (ys, zs) = (coords(a.y, yhi), coords(a.z, zhi));
        let mut out = Vec::with_capacity(ys.len() * zs.len());
        for &y in &ys {
            for &z in &zs {
                out.push(Apex::new(y, z, ydot));
            }
        }
        Ok((out, (a.y.1, a.z.1)))
    }
}
