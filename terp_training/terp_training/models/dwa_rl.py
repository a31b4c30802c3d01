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
