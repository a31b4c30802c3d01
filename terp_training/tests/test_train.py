"""Training runs, resumption, export and cards, on tiny runs (a few hundred steps)."""

from __future__ import annotations

import json
import math
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch
from stable_baselines3.common.vec_env import DummyVecEnv

from terp_training import core
from terp_training.export import attention_report
from terp_training.export.cli import export_attn_drl, export_dwa_rl
from terp_training.export.cli import main as export_main
from terp_training.export.tolerance import module_atol
from terp_training.export.torchscript import load_torchscript
from terp_training.export.trained import load_model
from terp_training.gridio import load_grid
from terp_training.models.dwa_rl import policy_logits
from terp_training.train import cli
from terp_training.train.config import ConfigError, TrainConfig
from terp_training.train.envs import make_single_env, sim_config
from terp_training.train.heldout import (
    HELD_OUT_BASE,
    HeldOutEpisode,
    held_out_episodes,
    reset_held_out,
)
from terp_training.train.run import RunDir, RunError, train
from terp_training.train.teacher_ppo import LabelledRolloutBuffer, TeacherLabels, TeacherPPO

CONFIGS = Path(__file__).resolve().parents[1] / "configs"
OBSERVATION = (1, 144, 10, core.OBSERVATION_FEATURES)  # one DWA-RL observation, batch 1

TINY_ATTN = {
    "run": {"algo": "attn-drl", "total_steps": 300, "checkpoint_every": 100, "seed": 3},
    "env": {"families": ["low", "medium"], "sim": {"task.time_limit": 6.0}},
    "algo": {
        "learning_starts": 50,
        "buffer_size": 1000,
        "batch_size": 8,
        "demo_every": 2,
        "demo_until": 300,
        "pi_arch": [32],
        "qf_arch": [32],
    },
    "eval": {"every": 150, "episodes_per_family": 1},
}
TINY_DWA = {
    "run": {"algo": "dwa-rl", "total_steps": 128, "checkpoint_every": 64, "seed": 4},
    "env": {"families": ["flat"], "sim": {"task.time_limit": 4.0}},
    "algo": {
        "n_steps": 64,
        "batch_size": 32,
        "n_epochs": 2,
        "net_arch": [32, 32],
        "rank_bias": 2.0,
    },
    "eval": {"every": 128, "episodes_per_family": 1, "families": ["flat"]},
}


def finite_column(rows, key) -> list[float]:
    values = [r[key] for r in rows if key in r]
    assert values, f"{key} was never logged"
    assert all(math.isfinite(v) for v in values), f"{key} has non-finite values: {values}"
    return values


def moved(before, after) -> float:
    """Largest absolute parameter change between two state dicts."""
    return max(float((before[k] - after[k]).abs().max()) for k in before)


@pytest.fixture(scope="module")
def attn_run(tmp_path_factory) -> RunDir:
    """A tiny Attn-DRL run, trained in two sessions: 200 steps, then resumed to 300."""
    path = tmp_path_factory.mktemp("runs") / "attn"
    config = TrainConfig.from_dict(TINY_ATTN)
    first = train(config, path, progress=False, stop_after=200)
    assert first["ended"] == "paused" and first["checkpoint_step"] == 200
    train(None, path, resume=True, progress=False)
    return RunDir(path)


@pytest.fixture(scope="module", params=["mlp", "row_scorer"])
def dwa_run(request, tmp_path_factory) -> RunDir:
    """A tiny DWA-RL run with each policy network."""
    path = tmp_path_factory.mktemp("runs") / f"dwa_{request.param}"
    data = {**TINY_DWA, "algo": {**TINY_DWA["algo"], "policy": request.param, "row_arch": [16]}}
    train(TrainConfig.from_dict(data), path, progress=False)
    return RunDir(path)


