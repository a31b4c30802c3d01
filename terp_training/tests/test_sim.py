"""The pybullet simulation: terrains, the Husky, the LiDAR, outcomes and metrics."""

from __future__ import annotations

import math

import numpy as np
import pytest

from terp_training.sim.lidar import LidarParams, Vlp16
from terp_training.sim.metrics import Trajectory, episode_metrics
from terp_training.sim.navigation import PHYSICS, NavigationSim, SimConfig
from terp_training.sim.perception import Perception
from terp_training.sim.task import Outcome, OutcomeDetector, Task, TaskParams, sample_task
from terp_training.sim.terrain import (
    CURB_HEIGHT_RANGE,
    FAMILIES,
    GAIN_RANGE,
    Terrain,
    TerrainFileError,
    TerrainParams,
)
from terp_training.sim.world import HuskyParams, HuskyState, HuskyWorld

CHASSIS_CLEARANCE = 0.136  # m, pybullet_data's husky.urdf (docs/sources.md)


def flat_with(profile, size: float = 24.0, resolution: float = 0.1) -> Terrain:
    """A terrain whose height depends on x only: heights = profile(x) [m]."""
    n = round(size / resolution) + 1
    x = np.linspace(-size / 2, size / 2, n)
    return Terrain(np.tile(profile(x), (n, 1)), resolution, (-size / 2, -size / 2), "test")


def drive(sim: NavigationSim, policy, max_steps: int = 600):
    step = sim.last
    for _ in range(max_steps):
        if sim.done:
            break
        step = sim.step(*policy(step))
    return step


def drive_straight(terrain: Terrain, physics: str = "pybullet") -> NavigationSim:
    """Drives at 0.5 m/s along +x from (-2, 0) towards (10, 0) until the episode ends."""
    sim = NavigationSim(SimConfig(physics=physics), perceive=False)
    sim.reset(np.random.default_rng(0), terrain=terrain, task=Task((-2.0, 0.0), 0.0, (10.0, 0.0)))
    drive(sim, lambda s: (0.5, 0.0), 300)
    return sim


def go_to_goal(step):
    return 0.5, float(np.clip(1.5 * step.alpha_goal, -0.4, 0.4))


# ---- terrains ----------------------------------------------------------------------------------
@pytest.mark.parametrize("family", FAMILIES)
def test_each_family_gain_lies_in_its_range(family):
    low, high = GAIN_RANGE[family]
    ground = TerrainParams(hazards=False)  # the gain is the ground's, hazards come on top
    gains = [Terrain.generate(family, seed, ground).elevation_gain for seed in range(12)]
    assert all(low - 1e-9 <= g <= high + 1e-9 for g in gains), gains
    assert np.ptp(gains) > 0 or family == "flat"  # seeds differ


def test_generation_is_seeded():
    a, b = Terrain.generate("high", 7), Terrain.generate("high", 7)
    np.testing.assert_array_equal(a.heights, b.heights)
    assert not np.array_equal(a.heights, Terrain.generate("high", 8).heights)


def test_high_terrain_has_regions_beyond_the_stability_limit_and_low_ground_has_none():
    steep = [np.mean(Terrain.generate("high", s).slope_deg() > 30) for s in range(6)]
    assert max(steep) > 0.01
    ground = TerrainParams(hazards=False)  # low's steep ground is its hazards' (test_tasks)
    assert all(Terrain.generate("low", s, ground).slope_deg().max() < 30 for s in range(6))


def test_curbs_are_taller_than_the_ground_clearance():
    for seed in range(8):
        t = Terrain.generate("curb", seed)
        ground = np.median(t.heights)
        raised = t.heights - ground
        assert raised.max() > CHASSIS_CLEARANCE
        # every raised region is a curb of the declared heights, not a ramp the robot can take
        assert CURB_HEIGHT_RANGE[0] <= raised.max() <= CURB_HEIGHT_RANGE[1] + 0.03
        assert 0.01 < np.mean(raised > CHASSIS_CLEARANCE) < 0.5


def test_height_lookup_is_bilinear_and_nan_outside():
    t = flat_with(lambda x: 0.5 * x + 1.0)
    assert t.height_at(2.0, 3.3) == pytest.approx(2.0)
    assert t.height_at(2.05, 0.0) == pytest.approx(2.025)
    assert math.isnan(float(t.height_at(100.0, 0.0)))


