"""``terp-export``: a trained run -> TorchScript files, held-out scores and a model card.

    terp-export attn-drl --run runs/attn_drl --out models [--which final] [--episodes 10]
    terp-export dwa-rl   --run runs/dwa_rl   --out models [--which final] [--episodes 20]
    terp-export tilt-attention --run runs/tilt_attention [--out models] [--name attention_tilt]

attn-drl writes ``attention.pt`` (E_N -> A, the cost-map plugin's default model) and
``attn_drl_actor.pt`` (the end-to-end actor), dwa-rl writes ``dwa_rl_policy.pt``
(observation -> logits, the planner's default policy); each with its golden pair and JSON.
Then the exported files themselves are driven through held-out episodes next to a baseline
(the heading controller, resp. the classic DWA choice of the same core), and the card
(``*_card.md``), learning curves and evaluation rows (``*_eval.json``) are written.
``--episodes 0`` exports only.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
import torch
from tqdm import tqdm

from terp_training.envs import AttnDrlRewardParams
from terp_training.export import attention_report
from terp_training.export.card import (
    paired_lines,
    plot_curves,
    run_summary,
    summaries,
    write_card,
)
from terp_training.export.tilt_attention import export_tilt_attention
from terp_training.export.tolerance import module_atol
from terp_training.export.torchscript import (
    export_attention_mask,
    export_policy,
    load_torchscript,
    torchscript_quietly,
)
from terp_training.export.trained import AttnDrlActor, load_model
from terp_training.models.dwa_rl import deployed_action, policy_logits
from terp_training.paths import models_dir
from terp_training.train.demo_ddpg import heading_demonstrator
from terp_training.train.envs import make_single_env, sim_config
from terp_training.train.heldout import held_out_episodes, reset_held_out, run_episode
from terp_training.train.run import RunDir
from terp_training.train.tilt_attention import TiltRunError

ATTN_FAMILIES = ("low", "medium", "high", "curb")
# Held-out seeds of the card: offset 500 keeps them apart from the in-training evaluations.
CARD_SEED_OFFSET = 500


def _metadata(run: RunDir, which: str, what: str, model) -> dict[str, Any]:
    summary = run_summary(run)
    return {
        "what": what,
        "training_run": run.path.name,
        "model": which,
        "model_step": int(model.num_timesteps),
        "steps": summary["steps"],
        "wall_s": summary["wall_s"],
        "resumptions": summary["resumptions"],
        "config": run.load_config().resolved(),
    }


def _evaluate(
    config, families, per_family: int, time_limit: float | None, policies: dict[str, Any]
) -> dict[str, list]:
    """Every policy through the same held-out episodes, in pybullet (the evaluation's world,
    whatever the run trained on); `time_limit` [s] replaces the training episodes' limit (None:
    keep it)."""
    episodes = held_out_episodes(families, per_family, CARD_SEED_OFFSET)
    if time_limit is not None:
        sim = {**config.env.sim, "task.time_limit": time_limit}
        config = dataclasses.replace(config, env=dataclasses.replace(config.env, sim=sim))
    env = make_single_env(config, families=tuple(families), physics="pybullet")
    results: dict[str, list] = {}
    try:
        for name, policy in policies.items():
            results[name] = [
                run_episode(env, e, policy) for e in tqdm(episodes, desc=name, unit="episode")
            ]
    finally:
        env.close()
    return results


def _limit_note(config, time_limit: float | None) -> str:
    trained = sim_config(config).task.time_limit
    used = trained if time_limit is None else time_limit
    return f"Episodes end after {used:g} s (training episodes: {trained:g} s)."


def export_attn_drl(
    run: RunDir, out: Path, which: str, per_family: int, time_limit: float | None = None
) -> dict[str, Any]:
    config = run.load_config()
    model = load_model(run, which)
    features = model.actor.features_extractor
    env = make_single_env(config, families=("medium",))
    obs, _ = reset_held_out(env, held_out_episodes(("medium",), 1, CARD_SEED_OFFSET)[0])
    resolution = float(env.unwrapped.sim.perception.resolution)
    env.close()
    meta = _metadata(
        run, which, "Attn-DRL attention branch: E_N -> A = sum_k F_ref[k] (Eq. 7)", model
    )
    meta |= {"grid_size": int(obs["elevation"].shape[-1]), "resolution": resolution}
    attention = export_attention_mask(
        features.attention_mask(), out / "attention.pt", obs["elevation"][0], meta
    )
    actor = AttnDrlActor(model.actor).eval()
    example = (torch.from_numpy(obs["elevation"][None]), torch.from_numpy(obs["vector"][None]))
    actor_path = out / "attn_drl_actor.pt"
    with torchscript_quietly(), torch.inference_mode():
        torch.jit.trace(actor, example).save(str(actor_path))
    scripted = load_torchscript(actor_path)
    with torch.inference_mode():
        golden = scripted(*example).numpy()
    np.savez(
        out / "attn_drl_actor.golden.npz", elevation=example[0], vector=example[1], action=golden
    )
    (out / "attn_drl_actor.json").write_text(
        json.dumps(
            _metadata(run, which, "end-to-end Attn-DRL actor: (E_N, vector) -> (a0, a1)", model)
            | {
                "inputs": ["elevation (1, 1, n, n)", "vector (1, 25)"],
                "output": "(1, 2) in [-1, 1]",
                "golden_atol": module_atol(scripted, golden, example[0].shape[-1] ** 2),
            },
            indent=2,
        )
        + "\n"
    )
    files = [attention.name, "attention.json", "attention.golden_input.txt",
             "attention.golden_output.txt", actor_path.name, "attn_drl_actor.json",
             "attn_drl_actor.golden.npz"]  # fmt: skip
    report: dict[str, Any] = {"files": files}
    if per_family <= 0:
        return report

    def act(obs, info):
        with torch.inference_mode():
            e = torch.from_numpy(obs["elevation"][None])
            return scripted(e, torch.from_numpy(obs["vector"][None]))[0].numpy()

    scaling = AttnDrlRewardParams.from_dict(config.env.reward)
    results = _evaluate(
        config,
        ATTN_FAMILIES,
        per_family,
        time_limit,
        {
            "Attn-DRL actor": act,
            "heading controller": lambda o, i: heading_demonstrator(o["vector"], scaling),
        },
    )
    extra = _attention_section(run, out, config, attention)
    summary = _publish(
        run,
        out,
        "attn_drl",
        "Attn-DRL (DDPG) training",
        "Attn-DRL: attention branch and end-to-end actor",
        [
            "DDPG (stable-baselines3) on `TerpAttnDRL-v0` (ground-truth elevation maps, the "
            "paper's reward with the authors' weights) across low, medium, high and curb terrain. "
            "The network is paper Fig. 4 scaled down for CPU training; the changes and their "
            "reasons are in `terp_training/models/attn_drl.py`. The heading controller is the "
            "teacher of the demonstration episodes (terrain-blind: it turns to the goal and "
            "drives)."
        ],
        [*files, "attn_drl_attention.png"],
        results,
        list(ATTN_FAMILIES),
        extra,
        _limit_note(config, time_limit),
    )
    return report | {"summary": summary}


def _publish(
    run, out, stem, curves_title, card_title, intro, files, results, families, extra, note,
    exported=None,
):  # fmt: skip
    """Learning curves, evaluation rows and the card of one exported model (`exported`: its
    metadata, for the checkpoint line); the summaries."""
    plot_curves(run, out / f"{stem}_curves.png", curves_title)
    summary = summaries(results)
    (out / f"{stem}_eval.json").write_text(
        json.dumps({"summary": summary, "episodes": results}, indent=1) + "\n"
    )
    files = [*files, f"{stem}_curves.png", f"{stem}_eval.json"]
    write_card(
        out / f"{stem}_card.md", card_title, run, intro, files, results, families, extra, note,
        exported,
    )  # fmt: skip
    return summary


def _attention_section(run: RunDir, out: Path, config, trained: Path) -> list[str]:
    """Exports the untrained network's mask too and compares trained / initial / uniform."""
    initial = load_model(run, "initial").actor.features_extractor.attention_mask()
    episodes = held_out_episodes(ATTN_FAMILIES, 2, CARD_SEED_OFFSET + 100)
    sim = sim_config(config)
    maps = attention_report.collect_elevations(sim, episodes)
    with tempfile.TemporaryDirectory() as tmp:
        initial_path = Path(tmp) / "initial.pt"
        export_attention_mask(initial, initial_path, maps[0]["E"], {"what": "initial"})
        models = {"uniform": "uniform", "initial": str(initial_path), "trained": str(trained)}
        stats, frames = attention_report.compare(maps, models, dict(sim.costmap))
    med = attention_report.medians(stats)
    picks = [
        max(range(len(stats)), key=lambda i: stats[i]["uniform_lethal_fraction"]),
        next(i for i, s in enumerate(stats) if s["family"] == "medium"),
        next(i for i, s in enumerate(stats) if s["family"] == "curb"),
    ]
    attention_report.draw(out / "attn_drl_attention.png", stats, frames, picks)
    (out / "attn_drl_attention.json").write_text(
        json.dumps({"medians": med, "maps": stats}, indent=1) + "\n"
    )
    keys = [
        ("cv", "std / mean of A (uniform: 0)"),
        ("corr_E_N", "correlation of A with E_N"),
        ("lethal_fraction", "lethal cells"),
        ("lethal_iou_vs_uniform", "lethal-cell IoU with the uniform mask's"),
        ("cost_change_vs_uniform", "mean abs(C - C_uniform), 0..100 scale"),
    ]
    lines = [
        "## Attention: trained vs initial vs uniform",
        "",
        f"{len(stats)} ground-truth elevation maps along a heading controller's drives through "
        f"{len(episodes)} held-out episodes (all four families), each through the C++ cost-map "
        "core with each attention model. Medians over the maps:",
        "",
        "| statistic | uniform | initial network | trained network |",
        "|---|---|---|---|",
    ]
    for key, label in keys:
        cells = [med.get(f"{name}_{key}") for name in ("uniform", "initial", "trained")]
        lines.append(
            f"| {label} | " + " | ".join("-" if c is None else f"{c:.3f}" for c in cells) + " |"
        )
    lines += [
        "",
        f"Correlation of the trained with the initial mask: {med['corr_trained_initial']:.3f} "
        "(median).",
        "",
        "![attention](attn_drl_attention.png)",
    ]
    return lines


