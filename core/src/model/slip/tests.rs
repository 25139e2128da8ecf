//! Unit tests of the SLIP maps: energy (conservation and the spring switch behind
//! (12)), symmetry, descent geometry, refusals of bad input, and the integrator.

use super::integrator::{step_to, Rhs, State};
use super::tableau::{A, B, BHH, C, E5};
use super::*;

fn params() -> Params {
    Params::default()
}

/// Mechanical energy of an apex above ground `h`, J.
fn apex_energy(p: &Params, a: Apex, h: f64) -> f64 {
    p.mass * p.g * (a.z - h) + 0.5 * p.mass * a.ydot * a.ydot
}

/// Mechanical energy of a flight state above ground `h` (spring at rest), J.
fn state_energy(p: &Params, s: FlightState, h: f64) -> f64 {
    p.mass * p.g * (s.z - h) + 0.5 * p.mass * (s.ydot * s.ydot + s.zdot * s.zdot)
}

/// A grid of apex states, touchdown angles and stiffnesses (`θ_td` roughly along
/// the motion, near and away from the neutral angle).
fn grid() -> Vec<(Apex, f64, f64, f64)> {
    let mut out = Vec::new();
    for &z in &[1.05, 1.2, 1.5, 2.0] {
        for &ydot in &[0.0, 0.5, 1.5, 2.5, -1.0] {
            for &k in &[10_000.0, 20_000.0, 40_000.0] {
                for &d in &[-0.05, 0.0, 0.08] {
                    for &h in &[0.0, 0.35] {
                        out.push((Apex::new(0.3, z + h, ydot), 0.1 * ydot + d, k, h));
                    }
                }
            }
        }
    }
    out
}

#[test]
fn energy_is_conserved_when_kc_equals_kd() {
    let p = params();
    let mut ok = 0;
    let cases = grid();
    for &(apex, theta, k, h) in &cases {
        let u = SlipControl::new(theta, k, k);
        let (next, st) = match stride(&p, apex, u, h) {
            Ok(r) => r,
            Err(SlipError::NoApex { .. } | SlipError::LegNotLoaded { .. }) => continue,
            Err(e) => panic!("{apex:?} {u:?}: {e}"),
        };
        ok += 1;
        let e0 = apex_energy(&p, apex, h);
        let rel = |e: f64| ((e - e0) / e0).abs();
        assert!(
            rel(apex_energy(&p, next, h)) < 1e-9,
            "{apex:?} {u:?}: {next:?}"
        );
        assert!(rel(state_energy(&p, st.touchdown, h)) < 1e-12);
        assert!(rel(state_energy(&p, st.liftoff, h)) < 1e-9);
        // At the bottom the spring holds the rest.
        let spring = 0.5 * k * (p.rho0 - st.rho_bottom).powi(2);
        assert!(rel(state_energy(&p, st.bottom, h) + spring) < 1e-9);
    }
    assert!(
        ok >= cases.len() * 3 / 4,
        "only {ok} of {} strides",
        cases.len()
    );
}

#[test]
fn spring_switch_changes_energy_by_half_dk_compression_squared() {
    let p = params();
    let mut n = 0;
    for &(z, ydot, theta) in &[(1.2, 0.0, 0.0), (1.3, 1.0, 0.12), (1.15, 2.5, 0.3)] {
        for &(kc, kd) in &[
            (20_000.0, 24_000.0),
            (20_000.0, 17_000.0),
            (12_000.0, 30_000.0),
        ] {
            let apex = Apex::new(0.0, z, ydot);
            let (next, st) = stride(&p, apex, SlipControl::new(theta, kc, kd), 0.0).unwrap();
            let e0 = apex_energy(&p, apex, 0.0);
            let want = 0.5 * (kd - kc) * (p.rho0 - st.rho_bottom).powi(2);
            let got = apex_energy(&p, next, 0.0) - e0;
            // 1e-8 of the change itself (a stricter test than 1e-8 of the energy).
            assert!(want.abs() > 1.0);
            assert!(
                (got - want).abs() < 1e-8 * want.abs(),
                "z {z} ẏ {ydot} kc {kc} kd {kd}: ΔE {got} vs {want}"
            );
            n += 1;
        }
    }
    assert_eq!(n, 9);
}

#[test]
fn vertical_bounce_returns_to_the_same_height() {
    let p = params();
    for &z in &[1.05, 1.3, 1.8] {
        let apex = Apex::new(0.7, z, 0.0);
        let (next, st) = stride(&p, apex, SlipControl::new(0.0, 20_000.0, 20_000.0), 0.0).unwrap();
        assert_eq!(next.y, 0.7);
        assert_eq!(next.ydot, 0.0);
        assert_eq!(st.theta_liftoff, 0.0);
        assert!((next.z - z).abs() < 1e-9 * z, "{z} -> {}", next.z);
        assert!((st.liftoff.zdot + st.touchdown.zdot).abs() < 1e-9);
    }
}

