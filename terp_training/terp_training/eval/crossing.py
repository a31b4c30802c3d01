"""Crossing-obstacle episodes: TERP with and without the planar laser's obstacle frames.

Whether the obstacle input matters: each bridge episode (its seed, family, obstacle count and,
with --held-out, the terrain of a held-out seed build the same terrain, task and obstacles as
terp_sim_bridge) driven twice by TERP, with and without the laser; an episode "meets the rule"
when TERP with the laser arrives and without it collides with an obstacle.

    python -m terp_training.eval.crossing --family flat --obstacles 2 --seeds 0-20
    python -m terp_training.eval.crossing --ros --held-out 30000 --obstacles 1 --seeds 0-20
    python -m terp_training.eval.crossing --move-base --held-out 30000 --obstacles 1 --repeat 2

prints one line per seed and run and stops at the first seed that meets the rule (--all goes on
to the end), then a tally per setting: arrivals, obstacle collisions, and of those the ones where
the robot had been told to stand (v = omega = 0) when the obstacle reached it.

Without --ros the episode runs in this process with the planner core the nodes run,
on the VLP-16 cost-map core's frames (eval.methods.Terp with laser=True: the DWA-RL env's ring,
180 beams, 8 m, 0.5 m above base_footprint, one frame per control step). With --ros it runs
through ROS as a robot would: ``roslaunch terp sim.launch lockstep:=true`` (the bridge, the
cost-map node, the planner node; laser:=false switches the obstacle input off), which repeats an
episode exactly, so that the episode found can be a rostest (test/ros/sim_obstacles*.test). Episode
k uses
bridge seed k and, with --held-out H, the terrain of held-out seed 2**31 + H + k (H = 30000: the
validation block's crossing episodes, protocol.py). --ros needs the catkin workspace sourced.
--move-base runs it through sim_move_base.launch instead (TERP's plugins in move_base, where the
navigation stack is built), whose lockstep paces the episode but does not make it repeat, so
--repeat N drives each setting N times and the rule must hold in every run.

Both sides run the same attention model: --attention, by default the one a robot runs (the
cost-map core's default, which the ROS nodes and plugins take: uniform); a TorchScript file
(models/attention.pt, the paper's DDPG mask) is passed to Terp in process and to the launch file
through ROS.
"""

from __future__ import annotations

import argparse
import functools
import json
import subprocess
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from terp_training import core
from terp_training.eval.methods import Terp
from terp_training.ros.launching import free_port, roslaunched
from terp_training.ros.sim_bridge import held_out_terrain
from terp_training.sim.navigation import NavigationSim, ObstacleParams, SimConfig


def robot_attention() -> str:
    """The attention model a robot runs by default: the cost-map core's, which the ROS nodes
    and plugins take when `attention_model` is not set."""
    return str(core.default_params()["attention_model"])


@dataclass(frozen=True)
class CrossingRun:
    seed: int
    laser: bool
    outcome: str
    cause: str
    time_s: float
    lockstep_timeouts: int = 0  # through ROS: > 0, the run may not repeat
    obstacle_gap_m: float = float("nan")  # the closest approach of an obstacle's surface
    standing_s: float = float("nan")  # how long it had been told (0, 0) when the episode ended

    @classmethod
    def from_metrics(cls, seed: int, laser: bool, m: dict) -> CrossingRun:
        """The run from an episode's metrics (NavigationSim.metrics(), or the bridge's ~metrics,
        whose JSON carries a non-finite number as null)."""
        gap, standing = m.get("obstacle_gap_m"), m.get("standing_s")
        return cls(seed, laser, m["outcome"], m["cause"], float(m["duration_s"]),
                   int(m.get("lockstep_timeouts", 0)),
                   float("nan") if gap is None else float(gap),
                   float("nan") if standing is None else float(standing))  # fmt: skip

    @property
    def hit_obstacle(self) -> bool:
        return self.outcome == "collision" and "obstacle" in self.cause

    @property
    def hit_standing(self) -> bool:
        """An obstacle walked into it while it was told to stand (v = omega = 0)."""
        return self.hit_obstacle and self.standing_s > 0


def run_episode(
    seed: int,
    family: str,
    obstacles: int,
    laser: bool,
    held_out: int = -1,
    attention: str | None = None,
) -> CrossingRun:
    """One bridge episode (the bridge's draws: default_rng(seed); its terrain that of held-out
    seed HELD_OUT_BASE + held_out, or with -1 drawn from the generator) driven by TERP (the
    shipped DWA-RL policy, `attention` or robot_attention(), Terp(laser=...)) on LiDAR cost-maps,
    with or without the laser's obstacle frames."""
    method = Terp(attention=attention or robot_attention(), laser=laser)
    config = SimConfig(
        families=(family,),
        perception="lidar",
        obstacles=ObstacleParams(count=obstacles),
        costmap=method.costmap(),
    )
    sim = NavigationSim(config)
    try:
        rng = np.random.default_rng(seed)
        if held_out < 0:
            step = sim.reset(rng, family=family)
        else:
            step = sim.reset(rng, terrain=held_out_terrain(family, held_out, 0, config.terrain))
        method.start(sim)
        while not sim.done:
            v, omega = method.act(sim, step)
            step = sim.step(v, omega)
        return CrossingRun.from_metrics(seed, laser, sim.metrics())
    finally:
        sim.close()


def parse_metrics(echoed: str) -> dict:
    """The bridge's ~metrics JSON from `rostopic echo -n1` output ('data: "..."' + '---')."""
    import yaml

    doc = yaml.safe_load(echoed.split("\n---")[0])
    return json.loads(doc["data"])


