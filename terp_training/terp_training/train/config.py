"""Training-run configuration: one TOML file per run, validated into frozen dataclasses.

    [run]    RunParams: algorithm, seed, steps, checkpoints, threads
    [env]    EnvParams: terrain families, reward scale; [env.sim] SimConfig overrides
             ("part.key" = value, see envs.common.make_config), [env.reward] reward overrides,
             [env.velocity] (dwa-rl) VelocityParams overrides, [env.teacher] (dwa-rl)
             DwaRlTeacherParams overrides
    [algo]   DdpgParams (attn-drl) or PpoParams (dwa-rl)
    [eval]   EvalParams: held-out evaluation during training

Every key is checked: an unknown one is an error naming the known ones, a value out of range an
error naming the range. ``resolved()`` is the whole configuration with defaults filled in; the
run folder keeps it (config.json) so a run states exactly what it trained with.
"""

from __future__ import annotations

import dataclasses
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from terp_training.params import Params, param
from terp_training.sim.navigation import PHYSICS, families_arg

ALGORITHMS = ("attn-drl", "dwa-rl")
PPO_POLICIES = ("mlp", "row_scorer")


class ConfigError(ValueError):
    """A training config that cannot be used; the message says which key and why."""


def _arch(value: Any, name: str) -> tuple[int, ...]:
    arch = tuple(value)
    if not arch or any(isinstance(h, bool) or not isinstance(h, int) or h < 1 for h in arch):
        raise ValueError(f"{name} must be a non-empty list of positive layer widths, got {value!r}")
    return arch


@dataclass(frozen=True)
class RunParams(Params):
    algo: str = param("attn-drl", "", None, None, "attn-drl (DDPG) or dwa-rl (PPO)")
    seed: int = param(0, "", 0, 2**31 - 1, "seeds torch, numpy, the envs and the noise")
    total_steps: int = param(50_000, "steps", 1, 10**9, "env steps of the whole run")
    checkpoint_every: int = param(5_000, "steps", 1, 10**9, "steps between checkpoints")
    n_envs: int = param(1, "", 1, 64, "envs stepped together (DummyVecEnv)")
    torch_threads: int = param(1, "", 1, 64, "torch intra-op threads")

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.algo not in ALGORITHMS:
            raise ValueError(f"run.algo must be one of {ALGORITHMS}, got {self.algo!r}")


@dataclass(frozen=True)
class EnvParams(Params):
    families: tuple[str, ...] = param(
        ("low", "medium", "high", "curb"), "", None, None, "terrain families drawn per episode"
    )
    reward_scale: float = param(
        0.01, "", 1e-6, 1e3, "the env's reward times this is what the learner sees"
    )
    sim: dict = field(default_factory=dict)  # SimConfig overrides, checked by the env
    reward: dict = field(default_factory=dict)  # reward parameter overrides
    velocity: dict = field(default_factory=dict)  # dwa-rl: VelocityParams overrides
    teacher: dict = field(default_factory=dict)  # dwa-rl: DwaRlTeacherParams overrides

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(self, "families", families_arg(self.families))


@dataclass(frozen=True)
class DdpgParams(Params):
    """DDPG (SB3) for Attn-DRL. Authors: actor 1e-4, critic 1e-3, tau 0.001, gamma 0.99,
    replay 10 000, batch 12; their episodes alternated with classic-DWA demonstrations."""

    actor_lr: float = param(1e-4, "", 1e-7, 1.0, "actor Adam learning rate")
    critic_lr: float = param(1e-3, "", 1e-7, 1.0, "critic Adam learning rate")
    tau: float = param(0.005, "", 1e-5, 1.0, "soft target update rate")
    gamma: float = param(0.99, "", 0.0, 1.0, "discount per control step")
    buffer_size: int = param(50_000, "transitions", 100, 10**7, "replay buffer (~13 kB each)")
    batch_size: int = param(32, "", 1, 4096, "minibatch per gradient step")
    learning_starts: int = param(1_000, "steps", 0, 10**8, "steps before the first update")
    train_freq: int = param(2, "steps", 1, 10**6, "env steps (per env) between updates")
    gradient_steps: int = param(1, "", 1, 1000, "gradient steps per update")
    noise_sigma: float = param(0.2, "", 0.0, 2.0, "Gaussian action noise (actions in [-1, 1])")
    demo_every: int = param(2, "episodes", 0, 10**6, "every k-th episode is a demo (0: none)")
    demo_until: int = param(20_000, "steps", 0, 10**9, "no demonstrations after this step")
    bc_weight: float = param(
        2.5, "", 0.0, 1e3, "behaviour cloning on demonstrations (0: plain DDPG)"
    )
    q_filter: bool = param(
        False, "", None, None, "clone a demonstrated action only where Q rates it above the actor's"
    )
    pi_arch: tuple[int, ...] = param((256, 64), "", None, None, "actor FC layers after the merge")
    qf_arch: tuple[int, ...] = param((256, 64), "", None, None, "critic FC layers")

    def __post_init__(self) -> None:
        super().__post_init__()
        if not isinstance(self.q_filter, bool):
            raise TypeError(f"algo.q_filter must be true or false, got {self.q_filter!r}")
        object.__setattr__(self, "pi_arch", _arch(self.pi_arch, "algo.pi_arch"))
        object.__setattr__(self, "qf_arch", _arch(self.qf_arch, "algo.qf_arch"))


