"""Crossing-obstacle episodes: TERP with and without the planar laser's obstacle frames.

Whether the obstacle input matters: each bridge episode (its seed, family and obstacle count build
the same terrain, task and obstacles as terp_sim_bridge) driven twice by the planner core the nodes
run, on the VLP-16 cost-map, with and without the laser; an episode "meets the rule" when TERP
with the laser arrives and without it collides with an obstacle (results/crossing has the counts;
through ROS, test/ros/sim_obstacles.test checks the plumbing, not an outcome):

    python -m terp_training.eval.crossing --family flat --obstacles 2 --seeds 0-20

prints one line per seed and run and stops at the first seed that meets the rule (--all goes on
to the end). The laser is the DWA-RL env's ring (envs.dwa_rl: 180 beams, 8 m, 0.5 m above
base_footprint), one frame per control step, the k newest kept, newest first, as the velocity
stage reads them (eval.methods.Terp with laser=True).
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass

import numpy as np

from terp_training.eval.methods import Terp
from terp_training.sim.navigation import NavigationSim, ObstacleParams, SimConfig


@dataclass(frozen=True)
class CrossingRun:
    seed: int
    laser: bool
    outcome: str
    cause: str
    time_s: float

    @property
    def hit_obstacle(self) -> bool:
        return self.outcome == "collision" and "obstacle" in self.cause


def run_episode(seed: int, family: str, obstacles: int, laser: bool) -> CrossingRun:
    """One bridge episode (the bridge's draws: default_rng(seed), reset with `family`) driven by
    TERP (shipped models, Terp(laser=...)) on LiDAR cost-maps, with or without the laser's
    obstacle frames."""
    method = Terp(laser=laser)
    config = SimConfig(
        families=(family,),
        perception="lidar",
        obstacles=ObstacleParams(count=obstacles),
        costmap=method.costmap(),
    )
    sim = NavigationSim(config)
    try:
        step = sim.reset(np.random.default_rng(seed), family=family)
        method.start(sim)
        while not sim.done:
            v, omega = method.act(sim, step)
            step = sim.step(v, omega)
        m = sim.metrics()
        return CrossingRun(seed, laser, sim.outcome.value, sim.cause, float(m["duration_s"]))
    finally:
        sim.close()


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--family", default="flat")
    ap.add_argument("--obstacles", type=int, default=4)
    ap.add_argument("--seeds", default="0-20", help="first-last, inclusive")
    ap.add_argument("--all", action="store_true", help="go on past the first seed that qualifies")
    args = ap.parse_args(argv)
    first, last = (int(s) for s in args.seeds.split("-"))
    for seed in range(first, last + 1):
        on = run_episode(seed, args.family, args.obstacles, laser=True)
        off = run_episode(seed, args.family, args.obstacles, laser=False)
        for r in (on, off):
            print(
                f"seed {seed:3d} laser {'on ' if r.laser else 'off'}: {r.outcome} "
                f"({r.cause}) {r.time_s:.1f} s",
                flush=True,
            )
        if on.outcome == "success" and off.hit_obstacle:
            print(f"seed {seed} meets the rule")
            if not args.all:
                return
    print("end of the range")


if __name__ == "__main__":
    main()
