"""Trained networks out of a run folder, as plain torch modules ready for TorchScript.

- `AttnDrlActor`: the end-to-end Attn-DRL actor, (E_N, vector) -> action in [-1, 1]^2;
- the attention branch: `AttnDrlFeatures.attention_mask()` of the actor (E_N -> A, Eq. 7);
- `DwaRlPolicyNet.from_ppo`: the DWA-RL logits, observation -> one logit per sorted row.
"""

from __future__ import annotations

from pathlib import Path

import torch
from stable_baselines3.common.base_class import BaseAlgorithm
from torch import nn

from terp_training.train.algorithms import ALGORITHM_CLASSES
from terp_training.train.run import RunDir

WHICH = ("final", "best", "initial")


class AttnDrlActor(nn.Module):
    """(E_N (B, 1, n, n) [m], vector (B, 25)) -> (a0, a1) (B, 2) in [-1, 1]; see
    TerpAttnDrlEnv.action_to_command for the (v, omega) they mean."""

    def __init__(self, actor: nn.Module) -> None:
        super().__init__()
        self.features = actor.features_extractor
        self.head = actor.mu  # merged FC layers ending in tanh

    def forward(self, elevation: torch.Tensor, vector: torch.Tensor) -> torch.Tensor:
        return self.head(self.features({"elevation": elevation, "vector": vector}))


def model_file(run: RunDir, which: str) -> Path:
    if which not in WHICH:
        raise ValueError(f"which must be one of {WHICH}, got {which!r}")
    path = {
        "final": run.checkpoint / "model.zip",
        "best": run.best / "model.zip",
        "initial": run.path / "initial" / "model.zip",
    }[which]
    if not path.exists():
        raise FileNotFoundError(f"{run.path} has no {which} model ({path} is missing)")
    return path


def load_model(run: RunDir, which: str = "final") -> BaseAlgorithm:
    """The SB3 model of a run on the CPU (no env attached, and a one-slot replay buffer: an
    export never needs the run's)."""
    algo = run.load_config().run.algo
    custom = {"buffer_size": 1} if algo == "attn-drl" else {}
    return ALGORITHM_CLASSES[algo].load(model_file(run, which), device="cpu", custom_objects=custom)
