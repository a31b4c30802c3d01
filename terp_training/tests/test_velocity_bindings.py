"""The DWA-RL velocity stage and the local planner through the bindings, with property tests."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from terp_training import core
from terp_training.gridio import load_grid

N = 40
RES = 0.5
DEFAULTS = core.default_planner_params()
V_MAX, W_MAX = DEFAULTS["max_v"], DEFAULTS["max_omega"]
DV = DEFAULTS["acc_v"] * DEFAULTS["control_period"]
DW = DEFAULTS["acc_omega"] * DEFAULTS["control_period"]


def random_map(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    cost = rng.uniform(0, 80, size=(N, N)).astype(np.float32)
    lethal = np.zeros((N, N), bool)
    for _ in range(int(rng.integers(0, 6))):
        r, c = rng.integers(0, N, size=2)
        radius = rng.uniform(1, 6)
        rows, cols = np.ogrid[:N, :N]
        lethal |= (rows - r) ** 2 + (cols - c) ** 2 < radius**2
    lethal[N // 2 - 1 : N // 2 + 2, N // 2 - 1 : N // 2 + 2] = False  # the robot's own cells
    return cost, lethal


@settings(max_examples=2000, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    seed=st.integers(0, 2**32 - 1),
    v=st.floats(0.0, V_MAX),
    omega=st.floats(-W_MAX, W_MAX),
    yaw=st.floats(-np.pi, np.pi),
    obstacles=st.integers(0, 3),
)
def test_commands_stay_in_the_window_and_out_of_lethal_cells(seed, v, omega, yaw, obstacles):
    rng = np.random.default_rng(seed)
    cost, lethal = random_map(rng)
    mapping = core.CellMapping.heading_aligned(N, RES, 0.0, 0.0, yaw)
    frames = [rng.uniform(-6, 6, size=(int(rng.integers(1, 30)), 2)) for _ in range(obstacles)]
    waypoint = rng.uniform(-5, 5, size=2)
    cmd = STAGE.compute((0.0, 0.0, yaw, v, omega), cost, lethal, mapping, waypoint, None, frames)
    assert np.isfinite(cmd["v"]) and np.isfinite(cmd["omega"])
    assert np.isfinite(cmd["observation"]).all()
    # Every sample lies in the dynamic window, whether or not any is feasible.
    samples = core.dynamic_window_samples(v, omega)
    assert np.all(samples[:, 0] >= max(0.0, v - DV) - 1e-12)
    assert np.all(samples[:, 0] <= min(V_MAX, v + DV) + 1e-12)
    assert np.all(np.abs(samples[:, 1] - np.clip(omega, -W_MAX, W_MAX)) <= DW + 1e-12)
    # Every row the stage calls feasible (rows are the samples in cmd["order"]) keeps its
    # rollout on the map, out of lethal cells and clear of the newest obstacle frame, whether
    # or not any row is feasible (the stage refuses more: tilt, the footprint).
    for row in np.flatnonzero(cmd["feasible"]):
        rollout = cmd["trajectories"][cmd["order"][row]]
        assert safe(rollout, mapping, lethal, frames), f"feasible row {row} is unsafe"
    if cmd["status"] != "ok":
        # Standing still is right only when every sample's rollout is refused.
        assert cmd["status"] == "no_feasible_sample" and (cmd["v"], cmd["omega"]) == (0.0, 0.0)
        assert not cmd["feasible"].any()
        return
    row = int(np.flatnonzero(cmd["order"] == cmd["sample"])[0])
    assert cmd["feasible"][row], "the command is an infeasible sample"
    np.testing.assert_allclose((cmd["v"], cmd["omega"]), samples[cmd["sample"]], atol=1e-12)


def safe(rollout: np.ndarray, mapping, lethal: np.ndarray, frames: list[np.ndarray]) -> bool:
    """Whether a rollout's poses (x, y, yaw) stay on the map, out of lethal cells, and at least
    the robot's radius from every point of the newest obstacle frame."""
    for x, y, _ in rollout:
        r, c = mapping.cell_of((x, y))
        if not (0 <= r < N and 0 <= c < N) or lethal[r, c]:
            return False
    if frames:
        gaps = np.linalg.norm(rollout[:, None, :2] - frames[0][None, :, :], axis=2)
        return bool(gaps.min() >= DEFAULTS["robot_radius"])
    return True


STAGE = core.VelocityStage()


