"""DWA-RL's learner: PPO over the feasible rows only (sb3-contrib's MaskablePPO, the env's
``action_masks()``), with imitation of the velocity stage's privileged teacher.

Masked, training samples from the rule the planner executes: the deployed stage takes the
feasible row with the highest logit (``bestFeasibleRow``), so a policy that learnt with every
row open spent probability on rows the robot never drives (the env turned them into the classic
choice, a different action than the one PPO credited)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import torch
import torch.nn.functional as F
from sb3_contrib import MaskablePPO
from sb3_contrib.common.maskable.buffers import MaskableRolloutBuffer
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper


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


class LabelledRolloutBuffer(MaskableRolloutBuffer):
    """A rollout buffer (with the action masks) that also keeps the teacher's labels of every
    stored observation."""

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

    def labelled_observations(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(observations (N, *shape), their teacher rows (N,), safe rows (N, n_actions), action
        masks (N, n_actions)), in the same order before and after SB3's get() has flattened the
        buffer env by env (it does not know the labels)."""
        labels = self.labels.swapaxes(0, 1).reshape(-1)
        safe = self.safe.swapaxes(0, 1).reshape(-1, self.safe.shape[-1])
        if self.generator_ready:  # already swapped and flattened
            return self.observations, labels, safe, self.action_masks
        flat = self.swap_and_flatten
        return flat(self.observations), labels, safe, flat(self.action_masks)


class TeacherPPO(MaskablePPO):
    """Masked PPO whose every update is followed by `teacher_epochs` passes of imitation on the same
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
        observations, labels, safe, masks = buffer.labelled_observations()
        obs = torch.as_tensor(observations, device=self.device)
        labels = torch.as_tensor(labels, device=self.device)
        safe = torch.as_tensor(safe, device=self.device)
        masks = torch.as_tensor(masks, device=self.device) > 0
        known = labels >= 0
        obs, labels, safe, masks = obs[known], labels[known], safe[known], masks[known]
        if labels.numel() == 0:
            raise RuntimeError("no teacher labels in the rollout (env not in TeacherLabels?)")
        self.policy.set_training_mode(True)
        losses = []
        for _ in range(self.teacher_epochs):
            for batch in torch.randperm(labels.numel()).split(self.batch_size):
                loss = self.imitation_loss(obs[batch], labels[batch], safe[batch], masks[batch])
                self.policy.optimizer.zero_grad()
                loss.backward()
                torch.nn.utils.clip_grad_norm_(self.policy.parameters(), self.max_grad_norm)
                self.policy.optimizer.step()
                losses.append(loss.item())
        with torch.no_grad():
            dist = self.policy.get_distribution(obs, action_masks=masks).distribution
            chosen = dist.probs.argmax(dim=1)
        self.logger.record("train/teacher_loss", float(np.mean(losses)))
        self.logger.record("train/teacher_agreement", float((chosen == labels).float().mean()))
        has_safe = safe.any(dim=1)
        if has_safe.any():
            on_safe = safe[torch.arange(len(chosen)), chosen][has_safe]
            self.logger.record("train/teacher_safe_choice", float(on_safe.float().mean()))

    def imitation_loss(
        self, obs: torch.Tensor, rows: torch.Tensor, safe: torch.Tensor, masks: torch.Tensor
    ) -> torch.Tensor:
        """Mean over the states of -log P(safe rows) (states with one) + row_weight x
        cross-entropy toward `rows` (states where that row is open), both under the masked
        distribution the rollouts sample from (see the class docstring)."""
        dist = self.policy.get_distribution(obs, action_masks=masks).distribution
        logits = dist.logits  # log-probabilities over the open rows
        open_row = masks[torch.arange(len(rows)), rows]
        loss = torch.zeros((), device=obs.device)
        if open_row.any():
            loss = self.row_weight * F.cross_entropy(logits[open_row], rows[open_row])
        has_safe = safe.any(dim=1)
        if has_safe.any():
            log_safe = torch.logsumexp(logits.masked_fill(~safe, -torch.inf), dim=1)
            loss = loss - log_safe[has_safe].mean()
        return loss