def _dwa_network(algo) -> str:
    if algo.policy == "row_scorer":
        return (f"one MLP {list(algo.row_arch)} shared by the 144 rows plus a learnt rank weight, "
                "`DwaRlRowScorer`")  # fmt: skip
    return f"MLP {list(algo.net_arch)}"


def _dwa_training(algo) -> str:
    if algo.teacher_epochs == 0:
        return ""
    until = f" until {algo.teacher_until} steps" if algo.teacher_until < 10**9 else ""
    return (f", each update followed by {algo.teacher_epochs} passes of imitation of the "
            f"privileged teacher's safe rows and row (`TeacherPPO`){until}")  # fmt: skip


# The card's name of the policy under the planner's decision rule, and under the rule of the
# cards before 2026-12-16 (the argmax of all 144 logits, the classic row where it is infeasible).
DEPLOYED_RULE = "DWA-RL policy"
ARGMAX_RULE = "DWA-RL policy, argmax of all rows"


def dwa_rl_card_policies(scripted, with_teacher: bool) -> dict[str, Any]:
    """What a DWA-RL card drives through its held-out episodes: the exported file under the
    planner's rule (deployed_action: the best feasible row), the same file under the earlier
    cards' argmax rule (paired against it), the classic DWA row, and, for a run that imitated
    it, the privileged teacher (the upper bound it was taught towards)."""

    def logits(obs):
        with torch.inference_mode():
            return scripted(torch.from_numpy(obs[None]))[0].numpy()

    policies = {
        DEPLOYED_RULE: lambda obs, info: deployed_action(logits(obs), info["feasible"]),
        ARGMAX_RULE: lambda obs, info: int(logits(obs).argmax()),  # the env: classic if infeasible
        "classic DWA": lambda obs, info: max(info["classic"], 0),
    }
    if with_teacher:
        policies["privileged teacher"] = lambda obs, info: info["teacher"]
    return policies


