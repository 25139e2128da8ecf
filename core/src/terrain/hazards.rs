//! A seeded generator of *hazard* courses: the terrain shapes that walk a
//! limited-range online planner into dead ends, yet stay feasible for the
//! hopper (apex about 1.3 m above the ground, speeds up to 2.5 m/s) when the
//! whole course is planned at once. Where [`generate`](super::generate) makes
//! courses uniformly rough, this one strings together the situations in which
//! what lies just beyond the sensor decides what the hopper must do now.
//!
//! The course starts with 2.5 m of flat ground at height 0 (from `y = -1`) and
//! then draws a random sequence of features:
//!
//! - **riser beside a narrow platform**: a platform 0.3–0.6 m wide with a step of
//!   0.2–0.35 m up or down onto it or off it. A planner that sees the riser late
//!   has no room on the narrow platform to adjust its speed or height for it.
//! - **fast approach**: a flat run-up 2.5–4 m long, then a gap of 0.3–0.7 m or a
//!   riser of 0.15–0.35 m. The run-up invites speed that the obstacle at its end
//!   may not allow.
//! - **steps** up and down of 0.05–0.35 m between platforms 0.3–1.8 m wide.
//! - **gaps** of 0.3–0.7 m between platforms 0.3–1.8 m wide.
//!
//! Every joint between two platforms is either a *step* (touching platforms at
//! least 0.05 m apart in height, so that each platform is its own flat extent)
//! or a *gap* (a hole, with at most ±0.1 m of height change across it). The
//! bounds keep each feature feasible: no gap is wider than 0.7 m, no step taller
//! than 0.35 m, no platform narrower than 0.3 m, and a gap and a riser taller than
//! 0.2 m are never on the two sides of one platform (a gap then a riser makes
//! infeasible combinations): a spacer platform is put between them instead.
//! Heights stay in `[-0.6, 0.8]`; a step that would leave that band is taken the
//! other way. The course ends with 2 m of flat ground, where [`Course::goal`]
//! puts the goal. The same `(length, seed)` always gives the same course.

use super::generate::{Course, CourseError, GOAL_HEIGHT};
use super::{Region, Terrain};
use crate::model::Apex;
use rand::Rng;
use rand_chacha::rand_core::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::ops::RangeInclusive;

/// What to generate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HazardSpec {
    /// Length of the course, m (in `[5, MAX_LENGTH]`).
    pub length: f64,
    /// Seed.
    pub seed: u64,
}

/// The longest course generated, m: about 70 bytes of JSON per metre, so this
/// bounds a course file to tens of megabytes.
pub const MAX_LENGTH: f64 = 1e6;
/// The narrowest platform, m: room for one stance with some margin.
pub const MIN_PLATFORM: f64 = 0.3;
/// The widest gap, m.
pub const MAX_GAP: f64 = 0.7;
/// The tallest step, m.
pub const MAX_STEP: f64 = 0.35;
/// The tallest riser allowed on the other side of a platform from a gap, m.
pub const RISER_BESIDE_GAP: f64 = 0.2;
/// The band the ground height stays in, m.
pub const HEIGHTS: RangeInclusive<f64> = -0.6..=0.8;

/// How two consecutive platforms are joined.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Joint {
    /// Touching platforms; the height change, m.
    Step(f64),
    /// A hole `width` wide, with a height change `dh` across it, m.
    Gap { width: f64, dh: f64 },
}

impl Joint {
    /// A riser taller than [`RISER_BESIDE_GAP`].
    fn is_tall_riser(self) -> bool {
        matches!(self, Joint::Step(dh) if dh.abs() > RISER_BESIDE_GAP + 1e-9)
    }

    fn is_gap(self) -> bool {
        matches!(self, Joint::Gap { .. })
    }
}

/// The course under construction.
struct Builder {
    rng: ChaCha8Rng,
    regions: Vec<Region>,
    height: f64,
    /// Features end here: 2 m before the course's end.
    stop: f64,
    /// The joint before the last platform (`None` for the start).
    last: Option<Joint>,
    /// No room is left for another platform.
    full: bool,
}

impl HazardSpec {
    /// Generates the course; see the [module docs](self).
    pub fn generate(&self) -> Result<Course, CourseError> {
        if !(self.length.is_finite() && self.length >= 5.0) {
            return Err(CourseError::Length(self.length));
        }
        if self.length > MAX_LENGTH {
            return Err(CourseError::TooLong {
                length: self.length,
                max: MAX_LENGTH,
            });
        }
        let mut b = Builder {
            rng: ChaCha8Rng::seed_from_u64(self.seed),
            regions: vec![Region {
                from: -1.0,
                to: 1.5,
                height: 0.0,
            }],
            height: 0.0,
            stop: self.length - 2.0,
            last: None,
            full: false,
        };
        while !b.full {
            b.feature();
        }
        let last = b.end();
        b.regions.push(Region {
            from: last,
            to: last.max(b.stop) + 2.0,
            height: b.height,
        });
        let terrain_end = b.end();
        let terrain = Terrain::new(b.regions)
            .expect("generated regions are sorted, finite and disjoint")
            .with_meta(
                Some(format!("hazards-{}m-s{}", self.length, self.seed)),
                Some(format!(
                    "generated by `stride course --kind hazards --length {} --seed {}`: \
                     narrow platforms beside risers, fast approaches, steps and gaps",
                    self.length, self.seed
                )),
            );
        let goal = Apex::new(terrain_end - 1.0, b.height + GOAL_HEIGHT, 0.0);
        Ok(Course { terrain, goal })
    }
}