def test_observation_is_sorted_normalised_and_classic_takes_the_first_feasible_row():
    rng = np.random.default_rng(4)
    cost, lethal = random_map(rng)
    mapping = core.CellMapping.heading_aligned(N, RES)
    frames = [rng.uniform(-4, 4, size=(20, 2)) for _ in range(10)]
    cmd = STAGE.compute((0.0, 0.0, 0.0, 0.3, 0.0), cost, lethal, mapping, (5.0, 1.0), None, frames)
    obs = cmd["observation"]
    assert obs.shape == (144, 10, core.OBSERVATION_FEATURES) and obs.dtype == np.float32
    assert np.all(np.diff(cmd["total"]) >= 0), "rows sorted by the newest frame's total cost"
    assert obs[:, :, 2].max() == pytest.approx(1.0) and obs[:, :, 3].max() == pytest.approx(1.0)
    samples = core.dynamic_window_samples(0.3, 0.0)
    np.testing.assert_allclose(obs[:, 0, :2], samples[cmd["order"]], atol=1e-6)
    first_feasible = int(np.argmax(cmd["feasible"]))
    assert cmd["sample"] == cmd["order"][first_feasible]


def test_predicted_proximity_follows_the_estimated_motion():
    # A 0.3 m-wide obstacle 2 m ahead-right walks left at 0.4 m/s (frames 0.1 s apart, newest
    # first): the core estimates that velocity, and the predicted proximity (channel 4) of the
    # straight rows exceeds what the same obstacle standing still gives.
    blob = np.array([[0.0, 0.0], [0.1, 0.05], [0.0, 0.15]])
    frames = [blob + np.array([2.0, -1.6 - 0.04 * j]) for j in range(10)]
    velocity = core.estimate_motion(frames[0], frames[9], 0.9)
    np.testing.assert_allclose(velocity, np.tile([0.0, 0.4], (3, 1)), atol=1e-9)
    assert not core.estimate_motion(frames[0], frames[9], 0.9, {"max_obstacle_speed": 0.01}).any()
    with pytest.raises(ValueError, match="cluster_gap"):
        core.estimate_motion(frames[0], frames[9], 0.9, {"cluster_gap": -1.0})
    cost = np.zeros((N, N), np.float32)
    lethal = np.zeros((N, N), bool)
    mapping = core.CellMapping.heading_aligned(N, RES)
    state, goal = (0.0, 0.0, 0.0, 0.5, 0.0), (8.0, 0.0)
    moving = STAGE.compute(state, cost, lethal, mapping, goal, None, frames)["observation"]
    still = STAGE.compute(state, cost, lethal, mapping, goal, None, [frames[0]] * 10)
    straight = np.abs(moving[:, 0, 1]) < 0.05
    assert straight.any()
    assert np.all(moving[straight, 0, 4] > still["observation"][straight, 0, 4] + 0.2)
    np.testing.assert_array_equal(moving[:, :, 4], moving[:, :1, 4].repeat(10, axis=1))


def test_torchscript_policy_is_obeyed_through_the_bindings(fixtures):
    logits_of = load_grid(fixtures / "policy_fixture.golden_output.txt")
    assert logits_of.shape == (144,)
    stage = core.VelocityStage(policy=fixtures / "policy_fixture.pt")
    assert "policy_fixture.pt" in stage.policy_description
    cost = np.zeros((N, N), np.float32)
    lethal = np.zeros((N, N), bool)
    mapping = core.CellMapping.heading_aligned(N, RES)
    # A lethal block ahead-right: the rows turning right are infeasible, the others are not.
    for r, c in np.ndindex(N, N):
        x, y = mapping.centre_of(r, c)
        lethal[r, c] = 0.6 < x < 3.0 and -3.0 < y < -0.3
    cmd = stage.compute((0.0, 0.0, 0.0, 0.3, 0.0), cost, lethal, mapping, (5.0, 0.0))
    assert cmd["status"] == "ok"
    feasible = np.asarray(cmd["feasible"], bool)
    assert 0 < feasible.sum() < 144, "the scene must leave some rows infeasible"
    # The card's and training's rule (models.dwa_rl.deployed_action) on the file's own logits
    # picks the row the deployed stage executed.
    from terp_training.export import load_torchscript
    from terp_training.models.dwa_rl import deployed_action

    module = load_torchscript(fixtures / "policy_fixture.pt")
    import torch

    with torch.inference_mode():
        logits = module(torch.from_numpy(cmd["observation"])[None])[0].numpy()
    row = deployed_action(logits, feasible)
    assert feasible[row] and logits[row] == logits[feasible].max()
    assert cmd["sample"] == cmd["order"][row]
    assert core.best_feasible_row(logits, np.zeros(144, bool)) == -1
    with pytest.raises(ValueError, match="one length"):
        core.best_feasible_row(logits, feasible[:10])
    with pytest.raises(
        core.ModelLoadError, match=r"missing\.pt' does not exist.*\(1, 144, 10, 5\)"
    ):
        core.VelocityStage(policy=fixtures / "missing.pt")


