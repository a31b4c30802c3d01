"""The same tasks under move_base several times: does a task that ends differently from the
in-process route setting do so every time, or does move_base's own variation decide it (its
threads wake on a tick in either order, so an episode does not repeat)? Run from the repository
root with the venv and the navigation workspace (.catkin-nav-ws) sourced:

    python results/fidelity/run4/move_base_check/repeat.py OUT REPEATS KEY [KEY ...]

KEY as in run4/move_base/episodes.jsonl (terp/high/2147505654). Appends every run to
OUT/episodes.jsonl and prints the outcomes per task."""

import json
import sys
from pathlib import Path

from terp_training.eval.runner import Job, Results, Settings, run_ros_job

out, repeats, keys = Results(Path(sys.argv[1])), int(sys.argv[2]), sys.argv[3:]
settings = Settings(runner="move_base", setting="route", split="validation")
run4 = Path(__file__).resolve().parent.parent / "move_base" / "episodes.jsonl"
rows = {r["key"]: r for r in map(json.loads, run4.read_text().splitlines())}
for key in keys:
    r = rows[key]
    outcomes = []
    for _ in range(repeats):
        row = run_ros_job(Job(r["method"], r["scenario"], r["seed"], r["index"]), settings)
        out.append(row)
        outcomes.append(f"{row['outcome']} ({row['duration_s']:.1f} s)")
    print(key, "; ".join(outcomes), flush=True)
