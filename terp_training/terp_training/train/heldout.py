"""Held-out episodes: terrains no training episode can draw, and a policy driven through them.

Training episodes draw their terrain seed from [0, 2**31) (``NavigationSim.reset``); held-out
terrains use seeds 2**31 + offset + i, so the two sets are disjoint by construction. The task
(start, goal, obstacles) comes from the env seeded with the same number.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any, TypeVar

import gymnasium as gym
import numpy as np

from terp_training.eval.tasks import MAX_VARIANTS, NoTask
from terp_training.sim.terrain import Terrain

HELD_OUT_BASE = 2**31

T = TypeVar("T")

# act(observation, info) -> action
Policy = Callable[[Any, dict[str, Any]], Any]


@dataclass(frozen=True)
class HeldOutEpisode:
    family: str
    seed: int


def held_out_episodes(
    families: Iterable[str], per_family: int, offset: int = 0
) -> list[HeldOutEpisode]:
    """per_family episodes of each family; family k's i-th episode has seed
    2**31 + offset + 1000 k + i (so adding episodes to a family keeps the others' seeds)."""
    if per_family > 1000:
        raise ValueError(f"at most 1000 held-out episodes per family, got {per_family}")
    return [
        HeldOutEpisode(family, HELD_OUT_BASE + offset + 1000 * k + i)
        for k, family in enumerate(families)
        for i in range(per_family)
    ]


def on_held_out_terrain(reset: Callable[[Terrain], T], episode: HeldOutEpisode, params) -> T:
    """reset(terrain) on the episode's terrain (`params`: TerrainParams). A sim or env that
    draws its tasks as the benchmark does (`tasks = "benchmark"`) may find no task of the kind
    it drew there; the terrain is then redrawn as the benchmark redraws it (`Terrain.generate`
    variants 1, 2, ..., at most MAX_VARIANTS; the last NoTask says why none had one)."""
    for variant in range(MAX_VARIANTS - 1):
        try:
            return reset(Terrain.generate(episode.family, episode.seed, params, variant))
        except NoTask:
            continue
    return reset(Terrain.generate(episode.family, episode.seed, params, MAX_VARIANTS - 1))


def reset_held_out(env: gym.Env, episode: HeldOutEpisode) -> tuple[Any, dict[str, Any]]:
    """Resets a TERP env to a held-out episode: its terrain, then the task from its seed."""
    return on_held_out_terrain(
        lambda terrain: env.reset(seed=episode.seed, options={"terrain": terrain}),
        episode,
        env.unwrapped.config.terrain,
    )


def run_episode(env: gym.Env, episode: HeldOutEpisode, policy: Policy) -> dict[str, Any]:
    """Drives one held-out episode; returns outcome, cause, return, steps and the sim metrics."""
    obs, info = reset_held_out(env, episode)
    total, steps, done = 0.0, 0, False
    while not done:
        obs, reward, terminated, truncated, info = env.step(policy(obs, info))
        total += float(reward)
        steps += 1
        done = terminated or truncated
    metrics = info.get("metrics", {})
    return {
        "family": episode.family,
        "seed": episode.seed,
        "outcome": info["outcome"],
        "cause": info["cause"],
        "return": total,
        "steps": steps,
        **{k: v for k, v in metrics.items() if isinstance(v, int | float | bool)},
    }


def summarize(rows: list[dict[str, Any]]) -> dict[str, float]:
    """Success and collision rates (overall and per family) and the mean return."""
    if not rows:
        return {}
    out: dict[str, float] = {
        "success_rate": float(np.mean([r["outcome"] == "success" for r in rows])),
        "collision_rate": float(np.mean([r["outcome"] == "collision" for r in rows])),
        "return_mean": float(np.mean([r["return"] for r in rows])),
        "episodes": float(len(rows)),
    }
    for family in sorted({r["family"] for r in rows}):
        mine = [r for r in rows if r["family"] == family]
        out[f"success_rate_{family}"] = float(np.mean([r["outcome"] == "success" for r in mine]))
    return out
