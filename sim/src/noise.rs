//! Seeded disturbances (Section VI-C): wind during flight, apex-state sensor noise,
//! and ground-map noise in the planner's picture of the terrain.

use rand::Rng;
use rand_chacha::rand_core::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use stride_core::model::Apex;
use stride_core::terrain::{Terrain, TerrainError};
use thiserror::Error;

/// The disturbances of one experiment.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Noise {
    /// Constant horizontal acceleration during flight, m/s² (the paper's wind: −0.2).
    pub wind: f64,
    /// Apex sensor noise: uniform in `±position` (m) for `y` and `z` and `±velocity`
    /// (m/s) for `ẏ` (the paper: 0.05 and 0.05).
    pub sensor: Option<(f64, f64)>,
    /// Ground-map noise: each region's height as the planner sees it is off by a
    /// uniform amount in `±ground` m (the paper: 0.15); the simulator uses the truth.
    pub ground: f64,
}

/// Bad noise settings.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum NoiseError {
    /// A magnitude is NaN, infinite, or negative where it must not be.
    #[error("{what} must be a finite number{}, got {value}", if *.nonnegative { " ≥ 0" } else { "" })]
    Bad {
        /// Which setting.
        what: &'static str,
        /// Its value.
        value: f64,
        /// Whether it must be non-negative.
        nonnegative: bool,
    },
    /// The perturbed terrain is not a valid terrain.
    #[error("ground noise made an invalid terrain: {0}")]
    Terrain(#[from] TerrainError),
}

impl Noise {
    /// Checks every magnitude.
    pub fn validate(&self) -> Result<(), NoiseError> {
        let bad = |what, value: f64, nonnegative| NoiseError::Bad {
            what,
            value,
            nonnegative,
        };
        if !self.wind.is_finite() {
            return Err(bad("wind", self.wind, false));
        }
        if let Some((p, v)) = self.sensor {
            for (what, x) in [("sensor position noise", p), ("sensor velocity noise", v)] {
                if !(x.is_finite() && x >= 0.0) {
                    return Err(bad(what, x, true));
                }
            }
        }
        if !(self.ground.is_finite() && self.ground >= 0.0) {
            return Err(bad("ground noise", self.ground, true));
        }
        Ok(())
    }

    /// Whether any disturbance is on.
    pub fn is_quiet(&self) -> bool {
        self.wind == 0.0 && self.sensor.is_none() && self.ground == 0.0
    }

    /// The apex as the sensor reports it.
    pub fn measure(&self, z: Apex, rng: &mut ChaCha8Rng) -> Apex {
        match self.sensor {
            None => z,
            Some((p, v)) => Apex::new(
                z.y + uniform(rng, p),
                z.z + uniform(rng, p),
                z.ydot + uniform(rng, v),
            ),
        }
    }

    /// The terrain as the planner sees it: every region's height off by
    /// `U(−ground, ground)`, drawn from `seed`. The true terrain when `ground = 0`.
    pub fn planner_terrain(&self, truth: &Terrain, seed: u64) -> Result<Terrain, NoiseError> {
        if self.ground == 0.0 {
            return Ok(truth.clone());
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(u64::MAX); // apart from the per-run streams
        Ok(truth.with_heights_perturbed(|_, r| r.height + uniform(&mut rng, self.ground))?)
    }
}

fn uniform(rng: &mut ChaCha8Rng, half_width: f64) -> f64 {
    if half_width == 0.0 {
        0.0
    } else {
        rng.random_range(-half_width..=half_width)
    }
}

/// The random stream of run `index` in an experiment seeded with `seed`: the same
/// for the same pair whatever thread, shard or order runs it.
pub fn run_rng(seed: u64, index: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index);
    rng
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sensor_noise_is_bounded_and_seeded() {
        let n = Noise {
            sensor: Some((0.05, 0.02)),
            ..Noise::default()
        };
        let z = Apex::new(1.0, 1.5, 0.5);
        let (mut a, mut b) = (run_rng(7, 3), run_rng(7, 3));
        let mut differs = false;
        for _ in 0..1000 {
            let (m, m2) = (n.measure(z, &mut a), n.measure(z, &mut b));
            assert_eq!(m, m2);
            assert!(
                (m.y - z.y).abs() <= 0.05
                    && (m.z - z.z).abs() <= 0.05
                    && (m.ydot - z.ydot).abs() <= 0.02
            );
            differs |= m != z;
        }
        assert!(differs);
        let mut c = run_rng(7, 4);
        assert_ne!(n.measure(z, &mut run_rng(7, 3)), n.measure(z, &mut c));
    }

    #[test]
    fn ground_noise_moves_heights_within_bounds_only() {
        let t = Terrain::builtin("rough-10m").unwrap();
        let n = Noise {
            ground: 0.15,
            ..Noise::default()
        };
        let p = n.planner_terrain(&t, 1).unwrap();
        assert_eq!(p, n.planner_terrain(&t, 1).unwrap());
        assert_ne!(p, n.planner_terrain(&t, 2).unwrap());
        for (a, b) in t.regions().iter().zip(p.regions()) {
            assert_eq!((a.from, a.to), (b.from, b.to));
            assert!((a.height - b.height).abs() <= 0.15);
        }
    }

    #[test]
    fn bad_magnitudes_are_refused() {
        assert!(Noise {
            wind: f64::NAN,
            ..Noise::default()
        }
        .validate()
        .is_err());
        assert!(Noise {
            sensor: Some((-0.1, 0.0)),
            ..Noise::default()
        }
        .validate()
        .is_err());
        assert!(Noise {
            ground: f64::INFINITY,
            ..Noise::default()
        }
        .validate()
        .is_err());
        assert!(Noise {
            wind: -0.2,
            sensor: Some((0.05, 0.05)),
            ground: 0.15
        }
        .validate()
        .is_ok());
    }
}