def test_terrain_file_round_trip(tmp_path):
    t = Terrain.generate("medium", 3)
    t.save(tmp_path / "dem.npz")
    back = Terrain.from_file(tmp_path / "dem.npz")
    np.testing.assert_allclose(back.heights, t.heights - t.heights.min())
    assert back.resolution == t.resolution
    np.save(tmp_path / "dem.npy", (t.heights * 100).astype(np.float32))  # centimetres
    scaled = Terrain.from_file(tmp_path / "dem.npy", resolution=0.2, z_scale=0.01)
    assert scaled.elevation_gain == pytest.approx(t.elevation_gain, rel=1e-5)


def test_corrupt_terrain_files_give_clear_errors(tmp_path):
    junk = tmp_path / "junk.npy"
    junk.write_bytes(b"\x93NUMPY this is not an array")
    with pytest.raises(TerrainFileError, match=r"junk\.npy: not a readable"):
        Terrain.from_file(junk, resolution=0.1)
    with pytest.raises(TerrainFileError, match="no such terrain file"):
        Terrain.from_file(tmp_path / "missing.npz")
    holes = np.ones((20, 20))
    holes[3, 4] = np.nan
    np.save(tmp_path / "holes.npy", holes)
    with pytest.raises(TerrainFileError, match="1 heights are NaN"):
        Terrain.from_file(tmp_path / "holes.npy", resolution=0.1)
    np.save(tmp_path / "line.npy", np.ones(30))
    with pytest.raises(TerrainFileError, match="2-D numeric"):
        Terrain.from_file(tmp_path / "line.npy", resolution=0.1)
    np.save(tmp_path / "nores.npy", np.ones((20, 20)))
    with pytest.raises(TerrainFileError, match="pass resolution"):
        Terrain.from_file(tmp_path / "nores.npy")
    np.savez(tmp_path / "two.npz", a=np.ones((20, 20)), b=np.ones((20, 20)))
    with pytest.raises(TerrainFileError, match="which array holds heights"):
        Terrain.from_file(tmp_path / "two.npz", resolution=0.1)


def test_unknown_family_and_bad_params_are_errors():
    with pytest.raises(ValueError, match="unknown terrain family"):
        Terrain.generate("swamp", 0)
    with pytest.raises(ValueError, match=r"HuskyParams.max_v = -1.0 m/s is outside"):
        HuskyParams(max_v=-1.0)
    with pytest.raises(KeyError, match="unknown TaskParams keys \\['goal_tol'\\]"):
        TaskParams.from_dict({"goal_tol": 1.0})
    with pytest.raises(TypeError, match="must be an integer"):
        LidarParams(rings=16.5)


# ---- tasks and outcomes --------------------------------------------------------------------------
@pytest.mark.parametrize("family", ["low", "high", "curb"])
def test_tasks_lie_on_stable_ground_at_the_asked_distance(family):
    params = TaskParams()
    for seed in range(5):
        t = Terrain.generate(family, seed)
        task = sample_task(t, np.random.default_rng(seed), params)
        assert params.min_goal_distance <= task.distance <= params.max_goal_distance
        mask = t.stable_mask(params.stable_slope, margin=params.edge_margin)
        for x, y in (task.start, task.goal):
            i = round((y - t.origin[1]) / t.resolution)
            j = round((x - t.origin[0]) / t.resolution)
            assert mask[i, j]


def state(t, x=0.0, y=0.0, roll=0.0, pitch=0.0, up_z=1.0):
    return HuskyState(t, x, y, 0.0, roll, pitch, 0.0, 0.0, 0.0, up_z)


def test_outcome_detector_causes():
    t = Terrain.generate("flat", 0)
    p = TaskParams(stuck_time=2.0, time_limit=5.0)
    d = OutcomeDetector(t, (5.0, 0.0), p)
    assert d.update(state(0.1), []) == (Outcome.RUNNING, "")
    assert d.update(state(0.2, roll=math.radians(31)), [])[0] is Outcome.UNSTABLE
    assert d.update(state(0.2, pitch=math.radians(-31)), [])[0] is Outcome.UNSTABLE
    assert d.update(state(0.2, up_z=-0.2), [])[0] is Outcome.FLIPPED
    assert d.update(state(0.2), ["terrain"]) == (Outcome.COLLISION, "chassis touched terrain")
    assert d.update(state(0.2, x=4.5), [])[0] is Outcome.SUCCESS
    assert d.update(state(0.2, x=19.9), [])[0] is Outcome.OFF_MAP
    # standing still for stuck_time is stuck; moving is not
    stuck = OutcomeDetector(t, (5.0, 0.0), p)
    outcomes = [stuck.update(state(0.1 * k, x=0.001 * k), [])[0] for k in range(1, 25)]
    assert outcomes[18] is Outcome.RUNNING and outcomes[-1] is Outcome.STUCK
    moving = OutcomeDetector(t, (50.0, 0.0), p)
    outcomes = [moving.update(state(0.1 * k, x=0.05 * k - 5), [])[0] for k in range(1, 52)]
    assert Outcome.STUCK not in outcomes and outcomes[-1] is Outcome.TIMEOUT


