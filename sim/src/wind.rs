//! The estimate of a steady horizontal disturbance (the paper's wind) from the
//! strides flown: a Kalman filter on a constant that may drift a little.
//!
//! Each stride gives one measurement of the disturbance (the acceleration that
//! makes the stride, flown again from the apex measured before it with the
//! control applied, end at the measured apex speed). Its variance is the
//! sensor's rated error carried through the stride; the estimate's own
//! variance starts at the prior's. With an exact sensor the gain is 1 and a
//! steady wind is learnt from one stride; with a noisy sensor the estimate
//! averages the strides, as a mean of independent measurements does.

use stride_core::model::Apex;

/// Standard deviation of the disturbance before any stride is flown, m/s²:
/// the paper's wind (−0.2) is one deviation away from calm.
const PRIOR_SD: f64 = 0.2;

/// Standard deviation of the disturbance's drift from one stride to the next,
/// m/s²: the experiments' wind is steady, but the filter must not freeze on
/// the strides it has averaged.
const DRIFT_SD: f64 = 0.01;

/// Largest disturbance the estimate may take, m/s² (the CLI's wind bound is
/// far above any a stride can survive).
const MAX_ESTIMATE: f64 = 2.0;

/// Standard deviations an estimate must lie from 0 to be acted on.
const SIGNIFICANT: f64 = 2.0;

/// Below this estimate, m/s², nothing has been learnt (rounding in the flights
/// that measure it).
const CALM: f64 = 1e-6;

/// The estimated disturbance, m/s², and its variance.
#[derive(Debug, Clone, Copy)]
pub(crate) struct WindEstimate {
    wind: f64,
    variance: f64,
}

impl Default for WindEstimate {
    fn default() -> Self {
        WindEstimate {
            wind: 0.0,
            variance: PRIOR_SD * PRIOR_SD,
        }
    }
}

impl WindEstimate {
    /// The estimate, m/s².
    pub fn wind(&self) -> f64 {
        self.wind
    }

    /// The estimate's standard deviation, m/s².
    pub fn deviation(&self) -> f64 {
        self.variance.sqrt()
    }

    /// The same estimate moved by `d`, m/s².
    pub fn shifted(self, d: f64) -> Self {
        WindEstimate {
            wind: self.wind + d,
            ..self
        }
    }

    /// Whether the estimate is told apart from calm: larger than [`SIGNIFICANT`]
    /// of its standard deviations (and than rounding). Under sensor noise alone
    /// the estimate is the noise averaged, and steering by it only adds error.
    pub fn significant(&self) -> bool {
        let w = self.wind.abs();
        w > CALM && w * w > SIGNIFICANT * SIGNIFICANT * self.variance
    }

    /// Folds in one stride's measurement `fit` (m/s²) of variance `noise`.
    pub fn fold(&mut self, fit: f64, noise: f64) {
        if !(fit.is_finite() && noise >= 0.0) {
            return;
        }
        let fit = fit.clamp(-MAX_ESTIMATE, MAX_ESTIMATE);
        let prior = self.variance + DRIFT_SD * DRIFT_SD;
        let gain = prior / (prior + noise);
        self.wind += gain * (fit - self.wind);
        self.variance = (1.0 - gain) * prior;
    }
}

/// The variance of a uniform error in `±bound`.
fn uniform_variance(bound: f64) -> f64 {
    bound * bound / 3.0
}

/// The variance of the end apex speed `a.ydot` of the stride flown by `fly`
/// from the measured apex `from`, as a measurement of the true one: the end
/// apex's own speed error, and the start apex's errors carried through the
/// stride (a finite difference over each error's bound). The sensor's errors
/// are uniform in `±(p, p, v)`.
pub(crate) fn speed_variance(
    (p, v): (f64, f64),
    from: Apex,
    a: Apex,
    fly: &dyn Fn(Apex) -> Option<Apex>,
) -> f64 {
    let shifts = [
        (Apex::new(from.y + p, from.z, from.ydot), p),
        (Apex::new(from.y, from.z + p, from.ydot), p),
        (Apex::new(from.y, from.z, from.ydot + v), v),
    ];
    shifts.iter().fold(uniform_variance(v), |var, &(s, b)| {
        // A shift the stride cannot be flown from: as uncertain as the bound.
        var + uniform_variance(fly(s).map_or(b, |e| e.ydot - a.ydot))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_exact_measurement_is_taken_whole() {
        let mut w = WindEstimate::default();
        w.fold(-0.2, 0.0);
        assert_eq!(w.wind(), -0.2);
        w.fold(-0.1, 0.0);
        assert_eq!(w.wind(), -0.1, "the newest exact stride wins");
    }

    #[test]
    fn noisy_measurements_are_averaged_not_chased() {
        // Alternating ±0.1 about −0.2 with the variance of such an error: the
        // estimate settles near the mean, far closer than the last measurement.
        let mut w = WindEstimate::default();
        for k in 0..40 {
            let e = if k % 2 == 0 { 0.1 } else { -0.1 };
            w.fold(-0.2 + e, 0.01);
        }
        assert!((w.wind() + 0.2).abs() < 0.03, "estimate {}", w.wind());
    }

    #[test]
    fn an_estimate_within_two_deviations_of_calm_is_not_acted_on() {
        let mut w = WindEstimate::default();
        assert!(!w.significant(), "nothing learnt");
        w.fold(0.03, 0.01);
        assert!(!w.significant(), "0.03 ± 0.1: {w:?}");
        w.fold(-0.2, 0.0);
        assert!(w.significant(), "an exact stride: {w:?}");
    }

    #[test]
    fn a_wild_measurement_is_bounded_and_a_bad_one_ignored() {
        let mut w = WindEstimate::default();
        w.fold(f64::NAN, 0.0);
        assert_eq!(w.wind(), 0.0);
        w.fold(50.0, 0.0);
        assert_eq!(w.wind(), MAX_ESTIMATE);
    }
}
