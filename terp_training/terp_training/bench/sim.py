"""``make benchmark`` (simulation part): control steps per second and LiDAR scan cost.

For each terrain family, one seeded episode is driven by a go-to-goal controller for `steps`
control steps (10 Hz control, 240 Hz physics) with ground-truth maps and with LiDAR maps
through the C++ cost-map core; the median time per step is reported as steps/s. A scan's cost
is the median of repeated VLP-16 scans at 360 and 1800 azimuth samples (5 760 / 28 800 rays),
with the rays alone through the ray scene the LiDAR uses and through pybullet's ray test.

    python -m terp_training.bench.sim --out out/bench_sim.json [--steps 100]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from terp_training.sim.lidar import LidarParams, Vlp16
from terp_training.sim.navigation import NavigationSim, SimConfig
from terp_training.sim.terrain import FAMILIES


def steps_per_second(family: str, perception: str, steps: int, seed: int = 0) -> dict:
    sim = NavigationSim(SimConfig(families=(family,), perception=perception))
    step = sim.reset(np.random.default_rng(seed))
    times = []
    for _ in range(steps):
        if sim.done:
            step = sim.reset(np.random.default_rng(seed + len(times)))
        t0 = time.perf_counter()
        step = sim.step(0.5, float(np.clip(1.5 * step.alpha_goal, -0.4, 0.4)))
        times.append(time.perf_counter() - t0)
    sim.close()
    median = float(np.median(times))
    return {"median_step_ms": round(median * 1e3, 2), "steps_per_s": round(1.0 / median, 1)}


def scan_ms(azimuth_samples: int, repeats: int) -> dict:
    """Median time of one scan's rays, through the ray scene (what the LiDAR uses) and through
    pybullet's ray test, side by side on the same rays, and of a whole scan (noise, points)."""
    sim = NavigationSim(SimConfig(families=("medium",)), perceive=False)
    sim.reset(np.random.default_rng(0))
    lidar = Vlp16(sim.world, LidarParams(azimuth_samples=azimuth_samples))
    origin, rot = lidar.sensor_origin()
    dirs = lidar._directions @ rot.T
    rng = np.random.default_rng(0)
    times: dict[str, list[float]] = {"scene": [], "pybullet": [], "scan": []}
    for _ in range(repeats):
        for key, run in (
            ("scene", lambda: lidar._cast(origin, dirs, lidar.params.max_range)),
            ("pybullet", lambda: lidar._cast_pybullet(origin, dirs, lidar.params.max_range)),
            ("scan", lambda: lidar.scan(rng)),
        ):
            t0 = time.perf_counter()
            run()
            times[key].append(time.perf_counter() - t0)
    sim.close()
    return {key: round(float(np.median(t)) * 1e3, 2) for key, t in times.items()}


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("out/bench_sim.json"))
    parser.add_argument("--steps", type=int, default=100, help="control steps per measurement")
    args = parser.parse_args(argv)
    result = {"steps_per_s": {}, "scan_ms": {}}
    print(f"{'family':<8} {'ground truth':>14} {'lidar':>14}   [control steps/s, median]")
    for family in FAMILIES[:4]:
        row = {p: steps_per_second(family, p, args.steps) for p in ("ground_truth", "lidar")}
        result["steps_per_s"][family] = row
        truth, lidar = row["ground_truth"]["steps_per_s"], row["lidar"]["steps_per_s"]
        print(f"{family:<8} {truth:>14} {lidar:>14}")
    for samples in (360, 1800):
        ms = result["scan_ms"][f"16x{samples}"] = scan_ms(samples, 15)
        print(
            f"one VLP-16 scan, 16 x {samples} rays: {ms['scan']} ms (rays: ray scene "
            f"{ms['scene']} ms, pybullet {ms['pybullet']} ms)"
        )
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
