"""The soak's bookkeeping (terp_training.ros.soak) and the bridge's episode sites, without ROS."""

from __future__ import annotations

import itertools
import math
import os

import pytest

from terp_training.ros.sim_bridge import EPISODE_RING, EPISODE_SITES, episode_offset
from terp_training.ros.soak import (
    CONTROL,
    NODES,
    at_episode_start,
    over_work,
    rss_mb,
    site_starts,
    slope_per_hour,
    summarize,
)


def test_consecutive_episodes_lie_far_apart_and_inside_the_octomaps_range():
    assert episode_offset(0) == (0.0, 0.0)
    sites = [episode_offset(k) for k in range(40)]
    for a, b in itertools.pairwise(sites):
        assert math.dist(a, b) > 100.0  # > keep_radius (30 m) + the grid's reach
    assert max(math.hypot(*s) for s in sites) == pytest.approx(EPISODE_RING)
    assert episode_offset(1) == episode_offset(1 + EPISODE_SITES)


def test_memory_slope_cycle_bound_and_outcomes_are_counted():
    assert slope_per_hour([0, 1800, 3600], [100.0, 110.0, 120.0]) == pytest.approx(20.0)
    assert math.isnan(slope_per_hour([0], [1.0]))
    rows = [
        {"t_s": t, "node": n, "rss_mb": 100.0 + (t / 360 if n == NODES[0] else 0.0)}
        for t in (60, 1800, 3600)
        for n in NODES
    ]
    # A preempted cycle: 6 ms of wall time, 1 ms of its own CPU time.
    cycles = {
        NODES[0]: {"wall": [1.0] * 99 + [6.0], "cpu": [0.8] * 99 + [1.0], "work": [10.0] * 100},
        NODES[1]: {"wall": [2.0] * 100, "cpu": [1.0] * 99 + [5.5], "work": [10.0] * 100},
    }
    s = summarize(rows, cycles, ["success: at goal", "stuck: moved", "success: x"], 5.0, 5.0)
    first, second = s["nodes"][NODES[0]], s["nodes"][NODES[1]]
    assert first["rss_slope_mb_per_h"] == pytest.approx(10.0)  # the first sample left out
    assert second["rss_slope_mb_per_h"] == pytest.approx(0.0)
    assert first["cycles_over_bound"] == 1 and second["cycles_over_bound"] == 0
    assert first["cpu_cycles_over_bound"] == 0 and second["cpu_cycles_over_bound"] == 1
    assert first["max_over_median"] == pytest.approx(6.0)
    assert second["cpu_max_ms"] == pytest.approx(5.5)
    assert s["outcomes"] == {"success": 2, "stuck": 1} and s["episodes"] == 3
    assert s["bounds"]["held"] == {"memory_slope": False, "deadline": True, "work_ratio": True}
    assert s["bounds"]["informational"] == {
        "cycle_ratio": False, "cycle_ratio_cpu": False,
        "cycle_ratio_within_episodes": False, "cycle_ratio_cpu_within_episodes": False,
    }  # fmt: skip
    one = {"wall": [1.0, 150.0], "cpu": [1.0, 1.0], "work": [5.0, 5.0]}
    other = {"wall": [1.0], "cpu": [1.0], "work": [5.0]}
    late = summarize(rows, {NODES[0]: one, NODES[1]: other}, [], 50.0, 500.0, 100.0)
    assert late["nodes"][NODES[0]]["cycles_over_deadline"] == 1
    assert late["bounds"]["held"] == {"memory_slope": True, "deadline": False, "work_ratio": True}
    assert all(late["bounds"]["informational"].values())
    # A node that reported no work count cannot hold the work bound.
    silent = summarize(rows, {NODES[0]: one | {"work": []}, NODES[1]: other}, [], 50.0, 500.0)
    assert not silent["bounds"]["held"]["work_ratio"]


def test_the_control_is_reported_beside_the_nodes_and_held_to_no_bound():
    rows = [
        {"t_s": t, "node": n, "rss_mb": 50.0} for t in (60, 120, 180) for n in (*NODES, CONTROL)
    ]
    steady = {"wall": [1.0] * 100, "cpu": [1.0] * 100, "work": [3.0] * 100}
    # The machine stalls the fixed cycle once: 30 x its median, by either clock.
    cycles = {NODES[0]: steady, NODES[1]: steady,
              CONTROL: {"wall": [1.0] * 99 + [30.0], "cpu": [1.0] * 99 + [30.0]}}  # fmt: skip
    s = summarize(rows, cycles, ["success: at goal"], 5.0, 5.0)
    assert set(s["nodes"]) == set(NODES)
    assert s["control"]["cycles_over_bound"] == 1 and s["control"]["cpu_max_over_median"] == 30.0
    assert all(s["bounds"]["held"].values()) and all(s["bounds"]["informational"].values())
    without = summarize([r for r in rows if r["node"] != CONTROL],
                        {n: steady for n in NODES}, [], 5.0, 5.0)  # fmt: skip
    assert without["control"] is None


