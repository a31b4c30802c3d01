"""The DWA-RL policy network (Patel et al., ICRA 2021): an MLP over the sorted dynamic window.

Input: the observation the C++ velocity stage builds, (B, samples, frames, 4); output: one logit
per row (B, samples). The stage takes the feasible row with the highest logit, so every command
stays inside the dynamic window whatever the network says. DWA-RL's policy and value MLPs are
[144, 144, 144].
"""

from __future__ import annotations

import torch
from torch import nn


class DwaRlPolicyNet(nn.Module):
    def __init__(self, samples: int = 144, frames: int = 10, hidden: tuple[int, ...] = (144,) * 3):
        super().__init__()
        layers: list[nn.Module] = [nn.Flatten()]
        width = samples * frames * 4
        for h in hidden:
            layers += [nn.Linear(width, h), nn.Tanh()]
            width = h
        layers.append(nn.Linear(width, samples))
        self.net = nn.Sequential(*layers)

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
        frames, rest = divmod(mlp[0].in_features if mlp else 0, samples * 4)
        if rest or frames < 1:
            raise ValueError(f"{mlp[0].in_features} inputs are not {samples} x frames x 4")
        net = cls(samples, frames, tuple(m.out_features for m in mlp))
        ours = [m for m in net.net if isinstance(m, nn.Linear)]
        for mine, theirs in zip(ours, [*mlp, policy.action_net], strict=True):
            mine.load_state_dict(theirs.state_dict())
        return net.eval()
