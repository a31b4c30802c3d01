"""Step cells of LiDAR frames against the true terrain's, with and without the slope reach.

Runs validation episodes (TERP without attention, route setting, LiDAR maps) and, in the frames
at 2, 6, 12 and 16 s, marks step cells on the frame's E with `core.step_cells` twice: heights
taken as exact (slope_reach 0, the rule before d254283) and with the reach the cost-map core
gives OctoMap maps (sqrt(2) x octree_resolution). Each is compared with the step cells of the
true terrain's grid at the same pose (the simulator's ground-truth map): a LiDAR step cell with
no true step cell within one cell is counted false; a true step cell on observed ground with a
LiDAR step cell within one cell is counted found.

    .venv/bin/python results/validation/probes/step_slope/false_steps.py high:0,2,8 curb:0,2,4
"""

from __future__ import annotations

import math
import sys

import numpy as np
from scipy.ndimage import binary_dilation

from terp_training import core
from terp_training.eval import runner
from terp_training.eval.runner import Job, Settings, episode_seed, job_episode, make_method

TIMES_S = (2.0, 6.0, 12.0, 16.0)
NEAR = np.ones((3, 3), bool)


def frames(scenario: str, index: int):
    """(LiDAR E, observed, true E, true observed) at TIMES_S of one validation episode."""
    settings = Settings(perception="lidar", split="validation", setting="route")
    job = Job("terp_no_attention", scenario, episode_seed("validation", scenario, index), index)
    method = make_method(job.method, **settings.method_kwargs(job.method))
    sim = runner.NavigationSim(runner.sim_config(settings, scenario, method))
    episode = job_episode(job, settings)
    step = sim.reset(episode.rng, terrain=episode.terrain, task=episode.task.task)
    method.start(sim)
    steps = {round(t * 10) for t in TIMES_S}
    k = 0
    while not sim.done and k <= max(steps):
        v, w = method.act(sim, step)
        if k in steps:
            true_e, true_seen = sim.perception.ground_truth_elevation(step.state)
            yield (np.asarray(step.frame.elevation), np.asarray(step.frame.observed, bool),
                   true_e, true_seen)  # fmt: skip
        step = sim.step(v, w)
        k += 1


def main(args: list[str]) -> None:
    params = core.TerrainCostmap({}).params
    max_step, resolution = params["max_step"], params["resolution"]
    reaches = {"exact": 0.0, "reach": math.sqrt(2.0) * params["octree_resolution"]}
    for arg in args:
        scenario, indices = arg.split(":")
        counts = {name: np.zeros(3, int) for name in reaches}  # cells, false, found
        true_total = 0
        for index in (int(i) for i in indices.split(",")):
            for e, seen, true_e, true_seen in frames(scenario, index):
                truth = core.step_cells(true_e, true_seen, max_step)
                true_on_seen = truth & seen
                true_total += int(true_on_seen.sum())
                for name, reach in reaches.items():
                    s = core.step_cells(e, seen, max_step, slope_reach=reach, resolution=resolution)
                    counts[name] += [
                        int(s.sum()),
                        int((s & ~binary_dilation(truth, NEAR)).sum()),
                        int((true_on_seen & binary_dilation(s, NEAR)).sum()),
                    ]
        for name, (cells, false, found) in counts.items():
            print(f"{scenario} {indices} {name}: {cells} LiDAR step cells, {false} false; "
                  f"true step cells on observed ground {true_total}, found {found} "
                  f"({found / max(true_total, 1):.0%})")  # fmt: skip


if __name__ == "__main__":
    main(sys.argv[1:] or ["high:0,2,8"])
