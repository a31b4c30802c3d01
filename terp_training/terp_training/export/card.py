"""Model cards: learning curves (PNG) and a Markdown page per shipped model.

A card states what was trained (the resolved config), for how long (steps, wall time, sessions
and resumptions), how it learnt (curves from the run's logs) and what it scores on held-out
episodes next to a baseline driven through the very same episodes.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from terp_training.stats import mcnemar
from terp_training.train.heldout import summarize
from terp_training.train.run import RunDir


def run_summary(run: RunDir) -> dict[str, Any]:
    """Steps, wall time and resumptions of a run, from sessions.json."""
    sessions = run.sessions()
    if not sessions:
        raise ValueError(f"{run.path} has no sessions")
    return {
        "steps": int(sessions[-1].get("checkpoint_step", sessions[-1]["last_step"])),
        "wall_s": float(sum(s["wall_s"] for s in sessions)),
        "sessions": len(sessions),
        "resumptions": len(sessions) - 1,
        "ended": sessions[-1]["ended"],
    }


def plot_curves(run: RunDir, path: Path, title: str) -> Path:
    """Episode return and success (training rollouts), losses, and held-out success."""
    rows = run.progress_rows()
    evals = run.eval_rows()

    def series(key: str) -> tuple[np.ndarray, np.ndarray]:
        pts = [(r["time/total_timesteps"], r[key]) for r in rows if key in r]
        return np.array(pts).T if pts else (np.array([]), np.array([]))  # type: ignore[return-value]

    fig, axes = plt.subplots(1, 3, figsize=(15, 4))
    x, y = series("rollout/ep_rew_mean")
    axes[0].plot(x, y, color="tab:blue")
    axes[0].set(title="training episodes: mean return (paper scale)", xlabel="env steps")
    x, y = series("rollout/success_rate")
    if len(x):
        twin = axes[0].twinx()
        twin.plot(x, y, color="tab:green", alpha=0.7)
        twin.set_ylabel("success rate (green)")
        twin.set_ylim(-0.05, 1.05)
    for key, color in (
        ("train/critic_loss", "tab:red"),
        ("train/actor_loss", "tab:purple"),
        ("train/value_loss", "tab:red"),
        ("train/policy_gradient_loss", "tab:purple"),
        ("train/teacher_loss", "tab:orange"),  # TeacherPPO's imitation
    ):
        x, y = series(key)
        if len(x):
            axes[1].plot(x, y, color=color, label=key.split("/")[1])
    axes[1].set(title="losses (symmetric log scale)", xlabel="env steps", yscale="symlog")
    axes[1].legend(loc="best")
    if evals:
        steps = sorted({r["step"] for r in evals})
        for metric, color in (("success", "tab:green"), ("collision", "tab:red")):
            rate = [
                np.mean([r["outcome"] == metric for r in evals if r["step"] == s]) for s in steps
            ]
            axes[2].plot(steps, rate, "o-", color=color, label=f"{metric} rate")
        axes[2].legend(loc="best")
    axes[2].set(title="held-out evaluation (deterministic policy)", xlabel="env steps")
    axes[2].set_ylim(-0.05, 1.05)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def results_table(results: dict[str, list[dict[str, Any]]], families: list[str]) -> list[str]:
    """Markdown rows: per policy and family, success / collision / other failures / return."""
    lines = [
        "| policy | family | episodes | success | collision | other failure | timeout | "
        "mean return |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name, rows in results.items():
        for family in [*families, "all"]:
            mine = rows if family == "all" else [r for r in rows if r["family"] == family]
            if not mine:
                continue
            n = len(mine)
            count = {o: sum(r["outcome"] == o for r in mine) for o in ("success", "collision")}
            timeout = sum(r["outcome"] == "timeout" for r in mine)
            other = n - count["success"] - count["collision"] - timeout
            lines.append(
                f"| {name} | {family} | {n} | {count['success'] / n:.0%} | "
                f"{count['collision'] / n:.0%} | {other / n:.0%} | {timeout / n:.0%} | "
                f"{np.mean([r['return'] for r in mine]):.0f} |"
            )
    return lines


def paired_lines(results: dict[str, list[dict[str, Any]]], a: str, b: str) -> list[str]:
    """Markdown bullets: collisions and arrivals of `a` against `b`, episode by episode."""
    rows_a = {r["seed"]: r for r in results[a]}
    rows_b = {r["seed"]: r for r in results[b]}
    seeds = sorted(rows_a.keys() & rows_b.keys())
    lines = []
    for outcome in ("collision", "success"):
        hit_a = {s for s in seeds if rows_a[s]["outcome"] == outcome}
        hit_b = {s for s in seeds if rows_b[s]["outcome"] == outcome}
        only_a, only_b, both = len(hit_a - hit_b), len(hit_b - hit_a), len(hit_a & hit_b)
        lines.append(
            f"- {outcome} ({len(seeds)} episodes), {a} against {b}: {len(hit_a)} against "
            f"{len(hit_b)}; only {a}: {only_a}, only {b}: {only_b}, both: {both} (exact "
            f"McNemar, two-sided: p = {mcnemar(only_a, only_b):.3g})"
        )
    return lines


def write_card(
    path: Path,
    title: str,
    run: RunDir,
    intro: list[str],
    files: list[str],
    results: dict[str, list[dict[str, Any]]],
    families: list[str],
    extra: list[str],
    evaluation_note: str = "",
    exported: dict[str, Any] | None = None,
) -> Path:
    """The Markdown card; `results` maps policy names to held-out episode rows; `exported`: the
    exported file's metadata (its checkpoint, "model", and that one's step, "model_step")."""
    summary = run_summary(run)
    config = run.load_config().resolved()
    lines = [
        f"# {title}",
        "",
        *intro,
        "",
        "## Files",
        "",
        *[f"- `{f}`" for f in files],
        "",
        "## Training",
        "",
        f"- run folder: `{run.path.name}` (not shipped), algorithm `{config['run']['algo']}`",
        f"- steps: {summary['steps']} env steps (10 Hz control)",
        *(
            [f"- exported: the `{exported['model']}` checkpoint, at {exported['model_step']} steps"]
            if exported
            else []
        ),
        f"- wall time: {summary['wall_s'] / 60:.1f} min on this machine (2 shared CPU cores)",
        f"- sessions: {summary['sessions']} ({summary['resumptions']} resumption(s)); "
        f"last session {summary['ended']}",
        "",
        "![learning curves](" + f"{path.stem.replace('_card', '')}_curves.png)",
        "",
        "Resolved config (every default filled in):",
        "",
        "```json",
        json.dumps(config, indent=2),
        "```",
        "",
        "## Held-out evaluation",
        "",
        "Terrain seeds 2^31 + ..., outside the range training draws from; the same episodes "
        "for every policy. Deterministic policies; the exported TorchScript file is what ran. "
        + evaluation_note,
        "",
        *results_table(results, families),
        "",
        *extra,
    ]
    path.write_text("\n".join(lines) + "\n")
    return path


def summaries(results: dict[str, list[dict[str, Any]]]) -> dict[str, dict[str, float]]:
    return {name: summarize(rows) for name, rows in results.items()}
