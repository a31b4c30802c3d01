"""``make demo``: TERP drives a simulated Husky across an episode of the benchmark's test block.

Each control step runs the deployed pipeline through the bindings: the simulated VLP-16's cloud
-> the C++ cost-map core (voxel filter, OctoMap, E, E_N, the shipped attention model
``models/attention.pt``, cost-map) -> the C++ planner core (least-cost waypoint on the
exploration arc by Dijkstra, adaptive radius, velocity stage with the shipped DWA-RL policy
``models/dwa_rl_policy.pt``) -> (v, omega) -> pybullet. Maps and plans run at the 10 Hz control
rate. The same episode is driven by the classic DWA baseline for contrast (``--methods`` picks
any of terp-eval's).

The episode is terp-eval's own (the same terrain, task and noise): by default the first one of
the test block's high-elevation scenario, index 0, which asks for a hazard on its straight line
(eval.tasks.wants_hazard); not chosen for TERP. ``--split validation`` or another
``--family`` / ``--index`` shows another.

Writes ``drive.png`` (terrain with the trajectories and TERP's waypoints, elevation profile,
roll/pitch, TERP's cost-map 3 s in with its plan, the ground TERP's cost-map remembers at the end
with its last route and its trajectory) and ``metrics.json`` (paper Sec. V-B metrics).

    python -m terp_training.demo --out out/demo [--split test] [--family high] [--index 0] \
        [--setting local|route]
"""

from __future__ import annotations

import argparse
import copy
import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import ListedColormap
from tqdm import tqdm

from terp_training.eval.figures import COLOURS, shade_terrain
from terp_training.eval.methods import METHODS, Method, Terp, make_method
from terp_training.eval.route import SETTINGS
from terp_training.eval.runner import SCENARIOS, Job, Settings, job_episode, make_jobs, sim_config
from terp_training.eval.tasks import BenchmarkEpisode
from terp_training.protocol import SPLITS
from terp_training.sim.navigation import NavigationSim
from terp_training.sim.terrain import Terrain

SNAPSHOT_STEP = 30  # TERP's cost-map panel: 3 s into the episode


@dataclass
class Drive:
    """One driven episode: metrics, trajectory, the waypoints chosen, a cost-map snapshot."""

    method: Method
    metrics: dict[str, Any]
    trajectory: dict[str, np.ndarray]
    waypoints: list[tuple[float, float]] = field(default_factory=list)
    snapshot: dict[str, Any] | None = None
    memory: dict[str, Any] | None = None  # the ground the cost-map remembers at the end
    route: np.ndarray | None = None  # the last route followed (--setting route), N x 2 [m]


def demo_job(split: str, family: str, index: int) -> Job:
    """terp-eval's job for episode `index` of scenario `family` in `split` (its seed)."""
    return make_jobs(["terp"], [family], index + 1, split)[-1]


def drive(settings: Settings, episode: BenchmarkEpisode, key: str) -> Drive:
    method = make_method(key, **settings.method_kwargs(key))
    sim = NavigationSim(sim_config(settings, episode.terrain.family, method))
    try:
        rng = copy.deepcopy(episode.rng)  # every method starts from the same generator state
        step = sim.reset(rng, terrain=episode.terrain, task=episode.task.task)
        method.start(sim)
        waypoints: list[tuple[float, float]] = []
        snapshot = None
        started = time.perf_counter()
        limit = int(settings.time_limit * sim.config.husky.control_hz)
        with tqdm(total=limit, desc=f"{key:>17}", unit="step", leave=False, disable=None) as bar:
            while not sim.done:
                v, omega = method.act(sim, step)
                plan = method.snapshot()
                w = plan.get("waypoint")
                if w is not None and (not waypoints or tuple(w) != waypoints[-1]):
                    waypoints.append(tuple(w))
                if len(sim.trajectory) == SNAPSHOT_STEP:
                    snapshot = {
                        "cost": np.array(step.frame.cost_scaled),
                        "lethal": np.array(step.frame.lethal),
                        "centres": sim.perception.mapping(step.state).centres(
                            *step.frame.cost_scaled.shape
                        ),
                        "plan": plan,
                    }
                step = sim.step(v, omega)
                bar.update()
        wall = time.perf_counter() - started
        memory = remembered(sim) if isinstance(method, Terp) else None
        route = method.snapshot().get("route")
        metrics = sim.metrics() | {"method": method.label, "wall_s": round(wall, 1)}
        metrics["steps_per_s"] = round(metrics["steps"] / wall, 1)
        metrics["start"], metrics["goal"] = list(sim.task.start), list(sim.task.goal)
        return Drive(method, metrics, sim.trajectory.arrays(), waypoints, snapshot, memory, route)
    finally:
        sim.close()


