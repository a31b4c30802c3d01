"""The DWA-RL policy networks (Patel et al., ICRA 2021) over the sorted dynamic window.

Input: the observation the C++ velocity stage builds, (B, samples, frames, F) with F =
`core.OBSERVATION_FEATURES` values per row and frame; output: one logit
per row (B, samples). The stage takes the feasible row with the highest logit (`deployed_action`,
the core's bestFeasibleRow), so every command stays inside the dynamic window whatever the network
says.

- `DwaRlPolicyNet`: DWA-RL's MLP ([144, 144, 144] policy and value) over the flattened window;
- `DwaRlRowScorer` / `RowScorerPolicy`: one MLP shared by all rows (see its docstring).
"""

from __future__ import annotations

import copy

import numpy as np
import torch
from sb3_contrib.common.maskable.policies import MaskableActorCriticPolicy
from stable_baselines3.common.policies import BasePolicy
from torch import nn

from terp_training import core
from terp_training.core import OBSERVATION_FEATURES as FEATURES


def tanh_layers(width: int, hidden: tuple[int, ...]) -> tuple[list[nn.Module], int]:
    """Linear + Tanh for each width in `hidden`, from `width` inputs; the layers and the output
    width."""
    layers: list[nn.Module] = []
    for h in hidden:
        layers += [nn.Linear(width, h), nn.Tanh()]
        width = h
    return layers, width


class DwaRlPolicyNet(nn.Module):
    def __init__(self, samples: int = 144, frames: int = 10, hidden: tuple[int, ...] = (144,) * 3):
        super().__init__()
        layers, width = tanh_layers(samples * frames * FEATURES, hidden)
        self.net = nn.Sequential(nn.Flatten(), *layers, nn.Linear(width, samples))

    def forward(self, observation: torch.Tensor) -> torch.Tensor:
        return self.net(observation)

    @classmethod
    def from_ppo(cls, policy) -> DwaRlPolicyNet:
        """The logits of a trained SB3 PPO MlpPolicy (Tanh MLP, Discrete(samples) actions) as
        this module, weights copied: the same network without SB3's wrapping."""
        mlp = [m for m in policy.mlp_extractor.policy_net if isinstance(m, nn.Linear)]
        acts = [m for m in policy.mlp_extractor.policy_net if not isinstance(m, nn.Linear)]
        if not all(isinstance(a, nn.Tanh) for a in acts):
            raise ValueError(f"the PPO policy must use Tanh activations, has {acts}")
        samples = policy.action_net.out_features
        frames, rest = divmod(mlp[0].in_features if mlp else 0, samples * FEATURES)
        if rest or frames < 1:
            raise ValueError(f"{mlp[0].in_features} inputs are not {samples} x frames x {FEATURES}")
        net = cls(samples, frames, tuple(m.out_features for m in mlp))
        ours = [m for m in net.net if isinstance(m, nn.Linear)]
        for mine, theirs in zip(ours, [*mlp, policy.action_net], strict=True):
            mine.load_state_dict(theirs.state_dict())
        return net.eval()


class DwaRlRowScorer(nn.Module):
    """One small MLP shared by every row: the logit of row i is f(row i's frames x F values)
    + rank_weight * i / (samples - 1).

    The stage sorts the rows by cost, so what makes a row good is in its own values (its
    proximity to each past obstacle frame, its goal cost, its (v, omega)), not in which of
    144 inputs it arrives on; a flat MLP has to learn the same rule 144 times, this learns
    it once (144 x fewer weights in the first layer). The rank term is the sorted order the
    authors found necessary, as one learnt weight. Deviation from DWA-RL's MLP, measured in
    models/dwa_rl_card.md.
    """

    def __init__(self, samples: int = 144, frames: int = 10, hidden: tuple[int, ...] = (64, 64)):
        super().__init__()
        self.body = RowFeatures(samples, frames, hidden)
        self.head = nn.Linear(hidden[-1], 1)
        self.rank_weight = nn.Parameter(torch.zeros(()))
        self.register_buffer("rank", torch.linspace(0.0, 1.0, samples))

    def forward(self, observation: torch.Tensor) -> torch.Tensor:
        logits = self.head(self.body(observation)).squeeze(-1)
        return logits + self.rank_weight * self.rank


