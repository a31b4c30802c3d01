"""TERP through ROS against TERP in process on the same benchmark tasks: per subset (scenario x
hazard / clear line) the arrivals of each, the share of tasks with the same outcome, and every
task whose outcome differs (outcome, cause, episode time of each), with the issue's criteria, and
how many tasks ran the same episode to the last bit.

    .venv/bin/python results/fidelity/compare.py PROCESS_FOLDER ROS_FOLDER [--points 5]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

SCENARIOS = ("low", "medium", "high", "curb")


def load(folder: str) -> dict[str, dict]:
    lines = (Path(folder) / "episodes.jsonl").read_text().splitlines()
    return {r["key"]: r for r in map(json.loads, lines)}


def cell(r: dict) -> str:
    return f"{r['outcome']} ({r['cause']}; {r['duration_s']:.1f} s)"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("process")
    ap.add_argument("ros")
    ap.add_argument("--points", type=float, default=5.0, help="largest success gap per subset")
    ap.add_argument("--same", type=float, default=95.0, help="smallest same-outcome share [%]")
    args = ap.parse_args()
    a, b = load(args.process), load(args.ros)
    keys = sorted(set(a) & set(b))
    if not keys:
        raise SystemExit("no task in both folders")
    print(f"{len(keys)} tasks in both ({len(a)} in process, {len(b)} through ROS)\n")
    print("| subset | tasks | in process | through ROS | gap [points] |")
    print("|---|---|---|---|---|")
    worst = 0.0
    for s in SCENARIOS:
        for kind in ("hazard", "clear"):
            sub = [k for k in keys if a[k]["scenario"] == s and a[k]["line"]["kind"] == kind]
            if not sub:
                continue
            x, y = sum(a[k]["success"] for k in sub), sum(b[k]["success"] for k in sub)
            gap = 100.0 * abs(x - y) / len(sub)
            worst = max(worst, gap)
            print(f"| {s} {kind} | {len(sub)} | {x} | {y} | {gap:.0f} |")
    same = [k for k in keys if a[k]["outcome"] == b[k]["outcome"]]
    share = 100.0 * len(same) / len(keys)
    total_a = sum(a[k]["success"] for k in keys)
    total_b = sum(b[k]["success"] for k in keys)
    print(f"| all | {len(keys)} | {total_a} | {total_b} | |\n")
    print(f"Same outcome: {len(same)} of {len(keys)} ({share:.1f} %).")
    # The same episode to the last bit: as many control steps and an equal path length.
    exact = [k for k in keys if a[k]["steps"] == b[k]["steps"]
             and a[k]["path_length_m"] == b[k]["path_length_m"]]  # fmt: skip
    print(
        f"Same trajectory (steps and path length equal to the last bit): {len(exact)} of "
        f"{len(keys)}.\n"
    )
    print("| task | line | in process | through ROS |")
    print("|---|---|---|---|")
    for k in keys:
        if k in same:
            continue
        print(f"| {k} | {a[k]['line']['kind']} | {cell(a[k])} | {cell(b[k])} |")
    # A lockstep wait that timed out stepped the bridge on without a command. Through the nodes
    # the episode then leaves the in-process one (rerun it: run4/ros_check/rerun.py); under
    # move_base a wait also ends so while move_base sends nothing (planning, recovering).
    waited = [f"{k} ({b[k]['lockstep_timeouts']})" for k in keys if b[k].get("lockstep_timeouts")]
    if waited:
        print(f"\nLockstep waits timed out (times): {', '.join(waited)}.")
    same_ok = "held" if share >= args.same else "NOT held"
    gap_ok = "held" if worst <= args.points else f"NOT held (worst {worst:.0f})"
    print(f"\nCriteria: same outcome >= {args.same:.0f} %: {same_ok}; success within "
          f"{args.points:.0f} points in every subset: {gap_ok}.")  # fmt: skip


if __name__ == "__main__":
    main()
