"""Which learner a TrainConfig asks for: DDPG for Attn-DRL (``demo_ddpg``), PPO for DWA-RL
(``teacher_ppo``). ``build_model`` turns a TrainConfig into the SB3 object; the run machinery
(``train.run``) owns seeding, checkpoints, logs and evaluation, and the envs come from
``train.envs``.
"""

from __future__ import annotations

import numpy as np
import torch
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.noise import NormalActionNoise
from stable_baselines3.common.vec_env import VecEnv

from terp_training.envs import AttnDrlRewardParams
from terp_training.models.attn_drl import AttnDrlFeatures
from terp_training.models.dwa_rl import RowScorerPolicy
from terp_training.train.config import DdpgParams, PpoParams, TrainConfig
from terp_training.train.demo_ddpg import DemoDDPG
from terp_training.train.teacher_ppo import TeacherPPO


def build_model(config: TrainConfig, env: VecEnv, tensorboard_dir: str | None) -> BaseAlgorithm:
    seed = config.run.seed
    if config.run.algo == "attn-drl":
        p: DdpgParams = config.algo
        noise = NormalActionNoise(np.zeros(2), np.full(2, p.noise_sigma)) if p.noise_sigma else None
        return DemoDDPG(
            "MultiInputPolicy",
            env,
            learning_rate=p.actor_lr,
            critic_lr=p.critic_lr,
            demo_every=p.demo_every,
            demo_until=p.demo_until,
            bc_weight=p.bc_weight,
            q_filter=p.q_filter,
            action_scaling=AttnDrlRewardParams.from_dict(config.env.reward),
            buffer_size=p.buffer_size,
            learning_starts=p.learning_starts,
            batch_size=p.batch_size,
            tau=p.tau,
            gamma=p.gamma,
            train_freq=(p.train_freq, "step"),
            gradient_steps=p.gradient_steps,
            action_noise=noise,
            policy_kwargs={
                "features_extractor_class": AttnDrlFeatures,
                "net_arch": {"pi": list(p.pi_arch), "qf": list(p.qf_arch)},
            },
            tensorboard_log=tensorboard_dir,
            seed=seed,
            verbose=0,
        )
    q: PpoParams = config.algo
    if q.policy == "row_scorer":
        policy, policy_kwargs = RowScorerPolicy, {"row_arch": q.row_arch, "rank_bias": q.rank_bias}
    else:
        policy = "MlpPolicy"
        policy_kwargs = {
            "net_arch": {"pi": list(q.net_arch), "vf": list(q.net_arch)},
            "activation_fn": torch.nn.Tanh,
        }
    model = TeacherPPO(
        policy,
        env,
        learning_rate=q.learning_rate,
        n_steps=q.n_steps,
        batch_size=q.batch_size,
        n_epochs=q.n_epochs,
        gamma=q.gamma,
        gae_lambda=q.gae_lambda,
        clip_range=q.clip_range,
        ent_coef=q.ent_coef,
        teacher_epochs=q.teacher_epochs,
        teacher_until=q.teacher_until,
        row_weight=q.teacher_row_weight,
        policy_kwargs=policy_kwargs,
        tensorboard_log=tensorboard_dir,
        seed=seed,
        verbose=0,
    )
    if q.policy == "mlp" and q.rank_bias > 0:
        # Rows come sorted by the stage's total cost (row 0: the classic DWA choice's
        # neighbourhood), so a bias falling with the row index starts the policy near the
        # classic ranking instead of a uniform draw over all 144 (v, omega) samples.
        bias = model.policy.action_net.bias
        with torch.no_grad():
            bias.copy_(-q.rank_bias * torch.linspace(0.0, 1.0, bias.numel()))
    return model


ALGORITHM_CLASSES: dict[str, type[BaseAlgorithm]] = {"attn-drl": DemoDDPG, "dwa-rl": TeacherPPO}
