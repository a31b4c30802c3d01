"""The training envs for a TrainConfig: the simulator settings, one env, a vector of them."""

from __future__ import annotations

import gymnasium as gym
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv

from terp_training.envs import TerpAttnDrlEnv, TerpDwaRlEnv
from terp_training.envs.attn_drl import DEFAULT_CONFIG as ATTN_DEFAULTS
from terp_training.envs.common import make_config
from terp_training.envs.dwa_rl import DEFAULT_CONFIG as DWA_DEFAULTS
from terp_training.sim.navigation import SimConfig
from terp_training.train.config import TrainConfig
from terp_training.train.teacher_ppo import TeacherLabels


class ScaledReward(gym.Wrapper):
    """The env's reward (the paper's scale, returns of ~1e4) times `scale` for the learner.
    Sits outside SB3's Monitor, so rollout/ep_rew_mean stays in the paper's scale; adds
    ``info["is_success"]`` at episode ends, which SB3 logs as rollout/success_rate."""

    def __init__(self, env: gym.Env, scale: float) -> None:
        super().__init__(env)
        self.scale = scale

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        if terminated or truncated:
            info["is_success"] = info["outcome"] == "success"
        return obs, reward * self.scale, terminated, truncated, info


def sim_config(
    config: TrainConfig, families: tuple[str, ...] | None = None, physics: str | None = None
) -> SimConfig:
    """The SimConfig the config's env runs: the env's defaults with [env.sim] and the
    families (`families` overrides the config's, `physics` [env.sim]'s)."""
    defaults = {"attn-drl": ATTN_DEFAULTS, "dwa-rl": DWA_DEFAULTS}[config.run.algo]
    overrides = {**config.env.sim, "families": families or config.env.families}
    if physics is not None:
        overrides["physics"] = physics
    return make_config(defaults, overrides)


def make_single_env(
    config: TrainConfig,
    families: tuple[str, ...] | None = None,
    teacher: bool | None = None,
    physics: str | None = None,
) -> gym.Env:
    """One env of the config's algorithm (unscaled reward); `families` overrides the config's,
    `physics` its world. `teacher` (dwa-rl): give ``info["teacher"]``; None: when the run
    imitates it."""
    env, sim = config.env, sim_config(config, families, physics)
    if config.run.algo == "attn-drl":
        return TerpAttnDrlEnv(config=sim, reward=env.reward)
    if teacher is None:
        teacher = config.algo.teacher_epochs > 0
    return TerpDwaRlEnv(
        config=sim,
        reward=env.reward,
        velocity=env.velocity,
        teacher=dict(env.teacher) if teacher else None,
    )


def make_vec_env(config: TrainConfig, seed: int) -> VecEnv:
    """config.run.n_envs training envs with scaled rewards, seeded seed, seed + 1, ..."""

    def factory() -> gym.Env:
        return ScaledReward(Monitor(make_single_env(config)), config.env.reward_scale)

    vec: VecEnv = DummyVecEnv([factory] * config.run.n_envs)
    vec.seed(seed)
    if config.run.algo == "dwa-rl" and config.algo.teacher_epochs > 0:
        vec = TeacherLabels(vec)
    return vec
