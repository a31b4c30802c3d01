"""``make demo``: a simulated Husky crosses a seeded high-elevation terrain, with a figure.

The Husky (pybullet) scans with a simulated VLP-16 every control step and each scan goes
through the C++ cost-map core (voxel filter, OctoMap, E, E_N, attention, cost-map). The same
seeded episode is driven twice: by a plain go-to-goal controller (blind to the terrain), and, as
a preview of the evaluation to come, by the C++ planner core (least-cost waypoint on the
exploration arc, Dijkstra, velocity stage) on those cost-maps, untuned for the simulator yet.
The cost-map weights E_N with the shipped attention (models/attention.pt; without it, a
uniform mask, the paper's "TERP without attention"); the velocity stage takes the classic DWA
choice, because the shipped DWA-RL policy does not beat it yet (models/dwa_rl_card.md).

Writes ``drive.png`` (terrain with both trajectories, elevation profile, roll/pitch, the last
cost-map with the planned path) and ``metrics.json`` (paper Sec. V-B metrics of both runs).

    python -m terp_training.demo --out out/demo [--seed 3] [--family high]
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import LightSource, ListedColormap
from tqdm import tqdm

from terp_training import core
from terp_training.sim.navigation import NavigationSim, SimConfig
from terp_training.sim.task import Task, TaskParams
from terp_training.sim.terrain import Terrain

REPO = Path(__file__).resolve().parents[2]
SHIPPED_ATTENTION = REPO / "models" / "attention.pt"


def attention_setting(requested: str | None) -> tuple[str, str]:
    """(cost-map attention_model value, label)."""
    if requested:
        return requested, requested
    if SHIPPED_ATTENTION.exists():
        return str(SHIPPED_ATTENTION), "shipped Attn-DRL attention"
    return "uniform", "uniform (TERP without attention: no trained model shipped yet)"


class TerpController:
    """The C++ planner core on the LiDAR cost-map of each step."""

    name = "TERP planner core (preview)"

    def __init__(self, goal: tuple[float, float]) -> None:
        # The classic DWA choice: the shipped DWA-RL policy does not beat it yet
        # (models/dwa_rl_card.md).
        self.planner = core.LocalPlanner()
        self.velocity_policy = "classic DWA"
        self.planner.set_goal(goal)
        self.version = 0
        self.last: dict[str, Any] | None = None

    def __call__(self, sim: NavigationSim, step) -> tuple[float, float]:
        frame = step.frame
        self.version += 1
        out = self.planner.compute_velocity(
            frame.cost_scaled,
            frame.lethal,
            sim.perception.mapping(step.state),
            self.version,
            step.state.planar,
        )
        self.last = out
        return out["v"], out["omega"]


class GoToGoal:
    """Turn towards the goal, drive at 0.5 m/s: blind to the terrain."""

    name = "go-to-goal"

    def __init__(self, goal: tuple[float, float]) -> None:
        self.goal = goal

    def __call__(self, sim: NavigationSim, step) -> tuple[float, float]:
        return 0.5, float(np.clip(1.5 * step.alpha_goal, -0.4, 0.4))


@dataclass
class EpisodeRun:
    """One driven episode: its metrics, trajectory arrays, task and the last step's map."""

    metrics: dict[str, Any]
    trajectory: dict[str, np.ndarray]
    task: Task
    frame: Any  # core.TerrainFrame of the last step
    mapping: core.CellMapping  # where that frame's cells lie in the world
    controller: Any


def run_episode(
    config: SimConfig, terrain: Terrain, seed: int, controller_type, label: str
) -> EpisodeRun:
    sim = NavigationSim(config)
    rng = np.random.default_rng(seed)
    step = sim.reset(rng, terrain=terrain)
    controller = controller_type(sim.task.goal)
    started = time.perf_counter()
    limit = int(config.task.time_limit * config.husky.control_hz)
    with tqdm(total=limit, desc=f"{label:>11}", unit="step", leave=False, disable=None) as bar:
        while not sim.done:
            step = sim.step(*controller(sim, step))
            bar.update()
    wall = time.perf_counter() - started
    result = sim.metrics() | {"controller": controller.name, "wall_s": round(wall, 2)}
    result["steps_per_s"] = round(result["steps"] / wall, 1)
    run = EpisodeRun(
        result,
        sim.trajectory.arrays(),
        sim.task,
        step.frame,
        sim.perception.mapping(step.state),
        controller,
    )
    sim.close()
    return run


def run(out: Path, seed: int, family: str, attention: str | None) -> dict[str, Any]:
    out.mkdir(parents=True, exist_ok=True)
    model, label = attention_setting(attention)
    config = SimConfig(
        families=(family,),
        perception="lidar",
        costmap={"attention_model": model},
        task=TaskParams(time_limit=150.0),
    )
    terrain = Terrain.generate(family, seed, config.terrain)
    runs = {}
    for name, controller in (("terp", TerpController), ("go_to_goal", GoToGoal)):
        runs[name] = run_episode(config, terrain, seed, controller, name)
    task = runs["terp"].task
    metrics = {
        "family": family,
        "seed": seed,
        "elevation_gain_m": terrain.elevation_gain,
        "attention": label,
        "velocity_policy": runs["terp"].controller.velocity_policy,
        "start": task.start,
        "goal": task.goal,
        "runs": {name: r.metrics for name, r in runs.items()},
    }
    figure = out / "drive.png"
    draw(figure, terrain, runs, task, label)
    (out / "metrics.json").write_text(json.dumps(metrics, indent=2) + "\n")
    metrics["figure"] = str(figure)
    return metrics


