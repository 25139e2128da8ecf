//! Felt ground ([`crate::SimConfig::feel_ground`]): the controller corrects the
//! planner's map where its own foot has touched down.
//!
//! At touchdown the leg is at its rest length, so the body's height then (known to
//! the state estimator as well as the apex is, with the sensor's position error)
//! less the leg gives the height of the ground under the foot. Map errors are per
//! platform (Section VI-C's ground noise moves each region as a whole), so the
//! height felt on a platform replaces the map's for every later stride that aims
//! at that platform: the deadbeat control (25)–(29), (12)–(16) then reaches its
//! goal apex in world height though the map put the ground elsewhere. Without
//! that, a goal platform mapped 12.5 cm too high keeps every stride on it
//! 12.5 cm short of the goal's height, and the run ends outside every domain.
//! A felt height within the sensor's rated position error of the map's keeps
//! the map's (the sensor cannot tell them apart; under sensor noise alone the
//! map is right). Only the control's ground height changes: domains, ranks and
//! prediction stay the planner's.

use stride_core::control::{Foothold, FOOTHOLD_MARGIN};

/// The platforms felt so far: each foothold's window and map height (which
/// name the platform as the planner knows it), with the height felt there.
#[derive(Debug, Clone, Default)]
pub(crate) struct FeltGround {
    felt: Vec<Felt>,
}

#[derive(Debug, Clone, Copy)]
struct Felt {
    window: (f64, f64),
    map_height: f64,
    height: f64,
}

impl Felt {
    fn names(&self, f: &Foothold) -> bool {
        self.window == f.window && self.map_height == f.height
    }
}

impl FeltGround {
    /// Records the ground height `felt` under the foot at `y`, after a stride
    /// aimed at `foothold`, measured to within `tolerance` (the sensor's rated
    /// position error); nothing if the foot landed off that platform (its
    /// window widened by the margin it was cut in by). A height within
    /// `tolerance` of the map's confirms the map: the sensor cannot tell them
    /// apart, and a noisy height must not replace a right one. Returns the
    /// platform's height as now held (felt, or the map's), `None` if nothing was
    /// learnt.
    pub fn learn(&mut self, foothold: &Foothold, y: f64, felt: f64, tolerance: f64) -> Option<f64> {
        let (a, b) = foothold.window;
        let on_it = a - FOOTHOLD_MARGIN <= y && y <= b + FOOTHOLD_MARGIN;
        if !(on_it && felt.is_finite()) {
            return None;
        }
        let map_holds = (felt - foothold.height).abs() <= tolerance;
        let known = self.felt.iter().position(|e| e.names(foothold));
        match (known, map_holds) {
            (Some(k), true) => {
                self.felt.swap_remove(k);
            }
            (Some(k), false) => self.felt[k].height = felt,
            (None, false) => self.felt.push(Felt {
                window: foothold.window,
                map_height: foothold.height,
                height: felt,
            }),
            (None, true) => {}
        }
        Some(if map_holds { foothold.height } else { felt })
    }

    /// `foothold` with the height felt on its platform, if it has been.
    pub fn correct(&self, foothold: Foothold) -> Foothold {
        match self.felt.iter().rev().find(|e| e.names(&foothold)) {
            Some(e) => Foothold {
                height: e.height,
                ..foothold
            },
            None => foothold,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn on(window: (f64, f64), height: f64) -> Foothold {
        Foothold { height, window }
    }

    #[test]
    fn a_platform_felt_is_corrected_and_only_that_one() {
        let mut g = FeltGround::default();
        let goal = on((9.35, 11.35), 0.125);
        let other = on((8.6, 8.8), 0.0);
        g.learn(&goal, 10.4, 0.003, 0.0);
        assert_eq!(g.correct(goal).height, 0.003);
        assert_eq!(g.correct(goal).window, goal.window);
        assert_eq!(g.correct(other).height, 0.0);
        // The newest touch counts.
        g.learn(&goal, 10.5, -0.002, 0.0);
        assert_eq!(g.correct(goal).height, -0.002);
    }

    #[test]
    fn a_height_within_the_sensor_error_of_the_map_keeps_the_map() {
        let mut g = FeltGround::default();
        let step = on((2.45, 3.55), 0.2);
        g.learn(&step, 3.0, 0.24, 0.05);
        assert_eq!(g.correct(step).height, 0.2, "4 cm off: the sensor's error");
        g.learn(&step, 3.0, 0.08, 0.05);
        assert_eq!(g.correct(step).height, 0.08, "12 cm off: the map is wrong");
        g.learn(&step, 3.1, 0.17, 0.05);
        assert_eq!(
            g.correct(step).height,
            0.2,
            "a touch that agrees with the map"
        );
    }

    #[test]
    fn a_foot_that_lands_off_its_platform_teaches_nothing() {
        let mut g = FeltGround::default();
        let island = on((1.7, 1.9), 0.05);
        g.learn(&island, 1.6, -0.4, 0.0);
        g.learn(&island, 1.7, f64::NAN, 0.0);
        assert_eq!(g.correct(island).height, 0.05);
        g.learn(&island, 1.67, 0.02, 0.0);
        assert_eq!(g.correct(island).height, 0.02, "within the margin");
    }
}