def test_cycles_at_the_start_of_an_episode_are_counted_apart():
    # An episode ends at 2.0 s: the cycles up to 1 s later start the next one.
    arrivals = [0.0, 0.1, 0.2, 2.2, 2.9, 3.1]
    marked = at_episode_start(arrivals, [2.0], 1.0)
    assert marked == [False, False, False, True, True, False]
    rows = [{"t_s": t, "node": n, "rss_mb": 50.0} for t in (60, 120, 180) for n in NODES]
    woke = {"wall": marked, "cpu": marked}
    slow_at_start = {"wall": [1.0, 1.0, 1.0, 8.0, 1.0, 1.0], "cpu": [1.0] * 3 + [6.0, 1.0, 1.0],
                     "work": [1.0] * 6}  # fmt: skip
    slow_running = {"wall": [1.0] * 5 + [8.0], "cpu": [1.0] * 6, "work": [1.0] * 6}
    s = summarize(
        rows, {NODES[0]: slow_at_start, NODES[1]: slow_running}, [], 5.0, 5.0, 100.0,
        {NODES[0]: woke, NODES[1]: woke},
    )  # fmt: skip
    first, second = s["nodes"][NODES[0]], s["nodes"][NODES[1]]
    assert first["cycles_over_bound"] == 1 and first["cycles_over_bound_at_episode_start"] == 1
    assert first["cpu_max_at_episode_start_ms"] == 6.0 and first["cycles_at_episode_start"] == 2
    assert second["cycles_over_bound"] == 1 and second["cycles_over_bound_at_episode_start"] == 0
    info = s["bounds"]["informational"]
    assert not info["cycle_ratio"] and not info["cycle_ratio_within_episodes"]  # the second's
    assert not info["cycle_ratio_cpu"] and info["cycle_ratio_cpu_within_episodes"]
    assert s["bounds"]["held"]["work_ratio"]


def test_the_first_laborious_cycle_at_each_new_site_is_excused_and_no_other():
    # Episodes end at 10 s and 20 s; the node's first cycle comes at 0.5 s.
    arrivals = [0.5, 0.6, 5.0, 10.2, 10.3, 15.0, 20.1, 25.0]
    sites = site_starts(arrivals, [10.0, 20.0], 1.0)
    assert sites == [0, 0, -1, 1, 1, -1, 2, -1]
    # The window is rebuilt at the run's start and after the first episode: one big cycle each.
    work = [900.0, 10.0, 10.0, 800.0, 10.0, 10.0, 10.0, 10.0]
    assert over_work(work, sites, 50.0) == (2, 0)
    # A second big cycle at the same site start, or one inside an episode, is not excused.
    assert over_work([900.0, 700.0, *work[2:]], sites, 50.0) == (3, 1)
    assert over_work([*work[:5], 600.0, *work[6:]], sites, 50.0) == (3, 1)
    rows = [{"t_s": t, "node": n, "rss_mb": 50.0} for t in (60, 120, 180) for n in NODES]
    steady = {"wall": [1.0] * 8, "cpu": [1.0] * 8, "work": work}
    inside = steady | {"work": [*work[:5], 600.0, *work[6:]]}
    s = summarize(rows, {NODES[0]: steady, NODES[1]: inside}, [], 5.0, 5.0, 100.0, None,
                  {NODES[0]: sites, NODES[1]: sites})  # fmt: skip
    first, second = s["nodes"][NODES[0]], s["nodes"][NODES[1]]
    assert first["work_cycles_over_bound"] == 2
    assert first["work_cycles_over_bound_beyond_first_at_site"] == 0
    assert second["work_cycles_over_bound_beyond_first_at_site"] == 1
    assert first["work_median"] == 10.0 and first["work_max_over_median"] == 90.0
    assert not s["bounds"]["held"]["work_ratio"]


def test_resident_memory_of_this_process_and_of_none():
    assert rss_mb(os.getpid()) > 1.0
    assert math.isnan(rss_mb(2**22 + 12345))


def test_the_slowest_cycles_say_when_they_came_and_how_far_into_their_episode():
    from terp_training.ros.soak import slowest

    cycles = {NODES[0]: {"wall": [1.0, 9.0, 2.0, 8.0], "cpu": [1.0, 1.0, 1.0, 1.0]}}
    times = {NODES[0]: {"wall": [1.0, 12.0, 13.0, 30.0], "cpu": [1.0, 12.0, 13.0, 30.0]}}
    s = slowest(cycles, times, outcome_times=[10.0, 25.0], count=2)
    assert s[NODES[0]]["wall"] == [
        {"t_s": 12.0, "ms": 9.0, "episode": 1, "s_into_episode": 2.0},
        {"t_s": 30.0, "ms": 8.0, "episode": 2, "s_into_episode": 5.0},
    ]
    assert s[NODES[0]]["cpu"][0]["episode"] == 0 and len(s[NODES[0]]["cpu"]) == 2


def test_each_soak_takes_a_free_port_and_refuses_a_taken_one(tmp_path):
    # Two soaks on one machine, or a soak beside make test's soak_short, once shared port 11417:
    # the second one's nodes registered under the same names and shut the first one's down.
    import socket

    from terp_training.ros import soak
    from terp_training.ros.launching import free_port, port_in_use

    a = free_port()
    assert 1024 <= a < 65536 and not port_in_use(a)
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("localhost", 0))
        s.listen(1)
        taken = s.getsockname()[1]
        assert port_in_use(taken)
        if soak.shutil.which("roslaunch") is None:
            pytest.skip("roslaunch not found: the soak stops before it looks at the port")
        assert soak.main(["--port", str(taken), "--duration", "1", "--out", str(tmp_path)]) == 2
