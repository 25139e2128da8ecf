//! Unit tests of `collision` on small hand-made terrains.

use super::*;
use crate::terrain::{Region, Terrain};

const G: f64 = 9.81;

/// Flat at 0 on [0, 1), a 0.5 m step on [1, 2), a hole (2, 2.5), flat at 0 on [2.5, 4].
fn steps() -> TerrainGeometry {
    let terrain = Terrain::builder()
        .flat(0.0..1.0, 0.0)
        .flat(1.0..2.0, 0.5)
        .flat(2.5..4.0, 0.0)
        .build()
        .unwrap();
    TerrainGeometry::new(&terrain, CollisionParams::default()).unwrap()
}

#[test]
fn the_ground_is_solid_down_to_the_floor() {
    let geo = steps();
    assert_eq!(geo.floor(), -5.0);
    assert!(geo.ball_intersects((0.5, 0.05), 0.1));
    assert!(!geo.ball_intersects((0.5, 0.15), 0.1));
    // Deep inside the ground, far from any surface.
    assert!(geo.ball_intersects((0.5, -2.0), 0.1));
    // Below the floor, or outside the terrain, there is nothing.
    assert!(!geo.ball_intersects((0.5, -5.2), 0.1));
    assert!(!geo.ball_intersects((-1.0, -1.0), 0.1));
    // In the hole, clear of both walls; then against the step's wall.
    assert!(!geo.ball_intersects((2.25, -1.0), 0.1));
    assert!(geo.ball_intersects((2.09, -1.0), 0.1));
    assert!(geo.ball_intersects((2.41, -1.0), 0.1));
    // At the step's corner: the distance is to the corner point.
    let d = 0.1 / 2f64.sqrt();
    assert!(geo.ball_intersects((1.0 - d + 1e-6, 0.5 + d - 1e-6), 0.1));
    assert!(!geo.ball_intersects((1.0 - d - 1e-6, 0.5 + d + 1e-6), 0.1));
}

#[test]
fn a_ball_dropped_on_flat_ground_touches_when_its_centre_is_a_radius_up() {
    let geo = steps();
    let arc = BallisticArc::new(0.5, 1.0, 0.0, 0.0, G);
    let hit = geo.ball_arc_collides(&arc, 0.0, 2.0, 0.1).expect("lands");
    let t_exact = (2.0 * 0.9 / G).sqrt();
    assert!(hit.t <= t_exact + 1e-9, "{hit:?}");
    assert!(t_exact - hit.t < 1e-4, "{hit:?}");
    assert!((hit.z - 0.1).abs() < 1e-3 && hit.y == 0.5, "{hit:?}");
    // Stopped just before: clear.
    assert!(geo
        .ball_arc_collides(&arc, 0.0, t_exact - 1e-3, 0.1)
        .is_none());
}

#[test]
fn a_low_flight_strikes_the_riser() {
    let geo = steps();
    // Level at z = 0.3 towards the step's riser at y = 1: the ball touches at y = 0.9.
    let arc = BallisticArc::new(0.2, 0.3, 2.0, 0.0, 0.0);
    let hit = geo.ball_arc_collides(&arc, 0.0, 1.0, 0.1).expect("riser");
    assert!(
        (hit.t - 0.35).abs() < 1e-9 && (hit.y - 0.9).abs() < 1e-9,
        "{hit:?}"
    );
    assert_eq!(geo.ball_cast((0.2, 0.3), (2.2, 0.3), 0.1), Some(0.35));
    // Just over the step's top: clear (it lands on nothing during the check).
    let over = BallisticArc::new(0.2, 0.61, 2.0, 0.0, 0.0);
    assert!(geo.ball_arc_collides(&over, 0.0, 0.8, 0.1).is_none());
}

#[test]
fn a_stride_arc_clear_of_the_ground_is_clear() {
    let geo = steps();
    // Liftoff at z = 1.0 over y = 0.1, 1 s of flight, apex ~2.2 m.
    let arc = BallisticArc::new(0.1, 1.0, 1.0, 0.5 * G, G);
    assert!(geo.ball_arc_collides(&arc, 0.0, 1.0, 0.1).is_none());
    assert!(geo.body_arc_collides(&arc, 0.0, 1.0).is_none());
    // With a headwind that reverses it too.
    let windy = BallisticArc { ay: -3.0, ..arc };
    assert!(geo.ball_arc_collides(&windy, 0.0, 1.0, 0.1).is_none());
}

#[test]
fn falling_into_the_hole_hits_its_wall() {
    let geo = steps();
    // From above the hole's middle, drifting right: it falls in and meets the far wall.
    let arc = BallisticArc::new(2.25, 0.5, 0.3, 0.0, G);
    let hit = geo.ball_arc_collides(&arc, 0.0, 3.0, 0.1).expect("wall");
    // The far wall is at y = 2.5: the ball's edge reaches it at y = 2.4.
    assert!(hit.y <= 2.4 + 1e-9 && hit.y > 2.39, "{hit:?}");
    assert!(hit.z < 0.0, "{hit:?}");
}

