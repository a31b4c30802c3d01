"""The benchmark: methods, runner (resume, determinism, Ray), Table I and figures."""

from __future__ import annotations

import csv
import itertools
import json
import math
import subprocess
import sys
from dataclasses import asdict, replace
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from terp_training import core, protocol
from terp_training.eval import cli, figures, table
from terp_training.eval.methods import (
    METHODS,
    Dwa,
    EgoGraph,
    EgoGraphPlus,
    Terp,
    make_method,
    velocity_policy_file,
)
from terp_training.eval.runner import (
    EVAL_SEED_OFFSET,
    SCENARIOS,
    Job,
    Results,
    Settings,
    make_jobs,
    method_configuration,
    run_benchmark,
    run_job,
    sim_config,
    warm_up,
)
from terp_training.eval.scenarios import PAPER_SCENARIOS, scenario_family, scenario_obstacles
from terp_training.eval.tasks import benchmark_episode
from terp_training.sim.metrics import cumulative_elevation_gradient
from terp_training.sim.navigation import NavigationSim, SimConfig
from terp_training.sim.task import Outcome
from terp_training.stats import mcnemar

QUICK = Settings(perception="ground_truth", time_limit=6.0)


# ---- methods ------------------------------------------------------------------------------------
def _step(gradient=None, elevation=None, n=40, yaw=0.0, alpha_goal=0.0):
    zeros = np.zeros((n, n), np.float32)
    frame = SimpleNamespace(
        gradient=zeros if gradient is None else gradient,
        elevation=zeros if elevation is None else elevation,
        cost_scaled=zeros,
    )
    state = SimpleNamespace(x=0.0, y=0.0, yaw=yaw, planar=(0.0, 0.0, yaw, 0.3, 0.0))
    return SimpleNamespace(frame=frame, state=state, alpha_goal=alpha_goal)


def test_ego_graph_arcs_leave_the_robot_ahead_and_bend_both_ways():
    method = EgoGraph()
    straight = len(method.curvatures) // 2
    assert method.curvatures[straight] == 0
    np.testing.assert_allclose(method.left[straight], 0)
    np.testing.assert_allclose(method.ahead[straight][-1], method.params.length)
    # every arc is as long as the others: consecutive points 'step' apart
    hops = np.hypot(np.diff(method.ahead, axis=1), np.diff(method.left, axis=1))
    np.testing.assert_allclose(hops, method.params.step, rtol=1e-2)
    assert method.left[0][-1] < 0 < method.left[-1][-1]  # right-most and left-most arcs