COLOURS = {"terp": "#d6336c", "go_to_goal": "#1c7ed6"}


def draw(path: Path, terrain: Terrain, runs, task, label: str) -> None:
    fig, axes = plt.subplots(1, 4, figsize=(24, 5.6), constrained_layout=True)
    x0, x1, y0, y1 = terrain.extent
    shade = LightSource(azdeg=315, altdeg=45).shade(
        terrain.heights, cmap=plt.get_cmap("terrain"), vert_exag=2.0, blend_mode="soft"
    )
    ax = axes[0]
    ax.imshow(shade, origin="lower", extent=(x0, x1, y0, y1))
    steep = np.ma.masked_where(terrain.slope_deg() <= 30, np.ones(terrain.shape))
    ax.imshow(
        steep, origin="lower", extent=(x0, x1, y0, y1), cmap=ListedColormap(["red"]), alpha=0.35
    )
    for name, run in runs.items():
        m, a = run.metrics, run.trajectory
        ax.plot(
            a["x"], a["y"], color=COLOURS[name], lw=2.2, label=f"{m['controller']}: {m['outcome']}"
        )
        ax.plot(a["x"][-1], a["y"][-1], "x", color=COLOURS[name], ms=10, mew=3)
    ax.plot(*task.start, "ko", ms=8, label="start")
    ax.plot(*task.goal, "k*", ms=16, label="goal")
    ax.set(
        title=f"{terrain.family} terrain, gain {terrain.elevation_gain:.1f} m "
        "(red: slope > 30 deg)",
        xlabel="x [m]",
        ylabel="y [m]",
    )
    ax.legend(loc="lower left", fontsize=8)

    for name, run in runs.items():
        m, a = run.metrics, run.trajectory
        s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(a["x"]), np.diff(a["y"])))])
        axes[1].plot(
            s, a["z"], color=COLOURS[name], label=f"{m['controller']}: CEG {m['ceg_m']:.2f} m"
        )
        axes[2].plot(
            a["t"],
            np.degrees(np.maximum(np.abs(a["roll"]), np.abs(a["pitch"]))),
            color=COLOURS[name],
            label=m["controller"],
        )
    axes[1].set(
        title="robot elevation along the path", xlabel="distance driven [m]", ylabel="z [m]"
    )
    axes[1].legend(fontsize=8)
    axes[2].axhline(30, color="k", ls="--", label="stability limit")
    axes[2].set(title="max(|roll|, |pitch|)", xlabel="t [s]", ylabel="[deg]")
    axes[2].legend(fontsize=8)

    terp = runs["terp"]
    frame, mapping, controller = terp.frame, terp.mapping, terp.controller
    n = frame.cost_scaled.shape[0]
    centres = mapping.centres(n, n)
    ax = axes[3]
    ax.pcolormesh(
        centres[..., 0], centres[..., 1], frame.cost_scaled, cmap="gray", shading="nearest"
    )
    lethal = np.ma.masked_where(~frame.lethal, np.ones_like(frame.cost_scaled))
    ax.pcolormesh(
        centres[..., 0], centres[..., 1], lethal, cmap=ListedColormap(["red"]), shading="nearest"
    )
    a = terp.trajectory
    ax.plot(a["x"], a["y"], color=COLOURS["terp"], lw=1.5)
    if controller.last is not None and len(controller.last["path"]):
        planned = np.asarray(controller.last["path"])
        ax.plot(planned[:, 0], planned[:, 1], "g-", lw=2, label="least-cost path")
        if controller.last["waypoint"] is not None:
            ax.plot(*controller.last["waypoint"], "g*", ms=14, label="waypoint")
    ax.set_aspect("equal")
    ax.set(
        title=f"last cost-map C (0..100, red lethal); A: {label[:30]}",
        xlabel="x [m]",
        ylabel="y [m]",
    )
    if ax.get_legend_handles_labels()[0]:  # no plan to show when the planner had none
        ax.legend(loc="lower left", fontsize=8)
    fig.suptitle("TERP in simulation: a Husky on uneven terrain, maps from a simulated VLP-16")
    fig.savefig(path, dpi=80)
    plt.close(fig)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("out/demo"), help="output folder")
    parser.add_argument("--seed", type=int, default=3, help="terrain, task and noise seed")
    parser.add_argument("--family", default="high", help="terrain family")
    parser.add_argument("--attention-model", default=None, help="TorchScript file or 'uniform'")
    args = parser.parse_args(argv)
    metrics = run(args.out, args.seed, args.family, args.attention_model)
    for name, m in metrics.pop("runs").items():
        print(
            f"{name:>11}: {m['outcome']:<9} {m['cause']:<40} CEG {m['ceg_m']:.2f} m, "
            f"length x{m['normalized_length']:.2f}, max tilt "
            f"{max(m['max_abs_roll_deg'], m['max_abs_pitch_deg']):.0f} deg, "
            f"{m['steps_per_s']} steps/s"
        )
    for key, value in metrics.items():
        print(f"{key}: {value}")


if __name__ == "__main__":
    main()
