"""Attn-DRL's learner: DDPG with demonstration episodes (the authors' trick)."""

from __future__ import annotations

from typing import Any

import numpy as np
import torch
import torch.nn.functional as F
from stable_baselines3 import DDPG
from stable_baselines3.common.buffers import DictReplayBuffer
from stable_baselines3.common.type_aliases import DictReplayBufferSamples
from stable_baselines3.common.utils import polyak_update

from terp_training.envs import AttnDrlRewardParams

DEFAULT_SCALING = AttnDrlRewardParams()  # the env's default (v, omega) <-> action scaling


def heading_demonstrator(
    vector: np.ndarray, scaling: AttnDrlRewardParams = DEFAULT_SCALING
) -> np.ndarray:
    """The demonstration controller, in the actor's action space: turn towards the goal, drive
    at 0.6 m/s once roughly facing it (within 60 deg), 0.15 m/s while turning. It reads only
    the observation vector (alpha_goal is its second value), so demonstrations need nothing
    the actor does not see. (The authors used a classic DWA; a terrain-blind heading
    controller is a weaker teacher on purpose: the actor has to learn the terrain from the
    reward.) `scaling` maps (v, omega) to actions as the env does (its reward parameters)."""
    alpha = np.asarray(vector, dtype=np.float64)[..., 1]
    omega = np.clip(1.5 * alpha, -0.4, 0.4)
    v = np.where(np.abs(alpha) < np.radians(60.0), 0.6, 0.15)
    return scaling.command_to_action(v, omega)


