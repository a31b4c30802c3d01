"""How attention masks separate the cells where a Husky passes its limits from the rest, and what
each does to the cost-map, on the tilt-attention card's 200 maps (export.tilt_attention):

    .venv/bin/python results/training/attention_designs/mask_scores.py [--costmap KEY=VALUE] \
        NAME=FILE ...

A uniform mask (TERP without attention) is always the first row; --costmap (repeatable) sets a
cost-map core parameter for every mask, e.g. max_step=0 (the step rule off).
"""

from __future__ import annotations

import sys

import numpy as np

from terp_training.export.tilt_attention import CARD_MAPS, CARD_SEED_OFFSET, cost_effects, masks_of
from terp_training.train.tilt_attention import TiltAttentionParams, draw_maps, scores

params = TiltAttentionParams()
maps = draw_maps(CARD_MAPS, params, params.seed + CARD_SEED_OFFSET, progress=False)
print(
    "| attention | AUROC of A | median A beyond / within | lethal beyond / within "
    "| median cost beyond / within |"
)
print("|---|---|---|---|---|")
args, settings = sys.argv[1:], {}
while args and args[0] == "--costmap":
    key, value = args[1].split("=", 1)
    settings[key] = float(value)
    args = args[2:]
for arg in ["uniform=uniform", *args]:
    name, model = arg.split("=", 1)
    a = np.ones_like(maps.share) if model == "uniform" else masks_of(model, maps)
    s, c = scores(a, maps.share), cost_effects(model, maps, settings)
    print(
        f"| {name} | {s['auroc']:.3f} | {s['median_hazard']:.2f} / {s['median_safe']:.2f} | "
        f"{100 * c['lethal_beyond']:.1f} % / {100 * c['lethal_within']:.1f} % | "
        f"{c['cost_beyond']:.1f} / {c['cost_within']:.1f} |"
    )
