"""Validation low 10 (hazard), TERP without attention, LiDAR maps: at the scan of time T [s],
each cell straight ahead of the robot (0.5-4 m): its E and observed flag in the frame, the true
ground there, and the scan's points that fall within the cell's square (the three lowest and the
two highest, relative to the robot's ground):

    .venv/bin/python results/validation/probes/unmeasured_failures/ditch_points.py T
"""

import sys

import numpy as np

from terp_training.eval import runner
from terp_training.eval.methods import make_method
from terp_training.sim import perception as P

s = runner.Settings(perception="lidar", split="validation")
key = "terp_no_attention"
scenario = "low"
index = 10
seed = runner.episode_seed("validation", scenario, index)
method = make_method(key, **s.method_kwargs(key))
sim = runner.NavigationSim(runner.sim_config(s, scenario, method))
ep = runner.job_episode(runner.Job(key, scenario, seed, index), s)
captured = {}
orig = P.Perception.update


def update(self, state, rng=None):
    if self.mode == "lidar" and abs(state.t - float(sys.argv[1])) < 1e-6:
        pts = self.lidar.scan(np.random.default_rng(0), frame="world")
        captured["pts"] = pts
        captured["state"] = state
    return orig(self, state, rng)


P.Perception.update = update
step = sim.reset(ep.rng, terrain=ep.terrain, task=ep.task.task)
method.start(sim)
while not sim.done and "frame" not in captured:
    v, w = method.act(sim, step)
    if "pts" in captured and "frame" not in captured:
        captured["frame"] = step.frame
        captured["mapping"] = sim.perception.mapping(step.state)
    step = sim.step(v, w)
st = captured["state"]
f = captured["frame"]
m = captured["mapping"]
n = 40
c = n // 2
centres = np.asarray(m.centres(n, n))
pts = captured["pts"]
ter = sim.terrain
for k in range(1, 9):
    r = c - k
    cx, cy = centres[r, c]
    d = np.abs(pts[:, 0] - cx) <= 0.25
    d &= np.abs(pts[:, 1] - cy) <= 0.25  # the world square, roughly the cell
    inside = pts[d]
    tz = float(ter.height_at(cx, cy)) - st.z
    z = np.sort(inside[:, 2] - st.z)
    points = f"{np.round(z[:3], 2).tolist()} .. {np.round(z[-2:], 2).tolist()}" if len(z) else "-"
    e, seen = f.elevation[r, c], int(f.observed[r, c])
    head = f"cell {k * 0.5:.1f} m ahead: E {e:.2f} obs {seen} true {tz:.2f} | {len(z)} pts: "
    print(head, points)
