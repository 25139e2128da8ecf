//! The library refuses bad values at its entry points with the right error,
//! instead of planning on NaN or returning nothing (issue 14).

use std::mem::{discriminant, Discriminant};
use stride_core::model::bhop::{self, BhopControl};
use stride_core::model::slip::{self, SlipError, SlipLimits};
use stride_core::model::{Apex, ModelError, Params, MAX_APEX_COMPONENT};
use stride_core::plan::{ConfigError, Plan, PlanConfig, PlanError, PolicyDefinitionError};
use stride_core::terrain::Terrain;
use stride_online::sensing::{Sensor, SensorConfig, SensorError};
use stride_online::{OnlineConfig, OnlineError, OnlinePlanner};

fn rough() -> Terrain {
    Terrain::builtin("rough-10m").unwrap()
}

const GOAL: Apex = Apex::new(9.5, 1.3, 0.0);

/// A named change to a configuration, and the refusal it must meet.
type Change = (&'static str, fn(&mut PlanConfig), ConfigError);

/// The refusal's variant and, for a refused policy definition, its variant there.
fn kind(
    e: &ConfigError,
) -> (
    Discriminant<ConfigError>,
    Option<Discriminant<PolicyDefinitionError>>,
) {
    let inner = match e {
        ConfigError::Policy(p) => Some(discriminant(p)),
        _ => None,
    };
    (discriminant(e), inner)
}

#[test]
fn a_nan_or_negative_plan_setting_is_refused_before_planning() {
    let margin = |value| ConfigError::NotFiniteNonNegative {
        what: "the minimum goal margin",
        value,
    };
    let bad: [Change; 11] = [
        ("wind bound NaN", |c| c.wind_bound = f64::NAN, margin(0.0)),
        ("wind bound < 0", |c| c.wind_bound = -0.2, margin(0.0)),
        (
            "δ too large",
            |c| c.disturbance.y = 1e6,
            ConfigError::Disturbance(Default::default()),
        ),
        (
            "margin NaN",
            |c| c.min_goal_margin = f64::NAN,
            margin(f64::NAN),
        ),
        ("margin < 0", |c| c.min_goal_margin = -0.1, margin(-0.1)),
        ("w_e NaN", |c| c.weights.edge = f64::NAN, margin(0.0)),
        ("w_g inf", |c| c.weights.goal = f64::INFINITY, margin(0.0)),
        (
            "no templates",
            |c| c.policy.templates.clear(),
            ConfigError::Policy(PolicyDefinitionError::NoTemplates),
        ),
        (
            "depth weight NaN",
            |c| c.pick_best = stride_core::deploy::PickBest::SafetyLessDepth(f64::NAN),
            ConfigError::DepthWeight(0.0),
        ),
        (
            "half length 0",
            |c| c.policy.half_length = 0.0,
            ConfigError::Policy(PolicyDefinitionError::HalfLength(0.0)),
        ),
        (
            "cap 0",
            |c| c.edge_distance_cap = Some(0.0),
            ConfigError::EdgeDistanceCap(0.0),
        ),
    ];
    for (what, change, expected) in bad {
        let mut c = PlanConfig::default();
        change(&mut c);
        let got = c.validate();
        assert!(
            got.as_ref().is_err_and(|e| kind(e) == kind(&expected)),
            "{what}: {got:?}, expected {expected:?}"
        );
        assert!(got
            .unwrap_err()
            .to_string()
            .starts_with("invalid planner configuration: "));
        assert!(matches!(
            Plan::build(c, rough(), GOAL),
            Err(PlanError::Config(_))
        ));
    }
    assert!(PlanConfig::default().validate().is_ok());
}

#[test]
fn hopper_parameters_that_are_not_positive_are_refused() {
    for (mass, rho0, g) in [(0.0, 1.0, 9.81), (80.0, f64::NAN, 9.81), (80.0, 1.0, -9.81)] {
        let params = Params { mass, rho0, g };
        assert!(matches!(
            params.validate(),
            Err(ModelError::InvalidParams { .. })
        ));
        let mut c = PlanConfig::default();
        c.policy.params = params;
        assert!(matches!(
            Plan::build(c.clone(), rough(), GOAL),
            Err(PlanError::Config(ConfigError::Policy(
                PolicyDefinitionError::Params(ModelError::InvalidParams { .. })
            )))
        ));
        assert!(matches!(
            OnlinePlanner::new(
                OnlineConfig {
                    plan: c,
                    ..OnlineConfig::default()
                },
                GOAL
            ),
            Err(OnlineError::Plan(PlanError::Config(ConfigError::Policy(
                PolicyDefinitionError::Params(_)
            ))))
        ));
        let from = Apex::new(0.0, 1.3, 0.5);
        assert!(bhop::deadbeat(&params, from, Apex::new(0.5, 1.3, 0.5), 0.0).is_err());
    }
}

#[test]
fn apexes_from_outside_are_finite_and_bounded() {
    assert!(Apex::try_new(1.0, 1.3, 0.5).is_ok());
    assert!(Apex::try_new(-MAX_APEX_COMPONENT, 1.3, MAX_APEX_COMPONENT).is_ok());
    assert!(matches!(
        Apex::try_new(f64::NAN, 1.3, 0.0),
        Err(ModelError::NonFinite { what: "y", .. })
    ));
    assert!(matches!(
        Apex::try_new(0.0, 1.3, 1e308),
        Err(ModelError::OutOfRange { what: "ydot", .. })
    ));
}

#[test]
fn the_online_planner_refuses_a_goal_the_static_planner_refuses() {
    let far = Apex::new(1e308, 1.3, 0.0);
    assert!(Plan::build(PlanConfig::default(), rough(), far).is_err());
    assert!(matches!(
        OnlinePlanner::new(OnlineConfig::default(), far),
        Err(OnlineError::Goal(ModelError::OutOfRange { what: "y", .. }))
    ));
    let mut o = OnlinePlanner::new(OnlineConfig::default(), GOAL).unwrap();
    assert!(matches!(
        o.set_goal(far),
        Err(OnlineError::Goal(ModelError::OutOfRange { .. }))
    ));
    assert!(o.set_goal(GOAL).is_ok());
}

#[test]
fn a_stride_that_overflows_is_an_error_not_nulls() {
    let p = Params::default();
    let from = Apex::new(0.0, 1.3, 0.5);
    let huge = BhopControl::from_array([0.0, 0.0, 1e308]);
    assert!(matches!(
        bhop::apex_return_map(&p, from, huge, 0.0),
        Err(ModelError::Overflow { .. })
    ));
    let fine = BhopControl::from_array([0.0, 0.0, 1.0]);
    let next = bhop::apex_return_map(&p, from, fine, 0.0).unwrap();
    assert!(next.check_finite().is_ok());
}

#[test]
fn slip_deadbeat_refuses_a_target_below_ground() {
    let p = Params::default();
    let from = Apex::new(0.0, 1.3, 0.0);
    assert!(matches!(
        slip::deadbeat(
            &p,
            from,
            Apex::new(0.5, -1.0, 0.0),
            0.0,
            &SlipLimits::default()
        ),
        Err(SlipError::TargetBelowGround { .. })
    ));
    let (a, b) = (Apex::new(0.0, 1.5, 0.5), Apex::new(0.4, 1.5, 0.5));
    let d = slip::deadbeat(&p, a, b, 0.0, &SlipLimits::default()).unwrap();
    assert!(d.error < 1e-5, "{}", d.error);
}

#[test]
fn a_sensor_with_a_nan_range_is_an_error_not_silence() {
    let cfg = SensorConfig {
        range: f64::NAN,
        ..SensorConfig::default()
    };
    assert!(matches!(
        Sensor::new(cfg, &rough()),
        Err(SensorError::OutOfRange { what: "range", .. })
    ));
}