class RowFeatures(nn.Module):
    """(B, samples, frames, F) -> (B, samples, hidden[-1]): one Tanh MLP applied to each row."""

    def __init__(self, samples: int, frames: int, hidden: tuple[int, ...]) -> None:
        super().__init__()
        self.samples, self.width = samples, frames * FEATURES  # plain ints for TorchScript
        layers, _ = tanh_layers(self.width, hidden)
        self.mlp = nn.Sequential(*layers)

    def forward(self, observation: torch.Tensor) -> torch.Tensor:
        rows = observation.reshape(observation.shape[0], self.samples, self.width)
        return self.mlp(rows)


class RowScorerExtractor(nn.Module):
    """SB3's mlp_extractor for `RowScorerPolicy`: the actor's latent is already the logits;
    the critic pools a second row network's features over the rows (mean and max)."""

    def __init__(self, samples: int, frames: int, hidden: tuple[int, ...]) -> None:
        super().__init__()
        self.actor = DwaRlRowScorer(samples, frames, hidden)
        self.critic = RowFeatures(samples, frames, hidden)
        self.latent_dim_pi = samples
        self.latent_dim_vf = 2 * hidden[-1]

    def forward_actor(self, features: torch.Tensor) -> torch.Tensor:
        return self.actor(features)

    def forward_critic(self, features: torch.Tensor) -> torch.Tensor:
        rows = self.critic(features)
        return torch.cat([rows.mean(dim=1), rows.amax(dim=1)], dim=1)

    def forward(self, features: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        return self.forward_actor(features), self.forward_critic(features)


class RowScorerPolicy(MaskableActorCriticPolicy):
    """PPO policy over the sorted dynamic window with `DwaRlRowScorer` as the actor: the
    distribution's logits are the scorer's output (no action layer mixes rows). `rank_bias`
    starts the rank weight at -rank_bias, near the classic cost ranking."""

    def __init__(self, *args, row_arch: tuple[int, ...] = (64, 64), rank_bias: float = 0.0,
                 **kwargs) -> None:  # fmt: skip
        self.row_arch = tuple(row_arch)
        self.rank_bias = float(rank_bias)
        super().__init__(*args, **kwargs)

    def _build_mlp_extractor(self) -> None:
        samples, frames, _ = self.observation_space.shape
        self.mlp_extractor = RowScorerExtractor(samples, frames, self.row_arch)

    def _build(self, lr_schedule) -> None:
        super()._build(lr_schedule)
        self.action_net = nn.Identity()
        actor = self.mlp_extractor.actor
        with torch.no_grad():
            # Small initial logits, as SB3 does for its action layer, so the rank term leads.
            nn.init.orthogonal_(actor.head.weight, gain=0.01)
            actor.head.bias.zero_()
            actor.rank_weight.fill_(-self.rank_bias)
        self.optimizer = self.optimizer_class(
            self.parameters(), lr=lr_schedule(1), **self.optimizer_kwargs
        )

    def _get_constructor_parameters(self) -> dict:
        return super()._get_constructor_parameters() | {
            "row_arch": self.row_arch,
            "rank_bias": self.rank_bias,
        }


def policy_logits(policy: BasePolicy) -> nn.Module:
    """The logits network of a trained PPO policy of either kind, as a plain module taking
    the observation (B, samples, frames, F): what terp-export scripts."""
    if isinstance(policy, RowScorerPolicy):
        return copy.deepcopy(policy.mlp_extractor.actor).eval()
    return DwaRlPolicyNet.from_ppo(policy)


def deployed_action(logits, feasible) -> int:
    """The decision rule the planner executes, as an action of TerpDwaRL-v0: the feasible row with
    the highest logit (core.best_feasible_row; `feasible` is the env's info["feasible"]), or row
    0 when no row is feasible, which the env then turns into the stage's stop, as the planner
    stops. Training's held-out evaluations and the model card decide with it."""
    row = core.best_feasible_row(np.asarray(logits, np.float32).reshape(-1), feasible)
    return max(int(row), 0)