impl Builder {
    /// Appends one feature, drawn uniformly from the four kinds; sets `full` when
    /// the course has no room left.
    fn feature(&mut self) {
        match self.rng.random_range(0..4) {
            0 => self.narrow_riser(),
            1 => self.fast_approach(),
            2 => {
                for _ in 0..self.rng.random_range(2..=4) {
                    let joint = Joint::Step(self.signed(0.05..=MAX_STEP));
                    let width = self.length(MIN_PLATFORM..=1.8);
                    self.push(joint, width);
                }
            }
            _ => {
                for _ in 0..self.rng.random_range(1..=3) {
                    let joint = self.gap(0.3..=MAX_GAP);
                    let width = self.length(MIN_PLATFORM..=1.8);
                    self.push(joint, width);
                }
            }
        }
    }

    /// A platform 0.3–0.6 m wide with a riser of 0.2–0.35 m before or after it
    /// and a small step on its other side.
    fn narrow_riser(&mut self) {
        let riser = Joint::Step(self.signed(RISER_BESIDE_GAP..=MAX_STEP));
        let small = Joint::Step(self.signed(0.05..=0.15));
        let narrow = self.length(MIN_PLATFORM..=0.6);
        let landing = self.length(0.6..=1.8);
        let (onto, off) = if self.rng.random_bool(0.5) {
            (riser, small)
        } else {
            (small, riser)
        };
        if self.push(onto, narrow) {
            self.push(off, landing);
        }
    }

    /// A flat run-up 2.5–4 m long, then a gap of 0.3–0.7 m or a riser of
    /// 0.15–0.35 m onto a landing platform.
    fn fast_approach(&mut self) {
        let step = Joint::Step(self.signed(0.05..=0.15));
        let run_up = self.length(2.5..=4.0);
        let obstacle = if self.rng.random_bool(0.5) {
            self.gap(0.3..=MAX_GAP)
        } else {
            Joint::Step(self.signed(0.15..=MAX_STEP))
        };
        let landing = self.length(0.6..=1.8);
        if self.push(step, run_up) {
            self.push(obstacle, landing);
        }
    }

    /// Appends `joint` and a platform `width` wide after it, first a spacer
    /// platform if `joint` and the previous joint would put a gap and a tall
    /// riser on the two sides of one platform. False once the course is full.
    fn push(&mut self, joint: Joint, width: f64) -> bool {
        let clash = self.last.is_some_and(|last| {
            (last.is_gap() && joint.is_tall_riser()) || (last.is_tall_riser() && joint.is_gap())
        });
        if clash {
            let spacer = Joint::Step(self.signed(0.05..=0.15));
            let spacer_width = self.length(0.6..=1.2);
            if !self.place(spacer, spacer_width) {
                return false;
            }
        }
        self.place(joint, width)
    }

    /// Appends `joint` and a platform `width` wide (cut at `stop`), or sets
    /// `full` if less than [`MIN_PLATFORM`] would be left of it.
    fn place(&mut self, joint: Joint, width: f64) -> bool {
        if self.full {
            return false;
        }
        let (gap, dh) = match joint {
            Joint::Step(dh) => (0.0, dh),
            Joint::Gap { width, dh } => (width, dh),
        };
        let from = round(self.end() + gap);
        let to = round(from + width).min(self.stop);
        if to - from < MIN_PLATFORM - 1e-9 {
            self.full = true;
            return false;
        }
        // Reflect a step that would leave the band: it is at most 0.35 m and the
        // band is 1.4 m tall, so the other way stays inside.
        let dh = if HEIGHTS.contains(&(self.height + dh)) {
            dh
        } else {
            -dh
        };
        self.height = round(self.height + dh);
        self.regions.push(Region {
            from,
            to,
            height: self.height,
        });
        self.last = Some(match joint {
            Joint::Step(_) => Joint::Step(dh),
            Joint::Gap { width, .. } => Joint::Gap { width, dh },
        });
        true
    }

    /// The right end of the last platform.
    fn end(&self) -> f64 {
        self.regions.last().map_or(0.0, |r| r.to)
    }

    /// A length drawn from `range`, to the millimetre.
    fn length(&mut self, range: RangeInclusive<f64>) -> f64 {
        round(self.rng.random_range(range))
    }

    /// A height change with its size drawn from `size` and a random sign, to the millimetre.
    fn signed(&mut self, size: RangeInclusive<f64>) -> f64 {
        let size = self.length(size);
        if self.rng.random_bool(0.5) {
            size
        } else {
            -size
        }
    }

