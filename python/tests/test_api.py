"""The API's own facts: selection against the deployed table, deadbeat against the
return map, the online planner against a static plan, and documented arguments."""

import inspect

import numpy as np
import pytest

import stride


@pytest.fixture(scope="module")
def plan():
    return stride.Plan("rough-10m")


def test_terrain_from_regions_round_trips():
    t = stride.Terrain([(0.0, 2.0, 0.0), (2.5, 5.0, 0.2)], name="two")
    assert len(t) == 2 and t.span == (0.0, 5.0) and t.name == "two"
    np.testing.assert_array_equal(t.regions, [[0.0, 2.0, 0.0], [2.5, 5.0, 0.2]])
    assert t.height_at(2.2) is None and t.height_at(3.0) == 0.2
    assert t.default_goal() == (4.0, 1.5, 0.0)
    c = stride.course(30.0, 5, 0.4)
    assert c.regions.shape[1] == 3 and c.span[1] == pytest.approx(30.0, abs=1.0)
    assert stride.course(30.0, 5, 0.4).to_json() == c.to_json()


def test_select_is_the_first_deployed_domain_that_holds_the_apex(plan):
    table = plan.policies()
    assert table["rank"].tolist() == list(range(len(table)))
    start = (0.3, 1.5, 0.5)
    sel = plan.select(start)
    row = table[sel.rank]
    assert row["id"] == sel.id and tuple(row["goal"]) == sel.goal
    assert np.all(row["domain_lo"] <= start) and np.all(start <= row["domain_hi"])
    assert plan.select((5.0, 50.0, 0.0)) is None
    assert table["is_goal_policy"][:plan.goal_policies].all()


def test_control_is_deadbeat_to_the_selected_goal(plan):
    start = (0.3, 1.5, 0.5)
    sel, u = plan.control(start)
    nxt = stride.bhop.return_map(start, u, sel.segment[1])
    np.testing.assert_allclose(nxt, sel.goal, atol=1e-9)
    np.testing.assert_allclose(u, stride.bhop.deadbeat(start, sel.goal, sel.segment[1]))
    s_sel, su = plan.control(start, model="slip")
    assert s_sel.id == sel.id and su.shape == (3,)


def test_slip_deadbeat_reaches_a_reachable_target():
    a = (0.0, 1.5, 0.5)
    target = stride.slip.return_map(a, (0.05, 30000.0, 33000.0))
    assert not np.allclose(target, a)
    u = stride.slip.deadbeat(a, target)
    np.testing.assert_allclose(stride.slip.return_map(a, u), target, atol=1e-6)


def test_online_planner_knowing_the_whole_terrain_selects_as_the_static_plan(plan):
    t = stride.Terrain.load("rough-10m")
    p = stride.OnlinePlanner(t.default_goal())
    (a, b) = t.span
    r = p.patch([tuple(x) for x in t.regions], (a, b), 1)
    assert r["version"] == p.version > 0 and r["policies"] == p.live_policies > 0
    p.apex((0.3, 1.5, 0.5))
    table = p.policies()
    assert len(table) > 0 and np.isfinite(table["cost"]).all()
    sel = p.select((0.3, 1.5, 0.5))
    assert sel is not None and table[sel.rank]["id"] == sel.id
    # Streaming the same ground again changes nothing.
    v = p.version
    assert p.patch([tuple(x) for x in t.regions], (a, b), 1)["changed_metres"] == 0
    assert p.version == v


def test_online_update_at_plans_what_patch_then_apex_plans():
    t = stride.Terrain.load("rough-10m")
    regions = [tuple(x) for x in t.regions]
    one = stride.OnlinePlanner(t.default_goal())
    two = stride.OnlinePlanner(t.default_goal())
    (a, b) = t.span
    edge, stamp = a + 3.0, 1
    for p in (one, two):
        p.patch(regions, (a, edge), stamp)
    while edge < b:
        stamp += 1
        to = min(edge + 0.9, b)
        y = to - 3.0
        h = max((r[2] for r in regions if r[0] <= y <= r[1]), default=0.0)
        z = (y, h + 1.3, 0.8)
        r = one.update_at(regions, (edge, to), stamp, z)
        two.patch(regions, (edge, to), stamp)
        two.apex(z)
        assert r["policies"] == one.live_policies == two.live_policies
        s1, s2 = one.select(z), two.select(z)
        assert (s1 is None) == (s2 is None)
        if s1 is not None:
            assert (s1.segment, s1.template, s1.goal) == (s2.segment, s2.template, s2.goal)
        edge = to


def test_sweeps_start_from_the_robust_domain_unless_the_wind_bound_is_zero():
    every = stride.sweep(stride.Plan("rough-10m", wind_bound=0.0), n=(12, 10), y=(0.0, 3.0), z=(1.1, 2.3))
    robust = stride.sweep(stride.Plan("rough-10m"), n=(12, 10), y=(0.0, 3.0), z=(1.1, 2.3))
    assert every.initial_conditions == every.domain_points == robust.domain_points
    assert 0 < robust.initial_conditions < robust.domain_points


def test_every_argument_is_documented():
    for fn in (stride.run, stride.sweep, stride.course, stride.Plan, stride.OnlinePlanner):
        doc = fn.__doc__
        params = inspect.signature(fn).parameters
        assert params, fn
        for name in params:
            if name in ("self", "args", "kwargs"):
                continue
            assert f"{name}" in doc.split("Args:")[1], (fn, name)


def test_the_gil_is_free_while_a_sweep_runs():
    import threading

    ticks = []
    done = threading.Event()

    def work():
        stride.sweep("flat-10m", spacing=(0.1, 0.1))
        done.set()

    th = threading.Thread(target=work)
    th.start()
    # Python code runs beside the sweep; with the GIL held it would not run until
    # the sweep returned, and `done` would already be set at the first tick.
    while not done.is_set():
        ticks.append(done.is_set())
        done.wait(0.001)
    th.join()
    assert ticks and not any(ticks)