class DemoReplayBuffer(DictReplayBuffer):
    """A DictReplayBuffer that also remembers which transitions the demonstrator drove.

    The learner sets ``pending_demo`` (one flag per env) before each ``add``; after ``sample``,
    ``last_demo`` holds the flags of the sampled transitions.
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.is_demo = np.zeros((self.buffer_size, self.n_envs), dtype=bool)
        self.pending_demo = np.zeros(self.n_envs, dtype=bool)
        self.last_demo = np.zeros(0, dtype=bool)

    def add(self, *args: Any, **kwargs: Any) -> None:
        self.is_demo[self.pos] = self.pending_demo
        super().add(*args, **kwargs)

    def _get_samples(self, batch_inds: np.ndarray, env=None) -> DictReplayBufferSamples:
        env_inds = np.random.randint(0, high=self.n_envs, size=len(batch_inds))  # noqa: NPY002 (SB3 samples from the global RNG, which checkpoints save)
        self.last_demo = self.is_demo[batch_inds, env_inds]

        def pick(stored: dict[str, np.ndarray]) -> dict[str, torch.Tensor]:
            chosen = self._normalize_obs(
                {k: v[batch_inds, env_inds] for k, v in stored.items()}, env
            )
            return {k: self.to_torch(v) for k, v in chosen.items()}  # type: ignore[union-attr]

        not_timeout = 1 - self.timeouts[batch_inds, env_inds]
        rewards = self.rewards[batch_inds, env_inds].reshape(-1, 1)
        return DictReplayBufferSamples(
            observations=pick(self.observations),
            actions=self.to_torch(self.actions[batch_inds, env_inds]),
            next_observations=pick(self.next_observations),
            dones=self.to_torch(self.dones[batch_inds, env_inds] * not_timeout).reshape(-1, 1),
            rewards=self.to_torch(self._normalize_reward(rewards, env)),
        )


class DemoDDPG(DDPG):
    """DDPG with demonstrations: every `demo_every`-th episode per env (until `demo_until`
    steps) is driven by `heading_demonstrator`, and the actor's loss adds a behaviour-cloning
    term on the demonstrated transitions of each batch (Nair et al., ICRA 2018). The
    deterministic-policy gradient is scaled by 1 / mean |Q| (as TD3+BC, Fujimoto & Gu 2021),
    so `bc_weight` does not depend on the reward scale; the Q term is what lets the actor
    outgrow a terrain-blind teacher. With `q_filter`, a demonstrated action is cloned only
    where the critic rates it above the actor's own (Nair et al.'s filter). `bc_weight = 0` is
    plain DDPG. The critic and actor keep separate learning rates (SB3 sets one for both).

    Why: plain DDPG here drove the actor into tanh saturation, (a0, a1) = (1, 1), i.e. circling
    at full speed, by 10 k steps (0 of 6 held-out low/medium episodes reached the goal); with
    the Q-filter on, the young critic rated the actor's actions above nearly every
    demonstrated one (BC loss ~1e-4 over the first 4 k steps), so the filter is off by
    default."""

    def __init__(
        self,
        *args: Any,
        critic_lr: float = 1e-3,
        demo_every: int = 0,
        demo_until: int = 0,
        bc_weight: float = 0.0,
        q_filter: bool = False,
        action_scaling: AttnDrlRewardParams | None = None,
        **kwargs: Any,
    ) -> None:
        # The env's reward parameters, for the demonstrator's (v, omega) -> action.
        self.action_scaling = action_scaling or DEFAULT_SCALING
        self.critic_lr = critic_lr
        self.demo_every = demo_every
        self.demo_until = demo_until
        self.bc_weight = bc_weight
        self.q_filter = q_filter
        kwargs.setdefault("replay_buffer_class", DemoReplayBuffer)
        super().__init__(*args, **kwargs)
        # (Replaced by the saved values when SB3 loads a checkpoint.)
        self.episodes_started = np.zeros(getattr(self, "n_envs", 1), dtype=np.int64)
        self.demo_steps = 0

    def _demo_envs(self) -> np.ndarray:
        if self.demo_every <= 0 or self.num_timesteps >= self.demo_until:
            return np.zeros(self.n_envs, dtype=bool)
        return self.episodes_started % self.demo_every == self.demo_every - 1

    def _sample_action(self, learning_starts, action_noise=None, n_envs=1):
        actions, buffer_actions = super()._sample_action(learning_starts, action_noise, n_envs)
        demo = self._demo_envs()
        self.replay_buffer.pending_demo = demo  # type: ignore[union-attr]
        if demo.any():
            vector = self._last_obs["vector"][demo]  # type: ignore[index]
            taught = heading_demonstrator(vector, self.action_scaling)
            actions[demo] = taught  # the action space is [-1, 1]^2: no rescaling
            buffer_actions[demo] = taught
            self.demo_steps += int(demo.sum())
        return actions, buffer_actions

    def _store_transition(self, replay_buffer, buffer_action, new_obs, reward, dones, infos):
        super()._store_transition(replay_buffer, buffer_action, new_obs, reward, dones, infos)
        self.episodes_started += np.asarray(dones, dtype=np.int64)

    def train(self, gradient_steps: int, batch_size: int = 100) -> None:
        """One DDPG update per gradient step (one critic, no target-policy noise, no delay)
        with the behaviour-cloning term (and optional Q-filter) of the class docstring."""
        self.policy.set_training_mode(True)
        self._update_learning_rate([self.actor.optimizer, self.critic.optimizer])
        logs: dict[str, list[float]] = {
            "actor_loss": [],
            "critic_loss": [],
            "bc_loss": [],
            "bc_fraction": [],
        }
        for _ in range(gradient_steps):
            self._n_updates += 1
            batch = self.replay_buffer.sample(batch_size, env=self._vec_normalize_env)
            demo = torch.as_tensor(self.replay_buffer.last_demo, device=self.device)
            with torch.no_grad():
                next_actions = self.actor_target(batch.next_observations)
                next_q = self.critic_target.q1_forward(batch.next_observations, next_actions)
                target = batch.rewards + (1 - batch.dones) * self.gamma * next_q
            q_taken = self.critic.q1_forward(batch.observations, batch.actions)
            critic_loss = F.mse_loss(q_taken, target)
            self.critic.optimizer.zero_grad()
            critic_loss.backward()
            self.critic.optimizer.step()

            actions = self.actor(batch.observations)
            q_actor = self.critic.q1_forward(batch.observations, actions)
            actor_loss = -q_actor.mean()
            bc_loss = torch.zeros((), device=self.device)
            if self.bc_weight > 0:
                actor_loss = actor_loss / q_actor.abs().mean().detach().clamp_min(1e-6)
                keep = demo
                if self.q_filter:
                    keep = keep & (q_taken.detach() > q_actor.detach()).squeeze(1)
                if keep.any():
                    error = (actions[keep] - batch.actions[keep]).pow(2).sum(dim=1)
                    bc_loss = error.sum() / len(keep)
                actor_loss = actor_loss + self.bc_weight * bc_loss
            self.actor.optimizer.zero_grad()
            actor_loss.backward()
            self.actor.optimizer.step()
            polyak_update(self.critic.parameters(), self.critic_target.parameters(), self.tau)
            polyak_update(self.actor.parameters(), self.actor_target.parameters(), self.tau)
            logs["actor_loss"].append(actor_loss.item())
            logs["critic_loss"].append(critic_loss.item())
            logs["bc_loss"].append(bc_loss.item())
            logs["bc_fraction"].append(float(demo.float().mean()))
        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        for key, values in logs.items():
            self.logger.record(f"train/{key}", float(np.mean(values)))

    def dump_logs(self) -> None:
        self.logger.record("rollout/demo_steps", self.demo_steps)
        super().dump_logs()

    def _update_learning_rate(self, optimizers) -> None:
        super()._update_learning_rate(optimizers)
        for group in self.critic.optimizer.param_groups:
            group["lr"] = self.critic_lr
        self.logger.record("train/critic_learning_rate", self.critic_lr)
