//! Event accuracy of the stance (10): the bottom and liftoff as the geometry
//! sees them, against an independent fixed-step RK4 integration of (10) as
//! printed, in polar coordinates (the stance itself integrates the Cartesian
//! form); and a cost report.

use super::*;

/// `(toe_y, leg length, ρ̇)` of a body state, from the touchdown geometry.
fn leg(p: &Params, st: &StanceResult, theta: f64, h: f64, s: FlightState) -> (f64, f64, f64) {
    let toe_y = st.touchdown.y + p.rho0 * theta.sin();
    let (dy, dz) = (s.y - toe_y, s.z - h);
    let r = dy.hypot(dz);
    (toe_y, r, (dy * s.ydot + dz * s.zdot) / r)
}

fn cases() -> Vec<(Apex, SlipControl, f64)> {
    vec![
        (
            Apex::new(0.0, 1.2, 0.0),
            SlipControl::new(0.0, 2e4, 2e4),
            0.0,
        ),
        (
            Apex::new(0.3, 1.35, 1.2),
            SlipControl::new(0.14, 2e4, 2.3e4),
            0.2,
        ),
        (
            Apex::new(-1.0, 1.1, 2.5),
            SlipControl::new(0.3, 1.5e4, 2.5e4),
            0.0,
        ),
        (
            Apex::new(2.0, 1.6, -1.5),
            SlipControl::new(-0.2, 3e4, 2.6e4),
            -0.4,
        ),
    ]
}

#[test]
fn events_are_located_on_the_geometry() {
    let p = Params::default();
    for (apex, u, h) in cases() {
        let (_, st) = stride(&p, apex, u, h).unwrap();
        let (_, r_lo, rd_lo) = leg(&p, &st, u.theta_td, h, st.liftoff);
        assert!((r_lo - p.rho0).abs() < 1e-9, "liftoff leg {r_lo}");
        assert!(rd_lo > 0.0, "liftoff ρ̇ {rd_lo}");
        let (_, r_b, rd_b) = leg(&p, &st, u.theta_td, h, st.bottom);
        assert!(rd_b.abs() < 1e-9, "bottom ρ̇ {rd_b}");
        assert!((r_b - st.rho_bottom).abs() < 1e-12 && r_b < p.rho0);
        let (_, r_td, _) = leg(&p, &st, u.theta_td, h, st.touchdown);
        assert!((r_td - p.rho0).abs() < 1e-12);
    }
}

type Polar = [f64; 4];

/// (10) as printed, divided by `m` and `m ρ²`, for `[ρ, θ, ρ̇, θ̇]`.
fn eq10(k_over_m: f64, rho0: f64, g: f64, x: &Polar) -> Polar {
    let [r, th, rd, thd] = *x;
    [
        rd,
        thd,
        r * thd * thd - k_over_m * (r - rho0) - g * th.cos(),
        (-2.0 * r * rd * thd + g * r * th.sin()) / (r * r),
    ]
}

