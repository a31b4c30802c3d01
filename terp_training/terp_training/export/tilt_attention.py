"""Export and card of a tilt-supervised attention run (train.tilt_attention).

    terp-export tilt-attention --run runs/tilt_attention [--out models] [--name attention_tilt]

Writes NAME.pt with its golden pair and metadata (export.torchscript), NAME_card.md and
NAME.png: on maps the run never saw (training seeds, another draw), how well each attention
separates the cells where a Husky would pass its limits from the rest (AUROC of A), and what
each does to the cost-map through the C++ core with its defaults, beside the uniform mask (TERP
without attention) and the shipped DDPG attention; the learning curve; and a figure of E_N, the
target and both masks on hazard maps.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import torch

from terp_training import core
from terp_training.export.attention_report import map_panel
from terp_training.export.torchscript import export_attention_mask, load_torchscript
from terp_training.train.tilt_attention import (
    Maps,
    draw_maps,
    load_run,
    scores,
)

CARD_SEED_OFFSET = 2_000_029  # the card's maps: neither the training nor the held-out draw
CARD_MAPS = 200


def masks_of(model: str, maps: Maps) -> np.ndarray:
    """A of `model` (a TorchScript file) on every map's E_N, (count, n, n)."""
    module = load_torchscript(model)
    with torch.inference_mode():
        return np.concatenate(
            [
                module(torch.from_numpy(e[None, None].copy())).numpy()
                for e in maps.normalized_elevation
            ]
        )


def cost_effects(
    model: str, maps: Maps, costmap_params: dict[str, Any] | None = None
) -> dict[str, float]:
    """Through the cost-map core (its defaults under `costmap_params`): the lethal share of the
    cells beyond the limits and within them, and the median scaled cost (0..100) of each."""
    costmap = core.TerrainCostmap({**(costmap_params or {}), "attention_model": model})
    lethal, scaled = [], []
    for e, observed in zip(maps.elevation, maps.observed, strict=True):
        frame = costmap.compute_from_elevation(e, observed)
        lethal.append(np.asarray(frame.lethal))
        scaled.append(np.asarray(frame.cost_scaled))
    lethal_a, scaled_a = np.array(lethal), np.array(scaled)
    known = np.isfinite(maps.share)
    beyond, within = known & (maps.share > 0), known & (maps.share == 0)
    return {
        "lethal_beyond": float(lethal_a[beyond].mean()),
        "lethal_within": float(lethal_a[within].mean()),
        "cost_beyond": float(np.median(scaled_a[beyond])),
        "cost_within": float(np.median(scaled_a[within])),
    }


