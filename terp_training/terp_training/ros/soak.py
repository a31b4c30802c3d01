"""The closed loop through ROS for a long time: the nodes' memory and cycle times.

    python -m terp_training.ros.soak --duration 3600 --out results/soak      # make soak

Starts ``roslaunch terp soak.launch`` (sim.launch with ``episodes:=0``: the bridge runs episode
after episode, each on a new terrain with moving obstacles; the cost-map and planner nodes keep
running; beside them the control, ``terp_cycle_probe``) on a master of its own, and every
``--sample`` seconds records each node's resident memory (VmRSS of its process), the wall times,
CPU times and work counts of the cycles it reported since the last sample (``~cycle_ms``,
``~cycle_cpu_ms``: the CPU time of the thread that ran the cycle, without the time it waited for
a core while other processes ran; ``~cycle_work``: the cycle's elementary steps, cost-map
columns and OctoMap leaves read, or Dijkstra cells settled, rollout poses and (pose, point)
distances, a count that is the same on any machine), and the episodes' outcomes. Writes
``soak.csv`` (one row per sample and node), ``soak.json`` (memory slope per node from a
least-squares line, cycle statistics, outcomes, the bounds below) and ``soak.png``.

The control repeats one fixed cost-map cycle (the same map, the same pose, the same work) at
10 Hz, so the spread of its cycle times is the machine's: other processes, the hypervisor, the
caches they evict. It is reported like a node (``control`` in soak.json) and held to no bound;
a node's cycle over the bound means something about the node only where the control's cycles
stay under it.

Bounds (``bounds.held`` in soak.json, and with ``--check`` the exit status): a node's memory
grows by at most ``--max-slope`` MB per hour; no cycle takes more than ``--deadline`` ms of wall
time (the control period: a later cycle delays the next command); no cycle does more than
``--max-ratio`` times its node's median work, but for the first such cycle at a new site (within
``--start-window`` s of an episode's end, when the bridge has moved the robot 115-150 m and the
planner's first plan there searches the new map whole, or of the node's first cycle): one per
site start (site_starts()). The same ratio by wall time and by CPU time, with and without the cycles
at an episode's start (at_episode_start()), is reported beside the control's
(``bounds.informational``): on a shared machine even the control's fixed cycle breaks it.
Whatever ``--check`` says, the run fails (exit 1) when a node or the control dies or reports no
cycle, or no episode ends. Needs the catkin workspace sourced (``roslaunch`` on PATH).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import shutil
import subprocess
import sys
import threading
import time
import xmlrpc.client
from pathlib import Path
from typing import Any

import numpy as np

from terp_training.ros.launching import free_port, master_env, port_in_use, roslaunched

NODES = ("/terp_costmap", "/terp_planner")
CONTROL = "/terp_cycle_probe"  # one fixed cost-map cycle, repeated: the machine's spread
MONITORED = (*NODES, CONTROL)
CLOCKS = ("wall", "cpu")  # ~cycle_ms, ~cycle_cpu_ms [ms]
MEASURES = (*CLOCKS, "work")  # and ~cycle_work [elementary steps]
TOPICS = {"wall": "cycle_ms", "cpu": "cycle_cpu_ms", "work": "cycle_work"}


def per_clock() -> dict[str, dict[str, list[float]]]:
    """An empty list per MONITORED node and measure (the clocks and the work count)."""
    return {n: {c: [] for c in MEASURES} for n in MONITORED}


def rss_mb(pid: int) -> float:
    """Resident memory of process `pid` [MB] (VmRSS); NaN when it is gone."""
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return float("nan")


def slope_per_hour(t_s: list[float], values: list[float]) -> float:
    """Least-squares slope of `values` over `t_s` [units per hour]; NaN for fewer than 2."""
    t, v = np.asarray(t_s, float), np.asarray(values, float)
    keep = np.isfinite(v)
    if keep.sum() < 2 or np.ptp(t[keep]) == 0:
        return float("nan")
    return float(np.polyfit(t[keep], v[keep], 1)[0] * 3600.0)


def cycle_stats(cycles: list[float], unit: str = "_ms") -> dict[str, float]:
    c = np.asarray(cycles, float)
    if c.size == 0:
        return {"cycles": 0}
    return {
        "cycles": int(c.size),
        "median" + unit: float(np.median(c)),
        "p99" + unit: float(np.percentile(c, 99)),
        "max" + unit: float(c.max()),
    }


def over(cycles: list[float], bound: float) -> int:
    return int(sum(c > bound for c in cycles))


def into_episode(t: float, ends: np.ndarray) -> tuple[int, float]:
    """At `t` [s since the start], given the episodes' end times `ends` (ascending, as the soak
    records them): how many episodes had ended (the index of the one running), and how long it
    had been running [s] (since the last end, or since the start)."""
    ended = int(np.searchsorted(ends, t, side="right"))
    return ended, float(t - (ends[ended - 1] if ended else 0.0))


def at_episode_start(arrivals: list[float], episode_ends: list[float], window: float) -> list[bool]:
    """Per cycle, whether it came within `window` [s] of wall time after an episode ended (times
    since the start, as the soak records them). Then the bridge rebuilds the world (pybullet,
    the terrain: a fifth of a second in which it evicts the nodes' caches) and the robot
    reappears 115-150 m away: the cost-map forgets the old site and fills its window anew. No
    robot's day has such a jump but for a relocalisation. (site_starts() without the first site.)"""
    return [site > 0 for site in site_starts(arrivals, episode_ends, window)]


def site_starts(arrivals: list[float], episode_ends: list[float], window: float) -> list[int]:
    """Per cycle, the site it starts (the number of episodes ended before it) when it came
    within `window` [s] of that episode's end or, for the first site, of the node's first cycle;
    -1 for a cycle inside an episode. At each site start the planner's first cycle plans on a
    map it has not seen (a Dijkstra search over the grid, no kept path)."""
    ends = np.sort(np.asarray(episode_ends, float))
    first = arrivals[0] if arrivals else 0.0
    out = []
    for t in arrivals:
        ended, since = into_episode(t, ends)
        at_start = since <= window if ended else t - first <= window
        out.append(ended if at_start else -1)
    return out


def over_work(work: list[float], sites: list[int], bound: float) -> tuple[int, int]:
    """(cycles over `bound`, those left when the first one at each site start is excused)."""
    excess = [i for i, w in enumerate(work) if w > bound]
    excused = {sites[i] for i in excess if sites[i] >= 0}
    return len(excess), len(excess) - len(excused)


def summarize(
    rows: list[dict[str, Any]],
    cycles: dict[str, dict[str, list[float]]],
    outcomes: list[str],
    max_slope: float,
    max_ratio: float,
    deadline: float = 100.0,
    starts: dict[str, dict[str, list[bool]]] | None = None,
    sites: dict[str, list[int]] | None = None,
) -> dict[str, Any]:
    """The soak's result: per node memory (first, last, max, slope after the first sample) and
    cycle statistics over the whole run (`cycles[node]["wall"]` and `["cpu"]` [ms]; the CPU
    statistics prefixed cpu_; `["work"]`, the work counts, prefixed work_), the same for the
    control where `rows` or `cycles` have it, the outcomes, and whether each bound held for the
    nodes: `held` the ones --check enforces (memory slope, deadline, work ratio), `informational`
    the clocks' ratio. `starts[node][clock]` (at_episode_start()) marks the cycles at the start
    of an episode: how many of the cycles over the clock ratio bound they are is reported
    (..._at_episode_start), and that bound is also judged without them
    (cycle_ratio_within_episodes, cycle_ratio_cpu_within_episodes). `sites[node]`
    (site_starts(), one per work count; none: no cycle is at a site start) excuses the first
    cycle over the work bound at each site start."""
    nodes: dict[str, Any] = {}
    for node in MONITORED:
        if node == CONTROL and node not in cycles and not any(r["node"] == node for r in rows):
            continue
        mine = [r for r in rows if r["node"] == node]
        later = mine[1:] if len(mine) > 2 else mine  # start-up (model loading) is not a leak
        entry: dict[str, Any] = {
            "rss_mb_first": mine[0]["rss_mb"] if mine else float("nan"),
            "rss_mb_last": mine[-1]["rss_mb"] if mine else float("nan"),
            "rss_mb_max": max((r["rss_mb"] for r in mine), default=float("nan")),
            "rss_slope_mb_per_h": slope_per_hour(
                [r["t_s"] for r in later], [r["rss_mb"] for r in later]
            ),
        }
        for clock in CLOCKS:
            c = cycles.get(node, {}).get(clock, [])
            stats = cycle_stats(c)
            median = stats.get("median_ms")
            prefix = "" if clock == "wall" else "cpu_"
            entry |= {prefix + k: v for k, v in stats.items()}
            entry[prefix + "max_over_median"] = stats["max_ms"] / median if median else math.nan
            bound = max_ratio * median if median else math.inf
            entry[prefix + "cycles_over_bound"] = over(c, bound)
            marked = (starts or {}).get(node, {}).get(clock) or [False] * len(c)
            first = [x for x, m in zip(c, marked, strict=True) if m]
            entry[prefix + "cycles_at_episode_start"] = len(first)
            entry[prefix + "max_at_episode_start_ms"] = max(first, default=math.nan)
            entry[prefix + "cycles_over_bound_at_episode_start"] = over(first, bound)
        entry["cycles_over_deadline"] = over(cycles.get(node, {}).get("wall", []), deadline)
        work = cycles.get(node, {}).get("work", [])
        stats = cycle_stats(work, unit="")
        entry |= {"work_" + k: v for k, v in stats.items()}
        median = stats.get("median")
        entry["work_max_over_median"] = stats["max"] / median if median else math.nan
        at_site = (sites or {}).get(node) or [-1] * len(work)
        total, beyond = over_work(work, at_site, max_ratio * median if median else math.inf)
        entry["work_cycles_over_bound"] = total
        entry["work_cycles_over_bound_beyond_first_at_site"] = beyond
        nodes[node] = entry
    control = nodes.pop(CONTROL, None)
    counts: dict[str, int] = {}
    for o in outcomes:
        key = o.split(":")[0]
        counts[key] = counts.get(key, 0) + 1
    held = {
        "memory_slope": all(abs(n["rss_slope_mb_per_h"]) <= max_slope for n in nodes.values()),
        "deadline": all(n["cycles_over_deadline"] == 0 for n in nodes.values()),
        "work_ratio": all(
            n["work_cycles"] > 0 and n["work_cycles_over_bound_beyond_first_at_site"] == 0
            for n in nodes.values()
        ),
    }
    informational = {
        "cycle_ratio": all(n["cycles_over_bound"] == 0 for n in nodes.values()),
        "cycle_ratio_cpu": all(n["cpu_cycles_over_bound"] == 0 for n in nodes.values()),
        "cycle_ratio_within_episodes": all(
            n["cycles_over_bound"] == n["cycles_over_bound_at_episode_start"]
            for n in nodes.values()
        ),
        "cycle_ratio_cpu_within_episodes": all(
            n["cpu_cycles_over_bound"] == n["cpu_cycles_over_bound_at_episode_start"]
            for n in nodes.values()
        ),
    }
    return {
        "nodes": nodes,
        "control": control,
        "episodes": len(outcomes),
        "outcomes": counts,
        "bounds": {
            "max_slope_mb_per_h": max_slope,
            "max_ratio": max_ratio,
            "deadline_ms": deadline,
            "held": held,
            "informational": informational,
        },
    }


def slowest(
    cycles: dict[str, dict[str, list[float]]],
    times: dict[str, dict[str, list[float]]],
    outcome_times: list[float],
    count: int = 5,
) -> dict[str, dict[str, list[dict[str, float]]]]:
    """Each node's `count` slowest cycles by each clock (and most laborious by the work count): when
    they came [s since the start], how long they took [ms] (how much work), and how far into its
    episode (seconds after the last episode ended, or after the start): a cycle that is slow right
    after an episode change is the new terrain's."""
    out: dict[str, dict[str, list[dict[str, float]]]] = {}
    ends = np.sort(np.asarray(outcome_times, float))
    for node, by_clock in cycles.items():
        out[node] = {}
        for clock, c in by_clock.items():
            t = times[node][clock]
            worst = sorted(range(len(c)), key=lambda i: -c[i])[:count]
            rows = []
            for i in worst:
                episode, since = into_episode(t[i], ends)
                value = {"work": int(c[i])} if clock == "work" else {"ms": round(c[i], 3)}
                row = {"t_s": round(t[i], 1), **value, "episode": episode}
                rows.append(row | {"s_into_episode": round(since, 1)})
            out[node][clock] = rows
    return out


def plot(rows: list[dict[str, Any]], path: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (mem, cyc, work) = plt.subplots(1, 3, figsize=(17, 4))
    colors = ("tab:blue", "tab:orange", "tab:gray")
    for node, color in zip(MONITORED, colors, strict=True):
        mine = [r for r in rows if r["node"] == node]
        t = [r["t_s"] / 60 for r in mine]
        mem.plot(t, [r["rss_mb"] for r in mine], "o-", color=color, label=node, ms=3)
        cyc.plot(t, [r["cycle_ms_median"] for r in mine], "-", color=color, label=f"{node} median")
        cyc.plot(t, [r["cycle_ms_max"] for r in mine], ":", color=color, label=f"{node} max")
        cyc.plot(t, [r["cpu_ms_max"] for r in mine], "--", color=color, lw=0.8,
                 label=f"{node} max CPU time")  # fmt: skip
        work.plot(t, [r["work_median"] for r in mine], "-", color=color, label=f"{node} median")
        work.plot(t, [r["work_max"] for r in mine], ":", color=color, label=f"{node} max")
    mem.set(title="resident memory", xlabel="minutes", ylabel="MB")
    cyc.set(title="cycle time per sample interval (wall; CPU: dashed)", xlabel="minutes",
            ylabel="ms", yscale="log")  # fmt: skip
    work.set(title="work per cycle per sample interval (steps)", xlabel="minutes",
             ylabel="elementary steps", yscale="log")  # fmt: skip
    mem.legend(loc="best")
    cyc.legend(loc="best", fontsize=7)
    work.legend(loc="best", fontsize=7)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


class Soak:
    def __init__(self, args: argparse.Namespace) -> None:
        self.args = args
        self.cycles = per_clock()
        self.times = per_clock()  # [s] since start, per cycle
        self.recent = per_clock()
        self.outcome_times: list[float] = []
        self.started = time.monotonic()
        self.outcomes: list[str] = []
        self.lock = threading.Lock()

    def _on_cycle(self, node: str, clock: str, msg) -> None:
        with self.lock:
            self.cycles[node][clock].append(float(msg.data))
            self.times[node][clock].append(time.monotonic() - self.started)
            self.recent[node][clock].append(float(msg.data))

    def _on_outcome(self, msg) -> None:
        with self.lock:
            self.outcomes.append(msg.data)
            self.outcome_times.append(time.monotonic() - self.started)

    def run(self) -> int:
        args = self.args
        if shutil.which("roslaunch") is None:
            print("terp-soak: roslaunch not found: source the catkin workspace", file=sys.stderr)
            return 2
        args.out.mkdir(parents=True, exist_ok=True)
        # A master of its own, so a soak never joins another graph: a node of the same name
        # there would shut one of them down (two soaks, or a soak beside make test).
        port = args.port or free_port()
        if port_in_use(port):
            print(f"terp-soak: port {port} is taken (another master?): pass another --port",
                  file=sys.stderr)  # fmt: skip
            return 2
        os.environ["ROS_MASTER_URI"] = master_env(port)["ROS_MASTER_URI"]  # rospy's
        launch = [
            "soak.launch", f"family:={args.family}", f"obstacles:={args.obstacles}",
            f"seed:={args.seed}",
        ]  # fmt: skip
        with roslaunched(port, launch, args.out / "soak_launch.log") as (proc, _):
            return self._sample(proc)

    @staticmethod
    def _pids(master) -> dict[str, int]:
        """The process ids of the MONITORED nodes registered so far."""
        import rosgraph

        pids = {}
        for node in MONITORED:
            try:
                api = master.lookupNode(node)
                pids[node] = int(xmlrpc.client.ServerProxy(api).getPid("/terp_soak")[2])
            except (rosgraph.MasterError, OSError, xmlrpc.client.Error):
                pass  # not up yet
        return pids

    def _sample(self, proc: subprocess.Popen) -> int:
        import rosgraph
        import rospy
        from std_msgs.msg import Float32, String, UInt64

        args = self.args
        deadline = time.monotonic() + 60
        while not rosgraph.is_master_online():
            if time.monotonic() > deadline or proc.poll() is not None:
                print("terp-soak: the launch's master did not come up", file=sys.stderr)
                return 1
            time.sleep(0.5)
        rospy.init_node("terp_soak", disable_signals=True)
        for node in MONITORED:
            for clock in MEASURES:
                kind = UInt64 if clock == "work" else Float32
                rospy.Subscriber(f"{node}/{TOPICS[clock]}", kind,
                                 lambda m, n=node, c=clock: self._on_cycle(n, c, m))  # fmt: skip
        rospy.Subscriber("/terp_sim_bridge/outcome", String, self._on_outcome)
        master = rosgraph.Master("/terp_soak")
        pids: dict[str, int] = {}
        deadline = time.monotonic() + 60
        while len(pids) < len(MONITORED) and time.monotonic() < deadline:
            pids = self._pids(master)
            time.sleep(0.5)
        if len(pids) < len(MONITORED):
            print(f"terp-soak: nodes not up after 60 s: {sorted(pids)}", file=sys.stderr)
            return 1
        rows: list[dict[str, Any]] = []
        started = self.started = time.monotonic()
        csv_path = args.out / "soak.csv"
        fields = ["t_s", "node", "rss_mb", "cycles", "cycle_ms_median", "cycle_ms_max",
                  "cpu_ms_median", "cpu_ms_max", "work_median", "work_max",
                  "episodes"]  # fmt: skip
        with csv_path.open("w", newline="") as f:
            writer = csv.DictWriter(f, fields)
            writer.writeheader()
            while (now := time.monotonic() - started) < args.duration:
                time.sleep(min(args.sample, max(args.duration - now, 0.1)))
                t = round(time.monotonic() - started, 1)
                with self.lock:
                    recent = self.recent
                    self.recent = per_clock()
                    episodes = len(self.outcomes)
                for node in MONITORED:
                    c = np.asarray(recent[node]["wall"], float)
                    u = np.asarray(recent[node]["cpu"], float)
                    w = np.asarray(recent[node]["work"], float)
                    row = {
                        "t_s": t,
                        "node": node,
                        "rss_mb": round(rss_mb(pids[node]), 2),
                        "cycles": int(c.size),
                        "cycle_ms_median": round(float(np.median(c)), 3) if c.size else "",
                        "cycle_ms_max": round(float(c.max()), 3) if c.size else "",
                        "cpu_ms_median": round(float(np.median(u)), 3) if u.size else "",
                        "cpu_ms_max": round(float(u.max()), 3) if u.size else "",
                        "work_median": int(np.median(w)) if w.size else "",
                        "work_max": int(w.max()) if w.size else "",
                        "episodes": episodes,
                    }
                    rows.append(row)
                    writer.writerow(row)
                f.flush()
                print(
                    f"[{t / 60:5.1f} min] episodes {episodes}; "
                    + "; ".join(
                        f"{r['node']} {r['rss_mb']} MB, {r['cycles']} cycles, median "
                        f"{r['cycle_ms_median']} ms, max {r['cycle_ms_max']} ms (CPU "
                        f"{r['cpu_ms_median']} / {r['cpu_ms_max']} ms)"
                        for r in rows[-len(MONITORED) :]
                    ),
                    flush=True,
                )
        rospy.signal_shutdown("soak done")
        with self.lock:
            starts = {
                n: {c: at_episode_start(self.times[n][c], self.outcome_times, args.start_window)
                    for c in CLOCKS}
                for n in MONITORED
            }  # fmt: skip
            sites = {n: site_starts(self.times[n]["work"], self.outcome_times, args.start_window)
                     for n in MONITORED}  # fmt: skip
            summary = summarize(
                rows, self.cycles, self.outcomes, args.max_slope, args.max_ratio, args.deadline,
                starts, sites,
            )  # fmt: skip
        summary["slowest"] = slowest(self.cycles, self.times, self.outcome_times)
        summary |= {"duration_s": args.duration, "sample_s": args.sample, "launch": {
            "family": args.family, "obstacles": args.obstacles, "seed": args.seed}}  # fmt: skip
        (args.out / "soak.json").write_text(json.dumps(summary, indent=1) + "\n")
        title = f"terp soak: {args.duration / 60:.0f} min, {summary['episodes']} episodes"
        plot(rows, args.out / "soak.png", title)
        print(json.dumps(summary, indent=1))
        died = [n for n in MONITORED if not np.isfinite(rss_mb(pids[n]))]
        silent = [n for n in MONITORED if not self.cycles[n]["wall"]]
        if died or silent or summary["episodes"] == 0:
            print(f"terp-soak: failed: died {died}, no cycles {silent}, "
                  f"episodes {summary['episodes']}", file=sys.stderr)  # fmt: skip
            return 1
        if args.check and not all(summary["bounds"]["held"].values()):
            print(f"terp-soak: a bound failed: {summary['bounds']['held']}", file=sys.stderr)
            return 1
        return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="terp-soak", description=__doc__.split("\n\n")[0])
    ap.add_argument("--duration", type=float, default=3600.0, help="[s] wall time")
    ap.add_argument("--sample", type=float, default=60.0, help="[s] between samples")
    ap.add_argument("--out", type=Path, default=Path("out/soak"))
    ap.add_argument("--family", default="medium")
    ap.add_argument("--obstacles", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument(
        "--port", type=int, default=0, help="the soak's own ROS master's port (default: a free one)"
    )
    ap.add_argument("--max-slope", type=float, default=20.0, help="[MB/h] memory growth bound")
    ap.add_argument("--max-ratio", type=float, default=5.0,
                    help="a cycle's work bound / the node's median work")  # fmt: skip
    ap.add_argument("--deadline", type=float, default=100.0, help="[ms] cycle bound")
    ap.add_argument("--start-window", type=float, default=1.0,
                    help="[s] cycles this soon after an episode's end: a new site")  # fmt: skip
    ap.add_argument("--check", action="store_true", help="exit 1 when a bound fails")
    args = ap.parse_args(argv)
    if args.duration <= 0 or args.sample <= 0 or args.start_window < 0:
        ap.error("--duration and --sample must be positive, --start-window not negative")
    if not 0 <= args.port <= 65535:
        ap.error("--port must be a TCP port (0: a free one)")
    return Soak(args).run()


if __name__ == "__main__":
    sys.exit(main())
