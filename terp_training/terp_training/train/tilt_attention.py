"""The attention branch trained on where the Husky would pass its limits (issue 36's design B).

Attn-DRL's attention (paper Eq. 7) is learnt only through the DDPG actor's gradient. This
design trains the same branch (`MapAttentionBranch`: 3 x 3 convolution, CBAM) on a supervised
target instead, the auxiliary loss on its own: on each cell of a map, the share of `headings`
orientations in which a Husky standing on the cell's centre passes the stability limit (tilt
above `LineParams.max_tilt`) or touches the ground with its chassis (protrusion above
`LineParams.clearance`). The stances are the C++ core's (`Terrain.stances`, restOnGround), the
very rule that makes a benchmark line a hazard line, so there is one notion of "dangerous".

The mask is trained to A = 1 + `hazard_gain` x share (mean squared error over the cells whose
stances are all on the terrain): with `cost_form: shifted` the cost of a cell is its elevation
term times A / mean |A|, so a cell a Husky can stand on in every orientation costs what it
costs without attention, and one it cannot costs up to 1 + hazard_gain times more.

Maps come from training seeds only ([0, 2^31), as the DDPG runs): E_N from the cost-map core on
ground-truth elevation (`Perception`'s own sampling), at poses along benchmark-style tasks
(`sample_task`), facing the goal within +-`yaw_spread`.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
import tomllib
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch
from scipy.stats import rankdata
from tqdm import tqdm

from terp_training import core
from terp_training.models.attention import AttentionMask, MapAttentionBranch
from terp_training.params import Params, param
from terp_training.paths import resolve_config
from terp_training.sim.perception import GROUND_TRUTH_SUBSAMPLES
from terp_training.sim.straight_line import LineParams, body_geometry
from terp_training.sim.task import TaskParams, sample_task
from terp_training.sim.terrain import Terrain

TRAIN_FAMILIES = ("low", "medium", "high", "curb")
# The held-out maps: drawn from seed + this (terrain seeds still in the training range).
HELDOUT_SEED_OFFSET = 1_000_003


@dataclass(frozen=True)
class TiltAttentionParams(Params):
    """A tilt-supervised attention run: the maps it draws, its target and its training."""

    maps: int = param(3000, "", 1, 10**6, "training maps")
    heldout_maps: int = param(300, "", 1, 10**6, "held-out maps (other training seeds)")
    poses_per_terrain: int = param(10, "", 1, 1000, "maps drawn on one terrain")
    headings: int = param(4, "", 1, 64, "orientations over 180 deg each cell is judged in")
    yaw_spread: float = param(30.0, "deg", 0.0, 180.0, "yaw within this of the goal's bearing")
    lateral_spread: float = param(1.5, "m", 0.0, 20.0, "std of the offset across the task line")
    hazard_gain: float = param(3.0, "", 0.0, 100.0, "target A = 1 + hazard_gain x share")
    channels: int = param(8, "", 1, 256, "feature channels (the shipped branch's 8)")
    spatial_kernel: int = param(3, "", 1, 15, "CBAM spatial kernel (odd; the authors' 3)")
    epochs: int = param(30, "", 1, 10000, "passes over the training maps")
    batch: int = param(32, "", 1, 4096, "maps per gradient step")
    lr: float = param(3e-3, "", 1e-6, 1.0, "Adam learning rate")
    seed: int = param(0, "", 0, 2**31 - 1, "seeds the map draws and the network")

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.spatial_kernel % 2 != 1:
            raise ValueError(
                f"TiltAttentionParams.spatial_kernel must be odd, got {self.spatial_kernel}"
            )


def hazard_share(
    terrain: Terrain, centres: np.ndarray, headings: int, line: LineParams | None = None
) -> np.ndarray:
    """Per cell of `centres` (n x n x 2 world [m]): the share of `headings` orientations (over
    180 deg; the footprint is symmetric) in which a Husky standing there passes a limit of
    `line` (tilt or chassis protrusion); NaN where a stance leaves the terrain."""
    p = line or LineParams()
    n0, n1 = centres.shape[:2]
    flat = centres.reshape(-1, 2)
    yaws = np.arange(headings) * math.pi / headings
    poses = np.concatenate([np.column_stack([flat, np.full(len(flat), yaw)]) for yaw in yaws])
    stance = terrain.stances(poses, body_geometry(p))
    tilt = np.degrees(np.arctan(np.fmax(np.abs(stance[:, 1]), np.abs(stance[:, 2]))))
    protrusion = np.nan_to_num(stance[:, 5], nan=0.0)  # no box sample: nothing under the body
    known = np.isfinite(tilt)
    beyond = known & ((tilt > p.max_tilt) | (protrusion > p.clearance))
    share = beyond.reshape(headings, -1).mean(axis=0)
    share[~known.reshape(headings, -1).all(axis=0)] = np.nan
    return share.reshape(n0, n1)


@dataclass(frozen=True)
class Maps:
    """Drawn maps, (count, n, n) each: E_N [m] (the network's input), the hazard share (the
    target; NaN off the terrain), and the E [m] and observed mask they came from."""

    normalized_elevation: np.ndarray
    share: np.ndarray
    elevation: np.ndarray
    observed: np.ndarray
    families: tuple[str, ...]


def draw_maps(count: int, params: TiltAttentionParams, seed: int, progress: bool = True) -> Maps:
    """`count` maps drawn from `seed` (see the module docstring), the families in turn."""
    rng = np.random.default_rng(seed)
    costmap = core.TerrainCostmap({})
    n = int(costmap.params["grid_size"])
    resolution = float(costmap.params["resolution"])
    body = body_geometry(LineParams())
    task_params = TaskParams()
    inputs = np.zeros((count, n, n), np.float32)
    targets = np.zeros((count, n, n), np.float32)
    elevations = np.zeros((count, n, n), np.float32)
    observed_masks = np.zeros((count, n, n), bool)
    families = []
    terrain: Terrain | None = None
    bar = tqdm(total=count, desc="maps", unit="map", disable=not progress)
    for i in range(count):
        if i % params.poses_per_terrain == 0:
            family = TRAIN_FAMILIES[(i // params.poses_per_terrain) % len(TRAIN_FAMILIES)]
            terrain = Terrain.generate(family, int(rng.integers(2**31)))
        assert terrain is not None
        families.append(terrain.family)
        while True:
            task = sample_task(terrain, rng, task_params)
            start, goal = np.asarray(task.start, float), np.asarray(task.goal, float)
            d = goal - start
            u = d / max(float(np.hypot(*d)), 1e-9)
            across = rng.normal(0, params.lateral_spread) * np.array([-u[1], u[0]])
            point = start + rng.uniform(0, 1) * d + across
            bearing = math.atan2(u[1], u[0])
            yaw = bearing + math.radians(rng.uniform(-params.yaw_spread, params.yaw_spread))
            z = terrain.stances(np.array([[point[0], point[1], yaw]]), body)[0, 0]
            if math.isfinite(z):
                break
        # The ground-truth perception's grid, referenced to the stance's height.
        elevation, observed = terrain.sampler().max_elevation(
            n, resolution, GROUND_TRUTH_SUBSAMPLES, point[0], point[1], yaw, z
        )
        frame = costmap.compute_from_elevation(
            elevation, observed, pose=(point[0], point[1], z, yaw), reference_z=z
        )
        centres = core.CellMapping.heading_aligned(n, resolution, point[0], point[1], yaw).centres(
            n, n
        )
        inputs[i] = frame.normalized_elevation
        elevations[i], observed_masks[i] = elevation, observed
        targets[i] = hazard_share(terrain, np.asarray(centres), params.headings)
        bar.update()
    bar.close()
    return Maps(inputs, targets, elevations, observed_masks, tuple(families))


def mask_loss(predicted: torch.Tensor, share: torch.Tensor, gain: float) -> torch.Tensor:
    """Mean squared error of A against 1 + gain x share over the cells with a share."""
    known = torch.isfinite(share)
    target = 1.0 + gain * torch.nan_to_num(share)
    return ((predicted - target) ** 2)[known].mean()


def scores(mask: np.ndarray, share: np.ndarray) -> dict[str, float]:
    """How well A separates cells beyond the limits in some orientation from cells within them
    in all: AUROC (the Mann-Whitney statistic), the share of cells beyond, and the two classes'
    median A."""
    known = np.isfinite(share)
    a, s = mask[known].ravel(), share[known].ravel()
    positive = s > 0
    if positive.all() or not positive.any():
        nan = math.nan
        share_beyond = float(positive.mean()) if len(s) else nan
        return {
            "auroc": nan,
            "hazard_cells": share_beyond,
            "median_hazard": nan,
            "median_safe": nan,
        }
    ranks = rankdata(a)  # ties share their mean rank: a uniform mask scores 0.5
    k = positive.sum()
    auroc = (ranks[positive].sum() - k * (k + 1) / 2) / (k * (len(a) - k))
    return {
        "auroc": float(auroc),
        "hazard_cells": float(positive.mean()),
        "median_hazard": float(np.median(a[positive])),
        "median_safe": float(np.median(a[~positive])),
    }


class TiltRunError(RuntimeError):
    """A run folder that cannot be started or exported."""


def load_params(path: Path) -> TiltAttentionParams:
    """TiltAttentionParams from a flat TOML file (every key optional); unknown keys and values
    out of range are errors naming them."""
    with open(path, "rb") as f:
        values = tomllib.load(f)
    try:
        return TiltAttentionParams.from_dict(values)
    except (KeyError, TypeError) as error:
        raise ValueError(f"{path}: {error.args[0]}") from None


def train(params: TiltAttentionParams, run: Path, progress: bool = True) -> dict[str, Any]:
    """Draws the maps, trains the branch and writes the run folder: config.json, branch.pt (the
    weights), log.csv (losses per epoch) and summary.json (wall time, held-out scores). A run
    takes ~3 min on one core; it is not resumed but rerun (the same seed, the same weights)."""
    if (run / "summary.json").exists():
        raise TiltRunError(f"{run} already holds a run; choose another folder")
    run.mkdir(parents=True, exist_ok=True)
    (run / "config.json").write_text(json.dumps(asdict(params), indent=2) + "\n")
    started = time.time()
    train_maps = draw_maps(params.maps, params, params.seed, progress)
    held_maps = draw_maps(params.heldout_maps, params, params.seed + HELDOUT_SEED_OFFSET, progress)
    x, y = train_maps.normalized_elevation, train_maps.share
    hx, hy = held_maps.normalized_elevation, held_maps.share
    drawn_s = time.time() - started
    torch.manual_seed(params.seed)
    mask = AttentionMask(MapAttentionBranch(params.channels, spatial_kernel=params.spatial_kernel))
    optimiser = torch.optim.Adam(mask.parameters(), lr=params.lr)
    xt, yt = torch.from_numpy(x)[:, None], torch.from_numpy(y)
    hxt, hyt = torch.from_numpy(hx)[:, None], torch.from_numpy(hy)
    order_rng = torch.Generator().manual_seed(params.seed)
    rows = []
    bar = tqdm(range(params.epochs), desc="tilt-attention", unit="epoch", disable=not progress)
    for epoch in bar:
        order = torch.randperm(len(xt), generator=order_rng)
        total = 0.0
        for b in range(0, len(order), params.batch):
            idx = order[b : b + params.batch]
            loss = mask_loss(mask(xt[idx]), yt[idx], params.hazard_gain)
            optimiser.zero_grad()
            loss.backward()
            optimiser.step()
            total += float(loss.detach()) * len(idx)
        with torch.no_grad():
            held = float(mask_loss(mask(hxt), hyt, params.hazard_gain))
        rows.append({"epoch": epoch + 1, "train_loss": total / len(xt), "heldout_loss": held})
        bar.set_postfix(heldout_loss=f"{held:.3f}")
    with torch.no_grad():
        predicted = mask(hxt).numpy()
    torch.save(mask.branch.state_dict(), run / "branch.pt")
    with open(run / "log.csv", "w") as f:
        f.write("epoch,train_loss,heldout_loss\n")
        for r in rows:
            f.write(f"{r['epoch']},{r['train_loss']:.6f},{r['heldout_loss']:.6f}\n")
    summary = {
        "draw_s": round(drawn_s, 1),
        "wall_s": round(time.time() - started, 1),
        "heldout": scores(predicted, hy),
        "final": rows[-1],
    }
    (run / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary


def load_run(run: Path) -> tuple[TiltAttentionParams, AttentionMask, dict[str, Any]]:
    """(params, the trained E_N -> A module, summary) of a finished run folder."""
    if not (run / "summary.json").exists():
        raise TiltRunError(f"{run} holds no finished tilt-attention run (no summary.json)")
    params = TiltAttentionParams.from_dict(json.loads((run / "config.json").read_text()))
    branch = MapAttentionBranch(params.channels, spatial_kernel=params.spatial_kernel)
    branch.load_state_dict(torch.load(run / "branch.pt", weights_only=True))
    return params, AttentionMask(branch).eval(), json.loads((run / "summary.json").read_text())


def main(argv: list[str] | None = None) -> int:
    """``terp-train tilt-attention``: train the tilt-supervised attention into a run folder."""
    parser = argparse.ArgumentParser(
        prog="terp-train tilt-attention", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument(
        "--config", type=resolve_config, default="tilt_attention",
        help="flat TOML of TiltAttentionParams (default: the shipped tilt_attention)",
    )  # fmt: skip
    parser.add_argument("--run", type=Path, default=Path("runs/tilt_attention"))
    parser.add_argument("--no-progress", action="store_true", help="no progress bars")
    args = parser.parse_args(argv)
    try:
        if not Path(args.config).exists():
            raise ValueError(f"no config at {args.config}")
        summary = train(load_params(args.config), args.run, progress=not args.no_progress)
    except (TiltRunError, ValueError) as error:
        print(f"terp-train tilt-attention: {error}", file=sys.stderr)
        return 2
    h = summary["heldout"]
    print(
        f"terp-train tilt-attention: {args.run}: {summary['wall_s']:.0f} s, held-out AUROC "
        f"{h['auroc']:.3f} (median A {h['median_hazard']:.2f} beyond the limits, "
        f"{h['median_safe']:.2f} within)"
    )
    return 0
