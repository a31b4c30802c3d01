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

ROS time starts at 1 s (time zero means "unset" to ROS) and moves in whole control periods
(integer nanoseconds, so that a node's timer at the control rate fires on every tick); for the
first `warmup` seconds the clock and the sensors run while the episode waits, so the nodes can
start and map before its clock (timeout, stuck test) starts.

With `lockstep` the bridge waits for the graph at every step, so that an episode through ROS is
repeatable: it publishes the step's sensors stamped t (tf, scan, odometry, the cloud) while the
clock still reads the last step, waits for the cost-map stamped t on `lockstep_map_topic` (the
cost-map node with update_rate 0 computes one per cloud), then moves the clock to t, which fires
the planner's timer, and waits for its cmd_vel before stepping the physics with it. Every wait
ends after `lockstep_timeout` of wall time at the latest (counted in the metrics as
``lockstep_timeouts``; the episode then goes on as without lockstep), so a node that died or a
graph without a planner slows the bridge down but never hangs it. `real_time_factor` still caps
the pace (0: as fast as the graph goes). Repeatable means: as long as `lockstep_margin` of wall
time covers the delivery of tf before the scan and cloud, and of the cost-map before the clock;
an episode with ``lockstep_timeouts`` > 0 may not repeat (a node starved of CPU for longer).
Under move_base (sim_move_base.launch lockstep:=true) there is no per-cloud cost-map to wait for
(`lockstep_map_topic` ''): the layer computes in costmap_2d's update thread, which the same tick
wakes as the controller, in either order. The bridge then waits for move_base's command only, not
while the robot ignores it (`lockstep_idle_cmd` false: warmup, where move_base may have no plan
yet, and after the episode): it paces the episode to move_base whatever the machine's load, but
does not make it repeat exactly.

With `obstacles` > 0 the episode has that many moving cylinders walking across its start-goal
line (NavigationSim's ObstacleParams); touching one ends it as a collision. With `episodes` other
than 1 a new episode (the next terrain and task of the same generator) follows each one, with its
own warmup, `~outcome` and `~metrics`, placed elsewhere in odom (`episode_offset`): the nodes keep
running across them, which is what `terp_training.ros.soak` measures.

The message builders are plain functions of the simulation's state (tested without a master).
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from terp_training.envs.dwa_rl import (
    LASER_HEIGHT,
    LASER_RANGE,
    LASER_RANGE_MIN,
    laser_ring_ranges,
)
from terp_training.params import Params, param
from terp_training.sim.lidar import Vlp16
from terp_training.sim.navigation import NavigationSim, ObstacleParams, SimConfig
from terp_training.sim.task import TaskParams
from terp_training.sim.terrain import FAMILIES, Terrain
from terp_training.sim.world import HuskyState
from terp_training.train.heldout import HELD_OUT_BASE

CLOCK_START_NS = 10**9  # ROS time of the first step: 1 s
# Where episode k > 0 lies in odom: on a ring of EPISODE_SITES sites EPISODE_RING apart from the
# centre, so that consecutive episodes are > 100 m apart and the cost-map forgets the last terrain
# (keep_radius 30 m) instead of meeting it under the new one; the sites stay well inside the
# OctoMap's range (+-6.5 km at 0.2 m) however many episodes run.
EPISODE_RING = 150.0  # [m]
EPISODE_SITES = 8


def clock_ns(tick: int, control_hz: float) -> int:
    """ROS time [ns] of control step `tick`: whole periods from CLOCK_START_NS, no float sums (a
    timer at control_hz then fires on every tick, however long the run)."""
    return CLOCK_START_NS + tick * round(1e9 / control_hz)


def held_out_terrain(family: str, held_out: int, episode: int, params=None) -> Terrain:
    """The terrain of held-out seed HELD_OUT_BASE + held_out + episode (the protocol's
    validation block below held_out 40 000, its test block above; XML-RPC's 32-bit ints cannot
    carry the seed itself)."""
    if not 0 <= held_out + episode < 60_000:
        raise ValueError(f"held-out offset {held_out + episode} lies outside [0, 60000)")
    return Terrain.generate(family, HELD_OUT_BASE + held_out + episode, params)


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
    held_out: int = param(
        -1, "", -1, 59_999, "terrain of held-out seed 2**31 + this (-1: drawn from seed)"
    )
    real_time_factor: float = param(1.0, "", 0.0, 100.0, "sim time per wall time (0: no pacing)")
    cmd_timeout: float = param(0.5, "s", 0.0, 10.0, "older commands count as zero (sim time)")
    scan_every: int = param(1, "", 1, 100, "a LiDAR scan every this many control steps")
    obstacles: int = param(0, "", 0, 50, "moving obstacles crossing the start-goal line")
    episodes: int = param(1, "", 0, 10**6, "episodes one after another (0: until shut down)")
    cloud_until: float = param(0.0, "s", 0.0, 1e6, "fault test: no clouds after this (0: never)")
    benchmark_split: str = param(
        "", "", None, None, "'validation' or 'test': drive that block's episode of `family`"
    )
    benchmark_index: int = param(0, "", 0, 10**6, "benchmark_split: the episode's index")
    benchmark_time_limit: float = param(120.0, "s", 1.0, 3600.0, "benchmark_split: time limit")
    warmup: float = param(3.0, "s", 0.0, 600.0, "clock and sensors run, the robot waits (sim time)")
    odom_frame: str = param("odom", "", None, None, "world-fixed frame")
    base_frame: str = param("base_footprint", "", None, None, "robot frame on the ground")
    sensor_frame: str = param("velodyne", "", None, None, "LiDAR frame")
    laser_frame: str = param("laser", "", None, None, "planar laser frame (level)")
    lockstep: bool = param(False, "", None, None, "wait for the cost-map and the command each step")
    lockstep_map_topic: str = param(
        "/terp_costmap/terrain_frame",
        "",
        None,
        None,
        "lockstep: the terp/TerrainFrame to wait for ('': none)",
    )
    lockstep_timeout: float = param(5.0, "s", 0.01, 600.0, "lockstep: longest wait (wall time)")
    lockstep_margin: float = param(
        0.01, "s", 0.0, 1.0, "lockstep: wall time for the nodes to receive tf and the cost-map"
    )
    lockstep_idle_cmd: bool = param(
        True, "", None, None, "lockstep: also wait for ignored commands (warmup, after the end)"
    )
    lockstep_tf_listeners: int = param(
        2, "", 1, 16, "lockstep: tf listeners to wait for before the first step (one per node)"
    )

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.family not in FAMILIES:
            raise ValueError(f"family must be one of {FAMILIES}, got {self.family!r}")
        if self.benchmark_split:
            from terp_training.eval.runner import SCENARIOS
            from terp_training.protocol import SPLITS

            if self.benchmark_split not in SPLITS:
                raise ValueError(f"benchmark_split must be '' or one of {SPLITS}")
            if self.family not in SCENARIOS:
                raise ValueError(f"benchmark_split: family must be a scenario of {SCENARIOS}")
            if self.obstacles or self.episodes != 1 or self.held_out >= 0:
                raise ValueError("benchmark_split: one episode, no obstacles, no held_out")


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
    msg.range_min, msg.range_max = LASER_RANGE_MIN, max_range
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


def benchmark_episode_of(p: BridgeParams):
    """With benchmark_split: the episode eval.runner.run_job drives for that job (its terrain,
    task and generator), and the fields of a benchmark row the bridge adds to its ~metrics."""
    from terp_training.eval.runner import Job, Settings, episode_seed, job_episode

    seed = episode_seed(p.benchmark_split, p.family, p.benchmark_index)
    job = Job("terp", p.family, seed, p.benchmark_index)
    episode = job_episode(job, Settings(time_limit=p.benchmark_time_limit, split=p.benchmark_split))
    return episode, {"seed": seed, "index": p.benchmark_index, "line": episode.task.as_dict()}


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
            families=(params.family,),
            obstacles=ObstacleParams(count=params.obstacles),
            **({"task": TaskParams(time_limit=params.benchmark_time_limit)}
               if params.benchmark_split else {}),
        )  # fmt: skip
        self.sim = NavigationSim(config, perceive=False)
        self.benchmark: dict[str, Any] = {}  # benchmark_split: the episode's seed, index, line
        self.rng = np.random.default_rng(params.seed)
        self.step = self.reset(0)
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
        self._tick = 0  # control periods since CLOCK_START_NS: ROS time now
        self._cmd_time = -math.inf  # [s] ROS time of the newest command
        self._cmds = 0  # commands received
        self._map_stamp_ns = -1  # stamp of the newest cost-map on lockstep_map_topic
        self.lockstep_timeouts = 0
        self._cmd_sub = rospy.Subscriber("cmd_vel", Twist, self._on_cmd, queue_size=1)
        self._map_sub = None
        if params.lockstep and params.lockstep_map_topic:
            from terp.msg import TerrainFrame  # the planner node's input

            self._map_sub = rospy.Subscriber(
                params.lockstep_map_topic, TerrainFrame, self._on_map, queue_size=1
            )

    def reset(self, episode: int):
        """Episode `episode`'s terrain (drawn from the generator, or held_out_terrain), task and
        obstacles."""
        p = self.params
        if p.benchmark_split:
            bench, self.benchmark = benchmark_episode_of(p)
            step = self.sim.reset(bench.rng, terrain=bench.terrain, task=bench.task.task)
            # The clouds draw from the episode's generator, one scan per control step from the
            # reset pose on, as the in-process runner's perception does (with warmup 0 and
            # scan_every 1 the same draws in the same order).
            self.rng = bench.rng
            return step
        if p.held_out < 0:
            return self.sim.reset(self.rng, family=p.family)
        terrain = held_out_terrain(p.family, p.held_out, episode, self.sim.config.terrain)
        return self.sim.reset(self.rng, terrain=terrain)

    def _on_cmd(self, msg) -> None:
        v, omega = msg.linear.x, msg.angular.z
        if math.isfinite(v) and math.isfinite(omega):
            self._cmd, self._cmd_time = (v, omega), self._clock
        else:
            self.rospy.logwarn_throttle(2.0, "terp_sim_bridge: ignored a non-finite cmd_vel")
        self._cmds += 1

    def _on_map(self, msg) -> None:
        self._map_stamp_ns = msg.header.stamp.to_nsec()

    @property
    def _clock(self) -> float:
        """ROS time now [s]."""
        return clock_ns(self._tick, self.sim.config.husky.control_hz) * 1e-9

    def _stamp(self):
        return self.rospy.Time(0, clock_ns(self._tick, self.sim.config.husky.control_hz))

    def _advance(self) -> None:
        """The clock one control period on."""
        self._tick += 1

    def _wait(self, done, what: str) -> None:
        """Lockstep: polls `done()` until it holds or lockstep_timeout (wall time) passed."""
        deadline = time.monotonic() + self.params.lockstep_timeout
        while not done():
            if time.monotonic() > deadline:
                self.lockstep_timeouts += 1
                self.rospy.logwarn_throttle(
                    5.0,
                    f"terp_sim_bridge: lockstep: no {what} within {self.params.lockstep_timeout} "
                    f"s at t = {self._clock:.1f} s ({self.lockstep_timeouts} waits timed out)",
                )
                return
            if self.rospy.is_shutdown():
                return
            time.sleep(0.0005)

    def _wait_for_graph(self) -> None:
        """Lockstep: before the first step, until the nodes listen (the cloud, the odometry, the
        goal, /tf and /tf_static: the cost-map and the planner node), publish cmd_vel and the
        cost-map; or lockstep_timeout x 12 of wall time."""
        p = self.params
        listeners = p.lockstep_tf_listeners
        wanted = [
            (self.cloud_pub, 1, "a subscriber of the cloud"),
            (self.odom_pub, 1, "a subscriber of the odometry"),
            (self._cmd_sub, 1, "a publisher of cmd_vel"),
            # A latched goal reaches a late subscriber whenever it connects: at a tick that
            # would differ from run to run.
            (self.goal_pub, 1, "a subscriber of the goal"),
            # Every node's tf listener (the cost-map and planner nodes, or move_base alone): a
            # first cloud whose transform is not there yet would wait on the standing clock and
            # be dropped.
            (self.tf.pub_tf, listeners, f"{listeners} listeners of /tf"),
            (self.static_tf.pub_tf, listeners, f"{listeners} listeners of /tf_static"),
        ]
        if self._map_sub is not None:
            wanted.append((self._map_sub, 1, f"a publisher of {p.lockstep_map_topic}"))
        deadline = time.monotonic() + 12 * p.lockstep_timeout
        settled = None  # wall time when every connection was up
        while not self.rospy.is_shutdown():
            # The clock stands at the first tick meanwhile: the nodes' timers start from it.
            self.clock_pub.publish(self._clock_type(clock=self._stamp()))
            missing = [what for end, n, what in wanted if end.get_num_connections() < n]
            if missing:
                settled = None
            elif settled is None:
                settled = time.monotonic()
            elif time.monotonic() - settled > 0.5:  # the other ends finish setting up
                break
            if time.monotonic() > deadline:
                self.rospy.logwarn(f"terp_sim_bridge: lockstep: still no {', '.join(missing)}")
                break
            time.sleep(0.05)
        self._advance()  # the first step's clock is new to every timer

    def _publish(self, index: int, idle: bool = False) -> None:
        """The clock (at the current tick) and the sensors stamped with it; with lockstep, the
        sensors first, then the clock once the cost-map of this tick is out, then waits for the
        planner's command; while the robot ignores it (`idle`: warmup, after the episode) only
        with lockstep_idle_cmd (move_base sends none before it has a plan)."""
        if not self.params.lockstep:
            self.clock_pub.publish(self._clock_type(clock=self._stamp()))
            self._publish_sensors(index)
            return
        stamp_ns = self._stamp().to_nsec()
        if self._publish_sensors(index) and self._map_sub is not None:
            self._wait(lambda: self._map_stamp_ns >= stamp_ns, "cost-map")
        time.sleep(self.params.lockstep_margin)  # the planner receives what the bridge did
        cmds = self._cmds
        self.clock_pub.publish(self._clock_type(clock=self._stamp()))
        if self.params.lockstep_idle_cmd or not idle:
            self._wait(lambda: self._cmds > cmds, "cmd_vel")

    def _publish_sensors(self, index: int) -> bool:
        """tf, scan, odometry, IMU and (every scan_every steps) the cloud, stamped with the
        current tick; whether a cloud went out."""
        p, s = self.params, self.step.state
        s = dataclasses.replace(s, x=s.x + self._offset[0], y=s.y + self._offset[1])
        stamp = self._stamp()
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
        if p.lockstep:
            # The nodes look the transforms up at the stamp of the scan and the cloud; a lookup
            # that has to wait, waits on the clock, which stands still until the cost-map is out.
            time.sleep(p.lockstep_margin)
        ranges = laser_ring_ranges(self.lidar)  # the hits are the planner's to compute
        dt = 1.0 / self.sim.config.husky.control_hz
        self.scan_pub.publish(laser_scan_msg(ranges, LASER_RANGE, stamp, p.laser_frame, dt))
        self.odom_pub.publish(odom_msg(s, stamp, p.odom_frame, p.base_frame))
        self.imu_pub.publish(imu_msg(s, stamp, p.base_frame))
        # A sensor that stops (fault tests): no cloud once the episode is cloud_until old.
        stopped = p.cloud_until > 0 and self.step.state.t > p.cloud_until
        if index % p.scan_every == 0 and not stopped:
            points = self.lidar.scan(self.rng, frame="sensor")
            self.cloud_pub.publish(cloud_msg(points, stamp, p.sensor_frame))
            return True
        return False

    def run(self) -> None:
        p, lp = self.params, self.sim.config.lidar
        self.static_tf.sendTransform(
            transform_msg(
                p.base_frame, p.sensor_frame, self._stamp(), (lp.mount_x, 0.0, lp.mount_z)
            )
        )
        if p.lockstep:
            self._wait_for_graph()
        dt = 1.0 / self.sim.config.husky.control_hz
        episode, index = 0, 0
        while not self.rospy.is_shutdown():
            index = self._run_episode(episode, index)
            episode += 1
            if self.rospy.is_shutdown() or (p.episodes and episode >= p.episodes):
                break
            self.step = self.reset(episode)
            self._offset = episode_offset(episode)
            self._cmd_time = -math.inf  # the last episode's commands do not carry over
        # Keep the clock, odometry and tf going (the robot stands where the episode ended) so the
        # rest of the graph, and a rostest, can wind down on sim time.
        while not self.rospy.is_shutdown():
            self._advance()
            index += 1
            self._publish(index, idle=True)
            time.sleep(dt / max(p.real_time_factor, 1e-3) if p.real_time_factor > 0 else dt)

    def _run_episode(self, episode: int, index: int) -> int:
        """Warmup, then steps until the episode ends (or ROS shuts down); returns the step index."""
        p = self.params
        gx, gy = (g + o for g, o in zip(self.sim.task.goal, self._offset, strict=True))
        self.goal_pub.publish(pose_stamped_msg(gx, gy, self._stamp(), p.odom_frame))
        self._publish(index, idle=True)
        sx, sy = (s + o for s, o in zip(self.sim.task.start, self._offset, strict=True))
        self.rospy.loginfo(
            "terp_sim_bridge: episode %d, %s terrain, seed %d: start (%.1f, %.1f), goal "
            "(%.1f, %.1f)",
            episode, p.family, p.seed, sx, sy, gx, gy,
        )  # fmt: skip
        wall0, clock0 = time.monotonic(), self._clock
        while not self.rospy.is_shutdown() and not self.sim.done:
            self._advance()
            index += 1
            warming = self._clock - clock0 <= p.warmup
            if not warming:
                fresh = self._clock - self._cmd_time <= p.cmd_timeout
                self.step = self.sim.step(*(self._cmd if fresh else (0.0, 0.0)))
            self._publish(index, idle=warming)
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
            metrics["lockstep_timeouts"] = self.lockstep_timeouts
            if self.benchmark:  # a benchmark row's fields (eval.runner.run_job)
                metrics.update(self.benchmark, start=list(self.sim.task.start),
                               goal=list(self.sim.task.goal))  # fmt: skip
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
