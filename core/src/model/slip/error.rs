//! Typed failures of the SLIP maps: descent, stance (10) and ascent of the
//! return map (11). Every message says what was wrong and what to change.

use thiserror::Error;

/// What can go wrong when evaluating the SLIP model's maps.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SlipError {
    /// An input was NaN or infinite.
    #[error("{what} is not a finite number ({value}); pass finite values")]
    NonFinite {
        /// Which input.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// A physical parameter (mass, rest length, gravity) is not positive.
    #[error("parameter {what} = {value} must be positive (use e.g. Params::default())")]
    InvalidParams {
        /// Which parameter.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// A spring constant of the control is zero or negative.
    #[error(
        "spring stiffness {which} = {value} N/m is not positive: a leg without a spring \
         cannot carry the body; use k > 0 (e.g. DEFAULT_STIFFNESS = 20000 N/m)"
    )]
    NonPositiveStiffness {
        /// `"k_c"` or `"k_d"`.
        which: &'static str,
        /// Its value, N/m.
        value: f64,
    },
    /// `|θ_td| ≥ π/2`: the leg would point at or above the horizontal.
    #[error(
        "touchdown angle θ_td = {theta_td} rad points the leg at or above the horizontal \
         (|θ_td| ≥ π/2), so the toe never meets the ground; use |θ_td| < π/2"
    )]
    ToeMisses {
        /// The touchdown angle, rad.
        theta_td: f64,
    },
    /// The apex is below the touchdown height `h + ρ0 cos θ_td`.
    #[error(
        "apex height {z} m is below the touchdown height {touchdown_height} m \
         (ground + ρ0 cos θ_td): the toe would already be in the ground; raise the apex \
         or tilt the leg further from the vertical"
    )]
    ApexTooLow {
        /// The apex's world height, m.
        z: f64,
        /// `h + ρ0 cos θ_td`, m.
        touchdown_height: f64,
    },
    /// A deadbeat target apex at or below the ground: no stride ends there (at an
    /// apex the body is above its liftoff height, itself above the ground).
    #[error(
        "target apex height {z} m is not above the ground {ground} m: no stride ends \
         there; aim above the ground's virtual ground (ground + ρ0)"
    )]
    TargetBelowGround {
        /// The target's world height, m.
        z: f64,
        /// The ground height, m.
        ground: f64,
    },
    /// A touchdown state given to `stance` is not at touchdown height.
    #[error(
        "touchdown height z = {z} m does not put the toe on the ground: with this θ_td it \
         must be {expected} m (ground + ρ0 cos θ_td); take the state from `descent`"
    )]
    NotAtTouchdown {
        /// The state's height, m.
        z: f64,
        /// `h + ρ0 cos θ_td`, m.
        expected: f64,
    },
    /// At touchdown the body moves away from the toe, so the spring is never loaded.
    #[error(
        "at touchdown the body moves away from the toe (leg extension rate {rho_dot} m/s \
         ≥ 0 with no inward pull): the leg would lift off at once; place the toe along the \
         motion (θ_td with the sign of ẏ) or descend faster"
    )]
    LegNotLoaded {
        /// `ρ̇` at touchdown, m/s.
        rho_dot: f64,
    },
    /// The body reached the ground during stance (`ρ cos θ ≤ 0`).
    #[error(
        "the body reaches the ground {t} s into stance at leg angle {theta} rad (the \
         hopper falls over or the spring collapses): use a stiffer spring or a touchdown \
         angle closer to the neutral angle for this speed"
    )]
    BodyHitsGround {
        /// Time since touchdown, s.
        t: f64,
        /// Leg angle from the vertical there, rad.
        theta: f64,
    },
    /// The leg did not return to its rest length within the stance time limit.
    #[error(
        "the leg does not return to its rest length within {time_limit} s of stance \
         (longest leg after the bottom: {rho_max} m): the decompression spring k_d is too \
         weak to push the body back out to ρ0; raise k_d"
    )]
    NoLiftoff {
        /// The limit [`super::MAX_STANCE_TIME`], s.
        time_limit: f64,
        /// Longest leg length reached after the bottom, m (NaN if there was no
        /// bottom).
        rho_max: f64,
    },
    /// The liftoff velocity is not upwards, so the flight has no apex.
    #[error(
        "liftoff velocity ż = {zdot} m/s is not upwards: the flight after liftoff has no \
         apex; use a stiffer decompression spring k_d or a touchdown angle nearer the \
         vertical"
    )]
    NoApex {
        /// Vertical liftoff velocity, m/s.
        zdot: f64,
    },
    /// The numerical integration of stance failed.
    #[error("the stance integrator failed {t} s into stance: {reason}")]
    Integrator {
        /// Time since touchdown, s.
        t: f64,
        /// Why.
        reason: &'static str,
    },
}