# ---- metrics -----------------------------------------------------------------------------------
def test_angles_of_floats_are_those_of_arrays():
    from terp_training.sim.metrics import goal_angle, wrap_angle

    rng = np.random.default_rng(0)
    x, y, gx, gy = rng.uniform(-20, 20, (4, 2000))
    yaw = rng.uniform(-7, 7, 2000)
    arrays = goal_angle(x, y, yaw, (gx, gy))
    floats = [
        goal_angle(*map(float, v), (float(a), float(b)))
        for *v, a, b in zip(x, y, yaw, gx, gy, strict=True)
    ]
    assert all(isinstance(f, float) for f in floats)
    # The wrap is subtraction and fmod, exact in IEEE arithmetic: bit for bit on any CPU.
    np.testing.assert_array_equal([wrap_angle(float(a)) for a in yaw], wrap_angle(yaw))
    # atan2 is not: libm's (the float path) and numpy's SIMD loop (AVX-512 dispatches its own)
    # may differ in the last bit or two, and the subtraction of yaw and the wrap round that at
    # the largest magnitude they pass through, |atan2 - yaw| + pi <= 2 pi + 7 rad. Allowed: 4 ulp
    # there (1.8e-15 rad each).
    np.testing.assert_allclose(floats, arrays, rtol=0, atol=4 * np.spacing(2 * math.pi + 7.0))
    assert -math.pi < min(floats) and max(floats) <= math.pi


def test_metrics_of_a_hand_made_trajectory():
    # Up a 1 m bump and down again along x, then turn towards the goal at (4, 3).
    tr = Trajectory(goal=(4.0, 3.0))
    poses = [  # t, x, y, z, yaw
        (0.0, 0.0, 0.0, 0.0, 0.0),
        (1.0, 1.0, 0.0, 0.5, 0.0),
        (2.0, 2.0, 0.0, 1.0, 0.0),
        (3.0, 3.0, 0.0, 0.2, math.pi / 2),
        (4.0, 4.0, 3.0, 0.2, math.pi / 2),
    ]
    for t, x, y, z, yaw in poses:
        tr.record(HuskyState(t, x, y, z, 0.1 * t, -0.05 * t, yaw, 0.5, 0.0, 1.0))
    m = episode_metrics(tr, start=(0.0, 0.0), outcome="success")
    assert m["ceg_m"] == pytest.approx(0.5 + 0.5 + 0.8 + 0.0)
    assert m["path_length_m"] == pytest.approx(3.0 + math.sqrt(10.0))
    assert m["normalized_length"] == pytest.approx((3.0 + math.sqrt(10.0)) / 5.0)
    alphas = [
        math.atan2(3, 4),
        math.atan2(3, 3),
        math.atan2(3, 2),
        abs(math.atan2(3, 1) - math.pi / 2),
        0.0,
    ]  # at the goal the angle is 0 by atan2
    alphas[-1] = abs(math.atan2(0.0, 0.0) - math.pi / 2)
    assert m["heading_deviation_rad"] == pytest.approx(sum(alphas))
    assert m["max_abs_roll_deg"] == pytest.approx(math.degrees(0.4))
    assert m["max_abs_pitch_deg"] == pytest.approx(math.degrees(0.2))
    assert m["time_to_goal_s"] == 4.0 and m["success"] and m["steps"] == 5
    failed = episode_metrics(tr, start=(0.0, 0.0), outcome="stuck", cause="x")
    assert math.isnan(failed["time_to_goal_s"]) and not failed["success"]


# ---- physics -----------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def world():
    w = HuskyWorld()
    yield w
    w.close()