fn rk4(km: f64, p: &Params, x: &Polar, dt: f64) -> Polar {
    let f = |x: &Polar| eq10(km, p.rho0, p.g, x);
    let add = |a: &Polar, b: &Polar, s: f64| [0, 1, 2, 3].map(|i| a[i] + s * b[i]);
    let k1 = f(x);
    let k2 = f(&add(x, &k1, dt / 2.0));
    let k3 = f(&add(x, &k2, dt / 2.0));
    let k4 = f(&add(x, &k3, dt));
    [0, 1, 2, 3].map(|i| x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}

/// Fixed-step RK4 of (10) in polar coordinates, with events found by bisecting
/// the length of the last step: `(ρ_b, θ_lo, liftoff body state, stance time)`.
fn reference(
    p: &Params,
    td: FlightState,
    u: SlipControl,
    h: f64,
    dt: f64,
) -> (f64, f64, FlightState, f64) {
    let (s, c) = u.theta_td.sin_cos();
    // ρ̇ = −ẏ sin θ + ż cos θ, ρ θ̇ = −ẏ cos θ − ż sin θ.
    let mut x = [
        p.rho0,
        u.theta_td,
        -td.ydot * s + td.zdot * c,
        (-td.ydot * c - td.zdot * s) / p.rho0,
    ];
    let rho_dot = |x: &Polar| x[2];
    let ext = |x: &Polar| x[0] - p.rho0;
    let (mut t, mut km, mut rho_b) = (0.0, u.k_c / p.mass, None);
    loop {
        let g: &dyn Fn(&Polar) -> f64 = if rho_b.is_none() { &rho_dot } else { &ext };
        let next = rk4(km, p, &x, dt);
        if g(&next) < 0.0 {
            x = next;
            t += dt;
            assert!(t < 2.0, "reference never lifted off");
            continue;
        }
        let (mut a, mut b) = (0.0, dt);
        for _ in 0..80 {
            let m = 0.5 * (a + b);
            if g(&rk4(km, p, &x, m)) < 0.0 {
                a = m;
            } else {
                b = m;
            }
        }
        x = rk4(km, p, &x, b);
        t += b;
        if rho_b.is_none() {
            rho_b = Some(x[0]);
            km = u.k_d / p.mass;
            continue;
        }
        // body = toe + ρ (−sin θ, cos θ), v = ρ̇ e_ρ + ρ θ̇ e_θ.
        let [r, th, rd, thd] = x;
        let (s, c) = th.sin_cos();
        let toe_y = td.y + p.rho0 * u.theta_td.sin();
        let lo = FlightState {
            y: toe_y - r * s,
            z: h + r * c,
            ydot: -rd * s - r * thd * c,
            zdot: rd * c - r * thd * s,
        };
        return (rho_b.unwrap_or(f64::NAN), th, lo, t);
    }
}

#[test]
fn liftoff_matches_an_independent_rk4_of_eq10() {
    let p = Params::default();
    for (apex, u, h) in cases() {
        let (_, st) = stride(&p, apex, u, h).unwrap();
        let (rho_b, theta_lo, want, t) = reference(&p, st.touchdown, u, h, 2e-5);
        let lo = st.liftoff;
        let dpos = (lo.y - want.y).hypot(lo.z - want.z);
        let dvel = (lo.ydot - want.ydot).hypot(lo.zdot - want.zdot);
        assert!(
            dpos < 1e-9,
            "{apex:?} {u:?}: liftoff position off by {dpos:e} m"
        );
        assert!(dvel < 1e-8, "liftoff velocity off by {dvel:e} m/s");
        assert!((st.theta_liftoff - theta_lo).abs() < 1e-9);
        assert!(
            (st.stance_time - t).abs() < 1e-9,
            "{} vs {t}",
            st.stance_time
        );
        assert!(
            (st.rho_bottom - rho_b).abs() < 1e-10,
            "{} vs {rho_b}",
            st.rho_bottom
        );
    }
}

/// Prints the stance cost; run once in release mode:
/// `cargo test --release -p stride-core --lib slip::tests_events -- --ignored --nocapture`.
#[test]
#[ignore = "timing report, not a test"]
fn stance_cost_report() {
    let p = Params::default();
    let tds: Vec<_> = cases()
        .into_iter()
        .map(|(a, u, h)| (descent(&p, a, u.theta_td, h).unwrap(), u, h))
        .collect();
    let (mut times, mut steps) = (Vec::new(), Vec::new());
    for _ in 0..5000 {
        for &(td, u, h) in &tds {
            let t0 = std::time::Instant::now();
            let r = stance(&p, std::hint::black_box(td), u, h);
            times.push(t0.elapsed().as_secs_f64() * 1e6);
            steps.push(r.map(|r| r.steps).unwrap_or(0));
        }
    }
    times.sort_by(f64::total_cmp);
    steps.sort_unstable();
    let q = |v: &[f64], f: f64| v[((v.len() - 1) as f64 * f) as usize];
    println!(
        "stance: median {:.2} µs (p10 {:.2}, p90 {:.2}); steps median {} (min {}, max {})",
        q(&times, 0.5),
        q(&times, 0.1),
        q(&times, 0.9),
        steps[steps.len() / 2],
        steps[0],
        steps[steps.len() - 1]
    );
    let mut times = Vec::new();
    for _ in 0..5000 {
        for (a, u, h) in cases() {
            let t0 = std::time::Instant::now();
            let r = stride(&p, std::hint::black_box(a), u, h);
            times.push(t0.elapsed().as_secs_f64() * 1e6);
            assert!(r.is_ok());
        }
    }
    times.sort_by(f64::total_cmp);
    println!("stride: median {:.2} µs", q(&times, 0.5));
}
