"""The tasks whose outcome differed in run1, through ROS again after b54feb7 (the bridge's clouds
from the episode's generator, no warmup). Run from the repository root with the venv and the
catkin workspace sourced: python results/fidelity/aligned_probe/rerun.py OUT (appends to
OUT/episodes.jsonl; a rerun skips the tasks already there)."""

import json
import sys
from pathlib import Path

from terp_training.eval.runner import Job, Results, Settings, run_ros_job

RUN1 = Path("results/fidelity/run1")
keys = [
    line.split("|")[1].strip()
    for line in (RUN1 / "compare.txt").read_text().splitlines()
    if line.startswith("| terp/")
]
rows = [json.loads(line) for line in (RUN1 / "process/episodes.jsonl").read_text().splitlines()]
by_key = {r["key"]: r for r in rows}
out = Results(Path(sys.argv[1]))
done = out.done() if out.path.exists() else set()
settings = Settings(runner="ros", split="validation")
for key in keys:
    if key in done:
        continue
    r = by_key[key]
    job = Job("terp", r["scenario"], r["seed"], r["index"])
    row = run_ros_job(job, settings, Path(sys.argv[1]) / "logs")
    out.append(row)
    print(key, r["outcome"], "->", row["outcome"], flush=True)