@pytest.fixture(scope="module")
def teacher_run(tmp_path_factory) -> RunDir:
    """A tiny DWA-RL run that imitates the privileged teacher."""
    path = tmp_path_factory.mktemp("runs") / "dwa_teacher"
    algo = {**TINY_DWA["algo"], "policy": "row_scorer", "row_arch": [16], "teacher_epochs": 2}
    train(TrainConfig.from_dict({**TINY_DWA, "algo": algo}), path, progress=False)
    return RunDir(path)


def initial_rank_logits(policy) -> torch.Tensor:
    """The logits an all-zero observation gets: the rank prior alone for either network."""
    with torch.inference_mode():
        return policy_logits(policy)(torch.zeros(OBSERVATION))[0]


# ---- config --------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "name,algo",
    [
        ("attn_drl", "attn-drl"),
        ("attn_drl_fast", "attn-drl"),
        ("dwa_rl", "dwa-rl"),
        ("dwa_rl_terrain", "dwa-rl"),
    ],
)
def test_shipped_configs_load(name, algo):
    config = TrainConfig.load(CONFIGS / f"{name}.toml", algo)
    assert config.run.algo == algo
    assert config.resolved()["run"]["total_steps"] == config.run.total_steps


@pytest.mark.parametrize(
    "data,message",
    [
        ({"run": {"stpes": 5}}, "stpes"),
        ({"algo": {"batch_size": 0}}, "batch_size"),
        ({"algo": {"pi_arch": [64, -1]}}, "pi_arch"),
        ({"run": {"algo": "sac"}}, "run.algo"),
        ({"model": {}}, "model"),
        ({"eval": {"physics": "mujoco"}}, "eval.physics"),
    ],
)
def test_bad_config_is_an_error_naming_the_key(data, message):
    with pytest.raises(ConfigError, match=message):
        TrainConfig.from_dict(data)


