"""terp_sim_bridge: the simulated Husky (terp_training.sim) as a ROS robot.

One seeded episode of `NavigationSim` (terrain family, start and goal from `seed`), stepped at the
simulation's control rate and paced to `real_time_factor`; the bridge owns ROS time:

- publishes /clock (run the graph with use_sim_time), ``points`` (sensor_msgs/PointCloud2, one
  VLP-16 scan in the sensor frame), ``scan`` (sensor_msgs/LaserScan: the DWA-RL env's planar ring,
  180 beams, 8 m, 0.5 m above base_footprint and kept level, in the laser frame), ``odom``
  (nav_msgs/Odometry, odom -> base_footprint, twist in the body frame), ``imu`` (sensor_msgs/Imu:
  orientation with roll and pitch, yaw rate), tf odom -> base_footprint and base_footprint ->
  laser (dynamic: the ring is level) and base_footprint -> velodyne (static), and, latched, ``goal``
  (geometry_msgs/PoseStamped), ``~outcome`` and ``~metrics`` (std_msgs/String: the episode's
  outcome and its metrics as JSON once it ends);
- subscribes ``cmd_vel`` (geometry_msgs/Twist); a command older than `cmd_timeout` [s of sim
  time] is replaced by zero.

ROS time starts at 1 s (time zero means "unset" to ROS); for the first `warmup` seconds the clock
and the sensors run while the episode waits, so the nodes can start and map before its clock
(timeout, stuck test) starts.

With `obstacles` > 0 the episode has that many moving cylinders walking across its start-goal
line (NavigationSim's ObstacleParams); touching one ends it as a collision. With `episodes` other
than 1 a new episode (the next terrain and task of the same generator) follows each one, with its
own warmup, `~outcome` and `~metrics`, placed elsewhere in odom (`episode_offset`): the nodes keep
running across them, which is what `terp_training.soak` measures.

The message builders are plain functions of the simulation's state (tested without a master).
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from dataclasses import dataclass, fields

import numpy as np

from terp_training.envs.dwa_rl import LASER_HEIGHT, LASER_RANGE, laser_ring
from terp_training.params import Params, param
from terp_training.sim.lidar import Vlp16
from terp_training.sim.navigation import NavigationSim, ObstacleParams, SimConfig
from terp_training.sim.terrain import FAMILIES
from terp_training.sim.world import HuskyState

CLOCK_START = 1.0  # [s] ROS time of the first step
# Where episode k > 0 lies in odom: on a ring of EPISODE_SITES sites EPISODE_RING apart from the
# centre, so that consecutive episodes are > 100 m apart and the cost-map forgets the last terrain
# (keep_radius 30 m) instead of meeting it under the new one; the sites stay well inside the
# OctoMap's range (+-6.5 km at 0.2 m) however many episodes run.
EPISODE_RING = 150.0  # [m]
EPISODE_SITES = 8


def episode_offset(k: int) -> tuple[float, float]:
    """(x, y) [m] added to the simulation's positions in episode k (0 for the first)."""
    if k == 0:
        return (0.0, 0.0)
    a = 2 * math.pi * ((k - 1) % EPISODE_SITES) / EPISODE_SITES
    return (EPISODE_RING * math.cos(a), EPISODE_RING * math.sin(a))


@dataclass(frozen=True)
class BridgeParams(Params):
    """The bridge's private parameters (~name)."""

    family: str = param("medium", "", None, None, "terrain family: low, medium, high, curb, ...")
    seed: int = param(0, "", 0, 2**31 - 1, "seeds the terrain, the task and the LiDAR noise")
    real_time_factor: float = param(1.0, "", 0.0, 100.0, "sim time per wall time (0: no pacing)")
    cmd_timeout: float = param(0.5, "s", 0.0, 10.0, "older commands count as zero (sim time)")
    scan_every: int = param(1, "", 1, 100, "a LiDAR scan every this many control steps")
    obstacles: int = param(0, "", 0, 50, "moving obstacles crossing the start-goal line")
    episodes: int = param(1, "", 0, 10**6, "episodes one after another (0: until shut down)")
    cloud_until: float = param(0.0, "s", 0.0, 1e6, "fault test: no clouds after this (0: never)")
    warmup: float = param(3.0, "s", 0.0, 600.0, "clock and sensors run, the robot waits (sim time)")
    odom_frame: str = param("odom", "", None, None, "world-fixed frame")
    base_frame: str = param("base_footprint", "", None, None, "robot frame on the ground")
    sensor_frame: str = param("velodyne", "", None, None, "LiDAR frame")
    laser_frame: str = param("laser", "", None, None, "planar laser frame (level)")

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.family not in FAMILIES:
            raise ValueError(f"family must be one of {FAMILIES}, got {self.family!r}")


