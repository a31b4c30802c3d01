"""The four high-terrain validation tasks of fidelity run 4 that arrived under move_base (navfn's
route) and not in process (planRoute's), driven in process with route variants: which of
navfn's differences gets TERP through? Run from the repository root with the venv:

    .venv/bin/python results/validation/probes/route_distance/move_base_tasks.py default,unk100,dw25

Method terp (the shipped attention model), route setting, LiDAR maps; prints each task's outcome.
"""

import sys

from terp_training.eval.runner import Job, Settings, episode_seed, run_job

VARIANTS = {
    "default": {},
    "unk100": {"unknown_cost": 100.0},  # navfn's unknown: 253 of 252, near the dearest cell
    "dw25": {"route_distance_weight": 25.0},  # navfn's neutral cost 50 against 0.8 x 2.52 per C
}
TASKS = (16, 3, 9, 6)  # high 2147505664, 2147505651, 2147505657, 2147505654

for name in sys.argv[1].split(","):
    settings = Settings(
        perception="lidar", setting="route", split="validation",
        method_params={"terp": VARIANTS[name]},
    )  # fmt: skip
    outcomes = []
    for index in TASKS:
        job = Job("terp", "high", episode_seed("validation", "high", index), index)
        row = run_job(job, settings)
        outcomes.append(f"{index}:{row['outcome']}({row['duration_s']:.0f}s)")
    print(name, " ".join(outcomes), flush=True)
