"""The shipped DWA-RL policy (trained on flat ground) on the terrain card's 40 episodes, paired
against the policy trained on them (dwa_rl_card.md beside this file) and the classic choice.

    .venv/bin/python results/training/dwa_rl_terrain/shipped_on_terrain.py

Drives models/dwa_rl_policy.pt under the planner's rule through the same held-out episodes
(terp-export's card episodes of configs/dwa_rl_terrain.toml, in pybullet) and prints the
paired counts; writes shipped_on_terrain.json.
"""

import json
from pathlib import Path

from terp_training.export.cli import DEPLOYED_RULE, _evaluate, dwa_rl_card_policies
from terp_training.export.torchscript import load_torchscript
from terp_training.paths import SOURCE_ROOT
from terp_training.protocol import code_fingerprint
from terp_training.stats import mcnemar
from terp_training.train.config import TrainConfig

HERE = Path(__file__).parent
config = TrainConfig.load(SOURCE_ROOT / "terp_training/configs/dwa_rl_terrain.toml", "dwa-rl")
code = code_fingerprint()
shipped = dwa_rl_card_policies(load_torchscript(SOURCE_ROOT / "models/dwa_rl_policy.pt"), False)
runs = _evaluate(config, list(config.env.families), 20, None, {"shipped": shipped[DEPLOYED_RULE]})
card = json.loads((HERE / "dwa_rl_eval.json").read_text())["episodes"]
rows = {"shipped (flat-trained)": runs["shipped"], "terrain-trained": card[DEPLOYED_RULE],
        "classic DWA": card["classic DWA"]}  # fmt: skip
lines = []
for outcome in ("collision", "success"):
    hit = {k: [r["outcome"] == outcome for r in v] for k, v in rows.items()}
    for other in ("terrain-trained", "classic DWA"):
        a, b = hit["shipped (flat-trained)"], hit[other]
        only_a = sum(x and not y for x, y in zip(a, b, strict=True))
        only_b = sum(y and not x for x, y in zip(a, b, strict=True))
        lines.append(
            f"{outcome}: shipped {sum(a)} against {other} {sum(b)} of {len(a)}; only shipped "
            f"{only_a}, only {other} {only_b} (exact McNemar p = {mcnemar(only_a, only_b):.3g})"
        )
print("\n".join(lines))
(HERE / "shipped_on_terrain.json").write_text(
    json.dumps({"lines": lines, "shipped": runs["shipped"], "code": code}, indent=1) + "\n"
)
