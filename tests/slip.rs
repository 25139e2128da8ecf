//! Integration tests of the SLIP model (Section IV-A) and its position-aware
//! deadbeat controller (12)–(16): the controller must invert the true numerical
//! apex return map (11) within `SlipLimits`, honour the energy balance (12), refuse
//! malformed inputs with typed errors, and reach every equivalent BHop shift that
//! the reconstructed shift limits (35) of `stride_core::region::slip` admit. The
//! toe-window search `theta_range_for_toe` must only return leg angles whose toe
//! lands in the window.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use stride_core::model::slip::{
    apex_return_map, deadbeat, descent, stride, theta_range_for_toe, SlipControl, SlipError,
    SlipLimits,
};
use stride_core::model::{Apex, Params};
use stride_core::region::ShiftLimits;
use stride_core::template::Interval;

/// Required accuracy of the deadbeat solve on a reachable target (max-norm).
const HIT_TOL: f64 = 1e-6;
/// Rounding slack when comparing a control with its limits (relative).
const LIMIT_TOL: f64 = 1e-9;
/// Random reachable targets per seeded test.
const CASES: usize = 60;

/// A random start apex, ground height and admissible control as specified:
/// `ζ = z − h − ρ0 ∈ [0.2, 1.2]`, `ẏ ∈ [−2, 2]`, `h ∈ [−0.5, 0.5]`,
/// `θ_td ∈ [−0.4, 0.4]`, `k_c ∈ [8, 50] kN/m`, `k_d/k_c ∈ [0.6, 1.8]`.
fn random_case(p: &Params, rng: &mut ChaCha8Rng) -> (Apex, f64, SlipControl) {
    let h = rng.random_range(-0.5..=0.5);
    let zeta = rng.random_range(0.2..=1.2);
    let from = Apex::new(
        rng.random_range(-1.0..=1.0),
        h + p.rho0 + zeta,
        rng.random_range(-2.0..=2.0),
    );
    let k_c = rng.random_range(8_000.0..=50_000.0);
    let ratio = rng.random_range(0.6..=1.8);
    let u = SlipControl::new(rng.random_range(-0.4..=0.4), k_c, ratio * k_c);
    (from, h, u)
}

/// `CASES` reachable targets: random starts and controls whose stride is valid,
/// with the apex the true return map reaches (invalid strides are skipped).
fn reachable_cases(p: &Params, seed: u64) -> Vec<(Apex, f64, SlipControl, Apex)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::with_capacity(CASES);
    let mut attempts = 0;
    while out.len() < CASES {
        attempts += 1;
        assert!(
            attempts < 50 * CASES,
            "too few valid strides among {attempts} random controls ({} valid)",
            out.len()
        );
        let (from, h, u) = random_case(p, &mut rng);
        if let Ok(target) = apex_return_map(p, from, u, h) {
            out.push((from, h, u, target));
        }
    }
    out
}

fn energy(p: &Params, a: Apex) -> f64 {
    p.mass * p.g * a.z + 0.5 * p.mass * a.ydot * a.ydot
}

fn within(i: Interval, x: f64) -> bool {
    let slack = LIMIT_TOL * i.lo.abs().max(i.hi.abs()).max(1.0);
    i.lo - slack <= x && x <= i.hi + slack
}

fn assert_admissible(lim: &SlipLimits, u: SlipControl, what: &str) {
    assert!(
        within(lim.theta_td, u.theta_td),
        "{what}: θ_td {} outside {:?}",
        u.theta_td,
        lim.theta_td
    );
    assert!(
        within(lim.k_c, u.k_c),
        "{what}: k_c {} outside {:?}",
        u.k_c,
        lim.k_c
    );
    assert!(
        within(lim.ratio, u.k_d / u.k_c),
        "{what}: k_d/k_c {} outside {:?}",
        u.k_d / u.k_c,
        lim.ratio
    );
}

