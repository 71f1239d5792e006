"""Scenarios, planners as objects, evaluation rows and traces."""

import math

import numpy as np
import pytest

import trinav


def test_suite_cells_round_trip_through_toml_and_dicts(tmp_path):
    sc = trinav.Scenario.suite_cell(5, "high", seed=3)
    assert sc.num_targets == 8
    d = sc.to_dict()
    assert len(d["obstacles"]) == 8  # 4 static + 4 moving in 5 x 5 high
    again = trinav.Scenario.from_toml(sc.to_toml())
    assert again.to_dict() == d
    assert trinav.Scenario.from_dict(d).to_dict() == d
    path = tmp_path / "w.toml"
    sc.save(str(path))
    assert trinav.Scenario.load(str(path)).to_dict() == d
    assert trinav.Scenario.suite_cell(5, "high", seed=4).to_dict() != d


def test_scenario_errors_name_the_field(repo, tmp_path):
    with pytest.raises(ValueError, match="level"):
        trinav.Scenario.suite_cell(5, "extreme")
    with pytest.raises(ValueError, match="size"):
        trinav.Scenario.suite_cell(7, "high")
    with pytest.raises(ValueError, match="unknown suite"):
        trinav.Scenario.suite_cell(5, "high", suite="nope")
    text = (repo / "scenarios" / "single-obstacle.toml").read_text()
    bad = text.replace("x_min = -2.5", "x_minimum = -2.5", 1)
    assert bad != text
    with pytest.raises(ValueError, match="x_minimum"):
        trinav.Scenario.from_toml(bad)
    with pytest.raises(ValueError, match="no-such-file.toml"):
        trinav.Scenario.load(str(tmp_path / "no-such-file.toml"))


def test_render_writes_a_png(tmp_path):
    sc = trinav.Scenario.suite_cell(20, "moderate", seed=1)
    out = tmp_path / "w.png"
    sc.render(str(out), width=300, trajectories={"line": [(0.0, 0.0), (3.0, 1.0)]})
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(ValueError, match="width"):
        sc.render(str(out), width=10)


def test_planner_objects_plan_and_refuse_bad_input():
    goal = trinav.Planner("goal")
    assert goal.plan(0.0, 0.0, 0.0, [None, None, None], (3.0, 3.0)) > 0, "target to the left: turn left"
    assert goal.plan(0.0, 0.0, 0.0, [None, None, None], (3.0, -3.0)) < 0
    mpc = trinav.Planner("mpc")
    assert mpc.method == "mpc"
    free = mpc.plan(0.0, 0.0, 0.0, [None, None, None], (4.0, 0.0))
    mpc.reset()
    blocked = mpc.plan(0.0, 0.0, 0.0, [0.4, None, 0.3], (4.0, 0.0))
    assert math.isfinite(free) and abs(free) < 0.1, "nothing seen, target ahead: fly straight"
    assert abs(blocked) > 0.5, "an obstacle 0.4 m ahead: turn hard"
    mpc.reset()
    assert mpc.plan(0.0, 0.0, 0.0, [0.4, None, 0.3], (4.0, 0.0)) == blocked
    with pytest.raises(ValueError, match="3 beams"):
        mpc.plan(0.0, 0.0, 0.0, [None, None], (1.0, 0.0))
    with pytest.raises(ValueError, match="finite"):
        mpc.plan(float("nan"), 0.0, 0.0, [None, None, None], (1.0, 0.0))
    with pytest.raises(ValueError, match=">= 0"):
        mpc.plan(0.0, 0.0, 0.0, [-1.0, None, None], (1.0, 0.0))
    with pytest.raises(ValueError, match="unknown method `rrt`"):
        trinav.Planner("rrt")
    with pytest.raises(ValueError, match="no-such-dir"):
        trinav.Planner("policy:/no-such-dir")
    # The seen oracle needs to know what each reading returned from; the simulator does.
    seen = trinav.Planner("oracle-seen")
    with pytest.raises(ValueError, match="oracle-seen needs"):
        seen.plan(0.0, 0.0, 0.0, [None, None, None], (1.0, 0.0))
    line = trinav.Scenario.from_toml(
        'name = "line"\nworkspace = { x_min = -2.5, x_max = 2.5, y_min = -2.5, y_max = 2.5 }\n'
        'start = { x = 0.0, y = 0.0, yaw = 0.0 }\ntargets = [{ x = 2.0, y = 0.0 }]\n'
        'obstacles = [{ shape = "cylinder", x = 1.0, y = 0.0, radius = 0.2 }]\n'
    )
    flown = line.simulate(trinav.Planner("oracle-seen", scenario=line), target=0, seed=1, timing=False)
    assert flown["outcome"]["termination"] == "success", "the front beam shows the cylinder in time"
    # The tracker's search needs nothing but the readings: it plans from readings passed in.
    track = trinav.Planner("track-search")
    assert abs(track.plan(0.0, 0.0, 0.0, [None, None, None], (4.0, 0.0))) < 0.1, "nothing seen: straight on"
    track.reset()
    assert abs(track.plan(0.0, 0.0, 0.0, [0.4, None, None], (4.0, 0.0))) > 0.5, "a return 0.4 m ahead: turn"
    flown = line.simulate(trinav.Planner("track-search", scenario=line), target=0, seed=1, timing=False)
    assert flown["outcome"]["termination"] == "success"