@dataclass(frozen=True)
class PpoParams(Params):
    """PPO (SB3) for DWA-RL: DWA-RL's flat MLPs (policy "mlp", net_arch) or one MLP shared by
    the rows (policy "row_scorer", row_arch; models/dwa_rl.py)."""

    learning_rate: float = param(3e-4, "", 1e-7, 1.0, "Adam learning rate")
    n_steps: int = param(512, "steps", 8, 10**6, "rollout length per env per update")
    batch_size: int = param(64, "", 2, 10**6, "minibatch")
    n_epochs: int = param(10, "", 1, 100, "passes over each rollout")
    gamma: float = param(0.99, "", 0.0, 1.0, "discount per control step")
    gae_lambda: float = param(0.95, "", 0.0, 1.0, "GAE lambda")
    clip_range: float = param(0.2, "", 0.0, 1.0, "PPO ratio clip")
    ent_coef: float = param(0.01, "", 0.0, 1.0, "entropy bonus")
    policy: str = param("mlp", "", None, None, "mlp (DWA-RL's) or row_scorer")
    net_arch: tuple[int, ...] = param((144, 144, 144), "", None, None, "mlp: policy and value")
    row_arch: tuple[int, ...] = param((64, 64), "", None, None, "row_scorer: per-row MLP")
    rank_bias: float = param(
        0.0, "", 0.0, 50.0, "initial logit of row i: -rank_bias * i / (rows - 1) (0: uniform)"
    )
    teacher_epochs: int = param(
        0, "", 0, 100, "passes of imitation of the privileged teacher per rollout (0: off)"
    )
    teacher_until: int = param(10**9, "steps", 0, 10**9, "imitate until this many steps")
    teacher_row_weight: float = param(
        0.1, "", 0.0, 100.0, "imitation: weight of the teacher's row beside its safe rows"
    )

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.policy not in PPO_POLICIES:
            raise ValueError(f"algo.policy must be one of {PPO_POLICIES}, got {self.policy!r}")
        object.__setattr__(self, "net_arch", _arch(self.net_arch, "algo.net_arch"))
        object.__setattr__(self, "row_arch", _arch(self.row_arch, "algo.row_arch"))


@dataclass(frozen=True)
class EvalParams(Params):
    """Held-out evaluation: terrain seeds from ``2**31 + seed_offset`` up, outside the range
    [0, 2**31) that training episodes draw theirs from, so no evaluation terrain is trained on."""

    every: int = param(10_000, "steps", 1, 10**9, "steps between evaluations")
    episodes_per_family: int = param(2, "", 1, 1000, "held-out episodes per family")
    families: tuple[str, ...] = param(("low", "medium"), "", None, None, "evaluated families")
    seed_offset: int = param(0, "", 0, 2**30, "first held-out seed = 2**31 + this")
    physics: str = param(
        "pybullet", "", None, None, "the evaluation's world, whatever training runs on"
    )

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(self, "families", families_arg(self.families))
        if self.physics not in PHYSICS:
            raise ValueError(f"eval.physics must be one of {PHYSICS}, got {self.physics!r}")


ALGO_PARAMS: dict[str, type[Params]] = {"attn-drl": DdpgParams, "dwa-rl": PpoParams}


@dataclass(frozen=True)
class TrainConfig:
    run: RunParams
    env: EnvParams
    algo: Any  # DdpgParams | PpoParams, by run.algo
    eval: EvalParams

    @classmethod
    def from_dict(cls, data: dict[str, Any], algo: str | None = None) -> TrainConfig:
        """From the TOML tables; `algo` (the CLI's sub-command) must match run.algo if set."""
        data = dict(data)
        unknown = sorted(set(data) - {"run", "env", "algo", "eval"})
        if unknown:
            raise ConfigError(f"unknown config tables {unknown}; known: run, env, algo, eval")
        try:
            run_values = dict(data.get("run", {}))
            if algo is not None:
                if run_values.setdefault("algo", algo) != algo:
                    raise ValueError(f"run.algo is {run_values['algo']!r} but {algo!r} was asked")
            run = RunParams.from_dict(run_values)
            return cls(
                run=run,
                env=EnvParams.from_dict(data.get("env")),
                algo=ALGO_PARAMS[run.algo].from_dict(data.get("algo")),
                eval=EvalParams.from_dict(data.get("eval")),
            )
        except (KeyError, TypeError, ValueError) as error:
            raise ConfigError(str(error).strip("'\"")) from error

    @classmethod
    def load(cls, path: str | Path, algo: str | None = None) -> TrainConfig:
        path = Path(path)
        try:
            data = tomllib.loads(path.read_text())
        except FileNotFoundError as error:
            raise ConfigError(f"no config file at {path}") from error
        except tomllib.TOMLDecodeError as error:
            raise ConfigError(f"{path} is not valid TOML: {error}") from error
        try:
            return cls.from_dict(data, algo)
        except ConfigError as error:
            raise ConfigError(f"{path}: {error}") from error

    def resolved(self) -> dict[str, Any]:
        """Every setting with defaults filled in (JSON-ready: tuples become lists)."""
        return {
            part: _jsonable(dataclasses.asdict(getattr(self, part)))
            for part in ("run", "env", "algo", "eval")
        }

    def replace_run(self, **changes: Any) -> TrainConfig:
        return dataclasses.replace(self, run=self.run.replace(**changes))


def _jsonable(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    return value
