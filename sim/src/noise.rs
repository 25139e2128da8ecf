//! Seeded disturbances (Section VI-C): wind during flight, apex-state sensor noise,
//! and ground-map noise in the planner's picture of the terrain.

use rand::distr::uniform::{UniformFloat, UniformSampler};
use rand_chacha::rand_core::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use stride_core::model::Apex;
use stride_core::terrain::{Terrain, TerrainError};
use thiserror::Error;

/// Largest wind, m/s² (either way): about `g`. The paper's wind is 0.2; one of
/// `g` blows the hopper a leg length sideways in every flight.
pub const MAX_WIND: f64 = 10.0;

/// Largest apex sensor position noise, m: ten leg lengths, past which no measured
/// apex lies near the domain of the policy it should select (the paper: 0.05).
pub const MAX_SENSOR_POSITION: f64 = 10.0;

/// Largest apex sensor velocity noise, m/s: ten times the templates' fastest
/// apex speed range (the paper: 0.05).
pub const MAX_SENSOR_VELOCITY: f64 = 10.0;

/// Largest ground-map noise, m: the online sensor's limit,
/// [`stride_online::sensing::MAX_HEIGHT_NOISE`] (the paper: 0.15).
pub const MAX_GROUND: f64 = stride_online::sensing::MAX_HEIGHT_NOISE;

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
    /// A magnitude is NaN, infinite, negative where it must not be, or above its
    /// limit.
    #[error("{what} must be a finite number in [{}, {max}], got {value}", if *.nonnegative { 0.0 } else { -*.max })]
    Bad {
        /// Which setting.
        what: &'static str,
        /// Its value.
        value: f64,
        /// Whether it must be non-negative.
        nonnegative: bool,
        /// The largest magnitude accepted.
        max: f64,
    },
    /// The perturbed terrain is not a valid terrain.
    #[error("ground noise made an invalid terrain: {0}")]
    Terrain(#[from] TerrainError),
}

impl Noise {
    /// Checks every magnitude against its limit ([`MAX_WIND`],
    /// [`MAX_SENSOR_POSITION`], [`MAX_SENSOR_VELOCITY`], [`MAX_GROUND`]).
    pub fn validate(&self) -> Result<(), NoiseError> {
        let check = |what, value: f64, nonnegative: bool, max: f64| {
            let lo = if nonnegative { 0.0 } else { -max };
            if value.is_finite() && (lo..=max).contains(&value) {
                Ok(())
            } else {
                Err(NoiseError::Bad {
                    what,
                    value,
                    nonnegative,
                    max,
                })
            }
        };
        check("wind", self.wind, false, MAX_WIND)?;
        if let Some((p, v)) = self.sensor {
            check("sensor position noise", p, true, MAX_SENSOR_POSITION)?;
            check("sensor velocity noise", v, true, MAX_SENSOR_VELOCITY)?;
        }
        check("ground noise", self.ground, true, MAX_GROUND)
    }

    /// Whether any disturbance is on.
    pub fn is_quiet(&self) -> bool {
        self.wind == 0.0 && self.sensor.is_none() && self.ground == 0.0
    }

    /// The apex as the sensor reports it; refuses noise outside
    /// [`Noise::validate`]'s limits.
    pub fn measure(&self, z: Apex, rng: &mut ChaCha8Rng) -> Result<Apex, NoiseError> {
        self.validate()?;
        Ok(match self.sensor {
            None => z,
            Some((p, v)) => Apex::new(
                z.y + uniform(rng, p),
                z.z + uniform(rng, p),
                z.ydot + uniform(rng, v),
            ),
        })
    }

    /// The terrain as the planner sees it: every region's height off by
    /// `U(−ground, ground)`, drawn from `seed`. The true terrain when `ground = 0`.
    pub fn planner_terrain(&self, truth: &Terrain, seed: u64) -> Result<Terrain, NoiseError> {
        self.validate()?;
        if self.ground == 0.0 {
            return Ok(truth.clone());
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(u64::MAX); // apart from the per-run streams
        Ok(truth.with_heights_perturbed(|_, r| r.height + uniform(&mut rng, self.ground))?)
    }
}

/// `U(−half_width, half_width)`: `random_range`'s own sampler (the same draws),
/// without its panic on a width that overflows. The callers validate
/// `half_width` against limits far below that, so the fallback is never taken.
fn uniform(rng: &mut ChaCha8Rng, half_width: f64) -> f64 {
    if half_width == 0.0 {
        0.0
    } else {
        UniformFloat::<f64>::sample_single_inclusive(-half_width, half_width, rng).unwrap_or(0.0)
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
            let (m, m2) = (n.measure(z, &mut a).unwrap(), n.measure(z, &mut b).unwrap());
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
        assert_ne!(
            n.measure(z, &mut run_rng(7, 3)).unwrap(),
            n.measure(z, &mut c).unwrap()
        );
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

    #[test]
    fn magnitudes_above_the_limits_are_refused_and_never_sampled() {
        let z = Apex::new(1.0, 1.5, 0.5);
        let huge = [
            Noise {
                sensor: Some((1e308, 1e308)),
                ..Noise::default()
            },
            Noise {
                sensor: Some((0.0, MAX_SENSOR_VELOCITY * 2.0)),
                ..Noise::default()
            },
            Noise {
                ground: 1e308,
                ..Noise::default()
            },
            Noise {
                wind: -1e308,
                ..Noise::default()
            },
        ];
        let t = Terrain::builtin("rough-10m").unwrap();
        for n in huge {
            assert!(matches!(n.validate(), Err(NoiseError::Bad { .. })), "{n:?}");
            assert!(matches!(
                n.measure(z, &mut run_rng(1, 0)),
                Err(NoiseError::Bad { .. })
            ));
            assert!(matches!(
                n.planner_terrain(&t, 1),
                Err(NoiseError::Bad { .. })
            ));
        }
        let edge = Noise {
            wind: -MAX_WIND,
            sensor: Some((MAX_SENSOR_POSITION, MAX_SENSOR_VELOCITY)),
            ground: MAX_GROUND,
        };
        let m = edge.measure(z, &mut run_rng(1, 0)).unwrap();
        assert!((m.y - z.y).abs() <= MAX_SENSOR_POSITION);
        assert!(edge.planner_terrain(&t, 1).is_ok());
    }
}