#[test]
fn deadbeat_reaches_targets_of_the_forward_map() {
    let p = Params::default();
    let lim = SlipLimits::default();
    let cases = reachable_cases(&p, 0x5119_0001);
    // (true hit error against the dynamics, reported error, description)
    let mut results: Vec<(f64, f64, String)> = Vec::with_capacity(CASES);
    for (i, (from, h, u_true, target)) in cases.iter().copied().enumerate() {
        let what = format!("case {i}: from {from:?} on h = {h:.4} with {u_true:?} to {target:?}");
        let d = deadbeat(&p, from, target, h, &lim)
            .unwrap_or_else(|e| panic!("{what}: deadbeat failed on a reachable target: {e}"));
        assert_admissible(&lim, d.u, &what);
        assert!(d.error.is_finite(), "{what}: error {}", d.error);
        // Against the dynamics, not the controller's own `reached`.
        let hit = match apex_return_map(&p, from, d.u, h) {
            Ok(a) => a.max_abs_diff(target),
            Err(_) => f64::INFINITY,
        };
        results.push((hit, d.error, format!("{what}: got {:?}", d.u)));
    }
    let good = results
        .iter()
        .filter(|(hit, err, _)| *hit < HIT_TOL && *err < HIT_TOL)
        .count();
    results.sort_by(|a, b| b.0.max(b.1).total_cmp(&a.0.max(a.1)));
    let worst: Vec<String> = results
        .iter()
        .take(5)
        .map(|(hit, err, s)| format!("  hit {hit:.3e}, error {err:.3e}: {s}"))
        .collect();
    assert!(
        good * 100 >= 95 * CASES,
        "only {good} of {CASES} reachable targets hit to {HIT_TOL}; worst:\n{}",
        worst.join("\n")
    );
}

#[test]
fn deadbeat_errors_are_clear_not_panics() {
    let p = Params::default();
    let lim = SlipLimits::default();
    let a = Apex::new(0.0, 1.5, 0.5);
    let b = Apex::new(0.4, 1.5, 0.5);
    let bad = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
    for v in bad {
        let cases = [
            (Apex::new(v, 1.5, 0.5), b, 0.0),
            (Apex::new(0.0, v, 0.5), b, 0.0),
            (Apex::new(0.0, 1.5, v), b, 0.0),
            (a, Apex::new(v, 1.5, 0.5), 0.0),
            (a, Apex::new(0.4, v, 0.5), 0.0),
            (a, Apex::new(0.4, 1.5, v), 0.0),
            (a, b, v),
        ];
        for (from, to, h) in cases {
            let r = deadbeat(&p, from, to, h, &lim);
            assert!(
                matches!(r, Err(SlipError::NonFinite { .. })),
                "from {from:?} to {to:?} on h = {h}: {r:?}"
            );
        }
    }
    // Below the lowest touchdown height h + ρ0 cos(1.2) ≈ h + 0.362 m: no stride.
    for h in [0.0, 0.3, -0.4] {
        let low = Apex::new(0.0, h + p.rho0 * 1.2_f64.cos() - 0.05, 0.5);
        let r = deadbeat(&p, low, Apex::new(0.4, h + 1.5, 0.5), h, &lim);
        assert!(
            matches!(r, Err(SlipError::ApexTooLow { .. })),
            "from {low:?} on h = {h}: {r:?}"
        );
        let msg = r.unwrap_err().to_string();
        assert!(msg.contains("below the touchdown height"), "{msg}");
    }
    // Out of reach: a best effort, not an error and not a panic.
    let far = Apex::new(10.0, 1.5, 0.5);
    let d = deadbeat(&p, a, far, 0.0, &lim).expect("best effort for an unreachable target");
    assert!(d.error > 5.0, "10 m in one stride cannot be reached: {d:?}");
    assert_admissible(&lim, d.u, "best effort");
    let back = apex_return_map(&p, a, d.u, 0.0).expect("the best-effort control is a stride");
    assert!(
        (back.max_abs_diff(far) - d.error).abs() < 1e-9,
        "`error` is the true distance: {back:?} vs {d:?}"
    );
}