def draw(path: Path, maps: Maps, masks: dict[str, np.ndarray], picks: list[int]) -> Path:
    columns = [("E_N [m]", maps.normalized_elevation, "terrain")]
    columns.append(("share of orientations beyond the limits", maps.share, "viridis"))
    columns += [(f"A, {name}", a, "viridis") for name, a in masks.items()]
    fig, axes = plt.subplots(len(picks), len(columns), figsize=(3.2 * len(columns), 3 * len(picks)))
    axes = np.atleast_2d(axes)
    for r, i in enumerate(picks):
        for c, (title, grids, cmap) in enumerate(columns):
            map_panel(fig, axes[r, c], grids[i], cmap, title if r == 0 else None)
        axes[r, 0].set_ylabel(maps.families[i], fontsize=9)
    fig.suptitle("Where each attention looks (robot at the centre, facing up)")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def plot_curve(run: Path, path: Path) -> Path:
    with open(run / "log.csv") as f:
        rows = list(csv.DictReader(f))
    epochs = [int(r["epoch"]) for r in rows]
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(epochs, [float(r["train_loss"]) for r in rows], label="training maps")
    ax.plot(epochs, [float(r["heldout_loss"]) for r in rows], label="held-out maps")
    ax.set(xlabel="epoch", ylabel="mean squared error of A", title="tilt-supervised attention")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def export_tilt_attention(
    run: Path, out: Path, name: str = "attention_tilt", compare_with: Path | None = None
) -> dict[str, Any]:
    """Exports the run's mask as `out`/NAME.pt (+ golden pair, JSON) and writes its card;
    `compare_with`: another attention file for the card's comparison (default: the shipped
    models/attention.pt next to `out`, when there is one)."""
    params, mask, summary = load_run(run)
    out.mkdir(parents=True, exist_ok=True)
    maps = draw_maps(CARD_MAPS, params, params.seed + CARD_SEED_OFFSET, progress=False)
    n = maps.normalized_elevation.shape[1]
    resolution = float(core.TerrainCostmap({}).params["resolution"])
    metadata = {
        "what": "tilt-supervised attention: E_N -> A = sum_k F_ref[k] (Eq. 7), trained to "
        "1 + hazard_gain x the share of orientations a Husky passes its limits in",
        "grid_size": n,
        "resolution": resolution,
        "training_run": run.name,
        "wall_s": summary["wall_s"],
        "config": json.loads((run / "config.json").read_text()),
        "heldout": summary["heldout"],
    }
    pt = export_attention_mask(mask, out / f"{name}.pt", maps.normalized_elevation[0], metadata)
    other = compare_with or out / "attention.pt"
    models = {"uniform": "uniform"}
    if other.exists() and other.resolve() != pt.resolve():
        models["DDPG (shipped)" if compare_with is None else other.stem] = str(other)
    models["tilt-supervised"] = str(pt)
    table, masks = {}, {}
    for label, model in models.items():
        a = np.ones_like(maps.share) if model == "uniform" else masks_of(model, maps)
        if model != "uniform":
            masks[label] = a
        table[label] = scores(a, maps.share) | cost_effects(model, maps)
    beyond = np.nansum(maps.share > 0, axis=(1, 2))
    picks = [int(i) for i in np.argsort(-beyond)[:: max(1, CARD_MAPS // 4)][:4]]
    draw(out / f"{name}.png", maps, masks, picks)
    plot_curve(run, out / f"{name}_curve.png")
    lines = [
        f"# {name}.pt: the attention branch trained on the tilt model's limits",
        "",
        "Issue 36's design B (docs/training.md): the Attn-DRL attention branch (3 x 3 convolution"
        ", CBAM) trained alone, by mean squared error, to A = 1 + hazard_gain x the share of "
        f"{params.headings} orientations in which a Husky standing on the cell passes its tilt "
        "limit or touches the ground with its chassis (the C++ core's stances, the rule that makes"
        " a benchmark line a hazard line). "
        f"Run `{run.name}`: {params.maps} training maps, {params.epochs} epochs, "
        f"{summary['wall_s']:.0f} s (draws {summary['draw_s']:.0f} s) on one core.",
        "",
        f"On {CARD_MAPS} maps of training seeds neither trained nor held out on "
        f"({100 * table['uniform']['hazard_cells']:.1f} % of their cells beyond the limits in "
        "some orientation); cost through the C++ core with its defaults:",
        "",
        "| attention | AUROC of A | median A beyond / within | lethal beyond / within "
        "| median cost beyond / within |",
        "|---|---|---|---|---|",
    ]
    for label, row in table.items():
        auroc = f"{row['auroc']:.3f}"
        lines.append(
            f"| {label} | {auroc} | {row['median_hazard']:.2f} / {row['median_safe']:.2f} | "
            f"{100 * row['lethal_beyond']:.1f} % / {100 * row['lethal_within']:.1f} % | "
            f"{row['cost_beyond']:.1f} / {row['cost_within']:.1f} |"
        )
    lines += [
        "",
        f"![curve]({name}_curve.png)",
        "",
        f"![masks]({name}.png)",
        "",
        "What it does for the planner is measured in closed loop, not here: "
        "results/training/tilt_attention/README.md.",
        "",
    ]
    (out / f"{name}_card.md").write_text("\n".join(lines))
    (out / f"{name}_card.json").write_text(json.dumps(table, indent=1) + "\n")
    return {"files": [str(pt), str(out / f"{name}_card.md")], "summary": table}
