"""The Gymnasium envs: API conformance, determinism, observations and rewards."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import terp_training.envs  # noqa: F401  (registers the envs)
from terp_training import core
from terp_training.envs.attn_drl import TerpAttnDrlEnv
from terp_training.envs.dwa_rl import TerpDwaRlEnv
from terp_training.train.heldout import HeldOutEpisode, reset_held_out

ENV_IDS = ["TerpAttnDRL-v0", "TerpDwaRL-v0"]


@pytest.mark.parametrize("physics", ["pybullet", "kinematic"])
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_check_env(env_id, physics):
    env = gym.make(env_id, sim={"physics": physics}).unwrapped
    check_env(env, skip_render_check=True)
    env.close()


def test_attn_drl_observation_does_not_read_the_costmaps_memory():
    """The env keeps no memory of the ground seen (the planner's, not the actor's): the
    observations are those of an env that keeps one."""
    actions = [np.array([0.6, 0.3 * math.sin(k / 3)], np.float32) for k in range(30)]
    plain = TerpAttnDrlEnv(sim={"physics": "kinematic"})
    assert plain.config.costmap["memory_extent"] == 0.0
    remembering = TerpAttnDrlEnv(
        sim={"physics": "kinematic", "costmap": {**plain.config.costmap, "memory_extent": 200.0}}
    )
    assert_same(rollout(plain, 5, actions), rollout(remembering, 5, actions))


def rollout(env, seed: int, actions) -> list:
    obs, _ = env.reset(seed=seed)
    out = [obs]
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(a)
        out.append((obs, reward, info["d_goal"]))
        if terminated or truncated:
            break
    return out


def assert_same(a, b):
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        if isinstance(x, tuple):
            x_obs, y_obs = x[0], y[0]
            assert x[1:] == y[1:]
        else:
            x_obs, y_obs = x, y
        if isinstance(x_obs, dict):
            for k in x_obs:
                np.testing.assert_array_equal(x_obs[k], y_obs[k])
        else:
            np.testing.assert_array_equal(x_obs, y_obs)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_same_seed_and_actions_give_the_same_rollout(env_id):
    env = gym.make(env_id).unwrapped
    rng = np.random.default_rng(0)
    actions = [env.action_space.sample() for _ in range(25)]
    if env_id == "TerpDwaRL-v0":
        actions = [int(x) for x in rng.integers(0, env.action_space.n, 25)]
    a = rollout(env, 11, actions)
    b = rollout(env, 11, actions)
    assert_same(a, b)
    c = rollout(env, 12, actions)
    assert not np.array_equal(
        np.asarray(c[0]["vector"] if isinstance(c[0], dict) else c[0]),
        np.asarray(a[0]["vector"] if isinstance(a[0], dict) else a[0]),
    )
    env.close()


def test_attn_drl_observation_is_the_cost_map_cores_frame():
    env = TerpAttnDrlEnv(families="medium")
    obs, _ = env.reset(seed=5)
    frame = env.sim.last.frame
    np.testing.assert_array_equal(obs["elevation"][0], frame.normalized_elevation)
    np.testing.assert_allclose(obs["vector"][5:], frame.heading_gradient, rtol=1e-6)
    s = env.sim.last.state
    assert obs["vector"][0] == pytest.approx(env.sim.last.d_goal, rel=1e-6)
    assert obs["vector"][3:5] == pytest.approx([abs(s.roll), abs(s.pitch)], abs=1e-6)
    assert obs["vector"].shape == (25,) and obs["elevation"].shape == (1, 40, 40)
    env.close()


def test_attn_drl_action_scaling_and_reward_match_the_paper():
    env = TerpAttnDrlEnv(families="low")
    assert env.action_to_command([-1, 0]) == pytest.approx((0.0, 0.0))
    assert env.action_to_command([1, -1]) == pytest.approx((0.65, -0.4))
    assert env.action_to_command([0, 0.5]) == pytest.approx((0.325, 0.2))
    for action in ([-1, 0], [1, -1], [0.3, 0.7]):  # the params' inverse undoes the scaling
        back = env.reward_params.command_to_action(*env.action_to_command(action))
        np.testing.assert_allclose(back, action, atol=1e-6)
    env.reset(seed=2)
    before = env.sim.last
    _, reward, *_ = env.step(np.array([0.6, 0.1], np.float32))
    after = env.sim.last
    h = np.asarray(after.frame.heading_gradient)
    w = 1.0 - 0.05 * np.arange(20)
    expected = (
        6000 * (before.d_goal - after.d_goal)
        + 45 * (math.cos(after.state.roll) ** 2 + math.cos(after.state.pitch) ** 2)
        - 0.4 * abs(math.degrees(after.alpha_goal))
        - 2.2 * float(w @ h)
    ) / 5
    assert reward == pytest.approx(expected, rel=1e-9)
    env.close()


def test_attn_drl_failure_penalty_and_timeout_truncation():
    env = TerpAttnDrlEnv(families="flat", sim={"task.time_limit": 1.0})
    env.reset(seed=0)
    for _ in range(20):
        _, _, terminated, truncated, info = env.step(np.array([-1.0, 0.0], np.float32))
        if terminated or truncated:
            break
    assert truncated and not terminated and info["outcome"] == "timeout"
    assert "metrics" in info and info["metrics"]["outcome"] == "timeout"
    env.close()


def test_dwa_rl_observation_comes_from_the_planner_core():
    env = TerpDwaRlEnv()
    obs, info = env.reset(seed=3)
    assert obs.shape == (144, 10, core.OBSERVATION_FEATURES) and env.action_space.n == 144
    window = env._window
    # rows sorted by total cost, (v, omega) of each row are the core's samples in that order
    order = np.asarray(window["order"])
    np.testing.assert_allclose(obs[:, 0, :2], np.asarray(window["samples"])[order], rtol=1e-6)
    # info["classic"] is the row of the classic DWA choice: the cheapest feasible row
    total = np.where(np.asarray(window["feasible"]), np.asarray(window["total"]), np.inf)
    assert info["classic"] == int(np.argmin(total))
    # the classic DWA's choice, taken as an action, commands the classic sample
    _, _, _, _, step_info = env.step(info["classic"])
    assert (step_info["v"], step_info["omega"]) == pytest.approx(
        tuple(np.asarray(window["samples"])[window["sample"]])
    )
    with pytest.raises(ValueError, match="action must be in"):
        env.step(144)
    env.close()


def test_dwa_rl_env_executes_what_the_deployed_stage_would():
    env = TerpDwaRlEnv()
    obs, _ = env.reset(seed=3)
    assert obs[:, :, 2].min() >= 0.0 and obs[:, :, 2].max() <= 1.0  # obstacle proximity
    window = env._window
    order, samples = np.asarray(window["order"]), np.asarray(window["samples"])
    # an infeasible row is replaced by the first feasible one (the core's executed_row)
    feasible = np.zeros(len(order), bool)
    feasible[[5, 9]] = True
    window["feasible"] = feasible
    _, _, _, _, info = env.step(0)
    assert info["executed"] == 5
    assert (info["v"], info["omega"]) == pytest.approx(tuple(samples[order[5]]))
    # nothing feasible: the stage's stop, whatever the action
    env._window["feasible"] = np.zeros(len(order), bool)
    _, _, _, _, info = env.step(7)
    assert info["executed"] == -1 and (info["v"], info["omega"]) == (0.0, 0.0)
    env.close()


def test_dwa_rl_obstacles_move_and_are_seen():
    env = TerpDwaRlEnv(sim={"obstacles.count": 3})
    env.reset(seed=1)
    before = env.sim.obstacle_positions().copy()
    for _ in range(5):
        env.step(0)
    moved = np.linalg.norm(env.sim.obstacle_positions() - before, axis=1)
    assert np.all(moved > 0.05)
    assert len(env._frames) == 6  # one laser frame per step, newest first
    env.close()


def drive(env, seed: int, pick) -> str:
    """One episode of TerpDwaRL-v0 with `pick(info)` choosing the row; its outcome."""
    _, info = reset_held_out(env, HeldOutEpisode("flat", seed))
    done = False
    while not done:
        _, _, terminated, truncated, info = env.step(pick(info))
        done = terminated or truncated
    return info["outcome"]


@pytest.mark.slow
def test_dwa_rl_teacher_foresees_an_obstacle_the_classic_choice_runs_into():
    """Held-out card episode 5: an obstacle crosses from the side; the classic choice stops in
    its lane and is hit, the teacher (true velocities, 3 s ahead) lets it pass."""
    env = TerpDwaRlEnv(teacher={})
    seed = 2**31 + 500 + 5
    assert drive(env, seed, lambda info: max(info["classic"], 0)) == "collision"
    assert drive(env, seed, lambda info: info["teacher"]) == "success"
    env.close()


def test_dwa_rl_teacher_row_is_a_row_of_the_window_and_needs_a_teacher():
    env = TerpDwaRlEnv(teacher={"horizon": 2.0, "margin": 0.5})
    _, info = env.reset(seed=3)
    assert 0 <= info["teacher"] < env.action_space.n
    for _ in range(30):
        _, _, _, _, info = env.step(info["teacher"])
        safe = info["teacher_safe"]
        assert safe.shape == (env.action_space.n,) and safe.dtype == bool
        if safe.any():  # the teacher's row is its first safe row
            assert info["teacher"] == int(np.argmax(safe))
    env.close()
    plain = TerpDwaRlEnv()
    _, info = plain.reset(seed=3)
    assert "teacher" not in info
    with pytest.raises(RuntimeError, match="without a teacher"):
        plain.teacher_choice()
    plain.close()
    with pytest.raises(ValueError, match="horizon"):
        TerpDwaRlEnv(teacher={"horizon": 0.0})


def test_unknown_sim_settings_are_errors():
    with pytest.raises(KeyError, match="unknown sim setting"):
        TerpAttnDrlEnv(sim={"gravity": 3})
    with pytest.raises(KeyError, match="unknown task settings"):
        TerpAttnDrlEnv(sim={"task.goal_tol": 3})
    with pytest.raises(ValueError, match="families"):
        TerpAttnDrlEnv(families="swamp")