#[test]
fn shift_limits_lie_inside_what_the_slip_reaches() {
    let p = Params::default();
    let lim = SlipLimits::default();
    let shift = ShiftLimits::default();
    let h = 0.0;
    let mut failures = Vec::new();
    let mut worst: f64 = 0.0;
    let mut count = 0;
    for v in [-2.0, -1.5, -1.0, -0.5, 0.5, 1.0, 1.5, 2.0] {
        let (lo, hi) = shift.range(v);
        assert!(lo < hi, "empty shift range at v = {v}: ({lo}, {hi})");
        // Apex heights over the templates' energy range (33), 120–1120 J: from
        // ~160 J (z = 1.2, |v| = 0.5) to ~1100 J (z = 2.2, |v| = 2).
        for z in [1.2, 1.7, 2.2] {
            // ẏ0 = ẏ1 = v and equal heights: touchdown and liftoff points are both
            // a flight time √(2ζ/g) from the apexes.
            let t = (2.0 * (z - h - p.rho0) / p.g).sqrt();
            let from = Apex::new(0.0, z, v);
            for (end, dy) in [("lower", lo), ("middle", 0.5 * (lo + hi)), ("upper", hi)] {
                let to = Apex::new(dy + 2.0 * v * t, z, v);
                // The construction has the intended equivalent shift.
                let y_td = from.y + from.ydot * t;
                let y_lo = to.y - to.ydot * t;
                assert!(((y_lo - y_td) - dy).abs() < 1e-12);
                count += 1;
                match deadbeat(&p, from, to, h, &lim) {
                    Ok(d) => {
                        assert_admissible(&lim, d.u, "shift target");
                        let got = apex_return_map(&p, from, d.u, h)
                            .map(|a| a.max_abs_diff(to))
                            .unwrap_or(f64::INFINITY);
                        worst = worst.max(got);
                        if got >= 5e-3 {
                            failures.push(format!(
                                "v = {v:+}, z = {z}, {end} Δy = {dy:.4} (range [{lo:.4}, {hi:.4}]): \
                                 missed by {got:.4} (reported {:.4}) with {:?}",
                                d.error, d.u
                            ));
                        }
                    }
                    Err(e) => failures.push(format!(
                        "v = {v:+}, z = {z}, {end} Δy = {dy:.4}: deadbeat failed: {e}"
                    )),
                }
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {count} shift targets inside ShiftLimits::default() are not reached to 5 mm \
         (worst {worst:.4}):\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn toe_window_constrains_the_leg_angle() {
    let p = Params::default();
    let lim = SlipLimits::default();
    // (apex, ground, window)
    let cases = [
        (Apex::new(0.0, 1.5, 1.0), 0.0, (0.45, 0.65)),
        (Apex::new(0.0, 1.5, 1.0), 0.0, (0.2, 0.3)),
        (Apex::new(2.0, 1.9, -1.5), 0.2, (0.9, 1.2)),
        (Apex::new(-1.0, 1.2, 0.3), 0.1, (-0.95, -0.85)),
        (Apex::new(0.5, 1.4, 0.0), -0.2, (0.1, 0.4)),
    ];
    for (apex, h, window) in cases {
        let range = theta_range_for_toe(&p, apex, h, window, lim.theta_td)
            .unwrap_or_else(|| panic!("{apex:?} on h = {h}: no angle for window {window:?}"));
        assert!(
            range.lo <= range.hi
                && within(lim.theta_td, range.lo)
                && within(lim.theta_td, range.hi),
            "{range:?}"
        );
        for i in 0..20 {
            let th = range.lo + range.width() * i as f64 / 19.0;
            let td = descent(&p, apex, th, h)
                .unwrap_or_else(|e| panic!("{apex:?}, θ = {th}: no touchdown: {e}"));
            let toe = td.y + p.rho0 * th.sin();
            assert!(
                window.0 - 0.015 <= toe && toe <= window.1 + 0.015,
                "{apex:?} on h = {h}, window {window:?}: θ = {th:.4} in {range:?} puts the \
                 toe at {toe:.4}"
            );
        }
    }
    // Beyond any leg angle's reach.
    let apex = Apex::new(0.0, 1.5, 1.0);
    for window in [(5.0, 6.0), (-6.0, -5.0)] {
        assert_eq!(
            theta_range_for_toe(&p, apex, 0.0, window, lim.theta_td),
            None,
            "window {window:?}"
        );
    }
}

#[test]
fn toe_window_holds_where_the_toe_is_not_monotonic_in_the_leg_angle() {
    // Fast and low (ζ = 0.1 m, |ẏ| = 2.5 m/s, the templates' top speed, 328 J):
    // with the leg tilted back, the toe position has a minimum in θ_td, so the
    // window is hit on two separate branches of angles; an interval of angles can
    // only be returned if every angle in it still puts the toe in the window.
    let p = Params::default();
    let lim = SlipLimits::default();
    for (apex, window) in [
        (Apex::new(0.0, 1.1, 2.5), (0.03, 0.05)),
        (Apex::new(0.0, 1.1, -2.5), (-0.05, -0.03)),
    ] {
        // θ_td ≈ ∓0.5 puts the toe in the window: some angle must be returned.
        let range = theta_range_for_toe(&p, apex, 0.0, window, lim.theta_td)
            .unwrap_or_else(|| panic!("{apex:?}: no angle for window {window:?}"));
        // The sample farthest outside the window.
        let (th, toe, out) = (0..20)
            .map(|i| {
                let th = range.lo + range.width() * i as f64 / 19.0;
                let td = descent(&p, apex, th, 0.0)
                    .unwrap_or_else(|e| panic!("{apex:?}, θ = {th}: no touchdown: {e}"));
                let toe = td.y + p.rho0 * th.sin();
                (th, toe, (window.0 - toe).max(toe - window.1))
            })
            .max_by(|a, b| a.2.total_cmp(&b.2))
            .expect("twenty samples");
        assert!(
            out <= 0.015,
            "{apex:?}, window {window:?}: θ = {th:.4} in the returned {range:?} puts the \
             toe at {toe:.4}, {out:.4} m outside"
        );
    }
}

#[test]
fn energy_balance_of_the_deadbeat() {
    let p = Params::default();
    let lim = SlipLimits::default();
    let cases = reachable_cases(&p, 0x5119_0005);
    let mut solved = 0;
    let mut unclamped_far = 0;
    for (i, (from, h, _, target)) in cases.iter().copied().enumerate() {
        let e_target = energy(&p, target);
        let d = deadbeat(&p, from, target, h, &lim).expect("reachable target");
        if d.error < HIT_TOL {
            solved += 1;
            // Independently recomputed from the dynamics.
            let (after, st) = stride(&p, from, d.u, h).expect("the control is a stride");
            let rel = (energy(&p, after) - e_target).abs() / e_target;
            assert!(
                rel < 1e-6,
                "case {i}: apex energy {} after the stride, target {e_target} (rel {rel:.2e})",
                energy(&p, after)
            );
            // (12): switching the spring at the bottom changes the energy by
            // ½ (k_d − k_c)(ρ0 − ρ_b)², the only energy change of the stride.
            let dx = p.rho0 - st.rho_bottom;
            let switch = 0.5 * (d.u.k_d - d.u.k_c) * dx * dx;
            let de = energy(&p, after) - energy(&p, from);
            assert!(
                (switch - de).abs() < 1e-6 * e_target,
                "case {i}: spring switch {switch} J vs energy change {de} J"
            );
        }
        // The energy is matched by k_d whatever the position: 1 m further on, out
        // of reach, the best-effort control still has the target's energy unless
        // k_d/k_c sits at a limit.
        let far = Apex::new(target.y + 1.0, target.z, target.ydot);
        let d = deadbeat(&p, from, far, h, &lim).expect("best effort");
        let ratio = d.u.k_d / d.u.k_c;
        let clamped = (ratio - lim.ratio.lo).abs() < 1e-9 || (ratio - lim.ratio.hi).abs() < 1e-9;
        if !clamped {
            unclamped_far += 1;
            let after = apex_return_map(&p, from, d.u, h).expect("the control is a stride");
            let rel = (energy(&p, after) - e_target).abs() / e_target;
            assert!(
                rel < 1e-6,
                "case {i}, 1 m beyond reach: apex energy {} vs target {e_target} (rel {rel:.2e}) \
                 with {:?}",
                energy(&p, after),
                d.u
            );
        }
    }
    assert!(
        solved * 100 >= 95 * CASES,
        "only {solved} of {CASES} reachable targets solved"
    );
    assert!(
        unclamped_far * 2 >= CASES,
        "only {unclamped_far} of {CASES} out-of-reach targets left k_d/k_c inside its limits"
    );
}
