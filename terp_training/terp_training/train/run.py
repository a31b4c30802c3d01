"""A training run: its folder, checkpoints, logs, held-out evaluation and resumption.

Folder layout (``runs/NAME`` by default)::

    config.json            the resolved config (every default filled in)
    sessions.json          one entry per start: first/last step, wall time, how it ended
    checkpoint/            model.zip, replay_buffer.pkl (DDPG), rng.pkl, state.json
    best/model.zip         the checkpoint with the best held-out success so far (+ best.json)
    initial/model.zip      the network before any update (for comparisons)
    logs/session-K/        SB3's progress.csv and TensorBoard events of session K
    eval.csv               one row per held-out episode of every evaluation

A run interrupted at any moment (Ctrl-C, SIGTERM, a kill) resumes from ``checkpoint/`` as the
same run: step count, replay buffer, optimiser states, action-noise and RNG states come back.
What is lost is the work since that checkpoint and the episodes in progress (the envs start
fresh episodes, seeded seed + 1000 * session, so a resumed run does not replay its start).
Ctrl-C and SIGTERM save a checkpoint before exiting. Checkpoints are written to a temporary
folder and swapped in by renames, so a kill while saving leaves the previous one intact.
"""

from __future__ import annotations

import csv
import json
import pickle
import random
import shutil
import signal
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
import torch
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.logger import configure
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from tqdm import tqdm

from terp_training.models.dwa_rl import deployed_action
from terp_training.train.algorithms import ALGORITHM_CLASSES, build_model
from terp_training.train.config import ConfigError, TrainConfig
from terp_training.train.envs import make_single_env, make_vec_env
from terp_training.train.heldout import held_out_episodes, run_episode, summarize

EVAL_FIELDS = ("step", "family", "seed", "outcome", "cause", "return", "steps")


class RunError(RuntimeError):
    """A run folder that cannot be started or resumed as asked."""


class RunDir:
    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)

    # files
    config = property(lambda self: self.path / "config.json")
    sessions_file = property(lambda self: self.path / "sessions.json")
    checkpoint = property(lambda self: self.path / "checkpoint")
    best = property(lambda self: self.path / "best")
    eval_csv = property(lambda self: self.path / "eval.csv")
    logs = property(lambda self: self.path / "logs")

    def exists(self) -> bool:
        return self.config.exists()

    def sessions(self) -> list[dict[str, Any]]:
        return json.loads(self.sessions_file.read_text()) if self.sessions_file.exists() else []

    def write_sessions(self, sessions: list[dict[str, Any]]) -> None:
        _write_atomic(self.sessions_file, json.dumps(sessions, indent=2) + "\n")

    def latest_checkpoint(self) -> Path | None:
        """checkpoint/, or checkpoint.old/ if a kill hit between the two renames of a save."""
        for candidate in (self.checkpoint, self.path / "checkpoint.old"):
            if (candidate / "state.json").exists():
                return candidate
        return None

    def load_config(self) -> TrainConfig:
        return TrainConfig.from_dict(json.loads(self.config.read_text()))

    def progress_rows(self) -> list[dict[str, float]]:
        """SB3's logged rows of all sessions, in step order. A session's rows past the step
        its successor resumed from were lost with the interruption, so they are dropped."""
        sessions = self.sessions()
        rows: list[dict[str, float]] = []
        for k in range(len(sessions)):
            path = self.logs / f"session-{k}" / "progress.csv"
            if not path.exists():
                continue
            end = sessions[k + 1]["first_step"] if k + 1 < len(sessions) else None
            with path.open() as f:
                for row in csv.DictReader(f):
                    values = {key: float(v) for key, v in row.items() if v not in ("", None)}
                    step = values.get("time/total_timesteps")
                    if step is not None and (end is None or step <= end):
                        rows.append(values)
        return rows

    def eval_rows(self) -> list[dict[str, Any]]:
        if not self.eval_csv.exists():
            return []
        with self.eval_csv.open() as f:
            return [_parse_eval_row(row) for row in csv.DictReader(f)]