    /// A gap with its width drawn from `width` and at most ±0.1 m of height change.
    fn gap(&mut self, width: RangeInclusive<f64>) -> Joint {
        Joint::Gap {
            width: self.length(width),
            dh: self.signed(0.0..=0.1),
        }
    }
}

/// Rounds to the millimetre, so the course reads well as JSON.
fn round(x: f64) -> f64 {
    (x * 1000.0).round() / 1000.0
}

#[cfg(test)]
mod tests {
    use super::*;

    fn course(length: f64, seed: u64) -> Course {
        HazardSpec { length, seed }.generate().unwrap()
    }

    /// `(gap width, height change)` of each joint between consecutive regions.
    fn joints(r: &[Region]) -> Vec<(f64, f64)> {
        r.windows(2)
            .map(|w| (w[1].from - w[0].to, w[1].height - w[0].height))
            .collect()
    }

    #[test]
    fn the_same_seed_gives_the_same_course_and_another_seed_another() {
        let a = course(60.0, 3);
        assert_eq!(a, course(60.0, 3));
        let b = course(60.0, 4);
        assert_ne!(a.terrain.regions(), b.terrain.regions());
        let (lo, hi) = a.terrain.span();
        assert_eq!(lo, -1.0);
        assert!((60.0..=60.0 + 1e-9).contains(&hi), "{hi}");
        assert_eq!(a.terrain.regions()[0].height, 0.0);
        assert_eq!(a.terrain.flat_extent(0.0), Some((-1.0, 1.5)));
        let last = a.terrain.regions().last().unwrap();
        assert_eq!(a.goal, Apex::new(hi - 1.0, last.height + GOAL_HEIGHT, 0.0));
        let (from, to) = a.terrain.flat_extent(hi).unwrap();
        assert!(to - from >= 2.0 - 1e-9, "{from} {to}");
    }

    #[test]
    fn features_stay_within_the_feasible_bounds() {
        for seed in 0..20 {
            let c = course(300.0, seed);
            let r = c.terrain.regions();
            for reg in r {
                assert!(reg.to - reg.from >= MIN_PLATFORM - 1e-9, "{seed}: {reg:?}");
                assert!(HEIGHTS.contains(&reg.height), "{seed}: {reg:?}");
            }
            let j = joints(r);
            for &(gap, dh) in &j {
                assert!((0.0..=MAX_GAP + 1e-9).contains(&gap), "{seed}: {gap}");
                assert!(dh.abs() <= MAX_STEP + 1e-9, "{seed}: {dh}");
                assert!(gap == 0.0 || dh.abs() <= 0.1 + 1e-9, "{seed}: {gap} {dh}");
            }
            let tall = |(gap, dh): (f64, f64)| gap == 0.0 && dh.abs() > RISER_BESIDE_GAP + 1e-9;
            for w in j.windows(2) {
                let clash = (w[0].0 > 0.0 && tall(w[1])) || (tall(w[0]) && w[1].0 > 0.0);
                assert!(
                    !clash,
                    "{seed}: gap and tall riser beside one platform: {w:?}"
                );
            }
        }
    }

    #[test]
    fn a_long_course_has_every_kind_of_feature() {
        let c = course(300.0, 1);
        let r = c.terrain.regions();
        let j = joints(r);
        let width = |i: usize| r[i].to - r[i].from;
        let is_gap = |i: usize| j[i].0 > 0.0;
        let is_step = |i: usize, min: f64| j[i].0 == 0.0 && j[i].1.abs() >= min - 1e-9;
        assert!((0..j.len()).any(is_gap), "a gap");
        assert!(
            (0..j.len()).any(|i| j[i].0 == 0.0 && j[i].1 < -0.05),
            "a step down"
        );
        let narrow_riser = (1..r.len() - 1)
            .any(|i| width(i) <= 0.6 + 1e-9 && (is_step(i - 1, 0.2) || is_step(i, 0.2)));
        assert!(narrow_riser, "a riser beside a narrow platform");
        let fast_approach =
            (1..r.len() - 1).any(|i| width(i) >= 2.5 - 1e-9 && (is_gap(i) || is_step(i, 0.15)));
        assert!(fast_approach, "a long run-up before a gap or riser");
    }

    #[test]
    fn bad_lengths_are_refused() {
        for length in [1.0, 4.999, -10.0, f64::NAN, f64::INFINITY] {
            assert!(
                matches!(
                    HazardSpec { length, seed: 0 }.generate(),
                    Err(CourseError::Length(_))
                ),
                "{length}"
            );
        }
        let e = HazardSpec {
            length: 2e6,
            seed: 0,
        }
        .generate()
        .unwrap_err();
        assert!(matches!(e, CourseError::TooLong { .. }), "{e}");
        assert!(e.to_string().contains("at most"), "{e}");
        assert!(HazardSpec {
            length: 5.0,
            seed: 0
        }
        .generate()
        .is_ok());
    }
}
