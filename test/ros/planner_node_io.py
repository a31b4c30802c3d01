#!/usr/bin/env python3
"""rostest: terp_planner_node drives toward the goal within its limits and stops, within one control
period and saying why, on stale odometry, a stale or all-lethal cost-map; it refuses malformed,
stale and foreign terrain frames, counts them and stops once no good frame is current; a laser
scan's obstacles reach the velocity stage, and a stale scan stops feeding it (and says so)."""

import math
import time
import unittest

import dynamic_reconfigure.client
import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import Odometry
from ros_test_support import Feed, terrain_frame, transform
from sensor_msgs.msg import LaserScan
from terp.msg import TerrainFrame
from tf2_ros import StaticTransformBroadcaster

MAX_V, MAX_OMEGA = 0.65, 0.4  # the planner core's defaults [m/s, rad/s]
CONTROL_PERIOD = 0.1  # [s] control_rate 10 Hz (planner_node_io.test)
TIMEOUT = 0.5  # [s] costmap_timeout and odom_timeout (planner_node_io.test)
# How late the first zero command may come after the data went stale: one control period, plus
# what a shared, loaded 2-core machine adds to ROS message delivery.
SLACK = 0.15  # [s]


def free_frame() -> TerrainFrame:
    return terrain_frame(40, 0.5)  # 20 m x 20 m around the robot, as the cost-map node's


def bad_frames() -> list[tuple[str, TerrainFrame]]:
    """(diagnostics counter, frame) for each kind of bad frame; stamps are set when sent."""
    nan = free_frame()
    nan.elevation = list(nan.elevation)
    nan.elevation[5] = math.nan
    short = free_frame()
    short.cost = short.cost[:-1]
    odd = free_frame()
    odd.size = 39
    return [
        ("maps refused: malformed", nan),
        ("maps refused: malformed", short),
        ("maps refused: malformed", odd),
        ("maps refused: wrong frame", terrain_frame(40, 0.5, frame="map")),
        ("maps refused: stale", free_frame()),  # stamped 2 s in the past
    ]


# [m] ahead of the robot's centre: with robot_radius 0.55 m, a rollout going more than 0.05 m
# forward collides, so only speeds below 0.05 / sim_time (1.5 s) stay feasible.
WALL = 0.6
CRAWL = 0.05  # [m/s] faster than any feasible speed at the wall


def wall_scan(stamp, distance: float) -> LaserScan:
    """A 360-beam scan in 'laser' with a wall `distance` ahead, across the front half."""
    scan = LaserScan()
    scan.header.stamp, scan.header.frame_id = stamp, "laser"
    scan.angle_min, scan.angle_increment = -math.pi, 2 * math.pi / 360
    scan.angle_max = scan.angle_min + 359 * scan.angle_increment
    scan.range_min, scan.range_max = 0.05, 8.0
    angles = [scan.angle_min + i * scan.angle_increment for i in range(360)]
    scan.ranges = [distance / math.cos(a) if abs(a) < 1.2 else math.inf for a in angles]
    return scan


