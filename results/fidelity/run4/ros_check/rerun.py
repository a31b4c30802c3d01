"""Through the ROS nodes again, one at a time on a quiet machine: the tasks of a `--runner ros`
folder whose episode had a lockstep wait time out (the bridge stepped on without the planner's
command, so the episode is no longer the in-process one's). Run from the repository root with
the venv and the catkin workspace sourced:

    python results/fidelity/run4/ros_check/rerun.py ROS_FOLDER OUT

Appends to OUT/episodes.jsonl (a rerun skips the tasks already there) and prints each task's
outcome before and after, and whether the rerun still timed out."""

import json
import sys
from pathlib import Path

from terp_training.eval.runner import Job, Results, Settings, run_ros_job

source, out = Path(sys.argv[1]), Results(Path(sys.argv[2]))
rows = [json.loads(x) for x in (source / "episodes.jsonl").open()]
done = out.done() if out.path.exists() else set()
settings = Settings(runner="ros", split="validation")
for r in rows:
    if not r.get("lockstep_timeouts") or r["key"] in done:
        continue
    row = run_ros_job(Job(r["method"], r["scenario"], r["seed"], r["index"]), settings)
    out.append(row)
    print(
        r["key"],
        r["outcome"],
        "->",
        row["outcome"],
        f"lockstep timeouts {r['lockstep_timeouts']} -> {row['lockstep_timeouts']}",
        flush=True,
    )