def test_learned_planner_and_wrappers_build_from_the_registry():
    sc = trinav.Scenario.suite_cell(5, "low", seed=1)
    for m in ("ppo-nomap", "ppo-standard", "mpc+sshape", "dwa+fence"):
        p = trinav.Planner(m, scenario=sc)
        assert math.isfinite(p.plan(0.0, 0.0, 0.0, [2.0, None, None], (1.5, 1.5)))


def test_simulate_matches_the_trace_it_writes(tmp_path):
    sc = trinav.Scenario.suite_cell(5, "low", seed=2)
    trace = tmp_path / "t.jsonl"
    ep = sc.simulate("mpc", target=1, seed=4, trace=str(trace), timing=False)
    n = len(ep["t"])
    assert n == ep["outcome"]["steps"] and n > 0
    assert ep["ranges"].shape == (n, 3) and ep["dynamic"].shape == (n, 1, 3)
    tr = trinav.read_trace(str(trace))
    for k in ("t", "x", "y", "yaw", "r_cmd", "energy_j", "clearance_centre"):
        np.testing.assert_array_equal(tr[k], ep[k])
    np.testing.assert_array_equal(np.isnan(tr["ranges"]), np.isnan(ep["ranges"]))
    assert tr["outcome"]["termination"] == ep["outcome"]["termination"]
    assert tr["header"]["planner"] == "mpc"
    # A Planner object flies the same episode as its name.
    again = sc.simulate(trinav.Planner("mpc", scenario=sc), target=1, seed=4, timing=False)
    np.testing.assert_array_equal(again["x"], ep["x"])
    with pytest.raises(ValueError, match="target 9"):
        sc.simulate("mpc", target=9)
    with pytest.raises(ValueError, match="dynamics"):
        sc.simulate("mpc", dynamics_name="boat")


def test_read_trace_errors(tmp_path):
    p = tmp_path / "bad.jsonl"
    p.write_text('{"type": "step"}\n')
    with pytest.raises(ValueError, match="bad.jsonl"):
        trinav.read_trace(str(p))


def test_evaluate_rows_are_per_episode_and_identical_across_methods(tmp_path):
    pd = pytest.importorskip("pandas")
    rows = trinav.evaluate(["goal", "oracle"], sizes=[5], levels=["low", "high"], layouts=3, targets=2)
    df = pd.DataFrame(rows)
    assert len(df) == 2 * 2 * 3 * 2
    for col in ("method", "size", "level", "layout_seed", "target", "outcome", "success", "path_length",
                "clearance", "plan_time_ms", "energy_j", "collider_kind"):
        assert col in df.columns
    inst = ["size", "level", "layout_seed", "target"]
    a = df[df.method == "goal"][inst].sort_values(inst).to_numpy()
    b = df[df.method == "oracle"][inst].sort_values(inst).to_numpy()
    assert (a == b).all()
    # The oracle sees every obstacle: it succeeds at least as often as the blind planner.
    rate = df.groupby("method")["success"].mean()
    assert rate["oracle"] >= rate["goal"]
    assert set(df.outcome) <= {"success", "collision", "exit", "timeout"}
    # Same instances, same outcomes; with `out` the episodes are kept and not rerun.
    out = tmp_path / "eval"
    first = trinav.evaluate("goal,oracle", sizes=[5], levels="low,high", layouts=3, targets=2, out=str(out))
    lines = (out / "episodes.csv").read_text().splitlines()
    assert len(lines) == 1 + len(rows)
    second = trinav.evaluate("goal,oracle", sizes=[5], levels="low,high", layouts=3, targets=2, out=str(out))
    assert len((out / "episodes.csv").read_text().splitlines()) == len(lines)
    key = lambda r: (r["method"], r["level"], r["layout_seed"], r["target"])  # noqa: E731
    for x, y in zip(sorted(first, key=key), sorted(second, key=key)):
        assert x["outcome"] == y["outcome"] and x["path_length"] == y["path_length"]
    assert [r["outcome"] for r in sorted(rows, key=key)] == [r["outcome"] for r in sorted(first, key=key)]


def test_evaluate_on_scenario_files(repo):
    path = str(repo / "scenarios" / "single-obstacle.toml")
    rows = trinav.evaluate(["mpc"], scenarios=[path], repeats=2)
    assert {r["repeat"] for r in rows} == {0, 1} and all(r["scenario"] == path for r in rows)
    assert all(r["size"] is None for r in rows)


def test_evaluate_refuses_bad_arguments():
    with pytest.raises(ValueError, match="unknown method `nope`"):
        trinav.evaluate(["nope"], sizes=[5], levels=["low"], layouts=1)
    with pytest.raises(ValueError, match="level"):
        trinav.evaluate(["goal"], sizes=[5], levels=["steep"], layouts=1)
    with pytest.raises(ValueError, match="targets"):
        trinav.evaluate(["goal"], sizes=[5], levels=["low"], layouts=1, targets=20)
    with pytest.raises(ValueError, match="unknown suite"):
        trinav.evaluate(["goal"], suite="nope")


def test_the_two_suites_are_different_worlds_and_rows_say_which():
    paper = trinav.Scenario.suite_cell(5, "high", seed=3, suite="paper")
    dense = trinav.Scenario.suite_cell(5, "high", seed=3, suite="dense")
    assert paper.to_dict() != dense.to_dict()
    rows = trinav.evaluate(["goal"], sizes=[5], levels=["low"], layouts=1, targets=1, suite="dense")
    assert [r["suite"] for r in rows] == ["dense"]
