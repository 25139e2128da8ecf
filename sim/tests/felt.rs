//! Felt ground (`SimConfig::feel_ground`, on by default, `--no-feel-ground`
//! off): strides onto a platform the foot has touched are controlled with the
//! height felt there, not the map's.

mod support;

use support::json as run;

/// Ground-noise map 4 puts the goal platform of `islands-12m` 12.5 cm above
/// the truth: with the map's height every stride on it ends about that much
/// below the goal's height, until an apex is below the map's virtual ground and
/// no control exists. With the height felt at the first touchdown there, the
/// strides reach the goal.
#[test]
fn a_mismapped_goal_platform_is_reached_with_the_height_felt_on_it() {
    let course = support::course("islands-12m");
    let args = [
        "run",
        "--terrain",
        &course,
        "--goal",
        "10.4,1.3,0",
        "--ground-noise",
        "0.15",
        "--seed",
        "4",
        "--start",
        "5.0,1.5,0.5",
        "--json",
    ];
    let felt = run(&args);
    let map = run(&[&args[..], &["--no-feel-ground"]].concat());
    assert_eq!(map["failure"], "no_policy", "{map}");
    assert_eq!(felt["reached_goal"], true, "{felt}");
    let last = felt["apexes"].as_array().unwrap().last().unwrap().clone();
    let z = last[1].as_f64().unwrap();
    assert!(
        (z - 1.3).abs() <= 0.05 + 1e-6,
        "ends in the success box: {last}"
    );
}

/// Where the map is right (no ground noise) the height felt is the map's and
/// nothing changes, stride for stride, under wind too.
#[test]
fn on_a_true_map_feeling_the_ground_changes_nothing() {
    let course = support::course("islands-12m");
    for noise in [&[][..], &["--wind", "-0.2"][..]] {
        let base = [
            "run",
            "--terrain",
            &course,
            "--goal",
            "10.4,1.3,0",
            "--start",
            "0.0,1.6,0.5",
            "--json",
        ];
        let on = run(&[&base[..], noise].concat());
        let off = run(&[&base[..], noise, &["--no-feel-ground"]].concat());
        for key in ["apexes", "controls", "policies", "reached_goal"] {
            assert_eq!(on[key], off[key], "{key} differs with {noise:?}");
        }
        assert!(
            on["apexes"].as_array().unwrap().len() > 3,
            "a run of strides"
        );
    }
}
