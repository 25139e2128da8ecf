//! Tests of the step bands against the shapes' own candidate search: a step the
//! bands refuse has an empty shape (sampled at random and at every band's ends),
//! and the bands refuse nearly every empty shape.

use super::*;
use crate::instantiate::ChoiceTable;
use crate::plan::PlanConfig;
use crate::policy::SituatedPolicy;
use crate::region::slip::SlipAdjust;
use crate::terrain::Segment;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The shape `(ti, tj, dk, dh)` as two situated policies: `i` on slot 0 at height
/// `dh`, `j` on slot `dk` at height 0.
fn pair(regions: &[TemplateRegions], l: f64, ti: usize, tj: usize, dk: i64, dh: f64) -> bool {
    let seg = |k: i64, h: f64| Segment::new(k, l, h, 1.0, 0).unwrap();
    let si = SituatedPolicy::new(&regions[ti], seg(0, dh));
    let sj = SituatedPolicy::new(&regions[tj], seg(dk, 0.0));
    !ChoiceTable::compute(&regions[ti], &si, &regions[tj], &sj)
        .1
        .is_empty()
}

/// `(t_i, t_j, Δk, Δh)`.
type Shape = (usize, usize, i64, f64);

/// What a sweep saw: shapes with a goal the bands refused (must be none), and
/// empty shapes, refused and admitted.
#[derive(Default, Debug)]
struct Sweep {
    wrongly_refused: Vec<Shape>,
    empty_refused: usize,
    empty_admitted: usize,
    non_empty: usize,
}

impl Sweep {
    /// Checks the shape `s`; `count` adds it to the sharpness counts (steps at
    /// band ends are admitted empty by construction, within [`PAD`]).
    fn check(&mut self, (r, b, l): (&[TemplateRegions], &StepBands, f64), s: Shape, count: bool) {
        let (ti, tj, dk, dh) = s;
        let has_goal = pair(r, l, ti, tj, dk, dh);
        match (has_goal, b.admits(ti, tj, dk, dh)) {
            (true, false) => self.wrongly_refused.push(s),
            _ if !count => {}
            (true, true) => self.non_empty += 1,
            (false, false) => self.empty_refused += 1,
            (false, true) => self.empty_admitted += 1,
        }
    }
}

/// Every template pair of `config`'s regions at offsets around its bands: random
/// steps, and each band's ends just inside and just outside.
fn sweep(config: &PlanConfig, seed: u64) -> Sweep {
    let l = config.policy.half_length;
    let regions = &config.template_regions().unwrap()[..];
    let b = StepBands::new(regions, l);
    let ctx = (regions, &b, l);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Sweep::default();
    let n = regions.len();
    for ti in 0..n {
        for tj in 0..n {
            let (dk_lo, ranges) = &b.pairs[ti * n + tj];
            for k in -1..=ranges.len() as i64 {
                let dk = dk_lo + k;
                for _ in 0..4 {
                    let dh = rng.random_range(-0.5..0.5);
                    out.check(ctx, (ti, tj, dk, dh), true);
                }
                let Some(&(a, z)) = usize::try_from(k).ok().and_then(|k| ranges.get(k)) else {
                    continue;
                };
                for &(lo, hi) in &b.bands[a as usize..z as usize] {
                    for d in [0.0, 0.5 * PAD, 2.0 * PAD, 1e-4] {
                        for dh in [lo + d, lo - d, hi + d, hi - d] {
                            out.check(ctx, (ti, tj, dk, dh), false);
                        }
                    }
                }
            }
        }
    }
    out
}

fn assert_sound_and_sharp(name: &str, s: &Sweep) {
    assert!(
        s.wrongly_refused.is_empty(),
        "{name}: {} shapes with a goal refused, e.g. {:?}",
        s.wrongly_refused.len(),
        &s.wrongly_refused[..s.wrongly_refused.len().min(5)]
    );
    let empty = s.empty_refused + s.empty_admitted;
    assert!(
        s.non_empty > 500 && empty > 500,
        "{name}: too few of either kind: {s:?}"
    );
    // Empty shapes the bands admit are those whose every candidate that passes
    // the tests fails the margin: rare.
    assert!(
        s.empty_refused as f64 >= 0.9 * empty as f64,
        "{name}: the bands refuse only {} of {empty} empty shapes",
        s.empty_refused
    );
}

#[test]
fn a_step_the_bands_refuse_has_an_empty_shape_and_most_empty_shapes_are_refused() {
    assert_sound_and_sharp("BHop", &sweep(&PlanConfig::default(), 1));
}

#[test]
fn the_bands_hold_for_the_slip_adjusted_regions() {
    let mut config = PlanConfig::default();
    config.policy.slip = Some(SlipAdjust::default());
    assert_sound_and_sharp("SLIP", &sweep(&config, 2));
}

#[test]
fn merged_bands_are_sorted_disjoint_and_cover_their_inputs() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..200 {
        let mut b: Vec<(f64, f64)> = (0..rng.random_range(0..12))
            .map(|_| {
                let lo: f64 = rng.random_range(-1.0..1.0);
                (lo, lo + rng.random_range(0.0..0.3))
            })
            .collect();
        let m = merged(&mut b.clone());
        assert!(m.windows(2).all(|w| w[0].1 < w[1].0), "{m:?}");
        for &(lo, hi) in &b {
            assert!(
                m.iter().any(|&(a, z)| a <= lo && hi <= z),
                "{lo}..{hi} not in {m:?}"
            );
        }
        // Nothing outside the inputs.
        b.sort_by(|x, y| x.0.total_cmp(&y.0));
        for &(a, z) in &m {
            assert!(b.iter().any(|&(lo, _)| lo == a) && b.iter().any(|&(_, hi)| hi == z));
        }
    }
}

#[test]
fn templates_outside_the_list_are_admitted() {
    let config = PlanConfig::default();
    let regions = config.template_regions().unwrap();
    let b = StepBands::new(&regions, config.policy.half_length);
    assert!(!b.is_empty());
    assert!(b.admits(regions.len(), 0, 0, 0.0));
    assert!(b.admits(0, regions.len(), 0, 0.0));
}
