"""The benchmark's episodes through ROS (``terp-eval --runner ros`` or ``--runner move_base``).

Each job's episode, the one the in-process runner drives (its terrain, its task, its time limit),
is driven by the simulation bridge (``benchmark_split`` / ``benchmark_index``) in lockstep,
with TERP as a robot runs it: ``sim.launch`` (the cost-map node publishes the terrain frame, the
planner node plans on it) or ``sim_move_base.launch`` (TERP's layer and planner in move_base).
The maps are LiDAR maps, as on a robot: compare with the in-process runner's
``--perception lidar`` on the same tasks. Through the nodes (``ros``) the bridge casts its clouds
with the episode's generator and without a warmup, so that they are the in-process runner's,
scan for scan; under move_base the robot stands for the bridge's warmup (5 s of sim time, while
move_base makes its first plan), and those scans draw from the generator too.

One episode at a time, on a master of its own (a free port): the three processes of an episode
(bridge, cost-map, planner) share the cores already.
"""

from __future__ import annotations

import subprocess
import tempfile
import time
from pathlib import Path
from typing import Any

from terp_training.eval.crossing import parse_metrics
from terp_training.paths import models_dir
from terp_training.ros.launching import free_port, roslaunched

RUNNERS = {"ros": "sim.launch", "move_base": "sim_move_base.launch"}
METHODS = ("terp", "terp_no_attention")  # what the ROS graph runs


def launch_args(
    runner: str,
    method: str,
    scenario: str,
    split: str,
    index: int,
    laser: bool,
    planner_params: Path | None = None,
) -> list[str]:
    """roslaunch arguments of one benchmark episode through ROS."""
    if runner not in RUNNERS:
        raise ValueError(f"runner must be one of {sorted(RUNNERS)}, not {runner!r}")
    if method not in METHODS:
        raise ValueError(f"through ROS only {', '.join(METHODS)} run, not {method!r}")
    attention = "uniform" if method == "terp_no_attention" else str(models_dir() / "attention.pt")
    args = [
        RUNNERS[runner],
        f"family:={scenario}", f"benchmark_split:={split}", f"benchmark_index:={index}",
        f"laser:={str(laser).lower()}", f"attention_model:={attention}",
        "lockstep:=true", "real_time_factor:=0",
    ]  # fmt: skip
    if runner == "ros":
        args.append("warmup:=0")  # the in-process runner's clouds, scan for scan
    if planner_params is not None:
        args.append(f"planner_params:={planner_params}")
    return args


def run_episode(
    runner: str,
    method: str,
    scenario: str,
    split: str,
    index: int,
    laser: bool,
    planner: dict[str, Any] | None = None,
    timeout: float = 900.0,
    log_dir: Path | None = None,
) -> dict[str, Any]:
    """The bridge's ~metrics of the episode (outcome, cause, CEG, ..., start, goal, line), driven
    through `runner`'s graph; RuntimeError when it does not end within `timeout` s of wall time
    or the launch exits first (its log says why)."""
    import yaml

    log_dir = Path(log_dir or tempfile.gettempdir())
    log_dir.mkdir(parents=True, exist_ok=True)
    params = None
    if planner:
        params = log_dir / f"{method}_planner_params.yaml"
        params.write_text(yaml.safe_dump(dict(planner)))
    args = launch_args(runner, method, scenario, split, index, laser, params)
    log_path = log_dir / f"{runner}_{method}_{scenario}_{index}.log"
    with roslaunched(free_port(), args, log_path) as (proc, env):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if proc.poll() is not None:
                raise RuntimeError(f"roslaunch exited ({proc.returncode}); see {log_path}")
            left = max(1.0, deadline - time.monotonic())
            try:
                echo = subprocess.run(
                    ["rostopic", "echo", "-n1", "/terp_sim_bridge/metrics"],
                    env=env, capture_output=True, text=True, timeout=left,
                )  # fmt: skip
            except subprocess.TimeoutExpired:
                break
            if echo.returncode == 0 and echo.stdout.strip():
                return parse_metrics(echo.stdout)
            time.sleep(1.0)  # the master is not up yet
    raise RuntimeError(f"the episode did not end within {timeout} s; see {log_path}")
