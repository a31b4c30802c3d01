"""Through ROS again at run 3's commit: the tasks that ended differently in run 2, the one whose
trajectory still differs from in process, and three that agreed. The ROS side of run 2 was at
5357d2b; 4a2d0bd changes it only by moving the command clamp into the core (the same
expressions). Run from the repository root with the venv and the catkin workspace sourced:
python results/fidelity/run3/ros_check/rerun.py OUT (appends to OUT/episodes.jsonl; a rerun skips
the tasks already there)."""

import json
import sys
from pathlib import Path

from terp_training.eval.runner import Job, Results, Settings, run_ros_job

KEYS = [
    "terp/curb/2147506650", "terp/curb/2147506654", "terp/high/2147505663",
    "terp/medium/2147504655", "terp/high/2147505654",
    "terp/low/2147503648", "terp/medium/2147504648", "terp/high/2147505651",
]  # fmt: skip
rows = [json.loads(x) for x in Path("results/fidelity/run2/ros/episodes.jsonl").open()]
by_key = {r["key"]: r for r in rows}
out = Results(Path(sys.argv[1]))
done = out.done() if out.path.exists() else set()
settings = Settings(runner="ros", split="validation")
for key in KEYS:
    if key in done:
        continue
    r = by_key[key]
    row = run_ros_job(Job("terp", r["scenario"], r["seed"], r["index"]), settings)
    out.append(row)
    same = row["steps"] == r["steps"] and row["path_length_m"] == r["path_length_m"]
    verdict = "same episode" if same else "differs"
    print(key, r["outcome"], "->", row["outcome"], verdict, flush=True)
