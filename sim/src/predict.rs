//! Stride prediction ([`SimConfig::predict`]): before a stride is taken, the
//! controller flies it over the terrain as the planner knows it, from the
//! measured apex, and skips a policy whose stride would strike the ground or end
//! outside every deployed domain. It looks [`HORIZON`] strides ahead: from where
//! each candidate's stride ends, the candidates there are controlled and flown
//! too, and the first candidate safe furthest ahead is taken (the next strides
//! use the policies' goals as they are, without `--compensation`).
//!
//! The flight uses a horizontal disturbance the controller *estimates* from the
//! strides it has flown (`crate::wind`), never the true one: after each stride,
//! the stride is flown again as it was flown, from the apex measured before it
//! with the control applied, onto level ground at the height the foot felt at
//! touchdown (the map's where nothing was felt), so that a map error under the
//! foot is not taken for wind. The constant acceleration that makes that
//! flight's apex speed equal the measured one (one secant step, exact for a
//! steady wind, which moves the apex speed linearly) is one measurement of the
//! disturbance. With nothing to explain (no wind, exact model) the estimate
//! stays 0 and prediction is a check of the nominal stride.
//!
//! The controller also acts on the estimate ([`Predictor::steer`]): the deadbeat
//! control (25)–(29) aims at the goal as if there were no disturbance; steering
//! moves the apex it aims at until the stride flown with the estimated
//! disturbance ends at the goal, so a learnt headwind no longer ends every
//! stride short.
//!
//! Under map errors ([`SimConfig::map_band`]) ties between candidates equally
//! safe on the map are broken by their safety with the platform each lands on
//! moved up and down by part of the map's rated error ([`Predictor::reach_in_band`]).

use crate::level::Level;
use crate::noise::Noise;
use crate::runner::{fly, Hopper, Policies, SimConfig, World};
use crate::wind::{speed_variance, WindEstimate};
use stride_core::collision::TerrainGeometry;
use stride_core::control::{ControlError, Foothold, Selection};
use stride_core::model::Apex;
use stride_core::terrain::Region;

/// Strides looked ahead: a candidate is preferred whose stride, and the best
/// next stride from where it ends, and so on, are predicted safe for this
/// many strides. One is the check of the stride alone; two also catches a
/// stride that ends where every next stride fails (a headwind's approach to a
/// gap that no candidate can cross any more).
pub(crate) const HORIZON: usize = 2;

/// Below this standard deviation of the estimate, m/s², the tie-break does
/// not fly the wind either side of it (a wind learnt, as from one stride with
/// an exact sensor).
const WIND_BAND_MIN: f64 = 0.05;

/// Step of the secant on the disturbance, m/s².
const PROBE: f64 = 0.1;

/// Most corrections of the aimed apex per steered stride; each costs one
/// control and one flight.
const STEER_STEPS: usize = 3;

/// Steering stops once the steered stride ends this close to the goal (each
/// coordinate, SI units).
const STEER_TOLERANCE: f64 = 1e-4;

/// The estimated disturbance and the stride it will learn from.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Predictor {
    estimate: WindEstimate,
    last: Option<Remembered>,
}

/// A stride as it was started: from the measured apex, with control `u`,
/// towards `sel`, onto ground the controller took to be at `height`.
#[derive(Debug, Clone, Copy)]
struct Remembered {
    from: Apex,
    u: [f64; 3],
    sel: Selection,
    height: f64,
}

/// What the controller knows of the stride it has just flown, besides the apex
/// it ended at.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Flown {
    /// The ground height the foot felt at touchdown (`None`: as the controller
    /// took it to be).
    pub touchdown: Option<f64>,
    /// The sensor's rated error, `(position m, velocity m/s)` half-widths of a
    /// uniform error (`None`: exact).
    pub sensor: Option<(f64, f64)>,
}

/// What a prediction needs of the closed loop: the model, the policies, and
/// the world as the planner knows it (its map, no disturbance, no path samples).
pub(crate) struct Ctx<'a> {
    pub model: &'a dyn Hopper,
    pub policies: &'a dyn Policies,
    pub known: World<'a>,
    pub goal: Apex,
    /// Level ground for the strides' own dynamics (`None`: none could be built,
    /// and nothing is learnt or steered).
    pub level: Option<&'a Level>,
    /// How far the tie-break moves a platform, m ([`SimConfig::map_band`] of
    /// the map's rated error, the bound of `--ground-noise`: the controller is
    /// told it as it is told the sensor's rating).
    pub map_band: f64,
}

impl<'a> Ctx<'a> {
    /// The context over `policies`' map, or `None` where they have none;
    /// `map_band` and `level` are [`Ctx::map_band`] and [`Ctx::level`].
    pub fn new(
        model: &'a dyn Hopper,
        policies: &'a dyn Policies,
        config: SimConfig,
        goal: Apex,
        map_band: f64,
        level: Option<&'a Level>,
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
            level,
            map_band,
        })
    }
}

impl Predictor {
    /// The estimated horizontal disturbance, m/s².
    pub fn wind(&self) -> f64 {
        self.estimate.wind()
    }

    /// The apex the stride `u` from `from` towards `sel` ends at, flown over the
    /// planner's map with horizontal disturbance `wind`; `None` if it strikes the
    /// ground or falls.
    fn fly(cx: &Ctx, from: Apex, u: &[f64; 3], sel: &Selection, wind: f64) -> Option<Apex> {
        fly(cx.model, &cx.known, wind, from, u, sel)
    }

