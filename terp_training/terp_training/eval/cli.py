"""``terp-eval``: the paper's Table I and figures, every method on the same held-out episodes.

    terp-eval --out results/benchmark --episodes 50            # the full benchmark (resumable)
    terp-eval --out out/eval-quick --quick                     # a few short episodes (CI)
    terp-eval --out results/benchmark --ray 10.0.0.5:6379      # episodes on a Ray cluster

Writes into --out: episodes.jsonl (one row per episode, appended as each ends; a re-run skips
what is done), settings.json, table.md, table.csv, summary.json, trajectories.png (Fig. 3
analogue) and terp_panels.png (Fig. 2 analogue). Exit status 2 on bad arguments.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

from terp_training.eval import figures, table
from terp_training.eval.methods import METHODS, Terp, velocity_policy_file
from terp_training.eval.route import SETTINGS
from terp_training.eval.runner import (
    RUNNER_SETTINGS,
    Settings,
    make_jobs,
    method_configuration,
    run_benchmark,
    sim_config,
)
from terp_training.eval.scenarios import PAPER_SCENARIOS, SCENARIOS, scenario_obstacles
from terp_training.protocol import SPLITS
from terp_training.sim.navigation import NavigationSim

QUICK = {"episodes": 1, "perception": "ground_truth", "time_limit": 8.0}


def _list(text: str, known, what: str) -> list[str]:
    if text == "paper" and what == "scenarios":
        return list(PAPER_SCENARIOS)
    items = list(known) if text == "all" else [x.strip() for x in text.split(",") if x.strip()]
    bad = [x for x in items if x not in known]
    if bad or not items:
        raise argparse.ArgumentTypeError(f"unknown {what} {bad}; known: {', '.join(known)}")
    return items


def _setting(text: str) -> tuple[str, Any]:
    key, sep, value = text.partition("=")
    if not sep or not key:
        raise argparse.ArgumentTypeError(f"expected KEY=VALUE, got {text!r}")
    try:
        return key, json.loads(value)
    except json.JSONDecodeError:
        return key, value  # a plain string, e.g. cost_form=authors


def _method_setting(text: str) -> tuple[str, str, Any]:
    key, value = _setting(text)
    method, dot, name = key.partition(".")
    if not dot or method not in METHODS or not name:
        raise argparse.ArgumentTypeError(
            f"expected METHOD.KEY=VALUE with METHOD one of {', '.join(METHODS)}, got {text!r}"
        )
    return method, name, value


def parse(argv: list[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog="terp-eval", description=__doc__.split("\n\n")[0])
    p.add_argument("--out", type=Path, required=True, help="results folder")
    p.add_argument("--methods", default="all", type=lambda t: _list(t, METHODS, "methods"),
                   help=f"comma-separated, or all ({', '.join(METHODS)})")  # fmt: skip
    p.add_argument("--scenarios", default="paper",
                   type=lambda t: _list(t, SCENARIOS, "scenarios"),
                   help=f"comma-separated; paper (the default: {', '.join(PAPER_SCENARIOS)}, "
                        f"Table I's) or all ({', '.join(SCENARIOS)}; crossing: medium terrain "
                        "with two cylinders walking across the line, in process only)")  # fmt: skip
    p.add_argument("--episodes", type=int, help="per method and scenario (default 50)")
    p.add_argument("--workers", type=int, default=2, help="local worker processes")
    p.add_argument("--perception", choices=("lidar", "ground_truth"),
                   help="maps from the simulated VLP-16 (default) or the true terrain")  # fmt: skip
    p.add_argument("--time-limit", type=float, help="episode limit [s] (default 120)")
    p.add_argument("--velocity-policy", default="shipped",
                   help="TERP's velocity stage: shipped (models/dwa_rl_policy.pt, the default), "
                   "classic (the classic DWA choice) or a DWA-RL TorchScript file")  # fmt: skip
    p.add_argument("--costmap", action="append", default=[], metavar="KEY=VALUE",
                   type=_setting, help="a cost-map core setting for every method (repeatable), "
                   "e.g. min_cost_span=1.0; attention_model=FILE gives TERP that mask (TERP "
                   "without attention stays uniform)")  # fmt: skip
    p.add_argument("--param", action="append", default=[], metavar="METHOD.KEY=VALUE",
                   type=_method_setting, help="a parameter of one method (repeatable), e.g. "
                   "dwa.obstacle_height=0.25 (docs/parameters.md)")  # fmt: skip
    p.add_argument("--quick", action="store_true",
                   help=f"CI mode: {QUICK} unless given explicitly")  # fmt: skip
    p.add_argument(
        "--split",
        choices=SPLITS,
        default="validation",
        help="seed block: validation (sweeps, probes, tuning) or test (Table I, once)",
    )
    p.add_argument("--no-laser", dest="laser", action="store_false",
                   help="both TERPs without the laser ring's obstacle frames (by default they "
                        "get them, as the ROS nodes do from a LaserScan, its ground hits "
                        "dropped)")  # fmt: skip
    p.add_argument("--runner", choices=("process", "ros", "move_base"), default="process",
                   help="where the episodes run: in process (default), or through ROS, as a "
                        "robot runs TERP: the nodes (ros) or the plugins in move_base "
                        "(move_base; needs navigation built); LiDAR maps, terp and "
                        "terp_no_attention only, one episode at a time")  # fmt: skip
    p.add_argument("--setting", choices=SETTINGS,
                   help="local (the default): the goal only (the paper's); route: each method "
                        "follows a route over the ground it has seen, in its own cost "
                        "(move_base's; eval.route); through ROS the graph's: local for "
                        "--runner ros, route for --runner move_base (TerpGlobalPlanner's "
                        "route, its default)")  # fmt: skip
    p.add_argument("--warmup", type=float, default=0.0, metavar="S",
                   help="in process: the robot stands S seconds while its perception scans "
                        "the start pose once a control period, before the episode's clock "
                        "starts (under move_base the bridge stands 5 s; default 0)")  # fmt: skip
    p.add_argument("--ray", metavar="ADDRESS", help="run episodes on this Ray cluster")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--no-figures", action="store_true",
                   help="tables only (no trajectories.png, terp_panels.png)")  # fmt: skip
    args = p.parse_args(argv)
    defaults = QUICK if args.quick else {"episodes": 50, "perception": "lidar",
                                         "time_limit": 120.0}  # fmt: skip
    defaults = {**defaults, "setting": RUNNER_SETTINGS.get(args.runner, "local")}
    for key, value in defaults.items():
        if getattr(args, key) is None:
            setattr(args, key, value)
    if args.episodes < 1 or args.workers < 1:
        p.error("--episodes and --workers must be >= 1")
    moving = [s for s in args.scenarios if scenario_obstacles(s) > 0]
    if moving and args.runner != "process":
        p.error(f"--runner {args.runner}: the bridge runs no moving obstacles in benchmark "
                f"episodes; {', '.join(moving)} run in process only")  # fmt: skip
    try:
        velocity_policy_file(args.velocity_policy)
    except FileNotFoundError as error:
        p.error(f"--velocity-policy: {error}")
    return args


def report(
    out: Path,
    rows: list[dict[str, Any]],
    settings: Settings,
    wall_s: float,
    figures_too: bool = True,
) -> dict:
    """table.md/.csv, summary.json and (`figures_too`) the figures from every row in `out`."""
    by_subset = table.summaries(rows)
    summary = by_subset["all"]
    text = table.markdown(summary) + "\n" + table.subsets_markdown(by_subset)
    text += table.tasks_markdown(rows) + "\n" + table.paired_markdown(table.paired(rows))
    hazard_rows = table.subset(rows, "hazard")
    if hazard_rows:
        text += "\n" + table.paired_markdown(
            table.paired(hazard_rows), "Paired comparisons, hazard on the straight line"
        )
    text += (
        f"\nSettings: {json.dumps(settings.__dict__)}. {len(rows)} episodes; this invocation "
        f"ran for {wall_s / 60:.1f} min.\n"
    )
    (out / "table.md").write_text(text)
    table.write_csv(summary, out / "table.csv")
    plain = {}
    for name, part in by_subset.items():
        suffix = "" if name == "all" else f"/{name}"
        plain.update({
            f"{m}/{s}{suffix}": {k: (v.as_dict() if isinstance(v, table.Estimate) else v)
                                 for k, v in g.items()}
            for (m, s), g in part.items()
        })  # fmt: skip
    (out / "summary.json").write_text(json.dumps(plain, indent=2, allow_nan=False) + "\n")
    made = [out / "table.md", out / "table.csv", out / "summary.json"]
    # Rows without a "line" come from before the benchmark's task rule (their terrains and tasks
    # cannot be redrawn): their folder keeps the figures it was made with.
    current = figures_too and all("line" in r for r in rows)
    if current:
        made.append(figures.success(by_subset, out / "success.png"))
    if current and any("trajectory" in r for r in rows):
        made.append(figures.trajectories(rows, out / "trajectories.png"))
    if current and any(r["method"] == "terp" for r in rows):
        made.append(_panels(out, rows, settings))
    return {"summary": plain, "files": [str(p) for p in made]}


def _panels(out: Path, rows: list[dict[str, Any]], settings: Settings) -> Path:
    scenario = "high" if any(r["scenario"] == "high" for r in rows) else rows[0]["scenario"]
    first = min((r for r in rows if r["scenario"] == scenario), key=lambda r: r["index"])
    method = Terp(**settings.method_kwargs("terp"))
    sim = NavigationSim(sim_config(settings, scenario, method))
    try:
        return figures.terp_panels(
            sim, method, first["seed"], scenario, out / "terp_panels.png", first["index"]
        )
    finally:
        sim.close()


def main(argv: list[str] | None = None) -> int:
    args = parse(argv)
    method_params: dict[str, dict[str, Any]] = {}
    for method, name, value in args.param:
        method_params.setdefault(method, {})[name] = value
    jobs = make_jobs(args.methods, args.scenarios, args.episodes, args.split)
    started = time.perf_counter()
    try:
        settings = Settings(
            perception=args.perception,
            time_limit=args.time_limit,
            velocity_policy=args.velocity_policy,
            method_params=method_params,
            costmap=dict(args.costmap),
            split=args.split,
            laser=args.laser,
            runner=args.runner,
            setting=args.setting,
            warmup=args.warmup,
        )
        for method in method_params:
            method_configuration(method, settings)  # a bad parameter fails here, not in a worker
    except (ValueError, KeyError, TypeError) as error:
        print(f"terp-eval: {error}", file=sys.stderr)
        return 2
    try:
        rows = run_benchmark(jobs, settings, args.out, args.workers, args.ray, not args.no_progress)
    except ValueError as error:
        print(f"terp-eval: {error}", file=sys.stderr)
        return 2
    keys = {j.key for j in jobs}
    rows = [r for r in rows if r["key"] in keys]
    result = report(args.out, rows, settings, time.perf_counter() - started, not args.no_figures)
    print((args.out / "table.md").read_text())
    print("\n".join(result["files"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
