//! Stride prediction ([`SimConfig::predict`]): before a stride is taken, the
//! controller flies it over the terrain as the planner knows it, from the
//! measured apex, and skips a policy whose stride would strike the ground or end
//! outside every deployed domain. It looks [`HORIZON`] strides ahead: from where
//! each candidate's stride ends, the candidates there are controlled and flown
//! too, and the first candidate safe furthest ahead is taken (the next strides
//! use the policies' goals as they are, without `--compensation`).
//!
//! The flight uses a horizontal disturbance the controller *estimates* from the
//! strides it has flown, never the true one: after each stride the estimate is
//! moved half way to the constant acceleration that makes the predicted apex
//! speed equal the measured one (one secant step on the predicted stride, from
//! the previous estimate; exact for a steady wind, which moves the apex speed
//! linearly), so a steady wind is learnt to within 1 % in seven strides. With
//! nothing to explain (no wind, exact model, known ground) the estimate stays 0
//! and prediction is a check of the nominal stride; under a steady wind it learns
//! the wind, and the controller avoids strides that the wind would end short.

use crate::noise::Noise;
use crate::runner::{started_at, stride, Hopper, Policies, SimConfig, World};
use stride_core::control::Selection;
use stride_core::model::Apex;

/// Largest disturbance the estimate may take, m/s² (the CLI's wind bound is
/// far above any a stride can survive).
const MAX_ESTIMATE: f64 = 2.0;

/// Weight of the newest stride in the estimate. Trusting the last stride alone
/// (1) learns a steady wind at once (narrow islands under wind: 96.5 % against
/// 95.1 % at ½), but also takes a ground-map error for wind: on `islands-12m`
/// under ground noise it lost 0.5 points and made 168 runs cycle to the step
/// limit (6 at ½, where no matrix row moved by more than 0.1 point but wind's).
const GAIN: f64 = 0.5;

/// Strides looked ahead: a candidate is preferred whose stride, and the best
/// next stride from where it ends, and so on, are predicted safe for this
/// many strides. One is the check of the stride alone; two also catches a
/// stride that ends where every next stride fails (a headwind's approach to a
/// gap that no candidate can cross any more).
pub(crate) const HORIZON: usize = 2;

/// Step of the secant on the disturbance, m/s².
const PROBE: f64 = 0.1;

/// The estimated disturbance and the stride it will learn from.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Predictor {
    wind: f64,
    last: Option<(Apex, [f64; 3], Selection)>,
}

/// What a prediction needs of the closed loop: the model, the policies, and
/// the world as the planner knows it (its map, no disturbance, no path samples).
pub(crate) struct Ctx<'a> {
    pub model: &'a dyn Hopper,
    pub policies: &'a dyn Policies,
    pub known: World<'a>,
    pub goal: Apex,
}

impl<'a> Ctx<'a> {
    /// The context over `policies`' map, or `None` where they have none.
    pub fn new(
        model: &'a dyn Hopper,
        policies: &'a dyn Policies,
        config: SimConfig,
        goal: Apex,
    ) -> Option<Self> {
        let (terrain, geometry) = policies.known_world()?;
        let known = World {
            terrain,
            geometry,
            noise: Noise::default(),
            config: SimConfig {
                path_samples: 0,
                ..config
            },
        };
        Some(Ctx {
            model,
            policies,
            known,
            goal,
        })
    }
}

impl Predictor {
    /// The estimated horizontal disturbance, m/s².
    pub fn wind(&self) -> f64 {
        self.wind
    }

    /// The apex the stride `u` from `from` towards `sel` ends at, flown over the
    /// planner's map with horizontal disturbance `wind`; `None` if it strikes the
    /// ground or falls.
    fn fly(cx: &Ctx, from: Apex, u: &[f64; 3], sel: &Selection, wind: f64) -> Option<Apex> {
        let world = World {
            noise: Noise {
                wind,
                ..cx.known.noise
            },
            ..cx.known
        };
        stride(cx.model, &world, &mut started_at(from), from, u, sel).ok()
    }

    /// Folds in the stride flown since the last call, which ended at `measured`.
    pub fn learn(&mut self, cx: &Ctx, measured: Apex) {
        let Some((from, u, sel)) = self.last.take() else {
            return;
        };
        let w = self.wind;
        let (Some(a), Some(b)) = (
            Self::fly(cx, from, &u, &sel, w),
            Self::fly(cx, from, &u, &sel, w + PROBE),
        ) else {
            return;
        };
        let slope = (b.ydot - a.ydot) / PROBE;
        if slope.abs() > 1e-6 && measured.ydot.is_finite() {
            let fit = (w + (measured.ydot - a.ydot) / slope).clamp(-MAX_ESTIMATE, MAX_ESTIMATE);
            self.wind = w + GAIN * (fit - w);
        }
    }

    /// Remembers the stride about to be flown, to learn from at the next apex.
    pub fn remember(&mut self, from: Apex, u: [f64; 3], sel: Selection) {
        self.last = Some((from, u, sel));
    }

    /// How many strides ahead the stride `u` from `measured` towards `sel` is
    /// predicted safe, up to [`HORIZON`]: 0 if, flown with the estimated
    /// disturbance over the planner's map, it strikes the ground or ends in an
    /// apex no deployed policy accepts; [`HORIZON`] if it reaches the goal (or
    /// completes a goal policy); otherwise 1 plus the best of the candidates at
    /// the apex it ends at, each controlled and flown the same way.
    pub fn reach(&self, cx: &Ctx, measured: Apex, u: &[f64; 3], sel: &Selection) -> usize {
        self.reach_within(cx, measured, u, sel, HORIZON)
    }

    fn reach_within(&self, cx: &Ctx, from: Apex, u: &[f64; 3], sel: &Selection, h: usize) -> usize {
        let Some(next) = Self::fly(cx, from, u, sel, self.wind) else {
            return 0;
        };
        let cfg = cx.known.config;
        if sel.is_goal_policy || next.max_abs_diff(cx.goal) <= cfg.goal_tolerance {
            return h;
        }
        if h == 1 {
            return usize::from(cx.policies.select(next, cfg.recovery).is_some());
        }
        let all = cx.policies.candidates(next, cfg.recovery);
        if all.is_empty() {
            return 0;
        }
        let mut best = 0;
        for s in &all {
            let foothold = cx.policies.foothold(s);
            if let Ok(v) = cx.model.control(next, s.goal, &foothold) {
                best = best.max(self.reach_within(cx, next, &v, s, h - 1));
                if best == h - 1 {
                    break;
                }
            }
        }
        1 + best
    }
}
