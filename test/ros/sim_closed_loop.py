#!/usr/bin/env python3
"""rostest: the simulated Husky, driven by the TERP nodes through ROS topics, ends its episode as
expected (~expected_outcome: its prefix, default "success"; "" takes any outcome; ~expected_cause:
a part of the cause), with the velocity stage the launch asked for and, where ~obstacle_input is
set, the planner reporting that obstacle input for at least 90 % of its cycles, and where
~max_obstacle_gap is set, a moving obstacle that came at least that close [m]; where
~min_yield_reports is set, the planner node's diagnostics said "yielding" (out of a moving
obstacle's way) that many times; where
~tilt_checks is "on", the planner planned on a terrain frame (E: its tilt checks on) in at least
90 % of its cycles (the node's diagnostics, or under move_base the plugin's ~status); where
~min_backoff_cycles is set (under move_base), the plugin backed off (its status "recovering",
with backwards commands on /cmd_vel) in at least that many cycles before the episode ended as
expected; where ~memory_costmap names an OccupancyGrid (a costmap whose TERP layer runs in
memory mode), its last grid still holds at least ~min_remembered_cells known cells (not -1)
farther than ~memory_beyond [m] from where the robot ended (beyond its newest frame's reach:
ground only a memory keeps). With the bridge in lockstep, no wait of the bridge timed out (so
the episode is the one that repeats)."""

import json
import math
import re
import time
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Twist
from nav_msgs.msg import OccupancyGrid, Odometry
from std_msgs.msg import String

MAX_V, MAX_OMEGA = 0.65, 0.4  # the planner core's defaults [m/s, rad/s]