def ros_launch_args(
    seed: int,
    family: str,
    obstacles: int,
    laser: bool,
    held_out: int = -1,
    move_base: bool = False,
    attention: str | None = None,
) -> list[str]:
    """roslaunch arguments of run_ros_episode's episode."""
    return [
        "sim_move_base.launch" if move_base else "sim.launch",
        f"family:={family}", f"seed:={seed}", f"held_out:={held_out}",
        f"obstacles:={obstacles}", f"laser:={str(laser).lower()}", "lockstep:=true",
        "real_time_factor:=0", f"attention_model:={attention or robot_attention()}",
    ]  # fmt: skip


def run_ros_episode(
    seed: int,
    family: str,
    obstacles: int,
    laser: bool,
    held_out: int = -1,
    timeout: float = 300.0,
    log_dir: Path | None = None,
    move_base: bool = False,
    attention: str | None = None,
) -> CrossingRun:
    """The same episode through ROS: sim.launch (or, with `move_base`, sim_move_base.launch: TERP's
    plugins in move_base, which lockstep paces but does not make exactly repeatable) in lockstep
    on a master of its own (a free port), with `attention` (robot_attention() when None); the
    outcome from the bridge's ~metrics. RuntimeError when the episode does not end within
    `timeout` seconds of wall time."""
    launch = ros_launch_args(seed, family, obstacles, laser, held_out, move_base, attention)
    log_dir = log_dir or Path(tempfile.gettempdir())
    log_path = (
        log_dir / f"crossing_{seed}_{'on' if laser else 'off'}{'_mb' if move_base else ''}.log"
    )
    with roslaunched(free_port(), launch, log_path) as (proc, env):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if proc.poll() is not None:
                raise RuntimeError(f"roslaunch exited ({proc.returncode}); see {log_path}")
            echo = subprocess.run(
                ["rostopic", "echo", "-n1", "/terp_sim_bridge/metrics"],
                env=env, capture_output=True, text=True, timeout=timeout,
            )  # fmt: skip
            if echo.returncode == 0 and echo.stdout.strip():
                return CrossingRun.from_metrics(seed, laser, parse_metrics(echo.stdout))
            time.sleep(1.0)  # the master is not up yet
        raise RuntimeError(f"the episode did not end within {timeout} s; see {log_path}")


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--family", default="flat")
    ap.add_argument("--obstacles", type=int, default=4)
    ap.add_argument("--seeds", default="0-20", help="first-last, inclusive")
    ap.add_argument(
        "--held-out", type=int, default=-1, help="episode k's terrain: held-out seed 2**31 + H + k"
    )
    ap.add_argument("--ros", action="store_true", help="through ROS (sim.launch, lockstep)")
    ap.add_argument(
        "--move-base", action="store_true", help="through ROS in move_base (sim_move_base.launch)"
    )
    ap.add_argument("--repeat", type=int, default=1, help="runs of each episode and setting")
    ap.add_argument(
        "--laser", choices=("both", "on", "off"), default="both", help="the settings to drive"
    )
    ap.add_argument("--all", action="store_true", help="go on past the first seed that qualifies")
    ap.add_argument(
        "--attention",
        default=None,
        help="attention model of both sides: uniform (the default a robot runs) or a file",
    )
    args = ap.parse_args(argv)
    first, last = (int(s) for s in args.seeds.split("-"))
    attention = args.attention or robot_attention()
    if attention != "uniform":
        if not Path(attention).exists():
            ap.error(f"no attention model at {attention}")
        attention = str(Path(attention).resolve())  # roslaunch runs elsewhere
    if args.ros or args.move_base:
        run = functools.partial(run_ros_episode, move_base=args.move_base, attention=attention)
    else:
        run = functools.partial(run_episode, attention=attention)
    settings = {"both": (True, False), "on": (True,), "off": (False,)}[args.laser]
    tally: list[CrossingRun] = []
    for seed in range(first, last + 1):
        held_out = args.held_out + seed if args.held_out >= 0 else -1
        runs = {laser: [run(seed, args.family, args.obstacles, laser, held_out)
                        for _ in range(args.repeat)] for laser in settings}  # fmt: skip
        for r in [r for laser in settings for r in runs[laser]]:
            print(
                f"seed {seed:3d} laser {'on ' if r.laser else 'off'}: {r.outcome} "
                f"({r.cause}) {r.time_s:.1f} s, obstacle within {r.obstacle_gap_m:.2f} m"
                + (f", told to stand for {r.standing_s:.1f} s" if r.hit_standing else "")
                + (
                    f" [{r.lockstep_timeouts} lockstep waits timed out]"
                    if r.lockstep_timeouts
                    else ""
                ),
                flush=True,
            )
            tally.append(r)
        # Every run with the laser arrives, every run without it is hit by an obstacle.
        if (
            len(settings) == 2
            and all(r.outcome == "success" for r in runs[True])
            and all(r.hit_obstacle for r in runs[False])
        ):
            print(f"seed {seed} meets the rule")
            if not args.all:
                break
    else:
        print("end of the range")
    for laser in settings:
        mine = [r for r in tally if r.laser == laser]
        print(
            f"laser {'on ' if laser else 'off'}: {len(mine)} runs, "
            f"{sum(r.outcome == 'success' for r in mine)} arrivals, "
            f"{sum(r.hit_obstacle for r in mine)} obstacle collisions, "
            f"{sum(r.hit_standing for r in mine)} of them while told to stand"
        )


if __name__ == "__main__":
    main()