class PlannerNodeIO(unittest.TestCase):
    def setUp(self):
        self.cmds: list[tuple[float, float, float]] = []  # (time, v, omega)
        rospy.Subscriber("/cmd_vel", Twist, self.on_cmd)
        self.frame_pub = rospy.Publisher("/terp_costmap/terrain_frame", TerrainFrame, queue_size=1)
        self.odom_pub = rospy.Publisher("/odom", Odometry, queue_size=1)
        self.goal_pub = rospy.Publisher("/goal", PoseStamped, queue_size=1, latch=True)
        self.publish_map = True
        self.publish_odom = True
        self.lethal_map = False
        self.last_odom = 0.0  # wall time of the last odometry published
        self.diagnostics: list[tuple[float, DiagnosticStatus]] = []
        rospy.Subscriber("/diagnostics", DiagnosticArray, self.on_diagnostics)
        self.free, self.lethal = free_frame(), terrain_frame(40, 0.5, lethal=True)
        self.bad: list[tuple[str, TerrainFrame]] = []  # sent in turn instead of good frames
        self.scan_pub = rospy.Publisher("/scan", LaserScan, queue_size=1)
        self.publish_scan = False
        self.feed = Feed(self.publish, 20.0)

    def tearDown(self):
        self.feed.stop()

    def on_cmd(self, msg: Twist):
        self.cmds.append((time.time(), msg.linear.x, msg.angular.z))

    def on_diagnostics(self, msg: DiagnosticArray):
        for status in msg.status:
            if "planner" in status.name:
                self.diagnostics.append((time.time(), status))

    def publish(self):
        now = rospy.Time.now()
        if self.bad:
            kind, frame = self.bad[int(time.time() * 20) % len(self.bad)]
            frame.header.stamp = now - rospy.Duration(2.0) if kind.endswith("stale") else now
            self.frame_pub.publish(frame)
        elif self.publish_map:
            frame = self.lethal if self.lethal_map else self.free
            frame.header.stamp = now
            self.frame_pub.publish(frame)
        if self.publish_odom:
            odom = Odometry()
            odom.header.stamp, odom.header.frame_id = now, "odom"
            odom.child_frame_id = "base_link"
            odom.pose.pose.orientation.w = 1.0
            self.odom_pub.publish(odom)
            self.last_odom = time.time()
        if self.publish_scan:
            self.scan_pub.publish(wall_scan(now, WALL))

    def wait_for(self, predicate, timeout: float) -> bool:
        deadline = time.time() + timeout
        while time.time() < deadline:
            if predicate():
                return True
            rospy.sleep(0.05)
        return False

    def test_drives_to_the_goal_within_limits_then_stops_on_a_stale_map(self):
        self.assertTrue(self.wait_for(lambda: len(self.cmds) > 5, 20.0), "no cmd_vel")
        self.assertTrue(all(v == 0.0 and w == 0.0 for _, v, w in self.cmds), "moved without goal")
        goal = PoseStamped()
        goal.header.stamp, goal.header.frame_id = rospy.Time.now(), "odom"
        goal.pose.position.x, goal.pose.orientation.w = 6.0, 1.0
        self.goal_pub.publish(goal)
        self.assertTrue(self.wait_for(lambda: self.cmds[-1][1] > 0.05, 10.0), "never drove")
        for _, v, w in self.cmds:
            self.assertTrue(math.isfinite(v) and math.isfinite(w))
            self.assertTrue(0.0 <= v <= MAX_V + 1e-9 and abs(w) <= MAX_OMEGA + 1e-9, (v, w))
        client = dynamic_reconfigure.client.Client("/terp_planner", timeout=20.0)
        self.assertEqual(client.update_configuration({"max_v": 0.3})["max_v"], 0.3)
        changed = time.time()
        rospy.sleep(2.0)
        late = [v for t, v, _ in self.cmds if t > changed + 0.3]
        self.assertTrue(late and max(late) <= 0.3 + 1e-9 and max(late) > 0.05, late[-5:])
        self.publish_map = False  # the cost-map goes stale (costmap_timeout 0.5 s)
        stopped_at = time.time()
        self.assertTrue(
            self.wait_for(
                lambda: self.cmds[-1][0] > stopped_at + 0.6 and self.cmds[-1][1] == 0.0, 5.0
            ),
            "still moving on a stale cost-map",
        )
        rospy.sleep(1.5)
        late = [c for c in self.cmds if c[0] > stopped_at + 1.0]
        self.assertTrue(late and all(v == 0.0 and w == 0.0 for _, v, w in late))

    def test_reports_the_velocity_stage_it_loaded(self):
        """The default is the shipped DWA-RL policy, and the node says so (parameter and
        diagnostics), so no one has to read it in the log."""
        loaded = rospy.get_param("/terp_planner/loaded_velocity_stage")
        self.assertIn("TorchScript", loaded)
        self.assertTrue(loaded.rstrip("'").endswith("models/dwa_rl_policy.pt"), loaded)
        self.assertTrue(
            self.wait_for(
                lambda: any(
                    kv.key == "velocity stage" and kv.value == loaded
                    for _, s in self.diagnostics
                    for kv in s.values
                ),
                10.0,
            ),
            "no 'velocity stage' in the diagnostics",
        )

    def send_goal(self, x: float):
        goal = PoseStamped()
        goal.header.stamp, goal.header.frame_id = rospy.Time.now(), "odom"
        goal.pose.position.x, goal.pose.orientation.w = x, 1.0
        self.goal_pub.publish(goal)

    def first_zero_after(self, t: float, timeout: float = 5.0) -> float:
        """Wall time of the first all-zero command received after `t` (fails if none)."""
        deadline = time.time() + timeout
        while time.time() < deadline:
            zeros = [c for c, v, w in self.cmds if c > t and v == 0.0 and w == 0.0]
            if zeros:
                return zeros[0]
            rospy.sleep(0.02)
        self.fail(f"no zero command within {timeout} s")

    def warned(self, since: float, text: str, timeout: float = 5.0) -> bool:
        return self.wait_for(
            lambda: any(
                t > since and s.level == DiagnosticStatus.WARN and text in s.message
                for t, s in self.diagnostics
            ),
            timeout,
        )

    def moving(self, timeout: float = 10.0) -> bool:
        return self.wait_for(lambda: self.cmds and self.cmds[-1][1] > 0.05, timeout)

    def test_faults_stop_the_robot_within_a_control_period_and_say_why(self):
        self.send_goal(6.0)
        self.assertTrue(self.moving(), "never drove")

        # Odometry stops: stale once TIMEOUT has passed since the last message.
        self.publish_odom = False
        rospy.sleep(0.05)
        stale = self.last_odom + TIMEOUT
        latency = self.first_zero_after(stale - CONTROL_PERIOD) - stale
        rospy.loginfo("stale odometry: first zero command %.3f s after it went stale", latency)
        self.assertLess(latency, CONTROL_PERIOD + SLACK, "late stop on stale odometry")
        self.assertTrue(self.warned(stale, "stale odometry"), "no diagnostics reason")
        self.publish_odom = True
        self.assertTrue(self.moving(), "did not resume with fresh odometry")

        # Every cell lethal: the next cost-map stops the robot.
        switched = time.time()
        self.lethal_map = True
        latency = self.first_zero_after(switched) - switched
        rospy.loginfo("all-lethal map: first zero command %.3f s after it was sent", latency)
        self.assertLess(latency, 0.05 + CONTROL_PERIOD + SLACK, "late stop on an all-lethal map")
        self.assertTrue(self.warned(switched, "no_safe_waypoint"), "no diagnostics reason")
        rospy.sleep(1.0)
        late = [c for c in self.cmds if c[0] > switched + 0.5]
        self.assertTrue(late and all(v == 0.0 and w == 0.0 for _, v, w in late))
        self.lethal_map = False
        self.assertTrue(self.moving(), "did not resume on a free map")

    def diagnostic(self, key: str) -> str:
        """The newest value of `key` in the planner's diagnostics ("" before any)."""
        values = [kv.value for _, s in self.diagnostics for kv in s.values if kv.key == key]
        return values[-1] if values else ""

    def test_terrain_frames_that_are_bad_are_refused_counted_and_stop_the_robot(self):
        # (named to run last: it leaves a goal set)
        self.send_goal(6.0)
        self.assertTrue(self.moving(), "never drove")
        self.assertTrue(self.wait_for(lambda: self.diagnostic("tilt checks") == "on", 3.0))
        self.bad = bad_frames()
        switched = time.time()
        # The last good frame stays in use until it is stale (costmap_timeout), then zero.
        latency = self.first_zero_after(switched) - switched
        rospy.loginfo("bad frames only: first zero command %.3f s after the last good one", latency)
        self.assertLess(latency, TIMEOUT + CONTROL_PERIOD + SLACK, "late stop on bad frames")
        rospy.sleep(1.5)
        late = [c for c in self.cmds if c[0] > switched + TIMEOUT + CONTROL_PERIOD + SLACK]
        self.assertTrue(late and all(v == 0.0 and w == 0.0 for _, v, w in late), late[-3:])
        for key in {kind for kind, _ in self.bad}:
            self.assertTrue(self.wait_for(lambda k=key: int(self.diagnostic(k) or 0) > 0, 3.0), key)
        self.assertTrue(self.warned(switched, "stale cost-map"), "no diagnostics reason")
        self.assertNotEqual(self.diagnostic("last map refused"), "")
        self.bad = []
        self.assertTrue(self.moving(), "did not resume on good frames")

    def obstacle_input(self) -> str:
        """The newest "obstacle input" value of the planner's diagnostics ("" before any)."""
        values = [
            kv.value for _, s in self.diagnostics for kv in s.values if kv.key == "obstacle input"
        ]
        return values[-1] if values else ""

    def test_laser_scan_obstacles_hold_the_robot_and_a_stale_scan_stops_feeding(self):
        laser = StaticTransformBroadcaster()
        laser.sendTransform(transform("odom", "laser", 0.5))
        self.send_goal(6.0)
        self.assertTrue(self.moving(), "never drove")
        self.assertTrue(self.warned(time.time() - 1.0, "no laser scan on '/scan'"), "no reason")
        # The laser's wall WALL ahead: every faster forward sample collides with its frames.
        walled = time.time()
        self.publish_scan = True
        self.assertTrue(self.wait_for(lambda: self.obstacle_input() == "ok", 5.0), "scans unused")
        rospy.sleep(1.0)
        late = [v for t, v, _ in self.cmds if t > walled + 0.5]
        self.assertTrue(late and max(late) < CRAWL, f"drove on into the wall: {late[-5:]}")
        # The laser stops: after scan_timeout (0.5 s) its last wall is not kept, the robot
        # drives again, and the diagnostics say why there are no frames.
        self.publish_scan = False
        quiet = time.time()
        self.assertTrue(self.moving(), "the stale scan's wall was kept")
        self.assertTrue(self.warned(quiet, "the newest laser scan is"), "no stale-scan reason")


if __name__ == "__main__":
    rospy.init_node("planner_node_io")
    rostest.rosrun("terp", "planner_node_io", PlannerNodeIO)