def test_husky_tracks_commands_on_flat_ground(world):
    terrain = Terrain.generate("flat", 0)
    for v, omega in [(0.5, 0.0), (0.0, 0.3), (0.4, -0.2)]:
        world.reset(terrain, 0.0, 0.0, 0.0)
        world.command(v, omega)
        states = [world.step() for _ in range(30)][10:]
        assert np.mean([s.v for s in states]) == pytest.approx(v, abs=0.05)
        assert np.mean([s.omega for s in states]) == pytest.approx(
            omega, abs=0.2 * abs(omega) + 0.02
        )


def test_husky_on_a_diagonal_wheel_pair_still_turns_in_place(world):
    # A medium-elevation terrain (benchmark episode medium/1) where the Husky facing -x stands on
    # its front-left and rear-right wheels only; under Bullet's default cone friction it spun its
    # wheels without yawing at every one of these poses (dyaw ~1 deg in 2 s).
    terrain = Terrain.generate("medium", 2147504649)
    for x in (5.9, 6.1, 6.3):
        s0 = world.reset(terrain, x, 8.6, math.pi)
        world.command(0.0, 0.5)
        s = [world.step() for _ in range(20)][-1]
        turned = math.degrees((s.yaw - s0.yaw + math.pi) % (2 * math.pi) - math.pi)
        assert turned > 30.0, f"x={x}: turned {turned:.1f} deg for 0.5 rad/s over 2 s"


def test_pose_is_base_footprint_on_the_ground(world):
    terrain = flat_with(lambda x: 0.3 + 0.0 * x)
    s = world.reset(terrain, 1.0, 2.0, 0.5)
    assert (s.x, s.y, s.yaw) == pytest.approx((1.0, 2.0, 0.5), abs=0.02)
    assert s.z == pytest.approx(0.3, abs=0.02)


def test_lidar_points_lie_on_the_terrain_surface(world):
    terrain = Terrain.generate("high", 3)
    world.reset(terrain, 2.0, -3.0, 0.7)
    noise = 0.01
    scan = Vlp16(world, LidarParams(range_noise=noise, azimuth_samples=720))
    points = scan.scan(np.random.default_rng(0))
    assert len(points) > 2000
    error = points[:, 2] - terrain.height_at(points[:, 0], points[:, 1])
    # range noise projects onto z by at most its own size; triangles vs bilinear adds ~2 mm
    assert np.percentile(np.abs(error), 99) < 4 * noise + 0.005
    origin, rot = scan.sensor_origin()
    ranges = np.linalg.norm(points - origin, axis=1)
    # the same scan (same noise draws) in the robot frame maps back onto the world points
    base, _ = world.base_footprint()
    local = scan.scan(np.random.default_rng(0), frame="robot")
    np.testing.assert_allclose(local @ rot.T + base, points, atol=1e-9)
    with pytest.raises(ValueError, match="frame must be"):
        scan.scan(frame="map")
    assert ranges.min() >= scan.params.min_range - 4 * noise
    assert ranges.max() <= scan.params.max_range + 4 * noise


def test_planar_laser_sees_every_obstacle_around_the_moving_robot():
    # Eight cylinders 2 m around a Husky driving on flat ground: every scan of the DWA-RL laser
    # ring hits each of them and never the robot. (At 0.35 m the ring started inside the
    # chassis' collision box: a third to two thirds of its rays hit the robot, some scans none
    # of the obstacles.)
    w = HuskyWorld()
    try:
        w.reset(Terrain.generate("flat", 0), 0.0, 0.0, 0.0)
        angles = np.arange(8) * math.pi / 4
        centres = 2.0 * np.stack([np.cos(angles), np.sin(angles)], axis=1)
        for x, y in centres:
            w.add_obstacle(x, y, 0.3, 1.0)
        laser = Vlp16(w, LidarParams())
        w.command(0.3, 0.2)
        for _ in range(20):
            w.step()
            ranges, points = laser.planar_scan()
            assert len(points) == np.count_nonzero(ranges < 8.0)
            pos, _ = w.base_footprint()
            seen = np.arctan2(*(points - pos[:2]).T[::-1])
            for b in np.arctan2(*(centres - pos[:2]).T[::-1]):
                gap = np.abs((seen - b + math.pi) % (2 * math.pi) - math.pi)
                assert gap.min() < 0.1, f"no hit within 6 deg of the obstacle at {b:.2f} rad"
            origin = pos + np.array([0.0, 0.0, 0.5])
            dirs = np.stack([np.cos(seen), np.sin(seen), np.zeros_like(seen)], axis=1)
            hits = w.client.rayTestBatch(
                np.broadcast_to(origin, dirs.shape).tolist(), (origin + 8.0 * dirs).tolist()
            )
            assert all(h[0] != w.robot for h in hits)
    finally:
        w.close()