def remembered(sim: NavigationSim, margin: float = 4.0) -> dict[str, Any] | None:
    """The cost-map core's memory (TerrainCostmap.memory_window) over the box of the start, the
    goal and the trajectory grown by `margin` [m]; None where the cost-map keeps none."""
    a = sim.trajectory.arrays()
    xs = np.concatenate([a["x"], [sim.task.start[0], sim.task.goal[0]]])
    ys = np.concatenate([a["y"], [sim.task.start[1], sim.task.goal[1]]])
    return sim.perception.costmap.memory_window(
        xs.min() - margin, ys.min() - margin, xs.max() + margin, ys.max() + margin
    )


def draw_memory(ax, drive: Drive) -> None:
    """`drive`'s remembered ground (cost grey, lethal red, never seen light blue), its last
    route (dashed) and its trajectory, in the world frame."""
    w = drive.memory
    assert w is not None
    rows, cols = w["cost"].shape
    c = w["mapping"].centres(rows, cols)
    ax.pcolormesh(c[..., 0], c[..., 1], w["cost"], cmap="gray", vmin=0, vmax=100,
                  shading="nearest")  # fmt: skip
    for mask, colour in ((~w["observed"], "lightskyblue"), (w["lethal"], "red")):
        shade = np.ma.masked_where(~mask, np.ones(mask.shape))
        ax.pcolormesh(c[..., 0], c[..., 1], shade, cmap=ListedColormap([colour]),
                      shading="nearest")  # fmt: skip
    key = drive.method.key
    if drive.route is not None and len(drive.route):
        ax.plot(drive.route[:, 0], drive.route[:, 1], "--", color="lime", lw=2, label="last route")
    a = drive.trajectory
    ax.plot(a["x"], a["y"], color=COLOURS[key], lw=1.8, label="trajectory")
    ax.plot(*drive.metrics["start"], "ko", ms=8)
    ax.plot(*drive.metrics["goal"], "k*", ms=16)
    ax.set_aspect("equal")
    ax.legend(loc="lower left", fontsize=8)
    ax.set(title=f"{drive.metrics['method']}'s memory at the end (red lethal, blue never seen)",
           xlabel="x [m]", ylabel="y [m]")  # fmt: skip


def run(out: Path, job: Job, methods: list[str], settings: Settings) -> dict:
    out.mkdir(parents=True, exist_ok=True)
    episode = job_episode(job, settings)
    drives = {key: drive(settings, episode, key) for key in methods}
    terrain = episode.terrain
    metrics = {
        "split": settings.split,
        "family": job.scenario,
        "index": job.index,
        "seed": job.seed,
        "line": episode.task.as_dict(),
        "elevation_gain_m": terrain.elevation_gain,
        "settings": settings.__dict__,
        "runs": {k: d.metrics for k, d in drives.items()},
    }
    draw(out / "drive.png", terrain, drives, settings.perception)
    (out / "metrics.json").write_text(json.dumps(metrics, indent=2, default=_plain) + "\n")
    return metrics


def _plain(x: Any) -> Any:
    return x.item() if isinstance(x, np.generic) else str(x)


