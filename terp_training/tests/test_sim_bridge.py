"""The ROS bridge's message builders and parameters (no master needed) and the package paths."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from terp_training import core, paths
from terp_training.envs.dwa_rl import LASER_BEAMS, LASER_HEIGHT, LASER_RANGE, laser_ring
from terp_training.ros.sim_bridge import (
    CLOCK_START_NS,
    BridgeParams,
    benchmark_episode_of,
    clock_ns,
    cloud_msg,
    held_out_terrain,
    imu_msg,
    laser_scan_msg,
    level_quaternion,
    odom_msg,
    quaternion,
)
from terp_training.sim.lidar import Vlp16
from terp_training.sim.navigation import NavigationSim, ObstacleParams, SimConfig
from terp_training.sim.world import HuskyState
from terp_training.train.heldout import HELD_OUT_BASE

rospy = pytest.importorskip("rospy")
point_cloud2 = pytest.importorskip("sensor_msgs.point_cloud2")


def state(**kw) -> HuskyState:
    base = dict(t=1.0, x=1.0, y=-2.0, z=0.3, roll=0.1, pitch=-0.2, yaw=2.5, v=0.4, omega=-0.3)
    return HuskyState(**{**base, **kw}, up_z=1.0)


def test_quaternion_matches_scipy_for_roll_pitch_yaw():
    for r, p, y in [(0.0, 0.0, 0.0), (0.1, -0.2, 2.5), (-1.0, 0.7, -3.0)]:
        expected = Rotation.from_euler("ZYX", [y, p, r]).as_quat()  # (x, y, z, w)
        got = np.array(quaternion(r, p, y))
        assert np.allclose(got, expected) or np.allclose(got, -expected)


def test_cloud_round_trips_through_point_cloud2():
    pts = np.random.default_rng(0).normal(size=(50, 3)).astype(np.float32)
    msg = cloud_msg(pts, rospy.Time(3, 0), "velodyne")
    assert msg.header.frame_id == "velodyne" and msg.width == 50
    back = np.array(list(point_cloud2.read_points(msg, field_names=("x", "y", "z"))))
    assert np.array_equal(back.astype(np.float32), pts)


def test_the_laser_scan_through_its_level_frame_lands_on_the_rings_hits():
    # A tilted start among obstacles; the scan's beams, placed through the tf chain the bridge
    # publishes (odom -> base_footprint -> laser), must end where the simulated ring hit.
    sim = NavigationSim(SimConfig(families=("high",), obstacles=ObstacleParams(count=6)), False)
    try:
        s = sim.reset(np.random.default_rng(11), family="high").state
        assert min(abs(s.roll), abs(s.pitch)) > 0.05, "the test needs a rolled and pitched robot"
        ranges, hits = Vlp16(sim.world).planar_scan(LASER_BEAMS, LASER_HEIGHT, LASER_RANGE)
        _, benchmark_hits = laser_ring(Vlp16(sim.world))
    finally:
        sim.close()
    assert len(hits) > 0
    msg = laser_scan_msg(ranges, LASER_RANGE, rospy.Time(2, 0), "laser", 0.1)
    r = np.asarray(msg.ranges)
    valid = np.isfinite(r) & (r >= msg.range_min) & (r <= msg.range_max)
    assert valid.sum() == len(hits) and np.isinf(r[~valid]).all()
    a = msg.angle_min + np.arange(len(r))[valid] * msg.angle_increment
    local = np.stack([r[valid] * np.cos(a), r[valid] * np.sin(a), np.zeros(a.size)], axis=-1)
    base = Rotation.from_quat(quaternion(s.roll, s.pitch, s.yaw))
    laser = Rotation.from_quat(level_quaternion(s.roll, s.pitch))
    mount, position = np.array([0.0, 0.0, LASER_HEIGHT]), np.array([s.x, s.y, s.z])
    world = base.apply(laser.apply(local) + mount) + position
    assert np.allclose(world[:, :2], hits, atol=1e-4)
    assert np.allclose(laser.apply([0.0, 0.0, 1.0]), base.inv().apply([0.0, 0.0, 1.0]))
    # The benchmark's laser (laser_ring) is the planner adapters' reading of this very message:
    # the core's laser_scan_points on its float32 fields, placed by the same tf chain. Only the
    # rotations' last bits may differ (1e-9 m); the float64 ring differs by up to 1e-4 m.
    frame = base * laser
    f32 = np.float32  # the message's fields as they arrive: serialised as float32
    adapters = core.laser_scan_points(
        np.asarray(msg.ranges, f32),
        float(f32(msg.angle_min)),
        float(f32(msg.angle_increment)),
        float(f32(msg.range_min)),
        float(f32(msg.range_max)),
        position + base.apply(mount),
        frame.as_matrix(),
        LASER_RANGE,
    )
    np.testing.assert_allclose(benchmark_hits, adapters, rtol=0, atol=1e-9)


def test_the_planners_ground_hit_filter_is_set_for_the_simulated_ring():
    # dropGroundHits() judges a hit by the ring's height: by default the Husky's ring, the one the
    # benchmark and the bridge's LaserScan come from. 0 would leave its hits on slopes in the
    # frames (results/validation/probes/laser_ground_hits: 6 arrivals fewer in 80).
    defaults = {f["name"]: f["default"] for f in core.planner_param_fields()}
    assert defaults["ground_hit_height"] == LASER_HEIGHT


def test_odometry_and_imu_carry_pose_and_body_twist():
    s = state()
    odom = odom_msg(s, rospy.Time(2, 0), "odom", "base_footprint")
    assert (odom.header.frame_id, odom.child_frame_id) == ("odom", "base_footprint")
    assert (odom.pose.pose.position.x, odom.pose.pose.position.y) == (1.0, -2.0)
    q = odom.pose.pose.orientation
    yaw = Rotation.from_quat([q.x, q.y, q.z, q.w]).as_euler("ZYX")[0]
    assert yaw == pytest.approx(2.5)
    assert (odom.twist.twist.linear.x, odom.twist.twist.angular.z) == (0.4, -0.3)
    imu = imu_msg(s, rospy.Time(2, 0), "base_footprint")
    assert imu.angular_velocity.z == -0.3 and imu.linear_acceleration_covariance[0] == -1.0


def test_bridge_params_are_validated():
    assert BridgeParams().family == "medium"
    with pytest.raises(ValueError, match="family"):
        BridgeParams(family="moon")
    with pytest.raises(ValueError, match="real_time_factor"):
        BridgeParams(real_time_factor=-1.0)
    with pytest.raises(KeyError, match="unknown"):
        BridgeParams.from_dict({"sead": 3})
    assert math.isfinite(BridgeParams().warmup)
    with pytest.raises(ValueError, match="lockstep_tf_listeners"):
        BridgeParams(lockstep_tf_listeners=0)  # lockstep would start before any node listens


def test_the_bridge_drives_the_benchmarks_own_episode():
    """benchmark_split: the bridge's episode is the in-process runner's for that job (terrain,
    task, generator), and only scenario episodes without obstacles qualify."""
    from terp_training.eval.runner import Settings, job_episode, make_jobs

    job = make_jobs(["terp"], ["high"], 3, "validation")[2]
    p = BridgeParams(family="high", benchmark_split="validation", benchmark_index=2)
    mine, fields = benchmark_episode_of(p)
    theirs = job_episode(job, Settings(split="validation"))
    assert fields["seed"] == job.seed and fields["index"] == 2
    assert fields["line"] == theirs.task.as_dict()
    assert mine.task.task == theirs.task.task
    np.testing.assert_array_equal(mine.terrain.heights, theirs.terrain.heights)
    assert mine.rng.random() == theirs.rng.random()
    # The bridge's clouds: the in-process perception's, scan for scan, from the same generator.
    from terp_training.sim.lidar import Vlp16
    from terp_training.sim.navigation import NavigationSim, SimConfig

    config = SimConfig(families=("high",), perception="lidar")
    ours, in_process = NavigationSim(config, perceive=False), NavigationSim(config)
    try:
        a, b = benchmark_episode_of(p)[0], job_episode(job, Settings(split="validation"))
        ours.reset(a.rng, terrain=a.terrain, task=a.task.task)
        first = in_process.reset(b.rng, terrain=b.terrain, task=b.task.task)
        lidar = Vlp16(ours.world, ours.config.lidar)
        assert in_process.perception.last_scan_points == len(lidar.scan(a.rng)) > 0
        assert first.frame is not None and a.rng.random() == b.rng.random()
    finally:
        ours.close()
        in_process.close()
    for bad in ({"family": "flat"}, {"obstacles": 1}, {"benchmark_split": "training"}):
        with pytest.raises(ValueError):
            BridgeParams(**{"family": "high", "benchmark_split": "validation", **bad})


def test_the_clock_moves_in_whole_periods_however_long_the_run():
    # A float sum of 0.1 s drifts off the nanosecond grid a node's 10 Hz timer expects.
    assert clock_ns(0, 10.0) == CLOCK_START_NS
    for tick in (1, 3, 7, 29, 10**6 + 3):
        assert clock_ns(tick, 10.0) == CLOCK_START_NS + tick * 100_000_000
    assert sum([0.1] * 3) != 0.3  # what the bridge used to add up
    assert rospy.Time(0, clock_ns(13, 10.0)).to_nsec() == 2_300_000_000


def test_held_out_terrains_are_the_protocols_validation_and_test_seeds():
    from terp_training.protocol import block_of

    t = held_out_terrain("medium", 30_000, 2)
    assert t.seed == HELD_OUT_BASE + 30_002 and block_of(t.seed) == "validation"
    assert block_of(held_out_terrain("flat", 40_000, 0).seed) == "test"
    assert np.array_equal(t.heights, held_out_terrain("medium", 30_002, 0).heights)
    assert not np.array_equal(t.heights, held_out_terrain("medium", 30_001, 0).heights)
    with pytest.raises(ValueError, match="outside"):
        held_out_terrain("flat", 59_999, 1)
    with pytest.raises(ValueError, match="held_out"):
        BridgeParams(held_out=-2)


def test_package_root_from_rospkg_or_the_source_tree(monkeypatch, tmp_path):
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    assert paths.package_root() == paths.SOURCE_ROOT
    assert (paths.models_dir() / "attention.pt").exists()
    other = tmp_path / "terp"
    other.mkdir()
    (other / "package.xml").write_text(
        (paths.SOURCE_ROOT / "package.xml").read_text(encoding="utf-8"), encoding="utf-8"
    )
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(tmp_path))
    assert paths.package_root() == other  # ROS's answer wins where it has one
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(tmp_path / "nowhere"))
    assert paths.package_root() == paths.SOURCE_ROOT


def test_param_fields_json_matches_the_cores():
    # cfg/*.cfg (dynamic_reconfigure) read this file; it must say what the compiled cores say.
    from terp_training.docs import param_fields

    assert param_fields.PATH.read_text(encoding="utf-8") == param_fields.render(), (
        "config/param_fields.json is out of date: run python -m terp_training.docs.param_fields"
    )


def test_configs_resolve_by_path_or_by_shipped_name(tmp_path):
    shipped = paths.configs_dir() / "attn_drl.toml"
    assert shipped.exists()
    assert paths.resolve_config("attn_drl") == shipped
    assert paths.resolve_config("attn_drl.toml") == shipped
    own = tmp_path / "attn_drl.toml"
    own.write_text("", encoding="utf-8")
    assert paths.resolve_config(own) == own  # a path that exists wins
    assert paths.resolve_config("no_such_config") == Path("no_such_config")


def test_move_base_config_never_reads_unknown_space_as_free():
    """Both costmaps of the shipped move_base config track unknown space: cells no layer wrote
    stay NO_INFORMATION, which the plugin reads as lethal (test/ros/test_conversions.cpp); with
    it off they would be 0, the cheapest cells of the map."""
    import yaml

    config = yaml.safe_load((paths.SOURCE_ROOT / "config" / "move_base_terp.yaml").read_text())
    for costmap in ("local_costmap", "global_costmap"):
        assert config[costmap]["track_unknown_space"] is True, costmap


def test_shipped_move_base_follows_the_benchmarks_route():
    """move_base's global plan is the route setting's route: TerpGlobalPlanner over the global
    costmap's TERP layer in memory mode, with the local planner's core keys, checked as often
    as the benchmark checks it (every control step: planner_frequency = controller_frequency)."""
    import yaml

    config = yaml.safe_load((paths.SOURCE_ROOT / "config" / "move_base_terp.yaml").read_text())
    assert config["base_global_planner"] == "terp_local_planner/TerpGlobalPlanner"
    assert config["planner_frequency"] == config["controller_frequency"]
    layers = [p["name"] for p in config["global_costmap"]["plugins"]]
    assert "terp_terrain" in layers
    assert config["global_costmap"]["terp_terrain"]["mode"] == "memory"
    assert config["TerpGlobalPlanner"]["planner_namespace"] == "TerpLocalPlannerROS"
    assert "TerpLocalPlannerROS" in config


def test_shipped_configs_set_the_benchmarks_parameters():
    """Every core key the shipped yaml files set (the standalone nodes', both move_base costmaps'
    layer and the move_base planner's) has the value the benchmark's TERP runs with: the core's
    default under the method's own (params_in_force.test reads back what the nodes load)."""
    import yaml

    from terp_training.eval.runner import Settings, method_configuration

    terp = method_configuration("terp", Settings())
    costmap = {k: v for k, v in terp["costmap"].items() if k != "attention_model"}
    planner = {**core.default_planner_params(), **terp["planner"]}
    config = paths.SOURCE_ROOT / "config"
    move_base = yaml.safe_load((config / "move_base_terp.yaml").read_text())
    files = [
        ("terp_costmap.yaml", yaml.safe_load((config / "terp_costmap.yaml").read_text()), costmap),
        ("terp_planner.yaml", yaml.safe_load((config / "terp_planner.yaml").read_text()), planner),
        ("move_base planner", move_base["TerpLocalPlannerROS"], planner),
    ] + [(f"move_base {c}", move_base[c]["terp_terrain"], costmap) for c in
         ("local_costmap", "global_costmap")]  # fmt: skip
    checked = 0
    for where, settings, expected in files:
        for key, value in settings.items():
            if key in expected:
                checked += 1
                assert value == pytest.approx(expected[key]), f"{where}: {key} = {value}"
    assert checked >= 3  # the planner's limits and goal tolerance at least
    assert (
        move_base["local_costmap"]["robot_base_frame"] == "base_footprint"
    )  # robot_frame_height 0
