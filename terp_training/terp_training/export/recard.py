"""Re-cards the shipped DWA-RL policy: its held-out evaluation again, without the run folder.

terp-export writes a card when it exports a run; the run folder is not shipped. When what the card
measures changes (here: the decision rule, which is now the planner's everywhere), this drives the
shipped `models/dwa_rl_policy.pt` through the card's held-out episodes again (the same seeds, the
training config recorded in `dwa_rl_policy.json`) with the card's policies
(`export.cli.dwa_rl_card_policies`), rewrites `dwa_rl_eval.json` and the card's "Held-out
evaluation" section, and prints the paired counts:

    python -m terp_training.export.recard --episodes 100
"""

from __future__ import annotations

import argparse
import json
import subprocess
from pathlib import Path

from terp_training.export.card import paired_lines, results_table, summaries
from terp_training.export.cli import (
    ARGMAX_RULE,
    DEPLOYED_RULE,
    _evaluate,
    _limit_note,
    dwa_rl_card_policies,
)
from terp_training.export.torchscript import load_torchscript
from terp_training.paths import SOURCE_ROOT, models_dir
from terp_training.train.config import TrainConfig

SECTION = "## Held-out evaluation"


def section(results, families, note: str, commit: str) -> list[str]:
    lines = [
        SECTION,
        "",
        "Terrain seeds 2^31 + ..., outside the range training draws from; the same episodes for "
        "every policy. Deterministic policies; the exported TorchScript file is what ran. "
        f"{note} Re-carded by `python -m terp_training.export.recard` at {commit}.",
        "",
        f"**{DEPLOYED_RULE}** decides as the planner does (the feasible row with the highest "
        f"logit, the core's `bestFeasibleRow`); **{ARGMAX_RULE}** is the rule of the cards "
        "before it (the argmax of all 144 logits, the classic row where that one is "
        "infeasible), on the same file and episodes.",
        "",
        *results_table(results, families),
        "",
        "Paired by episode:",
        "",
        *paired_lines(results, DEPLOYED_RULE, "classic DWA"),
        *paired_lines(results, ARGMAX_RULE, "classic DWA"),
        *paired_lines(results, DEPLOYED_RULE, ARGMAX_RULE),
        "",
    ]
    return lines


def replace_section(card: str, lines: list[str]) -> str:
    """`card` with its SECTION (up to the next "## " heading) replaced by `lines`."""
    start = card.index(SECTION)
    end = card.find("\n## ", start + len(SECTION))
    tail = card[end + 1 :] if end >= 0 else ""
    return card[:start] + "\n".join(lines) + "\n" + tail


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--models", type=Path, default=models_dir(), help="folder of the card")
    ap.add_argument("--episodes", type=int, default=100, help="held-out episodes per family")
    args = ap.parse_args(argv)
    commit = subprocess.run(  # the code that runs (read before the minutes of evaluation)
        ["git", "-C", str(SOURCE_ROOT), "rev-parse", "--short", "HEAD"],
        capture_output=True, text=True, check=False,
    ).stdout.strip() or "an unknown commit"  # fmt: skip
    meta = json.loads((args.models / "dwa_rl_policy.json").read_text())
    config = TrainConfig.from_dict(meta["config"])
    policies = dwa_rl_card_policies(
        load_torchscript(args.models / "dwa_rl_policy.pt"), config.algo.teacher_epochs > 0
    )
    families = list(config.env.families)
    results = _evaluate(config, families, args.episodes, None, policies)
    (args.models / "dwa_rl_eval.json").write_text(
        json.dumps({"summary": summaries(results), "episodes": results}, indent=1) + "\n"
    )
    lines = section(results, families, _limit_note(config, None), commit)
    card = args.models / "dwa_rl_card.md"
    card.write_text(replace_section(card.read_text(), lines))
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