class SimClosedLoop(unittest.TestCase):
    def test_reaches_the_goal(self):
        outcome: list[str] = []
        cmds: list[tuple[float, float]] = []
        rospy.Subscriber("/terp_sim_bridge/outcome", String, lambda m: outcome.append(m.data))
        metrics: list[dict] = []
        rospy.Subscriber(
            "/terp_sim_bridge/metrics", String, lambda m: metrics.append(json.loads(m.data))
        )
        rospy.Subscriber("/cmd_vel", Twist, lambda m: cmds.append((m.linear.x, m.angular.z)))
        obstacle_input: list[str] = []  # the planner node's diagnostics values, cycle by cycle
        tilt_checks: list[str] = []
        summaries: list[str] = []  # the planner node's status, each diagnostics period
        rospy.Subscriber("/diagnostics", DiagnosticArray, lambda m: (obstacle_input.extend(
            kv.value for st in m.status for kv in st.values if kv.key == "obstacle input"
        ), tilt_checks.extend(
            kv.value for st in m.status for kv in st.values if kv.key == "tilt checks"
        ), summaries.extend(
            st.message for st in m.status if "terp_planner" in st.hardware_id
        )))  # fmt: skip
        # Under move_base: the plugin's per-cycle status, to see where its waypoints came from.
        status_topic = rospy.get_param("~status_topic", "")
        statuses: list[str] = []
        if status_topic:
            rospy.Subscriber(status_topic, String, lambda m: statuses.append(m.data))
        # Under move_base: the global planner's ~status, where its plan comes from TERP's route.
        route_topic = rospy.get_param("~route_status_topic", "")
        routes: list[str] = []
        if route_topic:
            rospy.Subscriber(route_topic, String, lambda m: routes.append(m.data))
        memory_topic = rospy.get_param("~memory_costmap", "")
        grids: list[OccupancyGrid] = []
        poses: list[tuple[float, float]] = []
        if memory_topic:
            rospy.Subscriber(memory_topic, OccupancyGrid, grids.append)
            rospy.Subscriber("/odom", Odometry, lambda m: poses.append(
                (m.pose.pose.position.x, m.pose.pose.position.y)))  # fmt: skip
        timeout = rospy.get_param("~timeout", 240.0)  # [s] wall time
        deadline = time.time() + timeout
        while not outcome and time.time() < deadline and not rospy.is_shutdown():
            time.sleep(0.2)
        self.assertTrue(outcome, f"the episode did not end within {timeout} s of wall time")
        expected_outcome = rospy.get_param("~expected_outcome", "success")
        self.assertTrue(outcome[0].startswith(expected_outcome), outcome[0])
        self.assertIn(rospy.get_param("~expected_cause", ""), outcome[0])
        while not metrics and time.time() < deadline:
            time.sleep(0.1)
        self.assertTrue(metrics, "no ~metrics from the bridge")
        if rospy.get_param("/terp_sim_bridge/lockstep", False):
            self.assertEqual(metrics[0]["lockstep_timeouts"], 0, "a lockstep wait timed out")
        # Where set, a moving obstacle came this close (the robot's centre to its surface): the
        # robot met it, the episode did not avoid it by chance.
        max_gap = rospy.get_param("~max_obstacle_gap", math.inf)
        if math.isfinite(max_gap):
            self.assertLessEqual(metrics[0]["obstacle_gap_m"], max_gap)
        self.assertGreater(len(cmds), 50)
        # The velocity stage that drove: the shipped DWA-RL policy unless the launch says not.
        planner = rospy.get_param("~planner", "/terp_planner")
        loaded = rospy.get_param(f"{planner}/loaded_velocity_stage")
        expected = rospy.get_param("~velocity_stage", "models/dwa_rl_policy.pt")
        self.assertIn(expected, loaded)
        # The obstacle input the planner node reported, cycle by cycle ("ok": fresh scans).
        expected_input = rospy.get_param("~obstacle_input", "")
        if expected_input and not status_topic:
            share = obstacle_input.count(expected_input) / max(len(obstacle_input), 1)
            self.assertGreaterEqual(
                share, 0.9, f"{len(obstacle_input)} seen: {set(obstacle_input)}"
            )
        # Where set, the planner got out of a moving obstacle's way (its status "yielding") in
        # at least this many diagnostics reports (one a second) before it arrived.
        min_yield = rospy.get_param("~min_yield_reports", 0)
        if min_yield:
            yielded = [s for s in summaries if "yielding" in s]
            self.assertGreaterEqual(len(yielded), min_yield, f"{len(summaries)} reports")
        if rospy.get_param("~tilt_checks", "") == "on" and not status_topic:
            on = tilt_checks.count("on") / max(len(tilt_checks), 1)
            self.assertGreaterEqual(on, 0.9, f"{len(tilt_checks)} seen: {set(tilt_checks)}")
        if status_topic:
            # Under move_base the plugin's ~status carries the obstacle frames it passed.
            frames = [int(m.group(1)) for m in map(re.compile(r"obstacle frames (\d+)").search,
                                                   statuses) if m]  # fmt: skip
            if expected_input == "ok":
                share = sum(k > 0 for k in frames) / max(len(frames), 1)
                self.assertGreaterEqual(share, 0.9, f"obstacle frames per cycle: {frames[-10:]}")
            if rospy.get_param("~tilt_checks", "") == "on":
                on = sum("tilt checks on" in s for s in statuses) / max(len(statuses), 1)
                off = [s for s in statuses if "tilt checks on" not in s]
                self.assertGreaterEqual(on, 0.9, f"tilt checks off: {off[-3:]}")
            arcs = sum(re.search(r"waypoint (arc|widened_arc)\b", s) is not None for s in statuses)
            self.assertGreater(arcs, 0, f"no arc waypoint in {len(statuses)} cycles")
            # TERP's own recovery under move_base: the back-off ran (a new global plan to the
            # same goal keeps the progress history), and the robot drove backwards meanwhile.
            min_backoff = rospy.get_param("~min_backoff_cycles", 0)
            if min_backoff:
                recovering = sum(s.startswith("recovering") for s in statuses)
                self.assertGreaterEqual(recovering, min_backoff, f"{len(statuses)} cycles")
                self.assertTrue(any(v < -0.05 for v, _ in cmds), "no backwards command")
        if route_topic:
            # The route over the layer's memory, planned again (at least once a second) and kept
            # between, as the benchmark's route setting plans it.
            planned = [r for r in routes if r.startswith("planned")]
            self.assertGreater(len(planned), 5, routes[-5:])
            self.assertTrue(any(r.startswith("kept") for r in routes), routes[-5:])
        if memory_topic:
            self.assertTrue(grids and poses, f"no grid on {memory_topic} or no /odom")
            self.assertGreaterEqual(
                remembered(grids[-1], poses[-1], rospy.get_param("~memory_beyond", 16.0)),
                rospy.get_param("~min_remembered_cells", 50),
            )
        for v, w in cmds:
            self.assertTrue(math.isfinite(v) and math.isfinite(w))
            # Backwards only while recovering (back-off speed 0.2 m/s, below MAX_V).
            self.assertTrue(abs(v) <= MAX_V + 1e-9 and abs(w) <= MAX_OMEGA + 1e-9, (v, w))


def remembered(grid: OccupancyGrid, robot: tuple[float, float], beyond: float) -> int:
    """Known cells (not -1) of `grid` whose centres lie farther than `beyond` [m] from robot."""
    info = grid.info
    count = 0
    for i, value in enumerate(grid.data):
        if value == -1:
            continue
        x = info.origin.position.x + (i % info.width + 0.5) * info.resolution
        y = info.origin.position.y + (i // info.width + 0.5) * info.resolution
        count += math.hypot(x - robot[0], y - robot[1]) > beyond
    return count


if __name__ == "__main__":
    rospy.init_node("sim_closed_loop")
    rostest.rosrun("terp", "sim_closed_loop", SimClosedLoop)
