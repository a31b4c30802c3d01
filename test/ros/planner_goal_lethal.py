#!/usr/bin/env python3
"""rostest: terp_planner_node given a goal inside a lethal region drives to the nearest reachable
cell, never into the region, and stops there saying why (a kinematic robot: odometry integrates
cmd_vel)."""

import math
import threading
import time
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import OccupancyGrid, Odometry
from ros_test_support import Feed, square_grid

GOAL = (6.0, 0.0)
DISC = 1.5  # [m] lethal radius round the goal
RATE = 20.0  # [Hz] odometry and cost-map


def disc_grid() -> OccupancyGrid:
    """25 m x 25 m round the start, lethal within DISC of the goal."""
    return square_grid(
        100, 0.25, lambda x, y: 100 if math.hypot(x - GOAL[0], y - GOAL[1]) < DISC else 0
    )


class GoalInLethal(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Lock()
        self.x = self.y = self.yaw = self.v = self.w = 0.0
        self.cmds: list[tuple[float, float, float]] = []
        self.closest = math.inf  # [m] robot to goal
        self.reasons: list[tuple[float, str]] = []
        self.grid = disc_grid()
        self.grid_pub = rospy.Publisher("/terp_costmap/costmap", OccupancyGrid, queue_size=1)
        self.odom_pub = rospy.Publisher("/odom", Odometry, queue_size=1)
        self.goal_pub = rospy.Publisher("/goal", PoseStamped, queue_size=1, latch=True)
        rospy.Subscriber("/cmd_vel", Twist, self.on_cmd)
        rospy.Subscriber("/diagnostics", DiagnosticArray, self.on_diagnostics)
        self.feed = Feed(self.step, RATE)

    def tearDown(self):
        self.feed.stop()

    def on_cmd(self, msg: Twist):
        with self.lock:
            self.v, self.w = msg.linear.x, msg.angular.z
            self.cmds.append((time.time(), self.v, self.w))

    def on_diagnostics(self, msg: DiagnosticArray):
        for s in msg.status:
            if "planner" in s.name and s.level == DiagnosticStatus.WARN:
                self.reasons.append((time.time(), s.message))

    def step(self):
        dt = 1.0 / RATE
        with self.lock:  # the unicycle under the latest command
            self.x += self.v * math.cos(self.yaw) * dt
            self.y += self.v * math.sin(self.yaw) * dt
            self.yaw += self.w * dt
            self.closest = min(self.closest, math.hypot(self.x - GOAL[0], self.y - GOAL[1]))
            x, y, yaw, v, w = self.x, self.y, self.yaw, self.v, self.w
        now = rospy.Time.now()
        self.grid.header.stamp = now
        self.grid_pub.publish(self.grid)
        odom = Odometry()
        odom.header.stamp, odom.header.frame_id, odom.child_frame_id = now, "odom", "base_link"
        odom.pose.pose.position.x, odom.pose.pose.position.y = x, y
        odom.pose.pose.orientation.z, odom.pose.pose.orientation.w = (
            math.sin(yaw / 2),
            math.cos(yaw / 2),
        )
        odom.twist.twist.linear.x, odom.twist.twist.angular.z = v, w
        self.odom_pub.publish(odom)

    def test_drives_to_the_nearest_reachable_cell_and_stops_saying_why(self):
        rospy.sleep(1.0)
        goal = PoseStamped()
        goal.header.stamp, goal.header.frame_id = rospy.Time.now(), "odom"
        goal.pose.position.x, goal.pose.position.y = GOAL
        goal.pose.orientation.w = 1.0
        self.goal_pub.publish(goal)
        deadline = time.time() + 60.0
        text = "the goal lies in a lethal cell"
        while time.time() < deadline and not any(text in m for _, m in self.reasons):
            time.sleep(0.1)
        stopped = [t for t, m in self.reasons if text in m]
        self.assertTrue(stopped, f"no stop reason; last: {self.reasons[-1:]}")
        self.assertTrue(any(v > 0.05 for _, v, _ in self.cmds), "never drove towards the goal")
        rospy.sleep(2.0)
        late = [(v, w) for t, v, w in self.cmds if t > stopped[0] + 0.2]
        self.assertTrue(late and all(v == 0.0 and w == 0.0 for v, w in late), late[-5:])
        with self.lock:
            closest, here = self.closest, math.hypot(self.x - GOAL[0], self.y - GOAL[1])
        rospy.loginfo("goal in a lethal disc: stopped %.2f m from the goal, closest %.2f", here,
                      closest)  # fmt: skip
        self.assertGreater(closest, DISC, "entered the lethal disc")
        self.assertLess(here, DISC + 1.5, "stopped far from the disc")


if __name__ == "__main__":
    rospy.init_node("planner_goal_lethal")
    rostest.rosrun("terp", "planner_goal_lethal", GoalInLethal)