def test_local_planner_reaches_a_goal_around_a_lethal_disc():
    cost = np.full((80, 80), 10.0, np.float32)
    rows, cols = np.ogrid[:80, :80]
    mapping = core.CellMapping.world_aligned(-10.0, -20.0, RES)
    # world (x, y) of cell (r, c): (-10 + (c + .5) RES, -20 + (r + .5) RES)
    x, y = -10 + (cols + 0.5) * RES, -20 + (rows + 0.5) * RES
    lethal = np.hypot(x - 10.0, y - 0.3) < 3.0
    planner = core.LocalPlanner()
    planner.set_goal((20.0, 0.0))
    state = np.zeros(5)
    for _ in range(1500):
        out = planner.compute_velocity(cost, lethal, mapping, 1, tuple(state))
        if out["status"] == "goal_reached":
            break
        assert out["status"] == "moving", out["message"]
        v, w = out["v"], out["omega"]
        state[2] += w * 0.1
        state[0] += v * 0.1 * np.cos(state[2])
        state[1] += v * 0.1 * np.sin(state[2])
        state[3:] = v, w
        r, c = mapping.cell_of((state[0], state[1]))
        assert not lethal[r, c]
    assert out["status"] == "goal_reached"
    assert planner.goal_reached(tuple(state))


def test_elevation_makes_a_side_slope_infeasible_and_must_match_the_map():
    """The tilt critic through the bindings: driving up a 28 deg rise pitches beyond max_pitch -
    tilt_margin (25 deg); with the limits at 90 deg, or without the elevation, all is feasible;
    a robot already standing at 28 deg keeps its way along the slope."""
    cost = np.zeros((N, N), np.float32)
    lethal = np.zeros((N, N), bool)
    mapping = core.CellMapping.heading_aligned(N, RES)
    centres = mapping.centres(N, N)  # (N, N, 2) [m]
    ramp = np.maximum(centres[..., 1] - 1.0, 0.0)  # flat to 1 m to the left, then rising
    elevation = (np.tan(np.radians(28.0)) * ramp).astype(np.float32)
    state = (0.0, 1.5, 0.0, 0.3, 0.0)  # on the slope, facing along its contour lines
    blind = STAGE.compute(state, cost, lethal, mapping, (4.0, 1.5))
    assert blind["feasible"].all()
    judged = STAGE.compute(state, cost, lethal, mapping, (4.0, 1.5), elevation=elevation)
    assert judged["status"] == "ok", "standing at 28 deg, the limit is its present roll"
    flat = STAGE.compute((0.0, -2.0, 0.0, 0.3, 0.0), cost, lethal, mapping, (4.0, 1.5),
                         elevation=elevation)  # fmt: skip
    assert flat["feasible"].all(), "the flat ground to the right is all feasible"
    ahead = (np.tan(np.radians(28.0)) * np.maximum(centres[..., 0] - 0.5, 0.0)).astype(np.float32)
    start = (0.0, 0.0, 0.0, 0.6, 0.0)  # on flat ground, 0.5 m before a 28 deg rise
    onto = STAGE.compute(start, cost, lethal, mapping, (4.0, 0.0), elevation=ahead)
    assert not onto["feasible"].all(), "driving up it pitches beyond 25 deg"
    loose = core.VelocityStage({"max_roll": 90.0, "max_pitch": 90.0})
    free = loose.compute(start, cost, lethal, mapping, (4.0, 0.0), elevation=ahead)
    assert free["feasible"].all()
    small = np.zeros((3, 3), np.float32)
    with pytest.raises(ValueError, match=r"the elevation is 3 x 3, the cost 40 x 40"):
        STAGE.compute(state, cost, lethal, mapping, (4.0, 1.5), elevation=small)


def test_the_tilt_is_judged_on_measured_ground_only():
    """The observed mask through the bindings: a 28 deg rise that was never measured (the fill
    made it) is not judged, unless tilt_observed_only is off; a mask without an elevation, or of
    another shape, is refused."""
    cost = np.zeros((N, N), np.float32)
    lethal = np.zeros((N, N), bool)
    mapping = core.CellMapping.heading_aligned(N, RES)
    centres = mapping.centres(N, N)
    ahead = (np.tan(np.radians(28.0)) * np.maximum(centres[..., 0] - 0.5, 0.0)).astype(np.float32)
    observed = centres[..., 0] < 0.5  # the rise itself unmeasured
    start = (0.0, 0.0, 0.0, 0.6, 0.0)
    args = (start, cost, lethal, mapping, (4.0, 0.0))
    measured = STAGE.compute(*args, elevation=ahead, observed=observed)
    assert measured["feasible"].all(), "no rollout is refused on filled-in ground"
    reads_all = core.VelocityStage({"tilt_observed_only": False})
    assert not reads_all.compute(*args, elevation=ahead, observed=observed)["feasible"].all()
    seen = STAGE.compute(*args, elevation=ahead, observed=np.ones((N, N), bool))
    assert not seen["feasible"].all(), "measured, the rise is refused as before"
    with pytest.raises(ValueError, match="observed mask came without an elevation"):
        STAGE.compute(*args, observed=observed)
    with pytest.raises(ValueError, match="observed"):
        STAGE.compute(*args, elevation=ahead, observed=np.ones((3, 3), bool))


