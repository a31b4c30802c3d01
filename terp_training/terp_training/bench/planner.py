"""Benchmark (not a test): the local planner core's cycle, and waypoint selection vs skimage MCP.

Both solve the same problem on the same cost-maps, side by side in one run: the least-cost path
from the robot's cell to the cheapest cell of the exploration arc. MCP (what the authors' code
uses) gets the arc cells as its ends and, like our search, stops at the first end it reaches.
Our time includes the adaptive radius, the arc and the binding's array conversions. Also timed:
one velocity-stage cycle (144 samples, 10 obstacle frames of 50 points) and one whole planner
cycle (waypoint selection forced by a new map every call, plus the velocity stage). And the
route's cost (beyond the paper): writing a frame into the memory, one route over a memory
window of the route setting's size, and the memory's bytes after a 1 km drive. Prints JSON.

    python -m terp_training.bench.planner [--repeats 50] [--maps 10] [--out out/bench_planner.json]
"""

from __future__ import annotations

import argparse
import json
import time
from functools import partial
from itertools import count
from pathlib import Path

import numpy as np
from skimage.graph import MCP_Geometric

from terp_training import core

RESOLUTION = 0.5  # m/cell
STAGE = core.VelocityStage()
STATE = (0.0, 0.0, 0.0, 0.4, 0.0)  # x, y, yaw [m, m, rad], v, omega [m/s, rad/s]