def assert_same_hits(world, origin, dirs, hit, ranges, ref_hit, ref_ranges):
    """`hit`/`ranges` (the ray scene) against pybullet's `ref_hit`/`ref_ranges`. The same ranges
    (to 1 cm: Bullet's convex ray test stops 2-5 mm short of a cylinder), except: where the
    scene's hit comes first (or only the scene hits), pybullet must find the same point when
    the ray starts 1 m before it (its long-ray heightfield test misses rays that graze a crest
    by millimetres); where pybullet's comes first (or only pybullet hits), rays that graze a
    cylinder's silhouette (Bullet's cylinder is ~1 mm wider), at most one in 1 000."""
    same = np.abs(ranges - ref_ranges) < 0.01
    earlier = hit & ~same & (ranges < ref_ranges)
    assert np.count_nonzero(~same & ~earlier) <= max(1, len(hit) // 1000)
    for i in np.flatnonzero(earlier):
        start = origin + dirs[i] * (ranges[i] - 1.0)
        near = world.client.rayTest(start.tolist(), (start + 2.0 * dirs[i]).tolist())[0]
        assert near[0] >= 0 and 2.0 * near[2] == pytest.approx(1.0, abs=0.01), f"ray {i}"


def test_large_scans_are_batched_within_the_ray_limit(world):
    # pybullet (the reference ray test) answers at most 16 383 rays per call.
    world.reset(Terrain.generate("low", 1), 0.0, 0.0, 0.0)
    big = Vlp16(world, LidarParams(azimuth_samples=1200, range_noise=0.0))  # 19 200 rays
    assert big.params.num_rays > 16383
    origin, rot = big.sensor_origin()
    dirs = (big._directions @ rot.T)[::-1]  # the lowest rings last: past the first call's rays
    ref_hit, ref_ranges = big._cast_pybullet(origin, dirs, big.params.max_range)
    assert len(ref_hit) == 19200 and ref_hit[16383:].all()
    hit, ranges = big._cast(origin, dirs, big.params.max_range)
    assert_same_hits(world, origin, dirs, hit, ranges, ref_hit, ref_ranges)
    half = Vlp16(world, LidarParams(azimuth_samples=600, range_noise=0.0)).scan()
    assert len(big.scan()) == pytest.approx(2 * len(half), rel=0.05)


@pytest.mark.parametrize("family", ["low", "medium", "high", "curb"])
def test_the_ray_scene_sees_what_pybullet_sees(family):
    # The LiDAR's rays go through the core's HeightfieldScene, not pybullet: on every family's
    # terrain, with obstacles standing and moved, the same rays hit at the same range
    # (assert_same_hits says what may differ and why).
    w = HuskyWorld()
    try:
        w.reset(Terrain.generate(family, 11), 0.0, 0.0, 0.3)
        bodies = [w.add_obstacle(x, y, 0.4, 1.2) for x, y in ((3.0, 1.0), (-2.0, 4.0), (6, -5))]
        scan = Vlp16(w, LidarParams(azimuth_samples=720))
        for k in range(3):
            w.command(0.5, 0.3)
            for _ in range(5):
                w.step()
            w.move_obstacle(bodies[k], 1.5 + k, -2.0 + k)
            origin, rot = scan.sensor_origin()
            dirs = scan._directions @ rot.T
            hit, ranges = scan._cast(origin, dirs, 20.0)
            ref_hit, ref_ranges = scan._cast_pybullet(origin, dirs, 20.0)
            assert_same_hits(w, origin, dirs, hit, ranges, ref_hit, ref_ranges)
        # The obstacles are in the scene: a ray towards a moved one stops at its surface.
        x, y = 1.5 + 2, -2.0 + 2
        origin, _ = scan.sensor_origin()
        towards = np.array([[x - origin[0], y - origin[1], 0.0]])
        towards /= np.linalg.norm(towards)
        hit, ranges = scan._cast(origin, towards, 20.0)
        distance = math.hypot(x - origin[0], y - origin[1]) - 0.4
        assert hit[0] and ranges[0] == pytest.approx(distance, abs=0.02)
    finally:
        w.close()


def test_ground_truth_map_agrees_with_the_lidar_map():
    sim = NavigationSim(SimConfig(perception="lidar"))
    sim.reset(np.random.default_rng(4), family="medium")
    for _ in range(15):
        step = sim.step(0.4, 0.0)
    lidar = step.frame
    truth = Perception(sim.world, "ground_truth").update(step.state)
    seen = lidar.observed
    assert seen.mean() > 0.3
    diff = np.abs(lidar.elevation - truth.elevation)[seen]
    assert np.median(diff) < 0.05 and np.percentile(diff, 90) < 0.15
    # Column spans (the face rule, max_face) come from the OctoMap's columns: the LiDAR map has
    # them where it measured, the ground-truth map, handed in from E onwards, none.
    span = lidar.column_span
    assert span.shape == seen.shape and (span >= 0).all() and (span[~seen] == 0).all()
    assert (span[seen] > 0).any()
    assert truth.column_span.size == 0
    sim.close()


@pytest.mark.parametrize("physics", PHYSICS)
def test_driving_up_a_steep_slope_ends_in_a_stability_failure(physics):
    # A 34 deg incline entered through a smooth (hyperbolic) transition ~2 m long, so the
    # bumper does not hit the foot of the slope.
    slope = math.tan(math.radians(34))
    ramp = flat_with(lambda x: slope * (np.hypot(x - 2.0, 1.0) + (x - 2.0)) / 2)
    sim = drive_straight(ramp, physics)
    assert sim.outcome is Outcome.UNSTABLE, sim.cause
    assert "pitch" in sim.cause
    assert sim.metrics()["max_abs_pitch_deg"] > 30


@pytest.mark.parametrize("physics", PHYSICS)
def test_driving_into_a_curb_is_a_collision(physics):
    sim = drive_straight(flat_with(lambda x: np.where(x > 2.0, 0.25, 0.0)), physics)
    assert sim.outcome is Outcome.COLLISION, sim.cause
    assert "terrain" in sim.cause


@pytest.mark.parametrize("physics", PHYSICS)
def test_driving_on_flat_ground_reaches_the_goal(physics):
    sim = NavigationSim(SimConfig(families=("flat",), physics=physics), perceive=False)
    sim.reset(np.random.default_rng(0), task=Task((-6.0, -2.0), 0.3, (6.0, 3.0)))
    drive(sim, go_to_goal)
    assert sim.outcome is Outcome.SUCCESS, sim.cause
    m = sim.metrics()
    assert m["normalized_length"] == pytest.approx(1.0, abs=0.1)
    assert m["ceg_m"] < 0.1 and m["max_abs_pitch_deg"] < 5


@pytest.mark.parametrize("physics", PHYSICS)
def test_driving_into_a_standing_cylinder_is_a_collision_with_it(physics):
    from terp_training.sim.navigation import ObstacleParams

    standing = ObstacleParams(count=1, min_speed=0.0, max_speed=0.0, sweep=0.5)
    config = SimConfig(families=("flat",), physics=physics, obstacles=standing)
    sim = NavigationSim(config, perceive=False)
    try:
        sim.reset(np.random.default_rng(0), task=Task((-6.0, 0.0), 0.0, (6.0, 0.0)))
        x_cylinder = float(sim.obstacle_positions()[0, 0])
        drive(sim, lambda s: (0.5, 0.0), 300)
        assert sim.outcome is Outcome.COLLISION, sim.cause
        assert "obstacle 0" in sim.cause
        # The bumper (0.50 m ahead of the centre) met the cylinder's face (0.30 m before it).
        assert sim.last.state.x == pytest.approx(x_cylinder - 0.8, abs=0.1)
    finally:
        sim.close()


def test_the_kinematic_world_stands_where_the_physics_settles():
    """Both worlds stand the Husky on a 15 deg side slope at rest: the kinematic one by its
    wheel contacts, pybullet after settling. Its pose and tilt agree within what the wheels'
    rounded contact (not a point under the axle) allows."""
    slope = math.tan(math.radians(15))
    hill = flat_with(lambda x: slope * x)
    states = {}
    for physics in PHYSICS:
        sim = NavigationSim(SimConfig(families=("flat",), physics=physics), perceive=False)
        try:
            states[physics] = sim.reset(
                np.random.default_rng(0), terrain=hill, task=Task((0.0, 0.0), math.pi / 2, (0, 8))
            ).state
        finally:
            sim.close()
    bullet, kinematic = states["pybullet"], states["kinematic"]
    assert kinematic.roll == pytest.approx(-math.radians(15), abs=1e-6)  # right side up: < 0
    assert kinematic.pitch == pytest.approx(0.0, abs=1e-6)
    assert math.degrees(abs(bullet.roll - kinematic.roll)) < 1.0
    assert math.degrees(abs(bullet.pitch - kinematic.pitch)) < 1.0
    assert bullet.z == pytest.approx(kinematic.z, abs=0.03)


def test_an_unknown_physics_or_task_draw_is_an_error():
    with pytest.raises(ValueError, match="physics must be one of"):
        SimConfig(physics="mujoco")
    with pytest.raises(ValueError, match="tasks must be one of"):
        SimConfig(tasks="hard")


def test_benchmark_task_draws_give_hazard_and_clear_lines_only():
    from terp_training.sim.straight_line import line_stats

    sim = NavigationSim(SimConfig(physics="kinematic", tasks="benchmark"), perceive=False)
    terrain = Terrain.generate("medium", 3)
    kinds, wanted = [], []
    for seed in range(16):
        sim.reset(np.random.default_rng(seed), terrain=terrain)
        kinds.append(line_stats(terrain, sim.task.start, sim.task.goal).kind)
        # The episode's first draw decides which kind it asks for, at even odds.
        wanted.append("hazard" if np.random.default_rng(seed).random() < 0.5 else "clear")
    assert kinds == wanted
    assert set(kinds) == {"hazard", "clear"}
    sim.reset(np.random.default_rng(0))  # a drawn terrain too
    assert line_stats(sim.terrain, sim.task.start, sim.task.goal).kind != "marginal"


def test_metrics_say_how_long_the_robot_was_told_to_stand_when_it_was_hit():
    from terp_training.sim.navigation import ObstacleParams

    walker = ObstacleParams(count=1, min_speed=0.5, max_speed=0.5)
    config = SimConfig(
        families=("flat",), physics="kinematic", task=TaskParams(goal_tolerance=0.2),
        obstacles=walker,
    )  # fmt: skip
    sim = NavigationSim(config, perceive=False)
    # The cylinder crosses the line 0.3-0.85 m ahead of a robot whose bumper reaches 0.5 m.
    sim.reset(np.random.default_rng(0), task=Task((-6.0, 0.0), 0.0, (-5.0, 0.0)))
    for _ in range(5):
        sim.step(0.1, 0.0)  # a creep of 5 cm first: the standing starts after it
    while not sim.done:
        sim.step(0.0, 0.0)
    assert sim.outcome is Outcome.COLLISION and "obstacle 0" in sim.cause, sim.cause
    m = sim.metrics()
    assert (m["final_v_cmd"], m["final_omega_cmd"]) == (0.0, 0.0)
    assert m["standing_s"] == pytest.approx(m["duration_s"] - 0.5, abs=1e-6)
    sim.reset(np.random.default_rng(0), task=Task((-6.0, 0.0), 0.0, (-5.0, 0.0)))
    sim.step(0.2, 0.1)
    assert sim.metrics()["standing_s"] == 0.0 and sim.metrics()["final_v_cmd"] == 0.2


def test_metrics_report_how_close_the_moving_obstacles_came():
    from terp_training.sim.navigation import ObstacleParams

    config = SimConfig(families=("flat",), obstacles=ObstacleParams(count=2))
    sim = NavigationSim(config, perceive=False)
    try:
        step = sim.reset(np.random.default_rng(3), task=Task((-6.0, -2.0), 0.3, (6.0, 3.0)))

        def gap() -> float:
            s = step.state
            d = np.hypot(*(sim.obstacle_positions() - (s.x, s.y)).T).min()
            return float(d) - config.obstacles.radius

        gaps = [gap()]
        for _ in range(40):  # standing: the cylinders walk across the line, the gap changes
            step = sim.step(0.0, 0.0)
            gaps.append(gap())
        assert max(gaps) - min(gaps) > 0.05, "the test needs obstacles that move"
        assert sim.metrics()["obstacle_gap_m"] == pytest.approx(min(gaps), abs=1e-9)
    finally:
        sim.close()
    clear = NavigationSim(SimConfig(families=("flat",)), perceive=False)
    try:
        clear.reset(np.random.default_rng(3), task=Task((-6.0, -2.0), 0.3, (6.0, 3.0)))
        clear.step(0.0, 0.0)
        assert "obstacle_gap_m" not in clear.metrics()  # no obstacles: no such metric
    finally:
        clear.close()


def _walk_past_a_wall(
    physics: str, tracking: bool, max_step: float | None = None
) -> tuple[list[list[bool]], list, int]:
    """The Husky drives towards a wall (1 m high, x = 8-8.3 m) on flat ground while a cylinder
    (0.3 m, 1 m high) walks across in front of it at x = 5.5 m, 0.5 m/s; each frame from the
    simulated VLP-16 through the cost-map core, stamped with the clock. Returns, per frame from
    the second on, whether each cell of the wall was lethal; the trail cells found lethal (the
    cells the cylinder's edge left more than a second ago, beyond the 1.5 m the step rule marks
    around any obstacle, from 2 s on); and how many trail cells were looked at. `max_step`
    replaces the cost-map's step height."""
    heights = np.zeros((400, 400))
    xs = np.arange(400) * 0.1 - 20.0
    heights[np.ix_(np.abs(xs) < 3.0, (xs >= 8.0) & (xs < 8.3))] = 1.0
    terrain = Terrain(heights, 0.1, (-20.0, -20.0))
    costmap = {} if tracking else {"motion_min_travel": 0.0}
    if max_step is not None:
        costmap["max_step"] = max_step
    config = SimConfig(families=("flat",), perception="lidar", physics=physics, costmap=costmap)
    sim = NavigationSim(config)
    wall: list[list[bool]] = []
    trail_lethal: list[tuple[int, float, float]] = []
    trail = 0
    try:
        sim.reset(np.random.default_rng(0), terrain=terrain, task=Task((0, 0), 0, (12, 0)))
        body = sim.world.add_obstacle(5.5, -4.0, 0.3, 1.0)
        for k in range(1, 90):
            cylinder_y = -4.0 + 0.05 * k
            sim.world.move_obstacle(body, 5.5, cylinder_y)
            step = sim.step(0.25, 0.0)
            frame, mapping = step.frame, sim.perception.mapping(step.state)
            n = frame.lethal.shape[0]

            def lethal(x, y, frame=frame, mapping=mapping, n=n):
                r, c = mapping.cell_of((x, y))
                return 0 <= r < n and 0 <= c < n and bool(frame.lethal[r, c])

            if k >= 10:
                wall.append([lethal(x, y) for x in (7.75, 8.15) for y in np.arange(-2.5, 2.6, 0.5)])
            if k >= 20:
                for y in np.arange(-3.5, cylinder_y - 0.3 - 1.5 - 0.25, 0.5):
                    for x in (5.0, 5.5, 6.0):
                        trail += 1
                        if lethal(x, y):
                            trail_lethal.append((k, x, y))
    finally:
        sim.close()
    return wall, trail_lethal, trail


@pytest.mark.parametrize("physics", PHYSICS)
def test_a_wall_stays_lethal_while_a_cylinder_walks_past_and_its_trail_leaves(physics):
    wall, trail_lethal, trail = _walk_past_a_wall(physics, tracking=True)
    kept_wall, _, _ = _walk_past_a_wall(physics, tracking=False)
    assert trail > 100
    assert not trail_lethal, f"{len(trail_lethal)} of {trail}, first {trail_lethal[:3]}"
    # Without tracking, what clearing leaves of the cylinder's foot (its lowest voxels) stays
    # behind as low one-cell bumps: at 0.13 m the step rule's slope allowance in OctoMap maps
    # (which counts a bump's far side as slope) lets them pass, at a lower max_step they are
    # steps. There tracking still frees the trail, and without it the trail stays: the test
    # can fail.
    _, strict_trail, strict = _walk_past_a_wall(physics, tracking=True, max_step=0.08)
    _, kept_trail, _ = _walk_past_a_wall(physics, tracking=False, max_step=0.08)
    assert not strict_trail, f"{len(strict_trail)} of {strict}, first {strict_trail[:3]}"
    assert len(kept_trail) > strict // 10, "without tracking the trail stays"
    # The wall is lethal wherever it is without tracking (its face, seen by a moving robot, is
    # not lethal in every cell of every frame, with or without).
    lost = [(k, i) for k, (a, b) in enumerate(zip(wall, kept_wall, strict=True))
            for i, (on, off) in enumerate(zip(a, b, strict=True)) if off and not on]  # fmt: skip
    assert sum(map(sum, kept_wall)) > 5 * len(kept_wall)
    assert not lost, f"wall cells (frame, cell) lethal only without tracking: {lost[:5]}"