def test_ego_graph_avoids_the_steep_side_and_plus_weighs_the_goal_distance():
    n = 40
    steep_left = np.zeros((n, n), np.float32)
    steep_left[:, : n // 2 + 1] = 1.0  # the robot's column and all to its left (low index)
    sim = SimpleNamespace(
        task=SimpleNamespace(goal=(20.0, 0.0)), perception=SimpleNamespace(n=n, resolution=0.5)
    )
    v, omega = EgoGraph().act(sim, _step(gradient=steep_left))
    assert v > 0 and omega < 0  # turns right, away from the steep left
    # on flat ground both head for a goal to the left; ego-graph+ also scores the distance
    flat = _step()
    sim.task.goal = (0.0, 5.0)
    plain, plus = EgoGraph(), EgoGraphPlus()
    assert plain.act(sim, flat)[1] > 0 and plus.act(sim, flat)[1] > 0
    cost_plain, _ = plain.scores(flat, sim.task.goal, n, 0.5)
    cost_plus, _ = plus.scores(flat, sim.task.goal, n, 0.5)
    assert np.all(cost_plus >= cost_plain) and not np.allclose(cost_plus, cost_plain)


def test_dwa_treats_high_cells_as_obstacles_and_ignores_low_ones():
    from terp_training import core

    n = 40
    wall = np.zeros((n, n), np.float32)
    wall[: n // 2 - 1, :] = 1.0  # everything from 0.5 m ahead is 1 m higher
    sim = SimpleNamespace(
        task=SimpleNamespace(goal=(10.0, 0.0)),
        perception=SimpleNamespace(mapping=lambda s: core.CellMapping.heading_aligned(n, 0.5)),
    )
    assert Dwa().act(sim, _step(elevation=wall)) == (0.0, 0.0)  # nothing feasible: stop
    v, _ = Dwa({"obstacle_height": 1.5}).act(sim, _step(elevation=wall))
    assert v > 0


def test_unknown_methods_are_refused():
    with pytest.raises(KeyError, match="unknown method"):
        make_method("a_star")
    with pytest.raises(ValueError, match="unknown scenario"):
        make_jobs(["terp"], ["moon"], 1)


def test_terp_runs_the_shipped_dwa_rl_policy_unless_told_classic(tmp_path):
    assert velocity_policy_file(None) == velocity_policy_file("shipped")
    assert velocity_policy_file("shipped").endswith("models/dwa_rl_policy.pt")
    assert velocity_policy_file("classic") is None
    with pytest.raises(FileNotFoundError, match="no DWA-RL policy"):
        velocity_policy_file(tmp_path / "none.pt")
    assert Settings().method_kwargs("terp") == {"velocity_policy": "shipped", "laser": True}
    assert Settings(laser=False).method_kwargs("terp_no_attention")["laser"] is False
    assert "velocity_policy" not in Settings().method_kwargs("dwa")
    with pytest.raises(SystemExit):
        cli.main(["--out", str(tmp_path), "--velocity-policy", str(tmp_path / "none.pt")])


def test_another_mask_for_terp_leaves_terp_without_attention_uniform():
    # `terp-eval --costmap attention_model=FILE` evaluates TERP with FILE; the ablation beside
    # it must still be the uniform mask, or it would compare FILE with itself.
    mask = str(Path(__file__).resolve().parents[2] / "models" / "attention_tilt.pt")
    settings = Settings(costmap={"attention_model": mask, "min_cost_span": 2.0})
    terp = sim_config(settings, "low", make_method("terp")).costmap
    uniform = sim_config(settings, "low", make_method("terp_no_attention")).costmap
    assert terp["attention_model"] == mask and uniform["attention_model"] == "uniform"
    assert terp["min_cost_span"] == uniform["min_cost_span"] == 2.0  # other settings: both
    recorded = method_configuration("terp_no_attention", settings)["costmap"]
    assert recorded["attention_model"] == "uniform"


def test_terp_with_the_laser_feeds_its_obstacle_frames_to_the_planner():
    # A post 0.9 m ahead that the true-terrain map does not show: only the laser's frames tell
    # the velocity stage, which then keeps to speeds whose rollouts stay clear of it.
    sim = NavigationSim(SimConfig(families=("flat",)))
    try:
        step = sim.reset(np.random.default_rng(0), family="flat")
        s = step.state
        post = np.array([s.x + 0.9 * math.cos(s.yaw), s.y + 0.9 * math.sin(s.yaw)])
        sim.world.add_obstacle(*post, 0.3, 1.0)
        blind, laser = Terp(laser=False), Terp()
        commands = {}
        for m in (blind, laser):
            m.start(sim)
            commands[m.laser] = [m.act(sim, step) for _ in range(3)]
    finally:
        sim.close()
    assert not blind.frames and len(laser.frames) == 3  # one frame per control step
    assert np.linalg.norm(laser.frames[0] - post, axis=1).min() == pytest.approx(0.3, abs=0.01)
    assert laser.configuration()["laser"] and not blind.configuration()["laser"]
    v_blind, v_laser = commands[False][-1][0], commands[True][-1][0]
    assert v_blind > 0.08 and v_laser < 0.5 * v_blind, (v_blind, v_laser)


# ---- runner -------------------------------------------------------------------------------------
def test_every_method_sees_the_same_held_out_episodes():
    jobs = make_jobs(["dwa", "terp"], ["medium", "high"], 2)
    assert len(jobs) == 8
    seeds = {(j.scenario, j.index): set() for j in jobs}
    for j in jobs:
        seeds[(j.scenario, j.index)].add(j.seed)
        assert j.seed >= 2**31 + EVAL_SEED_OFFSET
    assert all(len(s) == 1 for s in seeds.values())  # one seed per episode, whatever the method
    # a scenario's seeds do not depend on which other scenarios run
    alone = make_jobs(["dwa"], ["high"], 2)
    assert [j.seed for j in alone] == [
        j.seed for j in jobs if j.method == "dwa" and j.scenario == "high"
    ]


def test_same_seed_same_episode_for_a_deterministic_method():
    job = make_jobs(["ego_graph"], ["medium"], 1)[0]
    a, b = run_job(job, QUICK), run_job(job, QUICK)
    assert a["trajectory"] == b["trajectory"]
    assert a["ceg_m"] == b["ceg_m"] and a["steps"] == b["steps"] and a["outcome"] == b["outcome"]


def test_the_warmup_scans_the_start_pose_while_the_robot_stands():
    # The start-up look of standing (--warmup): scans of the start pose, the episode's clock not
    # started, the robot where it was; the map knows more of the ground around the start.
    sim = NavigationSim(SimConfig(families=("high",), perception="lidar"))
    try:
        rng = np.random.default_rng(3)
        step = sim.reset(rng, family="high")
        once = int(np.count_nonzero(step.frame.observed))
        warm = warm_up(sim, step, 0.5, rng)  # 5 scans at 10 Hz
        assert warm.state == step.state and len(sim.trajectory) == 1
        assert int(np.count_nonzero(warm.frame.observed)) > once
        assert warm_up(sim, warm, 0.0, rng) is warm
    finally:
        sim.close()
    with pytest.raises(ValueError, match="warmup"):
        Settings(warmup=-1.0)
    with pytest.raises(ValueError, match="warmup"):
        Settings(runner="ros", warmup=5.0)


def test_results_resume_and_a_torn_line_is_redone(tmp_path):
    jobs = make_jobs(["ego_graph"], ["low"], 2)
    rows = run_benchmark(jobs, QUICK, tmp_path, workers=1, progress=False)
    assert sorted(r["key"] for r in rows) == sorted(j.key for j in jobs)
    path = tmp_path / "episodes.jsonl"
    before = path.read_text()
    run_benchmark(jobs, QUICK, tmp_path, workers=1, progress=False)  # nothing left to do
    assert path.read_text() == before
    # a kill mid-write leaves a torn last line: it is cut off and that episode redone
    lines = before.splitlines(keepends=True)
    path.write_text(lines[0] + lines[1][: len(lines[1]) // 2])
    assert [r["key"] for r in Results(tmp_path).load()] == [json.loads(lines[0])["key"]]
    rows = run_benchmark(jobs, QUICK, tmp_path, workers=1, progress=False)
    assert len(rows) == 2 and len(path.read_text().splitlines()) == 2
    # other settings must not mix into the same folder
    with pytest.raises(ValueError, match="other settings"):
        run_benchmark(jobs, Settings(perception="ground_truth", time_limit=7.0), tmp_path, 1,
                      progress=False)  # fmt: skip


def _as_if_run(folder, jobs):
    """Rows for `jobs` in `folder`, so that run_benchmark has nothing left to run."""
    for job in jobs:
        Results(folder).append({"key": job.key})


def test_a_folder_keeps_each_methods_configuration(tmp_path, monkeypatch):
    terp = make_jobs(["terp_no_attention"], ["low"], 1)
    _as_if_run(tmp_path, terp)
    run_benchmark(terp, QUICK, tmp_path, workers=1, progress=False)
    settings = tmp_path / "settings.json"
    recorded = json.loads(settings.read_text())["methods"]["terp_no_attention"]
    assert recorded["costmap"] == {**core.default_params(), "attention_model": "uniform"}
    assert recorded["velocity_policy"].startswith("dwa_rl_policy.pt sha256:")
    # a method new to the folder is added beside the earlier one
    dwa = make_jobs(["dwa"], ["low"], 1)
    _as_if_run(tmp_path, dwa)
    run_benchmark(dwa, QUICK, tmp_path, workers=1, progress=False)
    assert set(json.loads(settings.read_text())["methods"]) == {"terp_no_attention", "dwa"}
    # the code's configuration changed since those episodes: refused, saying what changed
    uniform = Terp.costmap
    monkeypatch.setattr(Terp, "costmap", lambda self: {**uniform(self), "slope_weight": 0.5})
    with pytest.raises(ValueError, match=r"terp_no_attention: costmap\.slope_weight: 3\.0 -> 0\.5"):
        run_benchmark(terp, QUICK, tmp_path, workers=1, progress=False)
    run_benchmark(dwa, QUICK, tmp_path, workers=1, progress=False)  # DWA's did not change


def test_a_folder_of_an_older_runner_is_reported_on_not_added_to(tmp_path):
    jobs = make_jobs(["dwa"], ["low"], 2)
    _as_if_run(tmp_path, jobs[:1])
    old = json.dumps(asdict(QUICK))  # no "methods", no "code"
    (tmp_path / "settings.json").write_text(old)
    with pytest.warns(UserWarning, match="does not record the code"):
        rows = run_benchmark(jobs[:1], QUICK, tmp_path, workers=1, progress=False)
    assert len(rows) == 1
    assert (tmp_path / "settings.json").read_text() == old, "an old record is left as it was"
    with pytest.raises(ValueError, match="new episodes would mix with them"):
        run_benchmark(jobs, QUICK, tmp_path, workers=1, progress=False)


def test_a_corrupt_middle_line_is_an_error(tmp_path):
    (tmp_path / "episodes.jsonl").write_text('{"key": "a"}\nnot json\n{"key": "b"}\n')
    with pytest.raises(ValueError, match=r"episodes\.jsonl:2"):
        Results(tmp_path).load()


def test_worker_processes_give_the_same_rows_as_one_process(tmp_path):
    jobs = make_jobs(["dwa", "ego_graph_plus"], ["curb"], 1)
    serial = run_benchmark(jobs, QUICK, tmp_path / "serial", workers=1, progress=False)
    parallel = run_benchmark(jobs, QUICK, tmp_path / "parallel", workers=2, progress=False)

    def strip(rows):
        drop = ("wall_s", "plan_ms_median", "plan_ms_p95", "map_ms_median")
        return sorted(({k: v for k, v in r.items() if k not in drop} for r in rows),
                      key=lambda r: r["key"])  # fmt: skip

    assert strip(serial) == strip(parallel)


@pytest.mark.slow
def test_ray_cluster_runs_the_same_episodes(tmp_path):
    ray = pytest.importorskip("ray")
    port = 26379 + (hash(str(tmp_path)) % 500)
    start = [sys.executable, "-m", "ray.scripts.scripts", "start", "--head", f"--port={port}",
             "--num-cpus=2", "--include-dashboard=false", "--disable-usage-stats"]  # fmt: skip
    subprocess.run(start, check=True, capture_output=True, timeout=120)
    try:
        jobs = make_jobs(["ego_graph"], ["low"], 2)
        local = run_benchmark(jobs, QUICK, tmp_path / "local", workers=1, progress=False)
        remote = run_benchmark(jobs, QUICK, tmp_path / "ray", ray_address=f"127.0.0.1:{port}",
                               progress=False)  # fmt: skip
        key = lambda r: r["key"]  # noqa: E731
        for a, b in zip(sorted(local, key=key), sorted(remote, key=key), strict=True):
            assert a["trajectory"] == b["trajectory"] and a["outcome"] == b["outcome"]
    finally:
        subprocess.run([sys.executable, "-m", "ray.scripts.scripts", "stop", "--force"],
                       capture_output=True, timeout=120)  # fmt: skip
        del ray


# ---- table --------------------------------------------------------------------------------------
def test_wilson_and_bootstrap_intervals():
    e = table.wilson(8, 10)  # textbook: 80 %, [49.0, 94.3]
    assert e.value == pytest.approx(80) and e.low == pytest.approx(49.0, abs=0.1)
    assert e.high == pytest.approx(94.3, abs=0.1)
    assert table.wilson(0, 5).low == 0 and table.wilson(5, 5).high == pytest.approx(100)
    assert math.isnan(table.wilson(0, 0).value)
    b = table.bootstrap_mean([1.0, 2.0, 3.0, None, float("nan")])
    assert b.value == pytest.approx(2.0) and b.n == 3 and 1.0 <= b.low < 2.0 < b.high <= 3.0
    assert b == table.bootstrap_mean([1.0, 2.0, 3.0])  # deterministic


def test_summary_counts_by_hand():
    rows = [
        {"method": "terp", "scenario": "high", "success": s, "outcome": o, "ceg_m": c,
         "normalized_length": n, "heading_deviation_rad": h, "plan_ms_median": 1.0,
         "plan_ms_p95": 2.0, "map_ms_median": 3.0}
        for s, o, c, n, h in [(True, "success", 2.0, 1.2, 10.0), (True, "success", 4.0, 1.4, 30.0),
                              (False, "unstable", 0.5, 0.3, 1.0), (False, "stuck", 0.1, 0.1, 2.0)]
    ]  # fmt: skip
    g = table.summarize(rows)[("terp", "high")]
    assert g["episodes"] == 4 and g["success"].value == pytest.approx(50)
    assert g["ceg"].value == pytest.approx(3.0) and g["ceg"].n == 2  # successful only
    assert g["length"].value == pytest.approx(0.75) and g["length"].n == 4  # all episodes
    assert g["heading"].value == pytest.approx(20.0)
    assert g["failures"] == {"unstable": 1, "stuck": 1}
    text = table.markdown(table.summarize(rows))
    assert "| Success rate (%) | TERP | 50 [15, 85] (4) / 73 |" in text
    assert g["plan_ms"] == 1.0 and g["map_ms"] == 3.0
    # Rows through ROS carry no timings of their own: none, and the failures table says so.
    ros = [{k: v for k, v in r.items() if not k.endswith(("_median", "_p95"))} for r in rows]
    h = table.summarize(ros)[("terp", "high")]
    assert h["plan_ms"] is None and h["map_ms"] is None and h["success"] == g["success"]
    assert "| n/a, n/a | n/a |" in table.markdown(table.summarize(ros))


# ---- the CLI in quick mode ----------------------------------------------------------------------
def test_quick_benchmark_writes_table_and_figures(tmp_path, capsys):
    out = tmp_path / "quick"
    assert cli.main(["--quick", "--out", str(out), "--workers", "2", "--no-progress"]) == 0
    rows = Results(out).load()
    assert len(rows) == len(METHODS) * 4
    outcomes = {o.value for o in Outcome} - {"running"}
    for r in rows:
        assert r["outcome"] in outcomes
        assert r["normalized_length"] >= 0 and r["steps"] > 1
        assert r["ceg_m"] > 0  # no scenario of the quick benchmark is flat
        if "trajectory" in r:  # the CEG of every 5th pose (z to 1 mm) is at most the whole
            z = r["trajectory"]["z"]
            assert cumulative_elevation_gradient(z) <= r["ceg_m"] + 1e-3 * len(z)
        assert math.isfinite(r["heading_deviation_rad"]) and r["plan_ms_median"] > 0
    with (out / "table.csv").open() as f:
        assert len(list(csv.DictReader(f))) == len(METHODS) * 4 * 4
    text = (out / "table.md").read_text()
    assert all(METHODS[m].label in text for m in METHODS) and "/ 73 |" in text
    for name in ("success.png", "trajectories.png", "terp_panels.png", "summary.json"):
        assert (out / name).stat().st_size > 1000
    (out / "success.png").unlink()
    figures.main([str(out)])  # re-drawn from episodes.jsonl alone
    assert (out / "success.png").stat().st_size > 1000
    assert "table.md" in capsys.readouterr().out


def test_cli_refuses_bad_arguments(tmp_path):
    with pytest.raises(SystemExit) as exit_info:
        cli.main(["--out", str(tmp_path), "--methods", "terp,a_star"])
    assert exit_info.value.code == 2
    with pytest.raises(SystemExit):
        cli.main(["--out", str(tmp_path), "--episodes", "0"])
    with pytest.raises(SystemExit):
        cli.main(["--out", str(tmp_path), "--param", "obstacle_height=0.2"])  # no method
    base = ["--quick", "--out", str(tmp_path / "p"), "--methods", "dwa", "--no-progress"]
    assert cli.main([*base, "--param", "dwa.obstacle_height=9"]) == 2  # out of its range
    assert cli.main([*base, "--param", "dwa.height=0.2"]) == 2  # not a DwaParams field
    assert not (tmp_path / "p").exists()


def test_method_parameters_reach_the_method_and_the_folder(tmp_path):
    out = tmp_path / "p"
    args = ["--quick", "--out", str(out), "--methods", "dwa", "--scenarios", "curb",
            "--param", "dwa.obstacle_height=0.15", "--no-progress"]  # fmt: skip
    assert cli.main(args) == 0
    settings = json.loads((out / "settings.json").read_text())
    assert settings["method_params"] == {"dwa": {"obstacle_height": 0.15}}
    assert settings["methods"]["dwa"]["params"]["obstacle_height"] == 0.15
    assert cli.main([*args[:-2], "dwa.obstacle_height=0.3", "--no-progress"]) == 2  # no mixing


def test_job_keys_name_method_scenario_and_seed():
    assert Job("terp", "high", 7, 0).key == "terp/high/7"


def test_seed_blocks_are_disjoint_and_every_split_stays_in_its_own():
    blocks = list(protocol.BLOCKS.values())
    for a, b in itertools.pairwise(blocks):
        assert a.stop <= b.start, "blocks overlap"
    validation = make_jobs(["dwa"], list(SCENARIOS), 50, "validation")
    test = make_jobs(["dwa"], list(SCENARIOS), 50, "test")
    assert {protocol.block_of(j.seed) for j in validation} == {"validation"}
    assert {protocol.block_of(j.seed) for j in test} == {"test"}
    assert not {j.seed for j in validation} & {j.seed for j in test}
    # The validation block holds the seeds of every earlier benchmark and the model cards.
    assert [j.seed for j in make_jobs(["dwa"], ["low"], 3)] == [
        2**31 + 20_000 + i for i in range(3)
    ]
    assert protocol.block_of(2**31 + 500) == "validation"  # export's card seeds
    assert protocol.block_of(12345) == "training"
    with pytest.raises(ValueError, match="split must be one of validation, test"):
        make_jobs(["dwa"], ["low"], 1, "train")
    with pytest.raises(ValueError, match="no seed block"):
        protocol.block_of(2**31 + 70_000)


def test_the_code_fingerprint_follows_the_code_not_the_docs(tmp_path):
    (tmp_path / "terp_common").mkdir()
    (tmp_path / "docs").mkdir()
    (tmp_path / "terp_common" / "a.cpp").write_text("int a = 1;\n")
    (tmp_path / "docs" / "a.md").write_text("words\n")
    first = protocol.code_fingerprint(tmp_path)  # not a git checkout: files are walked
    assert first["commit"] is None
    (tmp_path / "docs" / "a.md").write_text("other words\n")
    assert protocol.code_fingerprint(tmp_path)["sha256"] == first["sha256"]
    (tmp_path / "terp_common" / "a.cpp").write_text("int a = 2;\n")
    assert protocol.code_fingerprint(tmp_path)["sha256"] != first["sha256"]
    here = protocol.code_fingerprint()
    assert here["commit"] and len(here["sha256"]) == 64


def test_a_folder_made_by_other_code_is_reported_on_not_added_to(tmp_path):
    jobs = make_jobs(["dwa"], ["low"], 1)
    _as_if_run(tmp_path, jobs)
    run_benchmark(jobs, QUICK, tmp_path, workers=1, progress=False)
    path = tmp_path / "settings.json"
    record = json.loads(path.read_text())
    assert record["split"] == "validation"
    assert record["code"] == protocol.code_fingerprint()
    record["code"] = {**record["code"], "sha256": "0" * 64, "commit": "abc123"}
    path.write_text(json.dumps(record))
    more = make_jobs(["dwa"], ["low"], 2)
    with pytest.raises(ValueError, match=r"made by other code.*abc123"):
        run_benchmark(more, QUICK, tmp_path, workers=1, progress=False)  # would mix: refused
    with pytest.warns(UserWarning, match="reporting on them"):  # nothing to add: a report
        assert len(run_benchmark(jobs, QUICK, tmp_path, workers=1, progress=False)) == 1
    # another split is another set of settings: refused too
    record = json.loads(path.read_text())
    record["code"] = protocol.code_fingerprint()
    path.write_text(json.dumps(record))
    test_jobs = make_jobs(["dwa"], ["low"], 1, "test")
    with pytest.raises(ValueError, match="other settings"):
        run_benchmark(test_jobs, Settings(perception="ground_truth", time_limit=6.0, split="test"),
                      tmp_path, workers=1, progress=False)  # fmt: skip


def test_paired_comparisons_by_hand():
    # 10 episodes only the first arrives in, 2 only the second: p = 2 P(X <= 2 | 12, 1/2)
    assert mcnemar(10, 2) == pytest.approx(2 * (1 + 12 + 66) / 4096)
    assert mcnemar(0, 0) == 1.0
    rows = []
    for seed, (a_ok, b_ok) in enumerate([(1, 1), (1, 0), (1, 0), (0, 1), (1, 1)]):
        rows.append({"scenario": "low", "method": "dwa", "seed": seed, "success": bool(a_ok),
                     "ceg_m": 1.0 + seed})  # fmt: skip
        rows.append({"scenario": "low", "method": "terp", "seed": seed, "success": bool(b_ok),
                     "ceg_m": 0.5 + seed})  # fmt: skip
    rows.append({"scenario": "low", "method": "terp", "seed": 9, "success": True, "ceg_m": 0.1})
    (q,) = table.paired(rows)["low"]
    assert (q.a, q.b, q.episodes, q.only_a, q.only_b) == ("dwa", "terp", 5, 2, 1)
    assert q.p == pytest.approx(1.0)  # 2 against 1: nothing to see
    assert q.ceg_difference.value == pytest.approx(0.5) and q.ceg_difference.n == 2
    text = table.paired_markdown(table.paired(rows))
    assert "| Low | DWA | TERP | 5 | 2 | 1 | 1 | 0.50 [0.50, 0.50] (2) |" in text


def test_a_crossing_run_reads_the_simulations_and_the_bridges_metrics():
    from terp_training.eval.crossing import CrossingRun, parse_metrics

    bridge = {"outcome": "collision", "cause": "chassis touched obstacle 0", "duration_s": 44.2,
              "lockstep_timeouts": 3, "obstacle_gap_m": None}  # fmt: skip
    echoed = f"data: {json.dumps(json.dumps(bridge))}\n---\n"  # as rostopic echo -n1 prints it
    run = CrossingRun.from_metrics(25, False, parse_metrics(echoed))
    assert run.hit_obstacle and run.time_s == 44.2 and run.lockstep_timeouts == 3
    assert math.isnan(run.obstacle_gap_m)  # the bridge's JSON carries inf as null
    m = {"outcome": "success", "cause": "at the goal", "duration_s": 30.0, "obstacle_gap_m": 1.2}
    run = CrossingRun.from_metrics(3, True, m)  # NavigationSim.metrics(): no lockstep
    assert not run.hit_obstacle and run.lockstep_timeouts == 0 and run.obstacle_gap_m == 1.2


def test_a_crossing_episode_runs_the_robots_attention_on_both_sides():
    """Through ROS and in process the crossing probe runs one attention model: by default the
    robot's, the cost-map core's default that the launch files and the nodes take."""
    import xml.etree.ElementTree as ET

    from terp_training.eval.crossing import robot_attention, ros_launch_args
    from terp_training.paths import SOURCE_ROOT

    assert robot_attention() == core.default_params()["attention_model"] == "uniform"
    for launch in ("sim.launch", "sim_move_base.launch"):
        arg = ET.parse(SOURCE_ROOT / "launch" / launch).find("arg[@name='attention_model']")
        assert arg.get("default") == robot_attention(), launch
    args = ros_launch_args(25, "flat", 1, True, 30025)
    assert args[0] == "sim.launch" and {"attention_model:=uniform", "seed:=25"} <= set(args)
    args = ros_launch_args(25, "flat", 1, False, 30025, move_base=True, attention="/m/a.pt")
    assert args[0] == "sim_move_base.launch"
    assert {"attention_model:=/m/a.pt", "laser:=false", "held_out:=30025"} <= set(args)


def test_episode_seed_is_the_seed_make_jobs_gives():
    from terp_training.eval.runner import episode_seed

    jobs = make_jobs(["terp"], ["low", "curb"], 7, "validation")
    for job in jobs:
        assert episode_seed("validation", job.scenario, job.index) == job.seed
    assert episode_seed("test", "curb", 3) == make_jobs(["dwa"], ["curb"], 5, "test")[3].seed
    with pytest.raises(ValueError, match="unknown scenario"):
        episode_seed("validation", "moon", 0)


def test_the_ros_runners_settings_and_launch_arguments():
    """Through ROS: LiDAR maps, the shipped policy, the cores' cost-map defaults, the two TERPs
    only; the launch gets the benchmark's episode, the laser setting and the model."""
    from terp_training.ros.benchmark import launch_args

    assert Settings(runner="ros").runner == "ros"
    for bad in ({"perception": "ground_truth"}, {"velocity_policy": "classic"},
                {"costmap": {"slope_weight": 0.0}}, {"runner": "carrier_pigeon"}):  # fmt: skip
        with pytest.raises(ValueError):
            Settings(**{"runner": "ros", **bad})
    args = launch_args("ros", "terp_no_attention", "high", "validation", 4, laser=True)
    assert args[0] == "sim.launch"
    assert {"family:=high", "benchmark_split:=validation", "benchmark_index:=4", "laser:=true",
            "attention_model:=uniform", "lockstep:=true", "warmup:=0"} <= set(args)  # fmt: skip
    args = launch_args("move_base", "terp", "low", "test", 0, False, Path("/tmp/p.yaml"))
    assert args[0] == "sim_move_base.launch" and "planner_params:=/tmp/p.yaml" in args
    assert any(
        a.startswith("attention_model:=") and a.endswith("models/attention.pt") for a in args
    )
    with pytest.raises(ValueError, match="only terp"):
        launch_args("ros", "dwa", "low", "validation", 0, False)
    with pytest.raises(ValueError, match="runner must be"):
        launch_args("process", "terp", "low", "validation", 0, False)


def test_an_episode_whose_lockstep_wait_ran_out_is_driven_again_through_the_nodes(monkeypatch):
    """--runner ros: an episode in which the bridge stepped on without the planner's command is
    run again (at most LOCKSTEP_RETRIES times); under move_base the waits are the stack's own."""
    from terp_training.eval import runner

    waits = {"ros": [3, 1, 0], "move_base": [2, 0]}
    calls = []

    def fake(job, settings, log_dir=None):
        calls.append(settings.runner)
        return {"key": job.key, "lockstep_timeouts": waits[settings.runner][len(calls) - 1]}

    monkeypatch.setattr(runner, "run_ros_job", fake)
    job = make_jobs(["terp"], ["low"], 1, "validation")[0]
    row = runner.run_ros_job_retrying(job, Settings(runner="ros"))
    assert calls == ["ros"] * 3
    assert row["lockstep_timeouts"] == 0 and row["attempts"] == 3
    assert row["lockstep_timeouts_set_aside"] == 4
    calls.clear()
    row = runner.run_ros_job_retrying(job, Settings(runner="ros"), retries=1)
    assert len(calls) == 2 and row["lockstep_timeouts"] == 1 and row["attempts"] == 2
    calls.clear()
    row = runner.run_ros_job_retrying(job, Settings(runner="move_base", setting="route"))
    assert calls == ["move_base"] and row["lockstep_timeouts"] == 2 and row["attempts"] == 1


# ---- the moving-obstacle scenario ---------------------------------------------------------------
def test_the_crossing_scenario_is_medium_terrain_with_two_cylinders_on_seeds_of_its_own():
    assert scenario_family("crossing") == "medium" and scenario_obstacles("crossing") == 2
    assert scenario_family("curb") == "curb" and scenario_obstacles("curb") == 0
    with pytest.raises(ValueError, match="unknown scenario 'flat'"):
        scenario_family("flat")
    # Its seeds follow the paper's four (family k = 4), which keep theirs.
    jobs = make_jobs(["dwa"], ["crossing"], 3)
    assert [j.seed for j in jobs] == [2**31 + 24_000 + i for i in range(3)]
    assert [j.seed for j in make_jobs(["dwa"], ["curb"], 1)] == [2**31 + 23_000]
    config = sim_config(Settings(), "crossing", make_method("dwa"))
    assert config.families == ("medium",) and config.obstacles.count == 2
    assert sim_config(Settings(), "medium", make_method("dwa")).obstacles.count == 0
    # terp-eval runs the paper's four unless told otherwise.
    assert cli.parse(["--out", "x"]).scenarios == list(PAPER_SCENARIOS)
    assert cli.parse(["--out", "x", "--scenarios", "all"]).scenarios[-1] == "crossing"
    with pytest.raises(SystemExit):
        cli.parse(["--out", "x", "--scenarios", "crossing", "--runner", "ros"])
    # The setting defaults to the one the graph runs: move_base follows its global plan.
    assert cli.parse(["--out", "x"]).setting == "local"
    assert cli.parse(["--out", "x", "--runner", "move_base"]).setting == "route"
    assert cli.parse(["--out", "x", "--runner", "ros"]).setting == "local"


def test_a_collision_with_a_moving_obstacle_is_a_failure_of_its_own():
    rows = [
        {"method": "dwa", "scenario": "crossing", "success": False, "outcome": o, "cause": c,
         "ceg_m": 0.0, "normalized_length": 0.5, "heading_deviation_rad": 0.0}
        for o, c in [("collision", "obstacle 1"), ("collision", "chassis touched terrain"),
                     ("stuck", "moved 0.2 m in 10 s")]
    ]  # fmt: skip
    g = table.summarize(rows)[("dwa", "crossing")]
    assert g["failures"] == {"obstacle collision": 1, "collision": 1, "stuck": 1}


def test_the_true_terrain_map_holds_the_moving_obstacles():
    config = sim_config(Settings(perception="ground_truth"), "crossing", make_method("dwa"))
    assert config.obstacles.in_true_maps
    sim = NavigationSim(replace(config, physics="kinematic"))
    try:
        episode = benchmark_episode("crossing", make_jobs(["dwa"], ["crossing"], 1)[0].seed, 1)
        sim.reset(episode.rng, terrain=episode.terrain, task=episode.task.task)
        state = sim.world.state()
        assert sim.perception is not None
        bare, _ = sim.perception.ground_truth_elevation(state)
        body = sim.world.add_obstacle(state.x + 3.0, state.y, 0.3, 1.0)
        with_one, _ = sim.perception.ground_truth_elevation(state)
        changed = np.argwhere(with_one != bare)
        assert 1 <= len(changed) <= 9, "a 0.6 m cylinder covers a few 0.5 m cells"
        assert (with_one - bare).max() > 0.5, "its top above the ground there"
        sim.world.move_obstacle(body, state.x - 3.0, state.y)
        moved, _ = sim.perception.ground_truth_elevation(state)
        assert not np.array_equal(moved, with_one)
        sim.perception.obstacles_in_maps = False  # the DWA-RL env's: only the laser shows them
        assert np.array_equal(sim.perception.ground_truth_elevation(state)[0], bare)
    finally:
        sim.close()
