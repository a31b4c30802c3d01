"""``terp-sweep``: one method parameter over a list of values, on validation episodes only.

    terp-sweep --method dwa --param obstacle_height --values 0.15,0.25,0.5 --episodes 10 \\
        --out results/validation/sweeps

Runs terp-eval once per value (``<out>/<method>.<param>=<value>/``, each a resumable results
folder with its own settings and code fingerprint), then writes ``<out>/<method>.<param>.md``:
success and CEG per scenario, on all tasks and on the hazard subset, for every value, and the
value the rule picks: the most arrivals over all the sweep's episodes, ties broken by the most
arrivals on the hazard subset, then by the lower mean CEG over successes (to the centimetre),
then by the method's current default. The test block is not available here: sweeps tune,
Table I tests.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import asdict, is_dataclass
from pathlib import Path
from typing import Any

import numpy as np

from terp_training.eval import cli, table
from terp_training.eval.methods import METHODS
from terp_training.eval.runner import SCENARIOS, Results


def _values(text: str) -> list[Any]:
    out = []
    for item in (t.strip() for t in text.split(",")):
        if not item:
            continue
        try:
            out.append(json.loads(item))
        except json.JSONDecodeError:
            out.append(item)
    if not out:
        raise argparse.ArgumentTypeError("--values needs at least one value")
    return out


def parse(argv: list[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog="terp-sweep", description=__doc__.split("\n\n")[0])
    p.add_argument("--method", required=True, choices=list(METHODS))
    p.add_argument("--param", required=True, help="a field of the method's Params")
    p.add_argument("--values", required=True, type=_values, help="comma-separated")
    p.add_argument("--episodes", type=int, default=10, help="per scenario (validation block)")
    p.add_argument("--scenarios", default="all", help="comma-separated, or all")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--out", type=Path, required=True, help="sweeps folder")
    p.add_argument("--no-progress", action="store_true")
    return p.parse_args(argv)


def folder(out: Path, method: str, param: str, value: Any) -> Path:
    return out / f"{method}.{param}={value}"


def score(rows: list[dict[str, Any]]) -> tuple[int, int, float]:
    """(arrivals, arrivals with a hazard on the line, -mean CEG over arrivals in cm, rounded):
    larger is better."""
    ok = [r for r in rows if r["success"]]
    hazard = sum(1 for r in ok if r.get("line", {}).get("hazard"))
    ceg = round(float(np.mean([r["ceg_m"] for r in ok])) * 100) if ok else math.inf
    return len(ok), hazard, -ceg


def default_of(method: str, param: str) -> Any:
    """The method's current default for `param` (None when it has no such parameter)."""
    params = getattr(METHODS[method](), "params", None)
    return asdict(params).get(param) if is_dataclass(params) else None


def report(
    method: str, param: str, runs: dict[Any, list[dict[str, Any]]], default: Any = None
) -> tuple[str, Any]:
    """The sweep's markdown and the value the rule picks (ties: `default`, then the first)."""
    best = max(runs, key=lambda v: (*score(runs[v]), v == default))
    scenarios = [s for s in SCENARIOS if any(r["scenario"] == s for g in runs.values() for r in g)]
    label = METHODS[method].label
    lines = [f"# Sweep: {label}, `{param}`", ""]
    episodes = {len({r['seed'] for r in g if r['scenario'] == s}) for g in runs.values()
                for s in scenarios}  # fmt: skip
    lines.append(
        f"Validation block, {'/'.join(map(str, sorted(episodes)))} episodes per scenario and "
        "value (half with a hazard on the straight line). Each cell: arrivals / episodes on all "
        "tasks, on the hazard subset, and the mean CEG [m] over arrivals. Rule: most arrivals, "
        "then most hazard arrivals, then lowest CEG (to the cm), then the default"
        f" ({default})."
    )
    lines += ["", f"| {param} | " + " | ".join(table.SCENARIO_LABELS[s] for s in scenarios)
              + " | total | hazard total |", "|" + "---|" * (3 + len(scenarios))]  # fmt: skip
    for value, rows in runs.items():
        cells = []
        for s in scenarios:
            group = [r for r in rows if r["scenario"] == s]
            hazard = table.subset(group, "hazard")
            ok = [r for r in group if r["success"]]
            ceg = f"{np.mean([r['ceg_m'] for r in ok]):.2f}" if ok else "-"
            cells.append(
                f"{len(ok)}/{len(group)}, hazard {sum(r['success'] for r in hazard)}/"
                f"{len(hazard)}, {ceg}"
            )
        arrivals, hazard_arrivals, _ = score(rows)
        mark = " (picked)" if value == best else ""
        mark += " (default)" if value == default else ""
        lines.append(
            f"| {value}{mark} | " + " | ".join(cells) + f" | {arrivals}/{len(rows)} | "
            f"{hazard_arrivals}/{len(table.subset(rows, 'hazard'))} |"
        )
    return "\n".join(lines) + "\n", best


def main(argv: list[str] | None = None) -> int:
    args = parse(argv)
    default = default_of(args.method, args.param)
    runs: dict[Any, list[dict[str, Any]]] = {}
    for value in args.values:
        out = folder(args.out, args.method, args.param, value)
        argv_eval = [
            "--out", str(out), "--methods", args.method, "--scenarios", args.scenarios,
            "--episodes", str(args.episodes), "--workers", str(args.workers),
            "--perception", "ground_truth", "--split", "validation",
            "--param", f"{args.method}.{args.param}={json.dumps(value)}", "--no-figures",
        ]  # fmt: skip
        if args.no_progress:
            argv_eval.append("--no-progress")
        print(f"terp-sweep: {args.method}.{args.param} = {value} -> {out}", flush=True)
        status = cli.main(argv_eval)
        if status != 0:
            return status
        runs[value] = Results(out).load()
    text, best = report(args.method, args.param, runs, default)
    path = args.out / f"{args.method}.{args.param}.md"
    path.write_text(text)
    print(text)
    print(f"terp-sweep: picked {args.param} = {best}; {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