def _parse_eval_row(row: dict[str, str]) -> dict[str, Any]:
    out: dict[str, Any] = dict(row)
    for key in ("step", "seed", "steps"):
        out[key] = int(row[key])
    out["return"] = float(row["return"])
    return out


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    tmp.replace(path)


# ---- checkpoints -------------------------------------------------------------------------------
def save_checkpoint(model: BaseAlgorithm, run: RunDir, session: dict[str, Any]) -> None:
    tmp = run.path / "checkpoint.tmp"
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir()
    model.save(tmp / "model.zip")
    if isinstance(model, OffPolicyAlgorithm):
        model.save_replay_buffer(tmp / "replay_buffer.pkl")
    # SB3's Gaussian action noise draws from numpy's global RNG: its state is the noise state.
    rng = {
        "numpy": np.random.get_state(),  # noqa: NPY002
        "torch": torch.get_rng_state(),
        "python": random.getstate(),
    }
    (tmp / "rng.pkl").write_bytes(pickle.dumps(rng))
    state = {"steps": int(model.num_timesteps), "saved": time.strftime("%Y-%m-%dT%H:%M:%S")}
    (tmp / "state.json").write_text(json.dumps(state) + "\n")
    old = run.path / "checkpoint.old"
    shutil.rmtree(old, ignore_errors=True)
    if run.checkpoint.exists():
        run.checkpoint.rename(old)
    tmp.rename(run.checkpoint)
    shutil.rmtree(old, ignore_errors=True)
    session["checkpoint_step"] = int(model.num_timesteps)


def load_checkpoint(config: TrainConfig, where: Path, env, tensorboard_dir: str) -> BaseAlgorithm:
    cls = ALGORITHM_CLASSES[config.run.algo]
    model = cls.load(where / "model.zip", env=env, tensorboard_log=tensorboard_dir)
    if isinstance(model, OffPolicyAlgorithm):
        model.load_replay_buffer(where / "replay_buffer.pkl")
    rng = pickle.loads((where / "rng.pkl").read_bytes())
    np.random.set_state(rng["numpy"])  # noqa: NPY002
    torch.set_rng_state(rng["torch"])
    random.setstate(rng["python"])
    # The saved last observation belongs to an episode that no longer exists: start new ones.
    model._last_obs = None  # SB3 resets the envs when this is None
    return model


# ---- callbacks ---------------------------------------------------------------------------------
class _Stop:
    """Ctrl-C / SIGTERM ask the run to checkpoint and stop; a second Ctrl-C aborts at once."""

    def __init__(self) -> None:
        self.requested = False

    @contextmanager
    def installed(self) -> Iterator[None]:
        def handler(signum, frame):
            if self.requested and signum == signal.SIGINT:
                raise KeyboardInterrupt
            self.requested = True

        previous = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
        try:
            yield
        finally:
            for s, h in previous.items():
                signal.signal(s, h)