    /// Folds in the stride flown since the last call, which ended at `measured`:
    /// one measurement of the disturbance, of the variance the sensor's rated
    /// error gives it.
    pub fn learn(&mut self, cx: &Ctx, measured: Apex, flown: Flown) {
        let (Some(r), Some(level)) = (self.last.take(), cx.level) else {
            return;
        };
        let height = flown.touchdown.unwrap_or(r.height);
        let cfg = cx.known.config;
        let fly = |a: Apex, w: f64| level.fly(cx.model, cfg, a, &r.u, &r.sel, w, height);
        let w = self.wind();
        let (Some(a), Some(b)) = (fly(r.from, w), fly(r.from, w + PROBE)) else {
            return;
        };
        let slope = (b.ydot - a.ydot) / PROBE;
        if slope.abs() <= 1e-6 || !measured.ydot.is_finite() {
            return;
        }
        let fit = w + (measured.ydot - a.ydot) / slope;
        let noise = (flown.sensor).map_or(0.0, |s| speed_variance(s, r.from, a, &|z| fly(z, w)));
        self.estimate.fold(fit, noise / (slope * slope));
    }

    /// Remembers the stride about to be flown from `from` with control `u`
    /// towards `sel`, onto ground taken to be at `height`, to learn from at the
    /// next apex.
    pub fn remember(&mut self, from: Apex, u: [f64; 3], sel: Selection, height: f64) {
        self.last = Some(Remembered {
            from,
            u,
            sel,
            height,
        });
    }

    /// The control from `from` towards `sel` that reaches `goal` with the
    /// estimated disturbance, onto `foothold`: the deadbeat control (25)–(29)
    /// aimed at `goal`, then at `goal` moved by the steered stride's miss, up to
    /// [`STEER_STEPS`] times while the miss shrinks. The stride is flown on level
    /// ground at the foothold's height: whether it lands is the prediction's to
    /// judge. The deadbeat control itself where the estimate is not told apart
    /// from calm ([`WindEstimate::significant`]).
    pub fn steer(
        &self,
        cx: &Ctx,
        from: Apex,
        goal: Apex,
        foothold: &Foothold,
        sel: &Selection,
    ) -> Result<[f64; 3], ControlError> {
        let u = cx.model.control(from, goal, foothold)?;
        let (w, Some(level)) = (self.wind(), cx.level) else {
            return Ok(u);
        };
        if !self.estimate.significant() {
            return Ok(u);
        }
        let cfg = cx.known.config;
        let end = |u: &[f64; 3]| level.fly(cx.model, cfg, from, u, sel, w, foothold.height);
        let Some(mut e) = end(&u) else {
            return Ok(u);
        };
        let (mut best, mut miss, mut aim) = (u, e.max_abs_diff(goal), goal);
        for _ in 0..STEER_STEPS {
            if miss < STEER_TOLERANCE {
                break;
            }
            aim = Apex::new(
                aim.y + goal.y - e.y,
                aim.z + goal.z - e.z,
                aim.ydot + goal.ydot - e.ydot,
            );
            let Some((v, f)) =
                (cx.model.control(from, aim, foothold).ok()).and_then(|v| end(&v).map(|f| (v, f)))
            else {
                break;
            };
            if f.max_abs_diff(goal) >= miss {
                break;
            }
            (best, miss, e) = (v, f.max_abs_diff(goal), f);
        }
        Ok(best)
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

    /// [`Predictor::reach`] at the edges of what is not yet known, the least
    /// of them: the wind one standard deviation either side of the estimate
    /// (while that is above [`WIND_BAND_MIN`]), and the platform the stride
    /// lands on (the flat stretch of its foothold) moved [`Ctx::map_band`] up
    /// and down ([`HORIZON`] with neither). The controller breaks ties between candidates equally safe on the map
    /// by it, preferring a stride whose next apex a map error does not throw
    /// outside every domain: a platform mapped 10 cm off ends a stride onto
    /// it far from its goal, and some goals have no domain around them.
    pub fn reach_in_band(&self, cx: &Ctx, measured: Apex, u: &[f64; 3], sel: &Selection) -> usize {
        let mut worst = HORIZON;
        let sd = self.estimate.deviation();
        if sd > WIND_BAND_MIN {
            for d in [-sd, sd] {
                let p = Predictor {
                    estimate: self.estimate.shifted(d),
                    ..*self
                };
                worst = worst.min(p.reach_within(cx, measured, u, sel, HORIZON));
            }
        }
        let dh = cx.map_band;
        if dh <= 0.0 {
            return worst;
        }
        let (a, b) = cx.policies.foothold(sel).window;
        let under = |r: &Region| r.from < b && r.to > a;
        for d in [-dh, dh] {
            let moved = cx.known.terrain.with_heights_perturbed(|_, r| {
                if under(r) {
                    r.height + d
                } else {
                    r.height
                }
            });
            let Some((t, g)) = moved.ok().and_then(|t| {
                let g = TerrainGeometry::new(&t, *cx.known.geometry.params()).ok()?;
                Some((t, g))
            }) else {
                return 0;
            };
            let alt = Ctx {
                known: World {
                    terrain: &t,
                    geometry: &g,
                    ..cx.known
                },
                map_band: 0.0,
                ..*cx
            };
            worst = worst.min(self.reach_within(&alt, measured, u, sel, HORIZON));
        }
        worst
    }

    fn reach_within(&self, cx: &Ctx, from: Apex, u: &[f64; 3], sel: &Selection, h: usize) -> usize {
        let Some(next) = Self::fly(cx, from, u, sel, self.wind()) else {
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
            if let Ok(v) = self.steer(cx, next, s.goal, &foothold, s) {
                best = best.max(self.reach_within(cx, next, &v, s, h - 1));
                if best == h - 1 {
                    break;
                }
            }
        }
        1 + best
    }
}