def test_config_algo_must_match_the_command(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text('[run]\nalgo = "dwa-rl"\n')
    with pytest.raises(ConfigError, match="attn-drl"):
        TrainConfig.load(path, "attn-drl")
    path.write_text("[run\n")
    with pytest.raises(ConfigError, match="not valid TOML"):
        TrainConfig.load(path)


def test_held_out_seeds_lie_outside_the_training_range():
    episodes = held_out_episodes(("low", "medium"), 3, offset=7)
    assert [e.seed - HELD_OUT_BASE for e in episodes] == [7, 8, 9, 1007, 1008, 1009]
    assert all(e.seed >= 2**31 for e in episodes)


def test_a_held_out_terrain_without_a_benchmark_task_is_redrawn_as_the_benchmark_does():
    # With tasks drawn as the benchmark draws them, this high terrain has no solvable hazard
    # line: the card of the fast-world run stopped there. Its variants are the redraws.
    config = TrainConfig.load(CONFIGS / "attn_drl_fast.toml", "attn-drl")
    env = make_single_env(config, physics="kinematic")
    try:
        reset_held_out(env, HeldOutEpisode("high", 2147486151))
        terrain = env.unwrapped.sim.terrain
        assert terrain.seed == 2147486151 and terrain.variant >= 1  # 4 on this machine
    finally:
        env.close()
    # The card's attention maps reset the sim itself, on the same redraws.
    maps = attention_report.collect_elevations(
        sim_config(config), [HeldOutEpisode("high", 2147486248)], every=10, limit=11
    )
    assert len(maps) == 2 and maps[0]["family"] == "high"


# ---- Attn-DRL ------------------------------------------------------------------------------------
def test_attn_drl_logs_finite_losses_and_evaluations(attn_run):
    rows = attn_run.progress_rows()
    assert max(finite_column(rows, "train/critic_loss")) > 0
    finite_column(rows, "train/actor_loss")
    finite_column(rows, "rollout/ep_rew_mean")
    assert finite_column(rows, "rollout/demo_steps")[-1] > 0  # demonstrations happened
    assert max(finite_column(rows, "train/bc_fraction")) > 0  # ... and were sampled
    finite_column(rows, "train/bc_loss")
    events = list((attn_run.logs / "session-0").glob("events.out.tfevents.*"))
    assert events and all(e.stat().st_size > 0 for e in events)  # TensorBoard logged too
    evals = attn_run.eval_rows()
    assert sorted({r["step"] for r in evals}) == [150, 300]
    assert {r["family"] for r in evals} == {"low", "medium"}
    assert (attn_run.best / "best.json").exists()


def test_attn_drl_weights_moved(attn_run):
    initial = load_model(attn_run, "initial").policy.state_dict()
    final = load_model(attn_run, "final").policy.state_dict()
    assert moved(initial, final) > 1e-4
    # The attention branch itself learnt, not only the heads.
    branch = [k for k in initial if "actor.features_extractor.attention" in k]
    assert branch and max(float((initial[k] - final[k]).abs().max()) for k in branch) > 1e-5


def test_resume_continues_step_count_and_replay_buffer(attn_run):
    sessions = attn_run.sessions()
    assert [(s["first_step"], s["last_step"]) for s in sessions] == [(0, 200), (200, 300)]
    assert [s["ended"] for s in sessions] == ["paused", "finished"]
    steps = [r["time/total_timesteps"] for r in attn_run.progress_rows()]
    assert steps == sorted(steps) and steps[-1] <= 300
    model = load_model(attn_run, "final")
    assert model.num_timesteps == 300
    buffer = attn_run.checkpoint / "replay_buffer.pkl"
    model.load_replay_buffer(buffer)
    assert model.replay_buffer.size() == 300  # both sessions' transitions
    assert model.actor.optimizer.state  # Adam moments came back with the model


def test_starting_into_an_existing_run_is_refused(attn_run):
    with pytest.raises(RunError, match="already holds a run"):
        train(TrainConfig.from_dict(TINY_ATTN), attn_run.path)
    changed = TrainConfig.from_dict({**TINY_ATTN, "algo": {**TINY_ATTN["algo"], "tau": 0.5}})
    with pytest.raises(ConfigError, match="differs"):
        train(changed, attn_run.path, resume=True)


def test_attn_drl_export_round_trip(attn_run, tmp_path, golden_atol):
    report = export_attn_drl(attn_run, tmp_path, "final", per_family=0)
    assert "attention.pt" in report["files"]
    attention = load_torchscript(tmp_path / "attention.pt")
    e_n = load_grid(tmp_path / "attention.golden_input.txt")
    with torch.inference_mode():
        a = attention(torch.from_numpy(e_n[None, None].astype(np.float32)))[0].numpy()
    atol = golden_atol(tmp_path / "attention")
    np.testing.assert_allclose(a, load_grid(tmp_path / "attention.golden_output.txt"), 0, atol)
    # The exported branch is the trained actor's: same mask as the Python module.
    features = load_model(attn_run).actor.features_extractor
    with torch.inference_mode():
        expected = features.attention_mask()(torch.from_numpy(e_n[None, None].astype(np.float32)))
    np.testing.assert_allclose(a, expected[0].numpy(), rtol=0, atol=atol)
    meta = json.loads((tmp_path / "attention.json").read_text())
    assert meta["grid_size"] == 40 and meta["steps"] == 300 and meta["resumptions"] == 1
    actor = load_torchscript(tmp_path / "attn_drl_actor.pt")
    golden = np.load(tmp_path / "attn_drl_actor.golden.npz")
    with torch.inference_mode():
        action = actor(torch.from_numpy(golden["elevation"]), torch.from_numpy(golden["vector"]))
    atol = golden_atol(tmp_path / "attn_drl_actor")
    np.testing.assert_allclose(action.numpy(), golden["action"], rtol=0, atol=atol)
    assert np.all(np.abs(golden["action"]) <= 1.0)


@pytest.mark.slow
def test_attn_drl_card_and_attention_report(attn_run, tmp_path):
    report = export_attn_drl(attn_run, tmp_path, "final", per_family=1)
    assert set(report["summary"]) == {"Attn-DRL actor", "heading controller"}
    card = (tmp_path / "attn_drl_card.md").read_text()
    assert "1 resumption(s)" in card and "| Attn-DRL actor | curb |" in card
    for name in ("attn_drl_curves.png", "attn_drl_attention.png"):
        assert (tmp_path / name).stat().st_size > 10_000
    stats = json.loads((tmp_path / "attn_drl_attention.json").read_text())["medians"]
    assert stats["uniform_cv"] == pytest.approx(0.0, abs=1e-6)
    assert stats["initial_cv"] > 0 and stats["trained_cv"] > 0
    maps = json.loads((tmp_path / "attn_drl_attention.json").read_text())["maps"]
    for key in ("trained_lethal_iou_vs_uniform", "trained_cost_change_vs_uniform"):
        assert stats[key] == pytest.approx(float(np.median([m[key] for m in maps])))


# ---- DWA-RL -------------------------------------------------------------------------------------
def test_dwa_rl_logs_finite_losses_and_moves_weights(dwa_run):
    rows = dwa_run.progress_rows()
    finite_column(rows, "train/value_loss")
    finite_column(rows, "train/policy_gradient_loss")
    initial = load_model(dwa_run, "initial").policy.state_dict()
    final = load_model(dwa_run, "final").policy.state_dict()
    assert moved(initial, final) > 1e-5
    # rank_bias 2: row 0 starts about e^2 likelier than row 143, falling row by row.
    logits = initial_rank_logits(load_model(dwa_run, "initial").policy)
    assert float(logits[0] - logits[-1]) == pytest.approx(2.0, abs=0.05)
    assert bool(torch.all(logits.diff() < 0))
    assert [r["step"] for r in dwa_run.eval_rows()] == [128]


def test_dwa_rl_export_matches_the_trained_policy(dwa_run, tmp_path, golden_atol):
    model = load_model(dwa_run)
    net = policy_logits(model.policy)
    obs = torch.rand(3, *OBSERVATION[1:])
    with torch.inference_mode():
        logits = model.policy.get_distribution(obs).distribution.logits
        # SB3 normalises logits (log-softmax): compare up to a per-row constant.
        ours = torch.log_softmax(net(obs), dim=1)
    np.testing.assert_allclose(ours.numpy(), logits.numpy(), atol=1e-5)
    export_dwa_rl(dwa_run, tmp_path, "final", per_family=0)
    policy = load_torchscript(tmp_path / "dwa_rl_policy.pt")
    golden_in = load_grid(tmp_path / "dwa_rl_policy.golden_input.txt").reshape(
        1, 144, 10, core.OBSERVATION_FEATURES
    )
    with torch.inference_mode():
        out = policy(torch.from_numpy(golden_in.astype(np.float32))).numpy()
    np.testing.assert_allclose(
        out.ravel(),
        load_grid(tmp_path / "dwa_rl_policy.golden_output.txt").ravel(),
        rtol=0,
        atol=golden_atol(tmp_path / "dwa_rl_policy"),
    )


class CountingEnv(gym.Env):
    """Observation k (every entry) at the k-th call of reset/step, info["teacher"] = k % 5 and
    info["teacher_safe"] = rows k % 5 and (k + 2) % 5, episodes of 3 steps: labels that name
    the observation they belong to. Row (k + 4) % 5 is closed (action_masks); `taken` records
    (k, action) for each step."""

    observation_space = gym.spaces.Box(0.0, 1e6, (2,), np.float32)
    action_space = gym.spaces.Discrete(5)

    def __init__(self) -> None:
        self.k, self.t = 0, 0
        self.taken: list[tuple[int, int]] = []

    def action_masks(self) -> np.ndarray:
        return np.arange(5) != (self.k + 4) % 5

    def _out(self):
        self.k += 1
        safe = np.isin(np.arange(5), [self.k % 5, (self.k + 2) % 5])
        return np.full(2, self.k, np.float32), {"teacher": self.k % 5, "teacher_safe": safe}

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.t = 0
        return self._out()

    def step(self, action):
        self.taken.append((self.k, int(action)))
        self.t += 1
        obs, info = self._out()
        return obs, 0.0, self.t >= 3, False, info


def test_teacher_labels_belong_to_the_observations_they_are_stored_with():
    env = TeacherLabels(DummyVecEnv([CountingEnv, CountingEnv]))
    model = TeacherPPO("MlpPolicy", env, n_steps=8, batch_size=8, n_epochs=1, teacher_epochs=1,
                       seed=0)  # fmt: skip
    model.learn(16)
    buffer = model.rollout_buffer
    assert isinstance(buffer, LabelledRolloutBuffer)
    assert buffer.generator_ready  # flattened by PPO's update
    observations, labels, safe, masks = buffer.labelled_observations()
    assert labels.shape == (16,) and labels.min() >= 0 and safe.shape == (16, 5)
    np.testing.assert_array_equal(masks, np.arange(5) != (observations[:, :1] + 4) % 5)
    k = observations[:, 0].astype(int)
    np.testing.assert_array_equal(labels, k % 5)
    np.testing.assert_array_equal(
        np.nonzero(safe)[1].reshape(16, 2), np.sort([k % 5, (k + 2) % 5], 0).T
    )
    buffer.reset()
    buffer.labels[:] = np.arange(16).reshape(8, 2)  # (steps, envs), unflattened
    buffer.safe[:, :, 0] = np.arange(16).reshape(8, 2) % 3 == 0
    buffer.observations[:, :, 0] = np.arange(16).reshape(8, 2)
    observations, labels, safe, _ = buffer.labelled_observations()
    np.testing.assert_array_equal(labels, observations[:, 0])
    np.testing.assert_array_equal(safe[:, 0], observations[:, 0] % 3 == 0)


def test_imitation_loss_is_minus_log_p_of_the_safe_rows_plus_the_weighted_row_term():
    env = TeacherLabels(DummyVecEnv([CountingEnv]))
    model = TeacherPPO("MlpPolicy", env, n_steps=8, batch_size=8, teacher_epochs=1, seed=0,
                       row_weight=0.5)  # fmt: skip
    obs = torch.tensor([[1.0, 1.0], [2.0, 2.0]])
    rows = torch.tensor([0, 3])
    safe = torch.tensor([[True, False, True, False, False], [False] * 5])  # none in state 2
    open_rows = torch.ones(2, 5, dtype=torch.bool)
    with torch.no_grad():
        p = model.policy.get_distribution(obs).distribution.probs
        expected = 0.5 * -torch.log(p[[0, 1], rows]).mean() - torch.log(p[0, 0] + p[0, 2])
        loss = model.imitation_loss(obs, rows, safe, open_rows)
    assert loss.item() == pytest.approx(expected.item(), rel=1e-5)
    # Under a mask the probabilities are those of the open rows; a closed teacher row (state
    # 2's row 3) drops out of the row term instead of costing log(0).
    masks = torch.tensor([[True, True, True, False, True], [True, True, True, False, False]])
    with torch.no_grad():
        q = model.policy.get_distribution(obs, action_masks=masks).distribution.probs
        expected = 0.5 * -torch.log(q[0, 0]) - torch.log(q[0, 0] + q[0, 2])
        loss = model.imitation_loss(obs, rows, safe, masks)
    assert torch.all(q[~masks] < 1e-6)
    assert loss.item() == pytest.approx(expected.item(), rel=1e-5)


def test_masked_rollouts_never_take_a_closed_row():
    envs = [CountingEnv(), CountingEnv()]
    env = TeacherLabels(DummyVecEnv([lambda e=e: e for e in envs]))
    model = TeacherPPO("MlpPolicy", env, n_steps=32, batch_size=16, n_epochs=1, teacher_epochs=1,
                       seed=0)  # fmt: skip
    model.learn(256)
    taken = [pair for e in envs for pair in e.taken]
    assert len(taken) >= 256
    closed = [(k, a) for k, a in taken if a == (k + 4) % 5]
    assert closed == [], f"{len(closed)} closed rows sampled"
    assert {a for _, a in taken} == set(range(5))  # every row is open somewhere


def test_dwa_rl_imitation_logs_its_loss_and_agreement(teacher_run, tmp_path):
    rows = teacher_run.progress_rows()
    loss = finite_column(rows, "train/teacher_loss")
    assert all(v > 0.0 for v in loss)
    for key in ("train/teacher_agreement", "train/teacher_safe_choice"):
        assert all(0.0 <= v <= 1.0 for v in finite_column(rows, key))
    export_dwa_rl(teacher_run, tmp_path, "final", per_family=1)
    card = (tmp_path / "dwa_rl_card.md").read_text()
    assert "privileged teacher" in card and "DwaRlRowScorer" in card


# ---- the CLI -------------------------------------------------------------------------------------
def test_cli_reports_bad_input_with_exit_status_2(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("[algo]\nbatch_sise = 3\n")
    assert cli.main(["attn-drl", "--config", str(bad), "--run", str(tmp_path / "r")]) == 2
    assert "batch_sise" in capsys.readouterr().err
    assert cli.main(["dwa-rl", "--run", str(tmp_path / "none"), "--resume"]) == 2


def test_export_refuses_a_run_that_is_still_training(teacher_run, tmp_path, capsys):
    copy = tmp_path / "run"
    shutil.copytree(teacher_run.path, copy)
    sessions = json.loads((copy / "sessions.json").read_text())
    sessions[-1]["ended"] = "running"
    (copy / "sessions.json").write_text(json.dumps(sessions))
    out = tmp_path / "out"
    assert export_main(["dwa-rl", "--run", str(copy), "--out", str(out), "--episodes", "0"]) == 2
    assert "still training" in capsys.readouterr().err and not out.exists()


@pytest.mark.slow
def test_sigterm_checkpoints_and_the_run_resumes(tmp_path):
    """A run killed politely (SIGTERM) saves a checkpoint and resumes as the same run."""
    config = tmp_path / "tiny.toml"
    config.write_text(
        '[run]\nalgo = "dwa-rl"\ntotal_steps = 100000\ncheckpoint_every = 100000\n'
        '[env]\nfamilies = ["flat"]\n[algo]\nn_steps = 64\nbatch_size = 32\nn_epochs = 1\n'
        "net_arch = [16]\n[eval]\nevery = 100000\n"
    )
    run = tmp_path / "run"
    command = [sys.executable, "-m", "terp_training.train.cli", "dwa-rl", "--config", str(config)]
    process = subprocess.Popen([*command, "--run", str(run), "--no-progress"])
    deadline = time.monotonic() + 120
    while (
        time.monotonic() < deadline and not (run / "logs" / "session-0" / "progress.csv").exists()
    ):
        time.sleep(0.5)
    time.sleep(1.0)
    os.kill(process.pid, signal.SIGTERM)
    assert process.wait(timeout=120) == 3  # stopped before total_steps
    sessions = RunDir(run).sessions()
    assert sessions[0]["ended"] == "interrupted"
    stopped_at = sessions[0]["checkpoint_step"]
    assert stopped_at > 0
    resumed = subprocess.run(
        [*command[:-2], "--run", str(run), "--resume", "--stop-after", "64", "--no-progress"],
        check=False,
    )
    assert resumed.returncode == 3
    sessions = RunDir(run).sessions()
    assert sessions[1]["first_step"] == stopped_at
    assert sessions[1]["last_step"] >= stopped_at + 64


# ---- the shipped models --------------------------------------------------------------------------
MODELS = Path(__file__).resolve().parents[2] / "models"


def _attention(module, e_n: np.ndarray) -> np.ndarray:
    with torch.inference_mode():
        return module(torch.from_numpy(e_n[None, None]))[0].numpy()


def _actor(module, elevation: np.ndarray, vector: np.ndarray) -> np.ndarray:
    with torch.inference_mode():
        return module(torch.from_numpy(elevation), torch.from_numpy(vector)).numpy()


def _policy(module, obs: np.ndarray) -> np.ndarray:
    with torch.inference_mode():
        shape = (1, 144, 10, core.OBSERVATION_FEATURES)
        return module(torch.from_numpy(obs.reshape(shape))).numpy().ravel()


def _nudged(path: Path, parameter: str, delta: float = 1e-3):
    """The TorchScript file at `path` with the first value of `parameter` moved by `delta`."""
    module = load_torchscript(path)
    with torch.no_grad():
        dict(module.named_parameters())[parameter].view(-1)[0] += delta
    return module


@pytest.mark.golden
def test_shipped_models_reproduce_their_golden_pairs(golden_atol, cell_moved):
    """Each shipped file reproduces its golden output within the tolerance its export derived
    from the network's float32 sums (terp_training.export.tolerance), and that tolerance is
    tight enough to see a weight nudged by 1e-3 and one input cell moved."""
    for name in ("attention", "attention_tilt"):  # the DDPG branch, the tilt-supervised one
        stem = MODELS / name
        attention, atol = load_torchscript(f"{stem}.pt"), golden_atol(stem)
        e_n = load_grid(f"{stem}.golden_input.txt").astype(np.float32)
        expected = load_grid(f"{stem}.golden_output.txt")
        assert atol == pytest.approx(module_atol(attention, expected, e_n.size), rel=1e-6)
        a = _attention(attention, e_n)
        np.testing.assert_allclose(a, expected, rtol=0, atol=atol)
        assert a.std() / a.mean() > 0.1  # a real mask, not a constant
        nudged = _nudged(MODELS / f"{name}.pt", "branch.conv.weight")
        assert np.abs(_attention(nudged, e_n) - expected).max() > atol
        assert np.abs(_attention(attention, cell_moved(e_n)) - expected).max() > atol

    stem = MODELS / "attn_drl_actor"
    actor, atol = load_torchscript(f"{stem}.pt"), golden_atol(stem)
    golden = np.load(f"{stem}.golden.npz")
    elevation, vector = golden["elevation"], golden["vector"]
    cells = elevation.shape[-1] ** 2
    assert atol == pytest.approx(module_atol(actor, golden["action"], cells), rel=1e-6)
    np.testing.assert_allclose(_actor(actor, elevation, vector), golden["action"], 0, atol)
    nudged = _nudged(MODELS / "attn_drl_actor.pt", "features.vector.0.weight")
    assert np.abs(_actor(nudged, elevation, vector) - golden["action"]).max() > atol
    moved = _actor(actor, cell_moved(elevation), vector)
    assert np.abs(moved - golden["action"]).max() > atol

    stem = MODELS / "dwa_rl_policy"
    policy, atol = load_torchscript(f"{stem}.pt"), golden_atol(stem)
    obs = load_grid(f"{stem}.golden_input.txt").astype(np.float32)
    expected = load_grid(f"{stem}.golden_output.txt").ravel()
    assert atol == pytest.approx(module_atol(policy, expected), rel=1e-6)
    np.testing.assert_allclose(_policy(policy, obs), expected, rtol=0, atol=atol)
    nudged = _nudged(MODELS / "dwa_rl_policy.pt", "body.mlp.0.bias")
    assert np.abs(_policy(nudged, obs) - expected).max() > atol
    moved = obs.copy()
    moved[0, 0] += 0.01  # the best row's v in the newest frame, 0.01 m/s off
    assert np.abs(_policy(policy, moved) - expected).max() > atol
    for name in ("attention", "attn_drl_actor", "dwa_rl_policy"):
        meta = json.loads((MODELS / f"{name}.json").read_text())
        # trained for real, and the file is the run's last step when it was exported, or the
        # run's best held-out checkpoint (terp-export --which best) of a finished run
        assert meta["steps"] >= 20_000
        if meta["model"] == "best":
            assert 0 < meta["model_step"] <= meta["steps"]
        else:
            assert meta["model_step"] == meta["steps"]
        assert meta["config"]["run"]["algo"] in ("attn-drl", "dwa-rl")