class RunCallback(BaseCallback):
    """Progress bar, periodic checkpoints, held-out evaluation and stop requests."""

    def __init__(
        self,
        config: TrainConfig,
        run: RunDir,
        session: dict[str, Any],
        sessions: list[dict[str, Any]],
        stop: _Stop,
        progress: bool,
    ) -> None:
        super().__init__()
        self.config, self.run, self.session, self.sessions = config, run, session, sessions
        self.stop, self.show_progress = stop, progress
        self.started = time.perf_counter()
        self.wall_before = session["wall_s"]
        self.eval_env = None
        self.episodes = held_out_episodes(
            config.eval.families, config.eval.episodes_per_family, config.eval.seed_offset
        )
        self.bar: tqdm | None = None

    def _on_training_start(self) -> None:
        steps = self.model.num_timesteps
        self.next_checkpoint = (steps // self.config.run.checkpoint_every + 1) * (
            self.config.run.checkpoint_every
        )
        self.next_eval = (steps // self.config.eval.every + 1) * self.config.eval.every
        self.bar = tqdm(
            total=self.config.run.total_steps,
            initial=steps,
            unit="step",
            desc=f"{self.config.run.algo} {self.run.path.name}",
            disable=not self.show_progress,
            dynamic_ncols=True,
            # A redirected log gets one line every 30 s instead of ten updates a second.
            mininterval=0.1 if sys.stderr.isatty() else 30.0,
        )

    def _on_step(self) -> bool:
        if self.bar is not None:
            self.bar.update(self.model.num_timesteps - self.bar.n)
        # A stop request ends learn() before SB3 stores this step's transition: the one step
        # in flight is lost, nothing else.
        return not self.stop.requested

    def _on_rollout_start(self) -> None:
        self.between_rollouts()

    def between_rollouts(self) -> None:
        """Between rollouts the learner is consistent (every transition stored, the update of
        the last rollout done): the place for evaluations and checkpoints."""
        steps = self.model.num_timesteps
        if steps >= self.next_eval:
            self.next_eval = (steps // self.config.eval.every + 1) * self.config.eval.every
            self.evaluate()
        if steps >= self.next_checkpoint:
            every = self.config.run.checkpoint_every
            self.next_checkpoint = (steps // every + 1) * every
            self.checkpoint()

    def _on_training_end(self) -> None:
        if self.bar is not None:
            self.bar.close()

    def close(self) -> None:
        """After the session's last evaluation (train() calls it)."""
        if self.eval_env is not None:
            self.eval_env.close()
            self.eval_env = None

    def update_session(self) -> None:
        self.session["last_step"] = int(self.model.num_timesteps)
        self.session["wall_s"] = round(self.wall_before + time.perf_counter() - self.started, 1)
        self.run.write_sessions(self.sessions)

    def checkpoint(self) -> None:
        save_checkpoint(self.model, self.run, self.session)
        self.update_session()

    def evaluate(self) -> dict[str, float]:
        if self.eval_env is None:
            self.eval_env = make_single_env(
                self.config, families=self.config.eval.families, physics=self.config.eval.physics
            )
        step = int(self.model.num_timesteps)

        def policy(obs, info):
            if "feasible" in info:  # DWA-RL: the rule the planner executes (best feasible row)
                obs_t, _ = self.model.policy.obs_to_tensor(obs)
                with torch.no_grad():
                    dist = self.model.policy.get_distribution(obs_t).distribution
                return deployed_action(dist.logits[0].cpu().numpy(), info["feasible"])
            return self.model.predict(obs, deterministic=True)[0]

        rows = [run_episode(self.eval_env, e, policy) | {"step": step} for e in self.episodes]
        write_header = not self.run.eval_csv.exists()
        with self.run.eval_csv.open("a", newline="") as f:
            writer = csv.DictWriter(f, EVAL_FIELDS, extrasaction="ignore")
            if write_header:
                writer.writeheader()
            writer.writerows(rows)
        summary = summarize(rows)
        for key, value in summary.items():
            self.logger.record(f"eval/{key}", value)
        self.logger.record("time/total_timesteps", step)
        self.logger.dump(step)
        if self.bar is not None:
            self.bar.set_postfix(eval_success=f"{summary['success_rate']:.2f}")
        self._keep_best(summary, step)
        return summary

    def _keep_best(self, summary: dict[str, float], step: int) -> None:
        best_json = self.run.best / "best.json"
        score = (summary["success_rate"], summary["return_mean"])
        if best_json.exists():
            best = json.loads(best_json.read_text())
            if score <= (best["success_rate"], best["return_mean"]):
                return
        self.run.best.mkdir(exist_ok=True)
        self.model.save(self.run.best / "model.zip")
        _write_atomic(best_json, json.dumps({"step": step, **summary}, indent=2) + "\n")


# ---- the entry point ---------------------------------------------------------------------------
def train(
    config: TrainConfig | None,
    run_path: str | Path,
    resume: bool = False,
    progress: bool = True,
    stop_after: int | None = None,
) -> dict[str, Any]:
    """Starts (config given, folder new) or resumes (resume=True) a run; returns its last
    session entry. `stop_after` ends this session after that many more steps (tests, or
    training in slices); the run resumes later as usual. A config passed with resume=True
    must equal the run's, except run.total_steps (a run may be extended)."""
    run = RunDir(run_path)
    config = _settle_config(run, config, resume)
    sessions = run.sessions()
    for earlier in sessions:
        if earlier["ended"] == "running":  # that process died without a word
            earlier["ended"] = "killed"
    checkpoint = run.latest_checkpoint() if resume else None
    k = len(sessions)
    if checkpoint is None and resume and sessions:
        # The run started but never reached its first checkpoint: start it over.
        k = 0
        sessions = []
        shutil.rmtree(run.logs, ignore_errors=True)
        run.eval_csv.unlink(missing_ok=True)

    torch.set_num_threads(config.run.torch_threads)
    log_dir = run.logs / f"session-{k}"
    shutil.rmtree(log_dir, ignore_errors=True)
    env = make_vec_env(config, seed=config.run.seed + 1000 * k)
    if checkpoint is not None:
        model = load_checkpoint(config, checkpoint, env, str(log_dir))
        _truncate_eval_csv(run, model.num_timesteps)
    else:
        model = build_model(config, env, str(log_dir))
        # The untrained network, kept for comparisons (the attention report's "initial" mask).
        (run.path / "initial").mkdir(exist_ok=True)
        model.save(run.path / "initial" / "model.zip")
    logger = configure(str(log_dir), ["csv", "tensorboard"])
    model.set_logger(logger)
    first = int(model.num_timesteps)
    session = {
        "session": k,
        "first_step": first,
        "last_step": first,
        "wall_s": 0.0,
        "started": time.strftime("%Y-%m-%dT%H:%M:%S"),
        "ended": "running",
    }
    sessions.append(session)
    run.write_sessions(sessions)

    stop_at = config.run.total_steps
    if stop_after is not None:
        stop_at = min(stop_at, first + stop_after)
    stop = _Stop()
    callback = RunCallback(config, run, session, sessions, stop, progress)
    try:
        if stop_at <= first:
            raise RunError(f"{run.path} has already reached total_steps = {first}")
        with stop.installed():
            model.learn(
                stop_at - first,
                callback=CallbackList([callback]),
                reset_num_timesteps=False,
                log_interval=1 if config.run.algo == "dwa-rl" else 4,
            )
    except KeyboardInterrupt:
        session["ended"] = "aborted"
        callback.update_session()
        raise
    else:
        if not stop.requested:
            callback.between_rollouts()  # an evaluation due at the last step
        callback.checkpoint()
        done = model.num_timesteps >= config.run.total_steps
        session["ended"] = "finished" if done else "interrupted" if stop.requested else "paused"
        callback.update_session()
    finally:
        callback.close()
        env.close()
        logger.close()
    return session


def _settle_config(run: RunDir, config: TrainConfig | None, resume: bool) -> TrainConfig:
    if not resume:
        if config is None:
            raise RunError("a new run needs a config")
        if run.exists():
            raise RunError(
                f"{run.path} already holds a run: resume it (--resume) or choose another folder"
            )
        run.path.mkdir(parents=True, exist_ok=True)
        _write_atomic(run.config, json.dumps(config.resolved(), indent=2) + "\n")
        return config
    if not run.exists():
        raise RunError(f"{run.path} holds no run to resume (no config.json)")
    saved = run.load_config()
    if config is None:
        return saved
    if config.replace_run(total_steps=saved.run.total_steps).resolved() != saved.resolved():
        raise ConfigError(
            f"the config differs from the one {run.path} was started with (only run.total_steps "
            "may change on resume)"
        )
    _write_atomic(run.config, json.dumps(config.resolved(), indent=2) + "\n")
    return config


def _truncate_eval_csv(run: RunDir, step: int) -> None:
    """Drops evaluations made after the checkpoint being resumed (the run redoes them)."""
    rows = [r for r in run.eval_rows() if r["step"] <= step]
    if not run.eval_csv.exists():
        return
    with run.eval_csv.open("w", newline="") as f:
        writer = csv.DictWriter(f, EVAL_FIELDS, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(rows)