def draw(path: Path, terrain: Terrain, drives: dict[str, Drive], perception: str) -> None:
    remembering = [d for d in drives.values() if d.memory is not None][:1]
    panels = 4 + len(remembering)
    fig, axes = plt.subplots(1, panels, figsize=(6 * panels, 5.6), constrained_layout=True)
    ax = axes[0]
    shade_terrain(ax, terrain)
    first = next(iter(drives.values())).metrics
    for key, d in drives.items():
        m, a = d.metrics, d.trajectory
        ax.plot(a["x"], a["y"], color=COLOURS[key], lw=2.2, label=f"{m['method']}: {m['outcome']}")
        ax.plot(a["x"][-1], a["y"][-1], "x", color=COLOURS[key], ms=10, mew=3)
        if d.waypoints:
            w = np.asarray(d.waypoints)
            ax.plot(w[:, 0], w[:, 1], ".", color=COLOURS[key], ms=7, mec="k", mew=0.4,
                    label=f"{m['method']}: waypoints")  # fmt: skip
    ax.plot(*first["start"], "ko", ms=8, label="start")
    ax.plot(*first["goal"], "k*", ms=16, label="goal")
    ax.set(title=f"{terrain.family} terrain, gain {terrain.elevation_gain:.1f} m "
           "(red: slope > 30 deg)", xlabel="x [m]", ylabel="y [m]")  # fmt: skip
    ax.legend(loc="lower left", fontsize=8)
    for key, d in drives.items():
        m, a = d.metrics, d.trajectory
        s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(a["x"]), np.diff(a["y"])))])
        axes[1].plot(s, a["z"], color=COLOURS[key], label=f"{m['method']}: CEG {m['ceg_m']:.2f} m")
        tilt = np.degrees(np.maximum(np.abs(a["roll"]), np.abs(a["pitch"])))
        axes[2].plot(a["t"], tilt, color=COLOURS[key], label=m["method"])
    axes[1].set(title="robot elevation along the path", xlabel="distance driven [m]",
                ylabel="z [m]")  # fmt: skip
    axes[1].legend(fontsize=8)
    axes[2].axhline(30, color="k", ls="--", label="stability limit")
    axes[2].set(title="max(|roll|, |pitch|)", xlabel="t [s]", ylabel="[deg]")
    axes[2].legend(fontsize=8)
    ax = axes[3]
    key = "terp" if "terp" in drives else next(iter(drives))
    snap = drives[key].snapshot
    if snap is not None:
        c = snap["centres"]
        ax.pcolormesh(c[..., 0], c[..., 1], snap["cost"], cmap="gray", shading="nearest")
        red = np.ma.masked_where(~snap["lethal"], np.ones_like(snap["cost"]))
        ax.pcolormesh(c[..., 0], c[..., 1], red, cmap=ListedColormap(["red"]), shading="nearest")
        plan = snap["plan"]
        if plan.get("path") is not None and len(plan["path"]):
            p = np.asarray(plan["path"])
            ax.plot(p[:, 0], p[:, 1], "g-", lw=2, label="least-cost path")
        if plan.get("waypoint") is not None:
            ax.plot(*plan["waypoint"], "g*", ms=14, label="waypoint")
        a = drives[key].trajectory
        ax.plot(a["x"], a["y"], color=COLOURS[key], lw=1.5, label="trajectory")
        ax.set_aspect("equal")
        ax.legend(loc="lower left", fontsize=8)
    ax.set(title=f"{METHODS[key].label}: cost-map C 3 s in (0..100, red lethal)",
           xlabel="x [m]", ylabel="y [m]")  # fmt: skip
    for ax, d in zip(axes[4:], remembering, strict=True):
        draw_memory(ax, d)
    maps = "a simulated VLP-16" if perception == "lidar" else "the true terrain"
    fig.suptitle(f"TERP in simulation: a Husky on uneven terrain, maps from {maps}")
    fig.savefig(path, dpi=80)
    plt.close(fig)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("out/demo"), help="output folder")
    parser.add_argument("--split", default="test", choices=SPLITS, help="terp-eval seed block")
    parser.add_argument("--family", default="high", choices=SCENARIOS, help="scenario")
    parser.add_argument("--index", type=int, default=0,
                        help="episode of the scenario (even: a hazard on the line)")  # fmt: skip
    parser.add_argument("--methods", default="terp,dwa", help="comma-separated terp-eval methods")
    parser.add_argument("--perception", default="lidar", choices=("lidar", "ground_truth"))
    parser.add_argument("--time-limit", type=float, default=120.0, help="[s] (terp-eval's)")
    parser.add_argument("--setting", default="local", choices=SETTINGS,
                        help="terp-eval's: local (the goal only) or route (a route over the "
                        "ground seen)")  # fmt: skip
    args = parser.parse_args(argv)
    if not 0 <= args.index < 1000:
        parser.error(f"--index must be in 0..999, got {args.index}")
    methods = [m.strip() for m in args.methods.split(",") if m.strip()]
    unknown = [m for m in methods if m not in METHODS]
    if unknown or not methods:
        parser.error(f"unknown methods {unknown}; known: {', '.join(METHODS)}")
    settings = Settings(
        perception=args.perception, time_limit=args.time_limit, split=args.split,
        setting=args.setting,
    )  # fmt: skip
    metrics = run(args.out, demo_job(args.split, args.family, args.index), methods, settings)
    for key, m in metrics.pop("runs").items():
        print(
            f"{key:>17}: {m['outcome']:<9} {m['cause']:<40} CEG {m['ceg_m']:.2f} m, "
            f"length x{m['normalized_length']:.2f}, max tilt "
            f"{max(m['max_abs_roll_deg'], m['max_abs_pitch_deg']):.0f} deg, "
            f"{m['steps_per_s']} steps/s"
        )
    for key, value in metrics.items():
        print(f"{key}: {value}")
    print(f"figure: {args.out / 'drive.png'}")


if __name__ == "__main__":
    main()
