//! Property tests of the BHop deadbeat controller (25)–(29) against the apex
//! return map (22): over the paper's twenty templates, the control computed from a
//! domain point to a feasible goal must be admissible and must land the stride
//! exactly on the goal; malformed inputs must be refused without panicking.

use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::{FRAC_PI_2, PI};
use std::sync::OnceLock;
use stride_core::model::bhop::{apex_return_map, deadbeat, BhopControl};
use stride_core::model::{Apex, ModelError, Params};
use stride_core::region::{Box3, TemplateRegions};
use stride_core::template::{paper_templates, ControlLimits, Interval};

/// Half segment length `l` of the paper's experiments (2l = 0.15 m).
const HALF_LENGTH: f64 = 0.075;
/// Rounding slack when comparing a control with its limits.
const LIMIT_TOL: f64 = 1e-12;
/// Required accuracy of the return map on the target apex.
const HIT_TOL: f64 = 1e-9;

fn regions() -> &'static [TemplateRegions] {
    static R: OnceLock<Vec<TemplateRegions>> = OnceLock::new();
    R.get_or_init(|| {
        paper_templates()
            .into_iter()
            .enumerate()
            .map(|(i, t)| {
                TemplateRegions::new(i, t, Params::default(), HALF_LENGTH)
                    .unwrap_or_else(|e| panic!("template {i}: {e}"))
            })
            .collect()
    })
}

/// `cases` cases, or `PROPTEST_CASES` when set (for longer soak runs).
fn config(cases: u32) -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(cases);
    ProptestConfig {
        cases,
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

fn uniform(rng: &mut ChaCha8Rng, i: Interval) -> f64 {
    i.lo + (i.hi - i.lo) * rng.random::<f64>()
}

fn in_box(rng: &mut ChaCha8Rng, b: &Box3) -> Apex {
    Apex::new(uniform(rng, b.y), uniform(rng, b.z), uniform(rng, b.ydot))
}

/// Rejection sampling inside `b` until `accept`.
fn sample(rng: &mut ChaCha8Rng, b: &Box3, accept: impl Fn(Apex) -> bool) -> Apex {
    for _ in 0..1_000_000 {
        let z = in_box(rng, b);
        if accept(z) {
            return z;
        }
    }
    panic!("rejection sampling found no point in {b:?}");
}

/// Signed distance of `θ` to the limits, modulo π (the stance map is π-periodic).
fn theta_margin(limits: Interval, theta: f64) -> f64 {
    [theta, theta - PI, theta + PI]
        .into_iter()
        .map(|t| limits.margin(t))
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Smallest signed margin of the control to the template's limits (≥ 0 admissible).
fn control_margin(c: &ControlLimits, u: BhopControl) -> f64 {
    c.dy.margin(u.dy)
        .min(c.k.margin(u.k))
        .min(theta_margin(c.theta, u.theta))
}

fn shifted(z: Apex, dy: f64, dz: f64) -> Apex {
    Apex::new(z.y + dy, z.z + dz, z.ydot)
}

proptest! {
    #![proptest_config(config(256))]

    /// Deadbeat from a domain point to a feasible goal, situated on a segment at
    /// `(p_y, h)`, is admissible and the return map lands on the goal.
    #[test]
    fn deadbeat_from_domain_to_goal_is_admissible_and_lands_on_goal(
        index in 0usize..20,
        seed in any::<u64>(),
        h in -1.0f64..1.0,
        p_y in -10.0f64..10.0,
    ) {
        let r = &regions()[index];
        let p = r.params;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        for _ in 0..8 {
            let from = sample(&mut rng, &r.domain_box, |z| r.domain_contains(z));
            let to = sample(&mut rng, &r.goal_box, |z| r.goal_contains(z));
            let (from_w, to_w) = (shifted(from, p_y, h), shifted(to, p_y, h));
            let u = deadbeat(&p, from_w, to_w, h);
            prop_assert!(u.is_ok(), "template {index}: deadbeat {from:?} -> {to:?} failed: {u:?}");
            let u = u.unwrap();
            prop_assert!(
                -FRAC_PI_2 < u.theta && u.theta <= FRAC_PI_2,
                "θ = {} outside (−π/2, π/2]", u.theta
            );
            let margin = control_margin(&r.template.controls, u);
            prop_assert!(
                margin >= -LIMIT_TOL,
                "template {index}: control {u:?} from {from:?} to {to:?} is outside {:?} \
                 (margin {margin:e})",
                r.template.controls
            );
            let got = apex_return_map(&p, from_w, u, h);
            prop_assert!(got.is_ok(), "template {index}: return map failed: {got:?}");
            let got = got.unwrap();
            let err = got.max_abs_diff(to_w);
            prop_assert!(
                err <= HIT_TOL,
                "template {index}: from {from_w:?} with {u:?} landed on {got:?}, wanted \
                 {to_w:?} (error {err:e})"
            );
        }
    }
}

/// Apexes above the virtual ground of every `h ∈ [−1, 1]`.
fn apex_strategy() -> impl Strategy<Value = Apex> {
    (-5.0f64..5.0, 2.0f64..4.0, -3.0f64..3.0).prop_map(|(y, z, v)| Apex::new(y, z, v))
}

fn bad_value() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(-f64::NAN),
    ]
}