#[test]
fn the_leg_may_rest_its_toe_on_the_ground_but_not_cross_a_riser() {
    let geo = steps();
    assert!(!geo.leg_collides((0.5, 1.0), (0.4, 0.0)));
    assert!(geo.segment_intersects((0.5, 1.0), (0.4, 0.0)));
    // Toe on the low ground at y = 0.95, body beyond the riser's top, inside the step.
    assert!(geo.leg_collides((1.3, 0.45), (0.95, 0.0)));
    // Through the step's corner.
    assert!(geo.leg_collides((1.2, 1.0), (0.8, 0.0)));
    // A leg no longer than the tolerance checks nothing.
    assert!(!geo.leg_collides((0.5, 0.005), (0.5, 0.0)));
}

#[test]
fn bad_input_is_a_collision_and_bad_params_are_refused() {
    let geo = steps();
    let arc = BallisticArc::new(0.5, 3.0, 0.0, 0.0, G);
    assert!(geo.ball_arc_collides(&arc, 0.0, 0.1, f64::NAN).is_some());
    assert!(geo.ball_arc_collides(&arc, 0.0, 0.1, -1.0).is_some());
    assert!(geo
        .ball_arc_collides(&arc, 0.0, f64::INFINITY, 0.1)
        .is_some());
    assert!(geo.ball_arc_collides(&arc, 1.0, 0.0, 0.1).is_none());
    assert!(geo.ball_intersects((f64::NAN, 3.0), 0.1));
    assert!(geo.leg_collides((0.5, f64::INFINITY), (0.5, 0.0)));
    assert_eq!(geo.ball_cast((0.5, 3.0), (f64::NAN, 3.0), 0.1), Some(0.0));

    let terrain = Terrain::builtin("flat-10m").unwrap();
    for params in [
        CollisionParams::default().with_body_radius(-0.1),
        CollisionParams {
            floor_depth: 0.0,
            ..Default::default()
        },
        CollisionParams {
            sagitta_fraction: f64::NAN,
            ..Default::default()
        },
        CollisionParams {
            max_chords: 0,
            ..Default::default()
        },
    ] {
        let err = TerrainGeometry::new(&terrain, params).unwrap_err();
        assert!(matches!(err, CollisionError::InvalidParam { .. }), "{err}");
    }
}

#[test]
fn chords_keep_the_sagitta_under_a_quarter_radius() {
    let geo = steps();
    let n = geo.chord_count(1.0, G, 0.1);
    let dt = 1.0 / n as f64;
    assert!(G * dt * dt / 8.0 <= 0.025 + 1e-15);
    assert!(n <= 8, "{n}");
    assert_eq!(geo.chord_count(1.0, 0.0, 0.1), 1);
    assert_eq!(geo.chord_count(1.0, G, 0.0), 64);
    assert_eq!(geo.chord_count(1e9, G, 0.1), 64);
}

#[test]
fn regions_touching_within_tolerance_leave_no_gap() {
    let terrain = Terrain::builder()
        .flat(0.0..1.0, 0.0)
        .flat(1.0 + 1e-10..2.0, 0.0)
        .build()
        .unwrap();
    let geo = TerrainGeometry::new(&terrain, CollisionParams::default()).unwrap();
    assert!(geo.segment_intersects((1.0 + 5e-11, 1.0), (1.0 + 5e-11, -1.0)));
}

/// Skipping the chords of an arc with no box near it changes no answer: over
/// many arcs high and low across rough ground, the result equals sweeping every
/// chord, and both answers (hit and clear, skipped and swept) occur.
#[test]
fn arcs_far_from_every_box_skip_their_chords_with_the_same_answer() {
    let regions: Vec<Region> = (0..40)
        .map(|k| {
            Region::new(
                0.3 * k as f64,
                0.3 * k as f64 + 0.28,
                0.2 * ((k * 7 % 5) as f64),
            )
        })
        .collect();
    let geo =
        TerrainGeometry::new(&Terrain::new(regions).unwrap(), CollisionParams::default()).unwrap();
    let r = geo.params().body_radius;
    let (mut hits, mut clear, mut skipped) = (0, 0, 0);
    for i in 0..2000 {
        let f = i as f64;
        let arc = BallisticArc {
            y0: (f * 0.173) % 11.0,
            z0: 0.3 + (f * 0.037) % 1.6,
            vy: -2.0 + (f * 0.29) % 4.0,
            vz: -1.0 + (f * 0.13) % 3.0,
            ay: if i % 3 == 0 { 0.4 } else { 0.0 },
            g: G,
        };
        let t1 = 0.05 + (f * 0.011) % 0.6;
        let accel = arc.ay.hypot(arc.g);
        let n = geo.chord_count(t1, accel, r);
        let full = geo.sweep_chords(&arc, 0.0, t1, r, accel, n);
        let got = geo.ball_arc_collides(&arc, 0.0, t1, r);
        assert_eq!(got, full, "arc {i}");
        match got {
            Some(_) => hits += 1,
            None => clear += 1,
        }
        if geo.arc_is_far(&arc, 0.0, t1, r, accel, n) {
            skipped += 1;
        }
    }
    assert!(
        hits > 100 && clear > 100 && skipped > 100,
        "{hits} {clear} {skipped}"
    );
}
