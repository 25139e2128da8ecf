"""The bindings give the CLI's results for the same arguments."""

import json

import numpy as np
import pytest

import stride

COURSES = ["flat-10m", "rough-10m", "well-14m", "risers-12m", "deadend-40m"]


@pytest.mark.parametrize("name", COURSES)
def test_plan_counts_equal_the_cli(cli, name):
    want = cli("plan", "--terrain", name)
    plan = stride.Plan(name)
    got = plan.stats()
    for d in (want, got):
        d.pop("build_seconds")
    want.pop("terrain")
    assert list(plan.goal) == want.pop("goal")
    assert got == want
    assert len(plan.policies()) == want["deployed"]


def test_plan_options_change_counts_as_on_the_cli(cli):
    want = cli("plan", "--terrain", "rough-10m", "--pick-best", "safety", "--goal-box", "0")
    got = stride.Plan("rough-10m", pick_best="safety", goal_box=0.0).stats()
    for k in ("deployed", "robust_situated", "goal_policies", "instantiated"):
        assert got[k] == want[k], k


def same_run(r, want):
    assert r.reached_goal == want["reached_goal"]
    assert r.steps == want["steps"]
    assert r.failure == want["failure"]
    np.testing.assert_array_equal(r.apexes, np.array(want["apexes"]))
    np.testing.assert_array_equal(r.controls, np.array(want["controls"]).reshape(-1, 3))
    np.testing.assert_array_equal(r.goals, np.array(want["goals"]).reshape(-1, 3))
    assert r.policies.tolist() == want["policies"]
    np.testing.assert_array_equal(r.footholds, np.array(want["footholds"]).reshape(-1, 2))
    np.testing.assert_array_equal(r.wind_estimates, np.array(want["wind_estimates"]))


def test_static_run_equals_the_cli(cli):
    want = cli("run", "--terrain", "rough-10m", "--goal", "9.5,1.3,0", "--wind", "-0.2")
    r = stride.run("rough-10m", goal=(9.5, 1.3, 0.0), wind=-0.2)
    same_run(r, want)
    assert r.apexes.shape == (r.steps + 1, 3) and r.apexes.dtype == np.float64


def test_a_plan_is_reused_with_the_cli_result(cli):
    want = cli("run", "--start", "0.5,1.6,0.3", "--sensor-noise", "0.05,0.05", "--seed", "4")
    plan = stride.Plan("rough-10m")
    same_run(stride.run(plan, (0.5, 1.6, 0.3), sensor_noise=(0.05, 0.05), seed=4), want)


def test_online_and_slip_runs_equal_the_cli(cli):
    want = cli("run", "--planner", "online", "--range", "2.5", "--wind", "-0.1")
    r = stride.run(planner="online", range=2.5, wind=-0.1)
    same_run(r, want)
    assert r.updates.shape == (want["planner_updates"], 3)
    want = cli("run", "--model", "slip", "--terrain", "flat-10m")
    same_run(stride.run("flat-10m", model="slip"), want)


def test_noisy_seeded_sweep_equals_the_cli(cli):
    args = ["--wind", "-0.2", "--sensor-noise", "0.05,0.05", "--ground-noise", "0.15"]
    want = cli("sweep", *args, "--seed", "7", "--spacing", "0.2,0.2")
    res = stride.sweep(
        wind=-0.2, sensor_noise=(0.05, 0.05), ground_noise=0.15, seed=7, spacing=(0.2, 0.2)
    )
    got = json.loads(res.to_json())
    want.pop("seconds")
    assert got == want
    o = want["outcomes"]
    np.testing.assert_array_equal(res.starts, np.array([x["start"] for x in o]))
    assert res.reached.tolist() == [x["reached"] for x in o]
    assert res.steps.tolist() == [x["steps"] for x in o]
    names = [stride.FAILURE_NAMES[c] for c in res.failure]
    assert names == [x["failure"] for x in o]
    assert res.success_rate == want["success_rate"]
    assert 0 < res.success_rate < 1  # the noise makes some runs fail: the comparison bites


def test_a_shard_equals_the_cli_shard(cli):
    want = cli("sweep", "--y", "0,3", "--z", "1.2,2.2", "--n", "12,6", "--shard", "1/3", "--seed", "3",
               "--sensor-noise", "0.05,0.05")
    res = stride.sweep(y=(0, 3), z=(1.2, 2.2), n=(12, 6), shard=(1, 3), seed=3,
                       sensor_noise=(0.05, 0.05))
    want.pop("seconds")
    assert json.loads(res.to_json()) == want
    assert res.shard == (1, 3)


def test_predict_keyword_equals_the_cli_flag(cli):
    # A SLIP start whose first-ranked policy strikes the riser at 1.8 m: the
    # prediction (default) takes another candidate, `--no-predict` does not.
    start = (1.6, 1.5, 0.5)
    arg = ",".join(str(x) for x in start)
    for predict, flags in [(True, []), (False, ["--no-predict"])]:
        want = cli("run", "--model", "slip", "--start", arg, *flags)
        r = stride.run(model="slip", start=start, predict=predict)
        same_run(r, want)
        assert r.reached_goal == predict


def test_feel_ground_keyword_equals_the_cli_flag(cli):
    # Under ground-map noise the height felt at touchdown replaces the map's in
    # later strides' control (default); `--no-feel-ground` keeps the map's.
    runs = []
    for feel, flags in [(True, []), (False, ["--no-feel-ground"])]:
        want = cli("run", "--ground-noise", "0.15", "--seed", "2", *flags)
        r = stride.run(ground_noise=0.15, seed=2, feel_ground=feel)
        same_run(r, want)
        runs.append(r)
    assert not np.array_equal(runs[0].controls, runs[1].controls)
