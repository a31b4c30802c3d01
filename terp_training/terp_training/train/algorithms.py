"""The two learners: DDPG for Attn-DRL (with demonstration episodes), PPO for DWA-RL.

``make_env`` and ``build_model`` turn a TrainConfig into SB3 objects; the run machinery
(``train.run``) owns seeding, checkpoints, logs and evaluation.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
import torch
import torch.nn.functional as F
from stable_baselines3 import DDPG, PPO
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.buffers import DictReplayBuffer, RolloutBuffer
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.noise import NormalActionNoise
from stable_baselines3.common.type_aliases import DictReplayBufferSamples
from stable_baselines3.common.utils import polyak_update
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv, VecEnvWrapper

from terp_training.envs import AttnDrlRewardParams, TerpAttnDrlEnv, TerpDwaRlEnv
from terp_training.envs.attn_drl import DEFAULT_CONFIG as ATTN_DEFAULTS
from terp_training.envs.common import make_config
from terp_training.envs.dwa_rl import DEFAULT_CONFIG as DWA_DEFAULTS
from terp_training.models.attn_drl import AttnDrlFeatures
from terp_training.models.dwa_rl import RowScorerPolicy
from terp_training.sim.navigation import SimConfig
from terp_training.train.config import DdpgParams, PpoParams, TrainConfig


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


def sim_config(config: TrainConfig, families: tuple[str, ...] | None = None) -> SimConfig:
    """The SimConfig the config's env runs: the env's defaults with [env.sim] and the
    families (`families` overrides the config's)."""
    defaults = {"attn-drl": ATTN_DEFAULTS, "dwa-rl": DWA_DEFAULTS}[config.run.algo]
    return make_config(defaults, {**config.env.sim, "families": families or config.env.families})


def make_single_env(
    config: TrainConfig, families: tuple[str, ...] | None = None, teacher: bool | None = None
) -> gym.Env:
    """One env of the config's algorithm (unscaled reward); `families` overrides the config's.
    `teacher` (dwa-rl): give ``info["teacher"]``; None: when the run imitates it."""
    env, sim = config.env, sim_config(config, families)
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


# ---- DWA-RL: PPO with imitation of a privileged teacher -----------------------------------------
@dataclass
class TeacherLabel:
    """The teacher's labels of one observation per env: its row (-1 if none) and its safe rows
    (bool per action, all False if none)."""

    row: np.ndarray  # (n_envs,) int64
    safe: np.ndarray  # (n_envs, n_actions) bool

    @classmethod
    def of(cls, infos, n_actions: int) -> TeacherLabel:
        safe = np.zeros((len(infos), n_actions), dtype=bool)
        for k, info in enumerate(infos):
            if "teacher_safe" in info:
                safe[k] = info["teacher_safe"]
        rows = np.array([int(i.get("teacher", -1)) for i in infos], dtype=np.int64)
        return cls(rows, safe)


class TeacherLabels(VecEnvWrapper):
    """Keeps the privileged teacher's labels (``info["teacher"]``, ``info["teacher_safe"]``) of
    every env's current and previous observation; `previous` belongs to the observation a step
    acted on."""

    def __init__(self, venv: VecEnv) -> None:
        super().__init__(venv)
        self.n_actions = int(venv.action_space.n)
        self.current = TeacherLabel.of([{}] * venv.num_envs, self.n_actions)
        self.previous = self.current

    def reset(self):
        obs = self.venv.reset()
        self.current = TeacherLabel.of(self.venv.reset_infos, self.n_actions)
        self.previous = self.current
        return obs

    def step_wait(self):
        obs, rewards, dones, infos = self.venv.step_wait()
        # A finished env has already been reset: its new observation's info is the reset's.
        newest = [
            self.venv.reset_infos[i] if done else info
            for i, (done, info) in enumerate(zip(dones, infos, strict=True))
        ]
        self.previous, self.current = self.current, TeacherLabel.of(newest, self.n_actions)
        return obs, rewards, dones, infos


class LabelledRolloutBuffer(RolloutBuffer):
    """A rollout buffer that also keeps the teacher's labels of every stored observation."""

    source: TeacherLabels | None = None

    def reset(self) -> None:
        super().reset()
        self.labels = np.full((self.buffer_size, self.n_envs), -1, dtype=np.int64)
        n_actions = int(self.action_space.n)  # Discrete
        self.safe = np.zeros((self.buffer_size, self.n_envs, n_actions), dtype=bool)

    def add(self, *args: Any, **kwargs: Any) -> None:
        if self.source is not None:
            self.labels[self.pos] = self.source.previous.row
            self.safe[self.pos] = self.source.previous.safe
        super().add(*args, **kwargs)

    def labelled_observations(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(observations (N, *shape), their teacher rows (N,), safe rows (N, n_actions)), in the
        same order before and after SB3's get() has flattened the buffer env by env (it does not
        know the labels)."""
        labels = self.labels.swapaxes(0, 1).reshape(-1)
        safe = self.safe.swapaxes(0, 1).reshape(-1, self.safe.shape[-1])
        if self.generator_ready:  # already swapped and flattened
            return self.observations, labels, safe
        return self.swap_and_flatten(self.observations), labels, safe


class TeacherPPO(PPO):
    """PPO whose every update is followed by `teacher_epochs` passes of imitation on the same
    rollout (DAgger, Ross et al. 2011: the student's own states, the teacher's labels), until
    `teacher_until` steps; then plain PPO. `teacher_epochs = 0` is plain PPO. The imitation
    loss of a state is -log P(the teacher's safe rows) (where it has one) plus `row_weight` x
    the cross-entropy toward the teacher's own row.

    Why imitation: PPO alone (40 k steps, four-value observation) never learnt to anticipate
    the crossing obstacles, while a planner that knows their velocities avoids them, and labels
    are a far denser signal than one -10 000 per collision. The shipped policy is this with the
    row scorer on the five-value observation (models/dwa_rl_card.md).

    Why the safe-set term: rows next to each other in the window are near-duplicates, so the
    teacher's exact row is a noisy target; cloning it alone (offline, 8 k states, the
    five-value observation) reached 58 % validation accuracy, below the 76 % of always taking
    row 0, and drove as the classic choice (12 arrivals, 8 collisions in the card's first 20
    episodes). The safe-set term alone put 99 % of the argmax choices on safe rows but drifted
    from the goal (16 arrivals, 3 collisions, 1 stuck); both, with row_weight 0.1: 19
    arrivals, 1 collision."""

    def __init__(self, *args: Any, teacher_epochs: int = 0, teacher_until: int = 10**9,
                 row_weight: float = 0.1, **kwargs: Any) -> None:  # fmt: skip
        self.teacher_epochs = teacher_epochs
        self.teacher_until = teacher_until
        self.row_weight = row_weight
        super().__init__(*args, **kwargs)

    def _setup_model(self) -> None:
        if self.teacher_epochs > 0:
            self.rollout_buffer_class = LabelledRolloutBuffer
        super()._setup_model()
        if isinstance(self.rollout_buffer, LabelledRolloutBuffer):
            env = self.env
            while isinstance(env, VecEnvWrapper) and not isinstance(env, TeacherLabels):
                env = env.venv
            self.rollout_buffer.source = env if isinstance(env, TeacherLabels) else None

    def train(self) -> None:
        super().train()
        if self.teacher_epochs > 0 and self.num_timesteps <= self.teacher_until:
            self._imitate()

    def _imitate(self) -> None:
        buffer = self.rollout_buffer
        assert isinstance(buffer, LabelledRolloutBuffer)
        observations, labels, safe = buffer.labelled_observations()
        obs = torch.as_tensor(observations, device=self.device)
        labels = torch.as_tensor(labels, device=self.device)
        safe = torch.as_tensor(safe, device=self.device)
        known = labels >= 0
        obs, labels, safe = obs[known], labels[known], safe[known]
        if labels.numel() == 0:
            raise RuntimeError("no teacher labels in the rollout (env not in TeacherLabels?)")
        self.policy.set_training_mode(True)
        losses = []
        for _ in range(self.teacher_epochs):
            for batch in torch.randperm(labels.numel()).split(self.batch_size):
                loss = self.imitation_loss(obs[batch], labels[batch], safe[batch])
                self.policy.optimizer.zero_grad()
                loss.backward()
                torch.nn.utils.clip_grad_norm_(self.policy.parameters(), self.max_grad_norm)
                self.policy.optimizer.step()
                losses.append(loss.item())
        with torch.no_grad():
            chosen = self.policy.get_distribution(obs).distribution.probs.argmax(dim=1)
        self.logger.record("train/teacher_loss", float(np.mean(losses)))
        self.logger.record("train/teacher_agreement", float((chosen == labels).float().mean()))
        has_safe = safe.any(dim=1)
        if has_safe.any():
            on_safe = safe[torch.arange(len(chosen)), chosen][has_safe]
            self.logger.record("train/teacher_safe_choice", float(on_safe.float().mean()))

    def imitation_loss(
        self, obs: torch.Tensor, rows: torch.Tensor, safe: torch.Tensor
    ) -> torch.Tensor:
        """Mean over the states of -log P(safe rows) (states with one) + row_weight x
        cross-entropy toward `rows` (see the class docstring)."""
        logits = self.policy.get_distribution(obs).distribution.logits  # log-probabilities
        loss = self.row_weight * F.cross_entropy(logits, rows)
        has_safe = safe.any(dim=1)
        if has_safe.any():
            log_safe = torch.logsumexp(logits.masked_fill(~safe, -torch.inf), dim=1)
            loss = loss - log_safe[has_safe].mean()
        return loss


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
