#!/usr/bin/env python3
"""rostest: under move_base, a LiDAR that stops makes TerpCostmapLayer report not current, and
move_base stops the base: every cmd_vel after the last cloud plus the layer's cloud_timeout (and a
second of slack for move_base's loop on a shared machine) is zero."""

import time
import unittest

import rospy
import rostest
from geometry_msgs.msg import Twist
from sensor_msgs.msg import PointCloud2

CLOUD_TIMEOUT = 1.0  # [s] the layer's cloud_timeout (config/move_base_terp.yaml)
SLACK = 1.0  # [s]


class StaleCloud(unittest.TestCase):
    def test_move_base_stops_the_base_when_the_cloud_stops(self):
        clouds: list[float] = []  # ROS (sim) time of each cloud
        cmds: list[tuple[float, float, float]] = []  # (ROS time, v, omega)
        rospy.Subscriber("/points", PointCloud2, lambda m: clouds.append(m.header.stamp.to_sec()))
        rospy.Subscriber(
            "/cmd_vel",
            Twist,
            lambda m: cmds.append((rospy.Time.now().to_sec(), m.linear.x, m.angular.z)),
        )
        deadline = time.time() + 150.0
        # Wait for the clouds to stop (the bridge's cloud_until), then for three more seconds.
        while time.time() < deadline and not rospy.is_shutdown():
            time.sleep(0.5)
            if clouds and rospy.Time.now().to_sec() - clouds[-1] > CLOUD_TIMEOUT + SLACK + 3.0:
                break
        self.assertTrue(clouds, "no cloud at all")
        last = clouds[-1]
        self.assertGreater(rospy.Time.now().to_sec() - last, CLOUD_TIMEOUT + SLACK + 2.0,
                           "the clouds never stopped")  # fmt: skip
        before = [v for t, v, _ in cmds if t < last]
        self.assertTrue(any(v > 0.05 for v in before), "the base never drove while mapped")
        after = [(v, w) for t, v, w in cmds if t > last + CLOUD_TIMEOUT + SLACK]
        self.assertTrue(after, "move_base sent nothing after the clouds stopped")
        self.assertTrue(all(v == 0.0 and w == 0.0 for v, w in after), after[:5])
        first_zero = next((t for t, v, w in cmds if t > last and v == 0.0 and w == 0.0), None)
        rospy.loginfo("stale cloud: first zero command %.2f s after the last cloud",
                      first_zero - last if first_zero else float("nan"))  # fmt: skip


if __name__ == "__main__":
    rospy.init_node("move_base_stale_cloud")
    rostest.rosrun("terp", "move_base_stale_cloud", StaleCloud)