def cost_map(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """A hilly 0..100 cost-map with the cells above 80 lethal, as the cost-map core makes."""
    rng = np.random.default_rng(seed)
    y, x = np.mgrid[0:n, 0:n] * RESOLUTION
    heights = np.zeros((n, n))
    for _ in range(max(4, n // 8)):
        cx, cy = rng.uniform(0, n * RESOLUTION, size=2)
        heights += rng.uniform(0.3, 1.5) * np.exp(-((x - cx) ** 2 + (y - cy) ** 2) / 8.0)
    costmap = core.TerrainCostmap({"grid_size": n, "keep_radius": 2.0 * n * RESOLUTION})
    frame = costmap.compute_from_elevation(heights.astype(np.float32))
    lethal = frame.lethal.copy()
    lethal[n // 2, n // 2] = False
    return frame.cost_scaled, lethal


def timings_ms(fn, repeats: int) -> list[float]:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(1e3 * (time.perf_counter() - start))
    return times


def run(repeats: int, maps: int) -> dict[str, object]:
    results = []
    for n in (40, 80, 160):
        terp, mcp_times, statuses, stage_times, cycle_times = [], [], [], [], []
        for seed in range(maps):
            cost, lethal = cost_map(n, seed=1000 * n + seed)
            robot = (n // 2, n // 2)
            goal = (-1000.0, n // 2 + 300.0)  # far away, ahead and to the right
            ours = core.select_waypoint(cost, lethal, RESOLUTION, robot, goal)
            statuses.append(ours["status"])
            ends = [tuple(c) for c in ours["candidates"]]
            mcp_costs = np.where(lethal, np.inf, cost.astype(np.float64) + 1.0)  # C + distance

            def with_mcp(mcp_costs=mcp_costs, ends=ends, robot=robot):
                mcp = MCP_Geometric(mcp_costs, fully_connected=True)
                cumulative, _ = mcp.find_costs([robot], ends, find_all_ends=False)
                return mcp.traceback(min(ends, key=lambda e: cumulative[e]))

            def with_terp(cost=cost, lethal=lethal, robot=robot, goal=goal):
                return core.select_waypoint(cost, lethal, RESOLUTION, robot, goal)

            terp += timings_ms(with_terp, repeats)
            mcp_times += timings_ms(with_mcp, repeats)

            rng = np.random.default_rng(seed)
            frames = [rng.uniform(-8, 8, size=(50, 2)) for _ in range(10)]
            mapping = core.CellMapping.heading_aligned(n, RESOLUTION)
            waypoint = mapping.centre_of(*ours["waypoint"])
            path = np.array([mapping.centre_of(r, c) for r, c in ours["path"]])

            stage_cycle = partial(
                STAGE.compute, STATE, cost, lethal, mapping, waypoint, path, frames
            )
            planner = core.LocalPlanner()
            goal = mapping.centre_of(-1000, n // 2 + 300)

            # The goal set anew every call (a new map alone re-plans only when it blocks the
            # path), so each cycle re-plans the waypoint: the worst case.
            versions = count()

            def planner_cycle(p=planner, m=(cost, lethal, mapping), f=frames, v=versions, g=goal):
                p.set_goal(g)
                return p.compute_velocity(*m, next(v), STATE, f)

            stage_times += timings_ms(stage_cycle, repeats)
            cycle_times += timings_ms(planner_cycle, repeats)
        terp_ms, mcp_ms = float(np.median(terp)), float(np.median(mcp_times))
        results.append(
            {
                "n": n,
                "maps": maps,
                "statuses": sorted(set(statuses)),
                "terp_waypoint_ms": round(terp_ms, 4),
                "skimage_mcp_ms": round(mcp_ms, 4),
                "mcp_over_terp": round(mcp_ms / terp_ms, 2),
                "velocity_stage_ms": round(float(np.median(stage_times)), 4),
                "planner_cycle_ms": round(float(np.median(cycle_times)), 4),
            }
        )
    return {"repeats_per_map": repeats, "results": results, "route": route(repeats, maps)}


def route(repeats: int, maps: int) -> dict[str, object]:
    """The route setting's costs, beside the cycle: the memory's update per frame (every cycle),
    one route (planned once a second: route_period) from the robot to a goal 30 m away over the
    window the route setting reads (the robot-goal box grown by route_margin 10 m: 50 m x 20 m
    at 0.5 m) of a memory a 30 m drive filled, and the memory's bytes after a 1 km drive."""
    n = 40
    zeros = np.zeros((n, n), np.float32)  # E: flat (the route's cost is the cost-map's)
    update_ms, route_ms, settled = [], [], []
    for seed in range(maps):
        cost, lethal = cost_map(n, seed=7000 + seed)
        observed = np.ones((n, n), bool)
        memory = core.TerrainMemory(RESOLUTION, 200.0)
        drive = [core.CellMapping.heading_aligned(n, RESOLUTION, x, 0.0, 0.0) for x in range(31)]
        for mapping in drive:
            memory.update(mapping, zeros, 0.0, cost, lethal, observed, (0.0, 0.0))

        def update(memory=memory, m=drive[0], e=zeros, c=cost, le=lethal, o=observed):
            memory.update(m, e, 0.0, c, le, o, (0.0, 0.0))

        w = memory.window(-10.0, -10.0, 40.0, 10.0)

        def plan(w=w):
            return core.plan_route(w["cost"], w["lethal"], w["mapping"], (0.0, 0.0), (30.0, 0.0),
                                   {}, w["elevation"], w["observed"])  # fmt: skip

        update_ms += timings_ms(update, repeats)
        route_ms += timings_ms(plan, repeats)
        settled.append(plan()["cells_settled"])
    memory = core.TerrainMemory(RESOLUTION, 200.0)
    cost, lethal = cost_map(n, seed=7000)
    for k in range(1001):  # 1 km along x, a frame every metre
        mapping = core.CellMapping.heading_aligned(n, RESOLUTION, float(k), 0.0, 0.0)
        memory.update(mapping, zeros, 0.0, cost, lethal, np.ones((n, n), bool), (float(k), 0.0))
    return {
        "memory_update_ms": round(float(np.median(update_ms)), 4),
        "route_ms": round(float(np.median(route_ms)), 4),
        "route_ms_per_cycle": round(float(np.median(route_ms)) / 10.0, 4),  # 1 s / 0.1 s
        "route_cells_settled_median": int(np.median(settled)),
        "memory_bytes_after_1km": memory.bytes,
        "memory_max_bytes": memory.max_tiles * 64 * 64 * 9,
    }


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=50, help="calls per map and method")
    parser.add_argument("--maps", type=int, default=10, help="random cost-maps per grid size")
    parser.add_argument("--out", type=Path, default=None, help="also write the JSON here")
    args = parser.parse_args(argv)
    report = json.dumps(run(args.repeats, args.maps), indent=2)
    print(report)
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(report + "\n")


if __name__ == "__main__":
    main()