def quaternion(roll: float, pitch: float, yaw: float) -> tuple[float, float, float, float]:
    """(x, y, z, w) of the rotation R = Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return (
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
        cr * cp * cy + sr * sp * sy,
    )


def level_quaternion(roll: float, pitch: float) -> tuple[float, float, float, float]:
    """(x, y, z, w) of Rx(-roll) Ry(-pitch): a frame on a body of that roll and pitch
    (R = Rz Ry Rx) whose axes stay level, heading with the body."""
    sa, ca = math.sin(-roll / 2), math.cos(-roll / 2)
    sb, cb = math.sin(-pitch / 2), math.cos(-pitch / 2)
    return (sa * cb, ca * sb, sa * sb, ca * cb)


def laser_scan_msg(ranges: np.ndarray, max_range: float, stamp, frame: str, scan_time: float):
    """A LaserScan of `ranges` [m], beam i at i * 2 pi / N counter-clockwise from the frame's x
    axis; a beam at `max_range` (nothing hit) is +inf, no return (REP 117)."""
    from sensor_msgs.msg import LaserScan

    r = np.asarray(ranges, dtype=np.float64)
    msg = LaserScan()
    msg.header.stamp, msg.header.frame_id = stamp, frame
    msg.angle_increment = 2 * math.pi / len(r)
    msg.angle_min, msg.angle_max = 0.0, msg.angle_increment * (len(r) - 1)
    msg.scan_time, msg.time_increment = scan_time, 0.0
    msg.range_min, msg.range_max = 0.05, max_range
    msg.ranges = np.where(r >= max_range, np.inf, r).astype(np.float32).tolist()
    return msg


def cloud_msg(points: np.ndarray, stamp, frame: str):
    """A PointCloud2 of float32 x, y, z from (N, 3) points [m]."""
    from sensor_msgs.msg import PointCloud2, PointField
    from std_msgs.msg import Header

    pts = np.ascontiguousarray(points, dtype=np.float32).reshape(-1, 3)
    msg = PointCloud2()
    msg.header = Header(stamp=stamp, frame_id=frame)
    msg.height, msg.width = 1, len(pts)
    msg.fields = [PointField(n, 4 * i, PointField.FLOAT32, 1) for i, n in enumerate("xyz")]
    msg.is_bigendian, msg.is_dense = False, True
    msg.point_step, msg.row_step = 12, 12 * len(pts)
    msg.data = pts.tobytes()
    return msg


def odom_msg(state: HuskyState, stamp, odom_frame: str, base_frame: str):
    """Odometry of base_footprint in the odom frame; the twist in the body frame."""
    from nav_msgs.msg import Odometry

    msg = Odometry()
    msg.header.stamp, msg.header.frame_id, msg.child_frame_id = stamp, odom_frame, base_frame
    p = msg.pose.pose
    p.position.x, p.position.y, p.position.z = state.x, state.y, state.z
    q = quaternion(state.roll, state.pitch, state.yaw)
    p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w = q
    msg.twist.twist.linear.x = state.v
    msg.twist.twist.angular.z = state.omega
    return msg


def transform_msg(parent: str, child: str, stamp, xyz, q=(0.0, 0.0, 0.0, 1.0)):
    from geometry_msgs.msg import TransformStamped

    t = TransformStamped()
    t.header.stamp, t.header.frame_id, t.child_frame_id = stamp, parent, child
    t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = xyz
    r = t.transform.rotation
    r.x, r.y, r.z, r.w = q
    return t


def imu_msg(state: HuskyState, stamp, frame: str):
    """Orientation (roll, pitch, yaw) and yaw rate; no acceleration (covariance[0] = -1)."""
    from sensor_msgs.msg import Imu

    msg = Imu()
    msg.header.stamp, msg.header.frame_id = stamp, frame
    q = quaternion(state.roll, state.pitch, state.yaw)
    msg.orientation.x, msg.orientation.y, msg.orientation.z, msg.orientation.w = q
    msg.angular_velocity.z = state.omega
    msg.linear_acceleration_covariance[0] = -1.0
    return msg


def pose_stamped_msg(x: float, y: float, stamp, frame: str):
    from geometry_msgs.msg import PoseStamped

    msg = PoseStamped()
    msg.header.stamp, msg.header.frame_id = stamp, frame
    msg.pose.position.x, msg.pose.position.y = x, y
    msg.pose.orientation.w = 1.0
    return msg


def read_private_params(rospy) -> BridgeParams:
    """BridgeParams from ~name; unknown ~names are an error (a typo must not pass silently)."""
    ns = rospy.get_name() + "/"
    names = {f.name for f in fields(BridgeParams)}
    unknown = sorted(
        n[len(ns) :]
        for n in rospy.get_param_names()
        if n.startswith(ns) and n[len(ns) :] not in names
    )
    if unknown:
        raise KeyError(f"unknown parameters {unknown} under {ns}; known: {sorted(names)}")
    return BridgeParams.from_dict(
        {n: rospy.get_param("~" + n) for n in names if rospy.has_param("~" + n)}
    )


class SimBridge:
    """Runs the episode; call `run()` after rospy.init_node()."""

    def __init__(self, params: BridgeParams) -> None:
        import rospy
        import tf2_ros
        from geometry_msgs.msg import PoseStamped, Twist
        from nav_msgs.msg import Odometry
        from rosgraph_msgs.msg import Clock
        from sensor_msgs.msg import Imu, LaserScan, PointCloud2
        from std_msgs.msg import String

        self.rospy, self.params = rospy, params
        config = SimConfig(
            families=(params.family,), obstacles=ObstacleParams(count=params.obstacles)
        )
        self.sim = NavigationSim(config, perceive=False)
        self.rng = np.random.default_rng(params.seed)
        self.step = self.sim.reset(self.rng, family=params.family)
        self.lidar = Vlp16(self.sim.world, self.sim.config.lidar)
        self._clock_type, self._string = Clock, String
        self.clock_pub = rospy.Publisher("/clock", Clock, queue_size=10)
        self.cloud_pub = rospy.Publisher("points", PointCloud2, queue_size=2)
        self.scan_pub = rospy.Publisher("scan", LaserScan, queue_size=2)
        self.odom_pub = rospy.Publisher("odom", Odometry, queue_size=10)
        self.imu_pub = rospy.Publisher("imu", Imu, queue_size=10)
        self.goal_pub = rospy.Publisher("goal", PoseStamped, queue_size=1, latch=True)
        self.outcome_pub = rospy.Publisher("~outcome", String, queue_size=1, latch=True)
        self.metrics_pub = rospy.Publisher("~metrics", String, queue_size=1, latch=True)
        self.tf = tf2_ros.TransformBroadcaster()
        self.static_tf = tf2_ros.StaticTransformBroadcaster()
        self._cmd = (0.0, 0.0)
        self._offset = (0.0, 0.0)  # [m] of the current episode in odom (episode_offset)
        self._clock = CLOCK_START  # [s] ROS time now
        self._cmd_time = -math.inf  # [s] ROS time of the newest command
        rospy.Subscriber("cmd_vel", Twist, self._on_cmd, queue_size=1)

    def _on_cmd(self, msg) -> None:
        v, omega = msg.linear.x, msg.angular.z
        if math.isfinite(v) and math.isfinite(omega):
            self._cmd, self._cmd_time = (v, omega), self._clock
        else:
            self.rospy.logwarn_throttle(2.0, "terp_sim_bridge: ignored a non-finite cmd_vel")

    def _publish(self, index: int) -> None:
        p, s = self.params, self.step.state
        s = dataclasses.replace(s, x=s.x + self._offset[0], y=s.y + self._offset[1])
        stamp = self.rospy.Time.from_sec(self._clock)
        self.clock_pub.publish(self._clock_type(clock=stamp))
        self.tf.sendTransform(
            transform_msg(
                p.odom_frame,
                p.base_frame,
                stamp,
                (s.x, s.y, s.z),
                quaternion(s.roll, s.pitch, s.yaw),
            )
        )
        self.tf.sendTransform(
            transform_msg(
                p.base_frame,
                p.laser_frame,
                stamp,
                (0.0, 0.0, LASER_HEIGHT),
                level_quaternion(s.roll, s.pitch),
            )
        )
        ranges, _ = laser_ring(self.lidar)
        dt = 1.0 / self.sim.config.husky.control_hz
        self.scan_pub.publish(laser_scan_msg(ranges, LASER_RANGE, stamp, p.laser_frame, dt))
        self.odom_pub.publish(odom_msg(s, stamp, p.odom_frame, p.base_frame))
        self.imu_pub.publish(imu_msg(s, stamp, p.base_frame))
        # A sensor that stops (fault tests): no cloud once the episode is cloud_until old.
        stopped = p.cloud_until > 0 and self.step.state.t > p.cloud_until
        if index % p.scan_every == 0 and not stopped:
            points = self.lidar.scan(self.rng, frame="sensor")
            self.cloud_pub.publish(cloud_msg(points, stamp, p.sensor_frame))

    def run(self) -> None:
        p, lp = self.params, self.sim.config.lidar
        self.static_tf.sendTransform(
            transform_msg(
                p.base_frame,
                p.sensor_frame,
                self.rospy.Time.from_sec(self._clock),
                (lp.mount_x, 0.0, lp.mount_z),
            )
        )
        dt = 1.0 / self.sim.config.husky.control_hz
        episode, index = 0, 0
        while not self.rospy.is_shutdown():
            index = self._run_episode(episode, index)
            episode += 1
            if self.rospy.is_shutdown() or (p.episodes and episode >= p.episodes):
                break
            self.step = self.sim.reset(self.rng, family=p.family)
            self._offset = episode_offset(episode)
            self._cmd_time = -math.inf  # the last episode's commands do not carry over
        # Keep the clock, odometry and tf going (the robot stands where the episode ended) so the
        # rest of the graph, and a rostest, can wind down on sim time.
        while not self.rospy.is_shutdown():
            self._clock += dt
            index += 1
            self._publish(index)
            time.sleep(dt / max(p.real_time_factor, 1e-3) if p.real_time_factor > 0 else dt)

    def _run_episode(self, episode: int, index: int) -> int:
        """Warmup, then steps until the episode ends (or ROS shuts down); returns the step index."""
        p = self.params
        gx, gy = (g + o for g, o in zip(self.sim.task.goal, self._offset, strict=True))
        dt = 1.0 / self.sim.config.husky.control_hz
        self._publish(index)
        self.goal_pub.publish(
            pose_stamped_msg(gx, gy, self.rospy.Time.from_sec(self._clock), p.odom_frame)
        )
        sx, sy = (s + o for s, o in zip(self.sim.task.start, self._offset, strict=True))
        self.rospy.loginfo(
            "terp_sim_bridge: episode %d, %s terrain, seed %d: start (%.1f, %.1f), goal "
            "(%.1f, %.1f)",
            episode, p.family, p.seed, sx, sy, gx, gy,
        )  # fmt: skip
        wall0, clock0 = time.monotonic(), self._clock
        while not self.rospy.is_shutdown() and not self.sim.done:
            self._clock += dt
            index += 1
            if self._clock - clock0 > p.warmup:
                fresh = self._clock - self._cmd_time <= p.cmd_timeout
                self.step = self.sim.step(*(self._cmd if fresh else (0.0, 0.0)))
            self._publish(index)
            if p.real_time_factor > 0:
                ahead = (self._clock - clock0) / p.real_time_factor - (time.monotonic() - wall0)
                if ahead > 0:
                    time.sleep(ahead)
        if self.sim.done:
            metrics = {
                k: (v if not isinstance(v, float) or math.isfinite(v) else None)
                for k, v in self.sim.metrics().items()
                if isinstance(v, int | float | str)
            }
            metrics["episode"] = episode
            self.outcome_pub.publish(
                self._string(data=f"{self.sim.outcome.value}: {self.sim.cause}")
            )
            self.metrics_pub.publish(self._string(data=json.dumps(metrics)))
            self.rospy.loginfo("terp_sim_bridge: %s (%s)", self.sim.outcome.value, self.sim.cause)
        return index


def main() -> None:
    import rospy

    rospy.init_node("terp_sim_bridge")
    try:
        params = read_private_params(rospy)
    except (KeyError, TypeError, ValueError) as e:
        rospy.logfatal(f"terp_sim_bridge: {e}")
        raise SystemExit(1) from e
    SimBridge(params).run()


if __name__ == "__main__":
    main()