def test_step_cells_mark_a_kerb_not_a_slope():
    seen = np.ones((N, N), bool)
    slope = np.tile((np.arange(N) * RES * np.tan(np.radians(30.0)))[:, None], (1, N))
    assert not core.step_cells(slope.astype(np.float32), seen, 0.13).any()
    kerb = np.zeros((N, N), np.float32)
    kerb[:, N // 2 :] = 0.2
    steps = core.step_cells(kerb, seen, 0.13)
    assert steps[:, N // 2 - 1 : N // 2 + 1].all() and steps.sum() == 2 * N
    frame = core.TerrainCostmap({"max_step": 0.13, "min_cost_span": 10.0}).compute_from_elevation(
        kerb, seen
    )
    assert frame.lethal[:, N // 2 - 1 : N // 2 + 1].all(), "lethal whatever the scaling"
    # A height 0.1 m short of its cell's top on the 30 deg slope, as a sparse OctoMap column's
    # can be: a step compared as exact, none with a 0.2 m column's diagonal of reach.
    low = slope.astype(np.float32)
    low[N // 2, N // 2] -= 0.1
    assert core.step_cells(low, seen, 0.13)[N // 2, N // 2]
    assert not core.step_cells(low, seen, 0.13, slope_reach=0.283, resolution=RES).any()
    assert (core.step_cells(kerb, seen, 0.13, slope_reach=0.283, resolution=RES) == steps).all()
    with pytest.raises(ValueError, match="slope_reach"):
        core.step_cells(low, seen, 0.13, slope_reach=0.283)


def test_bad_inputs_stop_with_a_status_or_raise_clearly():
    cost = np.zeros((N, N), np.float32)
    lethal = np.zeros((N, N), bool)
    mapping = core.CellMapping.heading_aligned(N, RES)
    nan = STAGE.compute((np.nan, 0, 0, 0, 0), cost, lethal, mapping, (1.0, 0.0))
    assert nan["status"] == "invalid_input" and (nan["v"], nan["omega"]) == (0.0, 0.0)
    outside = STAGE.compute((50.0, 0, 0, 0, 0), cost, lethal, mapping, (1.0, 0.0))
    assert outside["status"] == "invalid_input" and "outside" in outside["message"]
    with pytest.raises(ValueError, match=r"state must be \(x, y, yaw, v, omega\)"):
        STAGE.compute((0.0, 0.0), cost, lethal, mapping, (1.0, 0.0))
    with pytest.raises(ValueError, match=r"obstacle frame must have shape \(N, 2\)"):
        STAGE.compute((0, 0, 0, 0, 0), cost, lethal, mapping, (1.0, 0.0), None, [np.zeros((3, 3))])
    with pytest.raises(core.ParameterError, match="unknown parameter 'max_vel'"):
        core.VelocityStage({"max_vel": 1.0})
    planner = core.LocalPlanner()
    assert (
        planner.compute_velocity(cost, lethal, mapping, 0, (0, 0, 0, 0, 0))["status"] == "no_goal"
    )


def test_corrupt_or_mismatched_policy_files_fail_at_load(tmp_path, fixtures):
    corrupt = tmp_path / "policy.pt"
    corrupt.write_bytes(b"PK\x03\x04 truncated")
    with pytest.raises(core.ModelLoadError, match=r"policy\.pt' is not a loadable TorchScript"):
        core.VelocityStage(policy=corrupt)
    with pytest.raises(core.ModelLoadError, match=r"failed on a zero observation.*\(1, 144\)"):
        core.LocalPlanner(policy=fixtures / "attention_fixture.pt")
    # The fixture was exported for 10 frames: a stage with 5 frames must refuse it.
    with pytest.raises(core.ModelLoadError, match=r"policy_fixture\.pt"):
        core.VelocityStage({"obstacle_frames": 5}, policy=fixtures / "policy_fixture.pt")


def test_cell_coordinates_of_the_heading_aligned_grid():
    mapping = core.CellMapping.heading_aligned(40, 0.5, 1.0, 2.0, np.pi / 2)  # facing +y
    assert mapping.cell_coordinates((1.0, 5.0)) == pytest.approx((14.0, 20.0))  # 3 m ahead
    assert mapping.cell_coordinates((0.0, 2.0)) == pytest.approx((20.0, 18.0))  # 1 m left
    assert mapping.cell_coordinates((1.0, 30.0)) == pytest.approx((-36.0, 20.0))  # off the grid
    assert mapping.cell_coordinates(mapping.centre_of(7, 31)) == pytest.approx((7.0, 31.0))