#[test]
fn neutral_angle_gives_a_symmetric_stance() {
    let p = params();
    let (apex, k) = (Apex::new(0.0, 1.25, 1.6), DEFAULT_STIFFNESS);
    let asym = |theta: f64| {
        let (_, st) = stride(&p, apex, SlipControl::new(theta, k, k), 0.0).unwrap();
        st.theta_liftoff + theta
    };
    let (mut lo, mut hi) = (0.0, 0.5);
    assert!(asym(lo) < 0.0 && asym(hi) > 0.0, "no bracket");
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if asym(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let theta = 0.5 * (lo + hi);
    let (next, st) = stride(&p, apex, SlipControl::new(theta, k, k), 0.0).unwrap();
    assert!((st.theta_liftoff + theta).abs() < 1e-9);
    let (td, lo_) = (st.touchdown, st.liftoff);
    assert!((lo_.ydot - td.ydot).abs() < 1e-7, "{td:?} {lo_:?}");
    assert!((lo_.zdot + td.zdot).abs() < 1e-7);
    assert!((next.ydot - apex.ydot).abs() < 1e-7 && (next.z - apex.z).abs() < 1e-8);
    // Mirror image about the toe.
    let toe = td.y + p.rho0 * theta.sin();
    assert!(((lo_.y - toe) + (td.y - toe)).abs() < 1e-8);
}

#[test]
fn descent_puts_the_toe_on_the_ground_ahead_of_the_body() {
    let p = params();
    for &(apex, theta, h) in &[
        (Apex::new(0.2, 1.4, 1.0), 0.25, 0.0),
        (Apex::new(-3.0, 2.1, -0.7), -0.3, 0.8),
        (Apex::new(5.0, 1.0, 0.0), 0.0, 0.0),
    ] {
        let td = descent(&p, apex, theta, h).unwrap();
        let (toe_y, toe_z) = (td.y + p.rho0 * theta.sin(), td.z - p.rho0 * theta.cos());
        assert!((toe_z - h).abs() < 1e-12);
        let fall = apex.z - td.z;
        assert!((td.zdot + (2.0 * p.g * fall).sqrt()).abs() < 1e-12);
        assert_eq!(td.ydot, apex.ydot);
        assert!((td.y - apex.y - apex.ydot * (-td.zdot / p.g)).abs() < 1e-12);
        // θ > 0: the toe is ahead (+y) of the body.
        assert_eq!((toe_y - td.y) > 0.0, theta > 0.0);
    }
}

#[test]
fn bad_inputs_are_refused_with_typed_errors() {
    use SlipError as E;
    let p = params();
    let a = Apex::new(0.0, 1.2, 1.0);
    let u = SlipControl::new(0.1, DEFAULT_STIFFNESS, DEFAULT_STIFFNESS);
    let nan = f64::NAN;
    let run = |p: &Params, a: Apex, u: SlipControl, h: f64| apex_return_map(p, a, u, h);
    assert!(matches!(
        run(&p, Apex::new(nan, 1.2, 1.0), u, 0.0),
        Err(E::NonFinite { .. })
    ));
    assert!(matches!(
        run(&p, Apex::new(0.0, f64::INFINITY, 1.0), u, 0.0),
        Err(E::NonFinite { .. })
    ));
    assert!(matches!(
        run(&p, a, u, f64::NEG_INFINITY),
        Err(E::NonFinite { .. })
    ));
    for bad in [[nan, 2e4, 2e4], [0.1, nan, 2e4], [0.1, 2e4, f64::INFINITY]] {
        let r = run(&p, a, SlipControl::from_array(bad), 0.0);
        assert!(matches!(r, Err(E::NonFinite { .. })), "{bad:?}: {r:?}");
    }
    let zero_mass = Params { mass: 0.0, ..p };
    assert!(matches!(
        run(&zero_mass, a, u, 0.0),
        Err(E::InvalidParams { what: "mass", .. })
    ));
    let r = run(&p, a, SlipControl::new(0.1, 0.0, 2e4), 0.0);
    assert!(matches!(
        r,
        Err(E::NonPositiveStiffness { which: "k_c", .. })
    ));
    let r = run(&p, a, SlipControl::new(0.1, 2e4, -5.0), 0.0);
    assert!(matches!(
        r,
        Err(E::NonPositiveStiffness { which: "k_d", .. })
    ));
    for theta in [
        std::f64::consts::FRAC_PI_2,
        -std::f64::consts::FRAC_PI_2,
        2.0,
        -7.0,
    ] {
        let r = run(&p, a, SlipControl::new(theta, 2e4, 2e4), 0.0);
        assert!(matches!(r, Err(E::ToeMisses { .. })), "{theta}: {r:?}");
    }
    // The toe would start inside the ground: apex below h + ρ0 cos θ_td.
    let r = run(
        &p,
        Apex::new(0.0, 1.25, 0.0),
        SlipControl::new(0.0, 2e4, 2e4),
        0.3,
    );
    assert!(matches!(r, Err(E::ApexTooLow { .. })), "{r:?}");
    // The body moves away from a toe planted behind it.
    let low = Apex::new(0.0, (-0.5f64).cos() + 1e-3, 3.0);
    let r = run(&p, low, SlipControl::new(-0.5, 2e4, 2e4), 0.0);
    assert!(matches!(r, Err(E::LegNotLoaded { .. })), "{r:?}");
    // A weak decompression spring: ½ k_d (ρ0 − ρ_b)² cannot lift the body back
    // to ρ0; it oscillates about ρ0 − m g / k_d until the time limit.
    let r = run(
        &p,
        Apex::new(0.0, 1.2, 0.0),
        SlipControl::new(0.0, 2e4, 3e3),
        0.0,
    );
    match r {
        Err(
            ref e @ E::NoLiftoff {
                rho_max,
                time_limit,
            },
        ) => {
            assert!(rho_max < p.rho0 && time_limit == MAX_STANCE_TIME);
            assert!(e.to_string().contains("raise k_d"));
        }
        other => panic!("{other:?}"),
    }
    // A nearly horizontal leg at low speed: the body falls over backwards.
    let r = run(
        &p,
        Apex::new(0.0, 0.5, 0.1),
        SlipControl::new(1.45, 2e4, 2e4),
        0.0,
    );
    assert!(matches!(r, Err(E::BodyHitsGround { .. })), "{r:?}");
    // A fast stride onto a steep leg lifts off still descending.
    let r = run(
        &p,
        Apex::new(0.0, 1.3, 5.0),
        SlipControl::new(0.1, 2e4, 1.2e4),
        0.0,
    );
    assert!(matches!(r, Err(E::NoApex { zdot }) if zdot <= 0.0), "{r:?}");
    let lo = FlightState {
        y: 0.0,
        z: 1.0,
        ydot: 1.0,
        zdot: -0.1,
    };
    assert!(matches!(ascent(&p, lo), Err(E::NoApex { .. })));
    // A touchdown state that does not put the toe on the ground.
    let td = FlightState {
        y: 0.0,
        z: 1.1,
        ydot: 1.0,
        zdot: -1.0,
    };
    let r = stance(&p, td, u, 0.0);
    assert!(matches!(r, Err(E::NotAtTouchdown { .. })), "{r:?}");
}

#[test]
fn control_round_trips_and_stride_agrees_with_the_map() {
    let u = SlipControl::new(0.2, 18_000.0, 21_000.0);
    assert_eq!(SlipControl::from_array(u.to_array()), u);
    assert_eq!(u.check_finite(), Ok(u));
    let p = params();
    let a = Apex::new(1.0, 1.3, 1.2);
    let (next, st) = stride(&p, a, u, 0.1).unwrap();
    assert_eq!(apex_return_map(&p, a, u, 0.1).unwrap(), next);
    assert_eq!(st.touchdown, descent(&p, a, u.theta_td, 0.1).unwrap());
    assert!(st.steps > 0 && st.stance_time > 0.0 && st.rho_bottom < p.rho0);
}

#[test]
fn tableau_is_consistent() {
    for i in 0..12 {
        let row: f64 = A[i].iter().sum();
        assert!((row - C[i]).abs() < 1e-14);
        assert!(A[i][i..].iter().all(|&a| a == 0.0), "explicit");
    }
    assert!((B.iter().sum::<f64>() - 1.0).abs() < 1e-14);
    assert!(E5.iter().sum::<f64>().abs() < 1e-14);
    assert!((BHH.iter().sum::<f64>() - 1.0).abs() < 1e-14);
}

/// `x'' = −x` (two copies, one phase-shifted).
struct Oscillator;
impl Rhs for Oscillator {
    fn eval(&self, x: &State) -> State {
        [x[2], x[3], -x[0], -x[1]]
    }
}

#[test]
fn integrator_converges_with_order_eight() {
    let err = |n: usize| {
        let h = 2.0 / n as f64;
        let mut x = [1.0, 0.0, 0.0, 1.0];
        for _ in 0..n {
            x = step_to(&Oscillator, &x, &Oscillator.eval(&x), h).0;
        }
        ((x[0] - 2f64.cos()).abs()).max((x[1] - 2f64.sin()).abs())
    };
    let (e1, e2) = (err(4), err(8));
    let order = (e1 / e2).log2();
    assert!(
        order > 7.5 && order < 9.5,
        "observed order {order} ({e1:e}, {e2:e})"
    );
}

#[test]
fn extreme_inputs_return_errors_or_finite_results() {
    let p = params();
    let big = 1e300;
    let mut n = 0;
    for &z in &[1.0, 1.2, 1e3, big] {
        for &ydot in &[0.0, 1.0, -50.0, 1e6, big] {
            for &theta in &[0.0, 0.3, -1.0, std::f64::consts::FRAC_PI_2 - 1e-7] {
                for &k in &[1e-300, 1e-3, 2e4, 1e12, big] {
                    for &h in &[0.0, -big] {
                        let u = SlipControl::new(theta, k, 0.5 * k);
                        if let Ok(a) = apex_return_map(&p, Apex::new(0.0, z, ydot), u, h) {
                            assert!(a.to_array().iter().all(|v| v.is_finite()), "{a:?}");
                            n += 1;
                        }
                    }
                }
            }
        }
    }
    assert!(n > 0);
}