fn corrupt(a: Apex, which: usize, bad: f64) -> Apex {
    let mut v = a.to_array();
    v[which] = bad;
    Apex::from_array(v)
}

proptest! {
    #![proptest_config(config(256))]

    /// Any NaN or infinite component of either apex or of the ground height makes
    /// deadbeat (and the return map) refuse with an error instead of panicking or
    /// returning a non-finite control.
    #[test]
    fn deadbeat_refuses_non_finite_inputs(
        from in apex_strategy(),
        to in apex_strategy(),
        h in -1.0f64..1.0,
        which in 0usize..7,
        bad in bad_value(),
    ) {
        let p = Params::default();
        let (from, to, h) = match which {
            0..=2 => (corrupt(from, which, bad), to, h),
            3..=5 => (from, corrupt(to, which - 3, bad), h),
            _ => (from, to, bad),
        };
        let got = deadbeat(&p, from, to, h);
        prop_assert!(
            matches!(got, Err(ModelError::NonFinite { .. })),
            "deadbeat({from:?}, {to:?}, {h}) = {got:?}"
        );
        let u = BhopControl { dy: 0.0, theta: 0.1, k: 1.0 };
        prop_assert!((3..=5).contains(&which) || apex_return_map(&p, from, u, h).is_err());
        if which < 6 {
            // A non-finite control component is refused too.
            let mut c = [0.05, 0.1, 1.0];
            c[which % 3] = bad;
            let sane = Apex::new(0.0, 1.5, 0.5);
            prop_assert!(apex_return_map(&p, sane, BhopControl::from_array(c), 0.0).is_err());
        }
    }

    /// A target (or a start) strictly below the virtual ground `h + ρ0` has no
    /// flight phase to it and is refused.
    #[test]
    fn deadbeat_refuses_apexes_below_the_virtual_ground(
        from in apex_strategy(),
        to in apex_strategy(),
        h in -1.0f64..1.0,
        depth in 1e-9f64..3.0,
    ) {
        let p = Params::default();
        let vg = h + p.rho0;
        let above = |a: Apex| Apex::new(a.y, vg + (a.z - vg).abs(), a.ydot);
        let below = |a: Apex| Apex::new(a.y, vg - depth, a.ydot);
        let got = deadbeat(&p, above(from), below(to), h);
        prop_assert!(
            matches!(got, Err(ModelError::BelowVirtualGround { .. })),
            "target below virtual ground: {got:?}"
        );
        let got = deadbeat(&p, below(from), above(to), h);
        prop_assert!(
            matches!(got, Err(ModelError::BelowVirtualGround { .. })),
            "start below virtual ground: {got:?}"
        );
    }
}

/// On the boundary of the virtual ground (apex exactly at `h + ρ0`) the maps are
/// still defined: deadbeat from and to such apexes does not error for a reachable
/// pair and the return map lands on the target.
#[test]
fn deadbeat_accepts_apexes_on_the_virtual_ground() {
    let p = Params::default();
    let h = 0.3;
    let from = Apex::new(0.0, h + p.rho0 + 0.4, 0.5);
    let to = Apex::new(0.4, h + p.rho0, 0.8);
    let u = deadbeat(&p, from, to, h).expect("reachable");
    let got = apex_return_map(&p, from, u, h).unwrap();
    assert!(got.max_abs_diff(to) <= HIT_TOL, "{got:?} vs {to:?}");
}