def _dwa_world(config) -> str:
    """What the run's episodes were: obstacles, ground, world (the card's words)."""
    sim = sim_config(config)
    ground = "flat ground" if sim.families == ("flat",) else f"{', '.join(sim.families)} ground"
    world = "the fast kinematic world" if sim.physics == "kinematic" else "pybullet"
    return (
        f"{sim.obstacles.count} moving obstacles crossing the start-goal line on {ground}, "
        f"trained on {world} (the card's episodes: pybullet)"
    )


def export_dwa_rl(
    run: RunDir, out: Path, which: str, per_family: int, time_limit: float | None = None
) -> dict[str, Any]:
    config = run.load_config()
    model = load_model(run, which)
    net = policy_logits(model.policy)
    env = make_single_env(config, families=("flat",))
    obs, _ = reset_held_out(env, held_out_episodes(("flat",), 1, CARD_SEED_OFFSET)[0])
    env.close()
    path = export_policy(
        net,
        out / "dwa_rl_policy.pt",
        obs,
        _metadata(run, which, "DWA-RL policy: logits per row", model),
    )
    files = [path.name, "dwa_rl_policy.json", "dwa_rl_policy.golden_input.txt",
             "dwa_rl_policy.golden_output.txt"]  # fmt: skip
    report: dict[str, Any] = {"files": files}
    if per_family <= 0:
        return report
    policies = dwa_rl_card_policies(load_torchscript(path), config.algo.teacher_epochs > 0)
    families = list(config.env.families)
    results = _evaluate(config, families, per_family, time_limit, policies)
    summary = _publish(
        run,
        out,
        "dwa_rl",
        "DWA-RL (masked PPO) training",
        "DWA-RL velocity policy",
        [
            "Masked PPO (sb3-contrib's MaskablePPO: rollouts sample the feasible rows only, "
            f"{_dwa_network(config.algo)}{_dwa_training(config.algo)}) on `TerpDwaRL-v0`: the C++ "
            "velocity stage's sorted 144 x 10 x 5 dynamic-window observation, Discrete(144) "
            f"actions, {_dwa_world(config)}. The "
            "classic DWA row is the same core's minimum-cost choice on the same episodes. "
            f"{DEPLOYED_RULE} decides as the planner does (the best feasible row)."
        ],
        files,
        results,
        families,
        [
            "Paired by episode:",
            "",
            *paired_lines(results, DEPLOYED_RULE, "classic DWA"),
            *paired_lines(results, DEPLOYED_RULE, ARGMAX_RULE),
            "",
        ],
        _limit_note(config, time_limit),
        json.loads((out / "dwa_rl_policy.json").read_text()),
    )
    return report | {"summary": summary}


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] == ["tilt-attention"]:
        return export_tilt_main(argv[1:])
    parser = argparse.ArgumentParser(prog="terp-export", description=__doc__.split("\n\n")[0])
    parser.add_argument("algo", choices=("attn-drl", "dwa-rl", "tilt-attention"))
    parser.add_argument("--run", type=Path, required=True, help="the run folder")
    parser.add_argument(
        "--out", type=Path, default=models_dir(), help="output folder (default: the models/)"
    )
    parser.add_argument("--which", choices=("final", "best"), default="final")
    parser.add_argument("--episodes", type=int, help="held-out episodes per family (0: none)")
    parser.add_argument(
        "--time-limit", type=float, help="evaluation episode limit [s] (default: training's)"
    )
    args = parser.parse_args(argv)
    run = RunDir(args.run)
    if not run.exists():
        print(f"terp-export: {args.run} holds no run", file=sys.stderr)
        return 2
    if run.load_config().run.algo != args.algo:
        print(f"terp-export: {args.run} is not a {args.algo} run", file=sys.stderr)
        return 2
    if run_summary(run)["ended"] == "running":
        # Exporting a run that is still training takes its last checkpoint, while the card,
        # written minutes later, would report the run's later steps.
        why = "its process died: `terp-train --resume` records that"
        print(f"terp-export: {args.run} is still training (or {why}); export it when its "
              "session has ended", file=sys.stderr)  # fmt: skip
        return 2
    args.out.mkdir(parents=True, exist_ok=True)
    export = export_attn_drl if args.algo == "attn-drl" else export_dwa_rl
    per_family = (
        args.episodes if args.episodes is not None else (10 if args.algo == "attn-drl" else 20)
    )
    try:
        report = export(run, args.out, args.which, per_family, args.time_limit)
    except FileNotFoundError as error:
        print(f"terp-export: {error}", file=sys.stderr)
        return 2
    print(json.dumps(report.get("summary", report["files"]), indent=2))
    return 0


def export_tilt_main(argv: list[str]) -> int:
    """``terp-export tilt-attention``: the tilt-supervised attention and its card."""
    parser = argparse.ArgumentParser(prog="terp-export tilt-attention")
    parser.add_argument("--run", type=Path, required=True, help="the run folder")
    parser.add_argument(
        "--out", type=Path, default=models_dir(), help="output folder (default: the models/)"
    )
    parser.add_argument("--name", default="attention_tilt", help="file stem (default: %(default)s)")
    args = parser.parse_args(argv)
    try:
        report = export_tilt_attention(args.run, args.out, args.name)
    except TiltRunError as error:
        print(f"terp-export: {error}", file=sys.stderr)
        return 2
    print(json.dumps(report["summary"], indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
