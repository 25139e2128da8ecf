"""Bad input raises stride.InvalidInput (a ValueError and a stride.Error) with the Rust message."""

import pytest

import stride


def raises(fn, *words):
    with pytest.raises(ValueError) as e:
        fn()
    assert isinstance(e.value, stride.Error)
    assert isinstance(e.value, stride.InvalidInput)
    for w in words:
        assert w in str(e.value), str(e.value)


def test_terrain_refusals_name_the_problem():
    raises(lambda: stride.Terrain([(0.0, 1.0, 0.0), (0.5, 2.0, 0.1)]), "overlap")
    raises(lambda: stride.Terrain([(0.0, float("nan"), 0.0)]), "NaN")
    raises(lambda: stride.Terrain.load("no-such-course"), "no-such-course")
    raises(lambda: stride.course(length=1.0), "length")
    raises(lambda: stride.course(difficulty=2.0), "difficulty")


def test_plan_refusals():
    raises(lambda: stride.Plan("rough-10m", goal=(4.5, 10.0, 0.0)), "outside every feasible goal region")
    raises(lambda: stride.Plan("rough-10m", pick_best="best"), "pick_best")
    raises(lambda: stride.Plan("rough-10m", body_radius=2.0), "body_radius", "[0, 1]")
    raises(lambda: stride.Plan("rough-10m", disturbance=(0.1, -1.0, 0.1)), "disturbance z")
    raises(lambda: stride.Plan("rough-10m", goal=(float("inf"), 1.3, 0.0)), "goal")


def test_run_and_sweep_refusals():
    raises(lambda: stride.run(wind=100.0), "wind", "[-10, 10]")
    raises(lambda: stride.run(model="cheetah"), "model")
    raises(lambda: stride.run(planner="magic"), "planner")
    raises(lambda: stride.run(max_steps=0), "max_steps")
    raises(lambda: stride.run(range=0.0, planner="online"), "range")
    raises(lambda: stride.run(sensor_noise=(-1.0, 0.0)), "sensor_noise position")
    raises(lambda: stride.run(start=(1e9, 1.0, 0.0)), "start")
    raises(lambda: stride.sweep(spacing=(0.001, 0.05)), "spacing dy")
    raises(lambda: stride.sweep(y=(0.0, 1.0)), "needs all of y, z and n")
    raises(lambda: stride.sweep(shard=(3, 3)), "shard")
    raises(lambda: stride.run(stride.Plan("flat-10m"), goal=(1.0, 1.3, 0.0)), "own goal")


def test_online_planner_refusals_merge_nothing():
    p = stride.OnlinePlanner((9.5, 1.3, 0.0))
    raises(lambda: p.patch([(0.0, 1.0, 0.0)], (1.0, 0.0), 1), "from < to")
    raises(lambda: p.patch([(0.0, 100.0, 0.0)], (0.0, 100.0), 1), "at most 50")
    raises(lambda: p.apex((float("nan"), 1.0, 0.0)), "state")
    raises(lambda: p.update_at([(0.0, 100.0, 0.0)], (0.0, 100.0), 1, (0.3, 1.5, 0.5)), "at most 50")
    raises(lambda: p.update_at([(0.0, 1.0, 0.0)], (0.0, 1.0), 1, (0.3, float("inf"), 0.5)), "state")
    assert p.version == 0 and len(p.policies()) == 0


def test_models_refuse_bad_input():
    raises(lambda: stride.bhop.deadbeat((0, 1.3, 0.5), (0.4, float("nan"), 0.5)), "to_apex")
    raises(lambda: stride.slip.return_map((0, 1.3, 0.5), (0.1, 1e4, 1e4), ground=float("inf")), "ground")
