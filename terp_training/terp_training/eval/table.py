"""Table I from episode rows: per method and scenario, with 95 % confidence intervals.

- success rate [%]: Wilson score interval;
- CEG [m] and goal heading deviation [rad] over the successful episodes (both grow with the
  time an episode lasts, so failures that end early would look good), mean with a bootstrap
  percentile interval (2 000 resamples, fixed seed: the same rows give the same table);
- normalised trajectory length over all episodes, as the paper defines it;
- failure causes (counted per method and scenario) and the planning step's latency;
- paired comparisons of every two methods on the episodes both drove: exact McNemar test of
  success, and the bootstrap interval of the mean CEG difference over episodes both succeeded in;
- the same three ways (`SUBSETS`): all tasks, the tasks with a hazard on the straight line and
  those with a clear line (``row["line"]["hazard"]``, eval.tasks), and the tasks' line
  statistics per scenario.
The paper's Table I is printed beside ours (its goal heading deviation is in unstated units).
The anchors (eval.anchors) appear in the tables, not in the paired comparisons.
"""

from __future__ import annotations

import csv
import math
from collections import Counter, defaultdict
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from terp_training.eval.methods import METHODS
from terp_training.eval.scenarios import PAPER_SCENARIOS
from terp_training.stats import mcnemar

SCENARIO_LABELS = {
    "low": "Low",
    "medium": "Medium",
    "high": "High",
    "curb": "City curb",
    "crossing": "Medium, crossing cylinders",
}

# Paper Table I (Weerakoon et al., ICRA 2022): method -> metric -> low, medium, high, curb.
PAPER = {
    "dwa": {"success": (71, 83, 61, 39), "ceg": (0.68, 1.34, 2.49, 0.298),
            "length": (1.15, 1.05, 1.17, 1.22), "heading": (49.24, 10.34, 7.19, 13.18)},
    "ego_graph": {"success": (69, 79, 62, 29), "ceg": (0.73, 1.25, 2.83, 0.407),
                  "length": (1.06, 1.19, 1.10, 1.01), "heading": (29.56, 43.02, 8.43, 12.14)},
    "ego_graph_plus": {"success": (67, 81, 54, 31), "ceg": (0.72, 1.23, 2.64, 0.380),
                       "length": (1.03, 1.20, 1.01, 1.04), "heading": (33.26, 69.23, 43.19, 24.16)},
    "attn_drl": {"success": (70, 79, 60, 45), "ceg": (0.65, 1.24, 2.15, 0.084),
                 "length": (1.42, 1.18, 0.98, 1.12), "heading": (83.51, 65.42, 71.86, 46.58)},
    "terp_no_attention": {"success": (76, 83, 67, 47), "ceg": (0.70, 1.47, 2.13, 0.032),
                          "length": (1.16, 1.23, 1.33, 0.91),
                          "heading": (45.93, 67.51, 75.78, 23.08)},
    "terp": {"success": (82, 85, 73, 62), "ceg": (0.61, 1.22, 2.09, 0.008),
             "length": (1.39, 1.21, 1.24, 1.55), "heading": (74.46, 53.98, 89.11, 161.91)},
}  # fmt: skip
SUBSETS = {
    "all": "all tasks",
    "hazard": "hazard on the straight line",
    "clear": "clear straight line",
}


def failure_kind(row: dict[str, Any]) -> str:
    """A failed episode's outcome; a collision with a moving obstacle is one of its own."""
    outcome = str(row["outcome"])
    if outcome == "collision" and "obstacle" in str(row.get("cause", "")):
        return "obstacle collision"
    return outcome


def subset(rows: list[dict[str, Any]], name: str) -> list[dict[str, Any]]:
    """The rows of `name` (SUBSETS); rows without line statistics belong to "all" only."""
    if name not in SUBSETS:
        raise ValueError(f"subset must be one of {', '.join(SUBSETS)}, not {name!r}")
    if name == "all":
        return list(rows)

    # Rows made before lines had a kind: every line was a hazard or clear.
    def kind(line: dict[str, Any]) -> str:
        return line.get("kind", "hazard" if line["hazard"] else "clear")

    return [r for r in rows if "line" in r and kind(r["line"]) == name]


def _paper(method: str, metric: str, scenario: str) -> str:
    values = PAPER.get(method)
    if values is None or scenario not in PAPER_SCENARIOS:
        return "-"
    return str(values[metric][PAPER_SCENARIOS.index(scenario)])


METRICS = (
    ("success", "Success rate (%)"),
    ("ceg", "CEG (m, successful episodes)"),
    ("length", "Normalised trajectory length (all episodes)"),
    ("heading", "Goal heading deviation (rad, successful episodes)"),
)


@dataclass(frozen=True)
class Estimate:
    value: float  # NaN when there is nothing to estimate from
    low: float
    high: float
    n: int

    def as_dict(self) -> dict[str, float | int | None]:
        """JSON-ready: NaN (nothing to estimate) becomes None."""
        return {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
                for k, v in self.__dict__.items()}  # fmt: skip

    def text(self, digits: int) -> str:
        if self.n == 0 or not math.isfinite(self.value):
            return "-"
        return f"{self.value:.{digits}f} [{self.low:.{digits}f}, {self.high:.{digits}f}]"


def wilson(successes: int, n: int, z: float = 1.959964) -> Estimate:
    """Success rate [%] with its Wilson score 95 % interval."""
    if n == 0:
        return Estimate(math.nan, math.nan, math.nan, 0)
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return Estimate(100 * p, 100 * max(0.0, centre - half), 100 * min(1.0, centre + half), n)


def bootstrap_mean(values: list[float], resamples: int = 2000, seed: int = 0) -> Estimate:
    """Mean with a bootstrap percentile 95 % interval (deterministic for given values)."""
    x = np.asarray([v for v in values if v is not None and math.isfinite(v)], dtype=float)
    if len(x) == 0:
        return Estimate(math.nan, math.nan, math.nan, 0)
    rng = np.random.default_rng(seed)
    means = x[rng.integers(0, len(x), (resamples, len(x)))].mean(axis=1)
    low, high = np.percentile(means, [2.5, 97.5])
    return Estimate(float(x.mean()), float(low), float(high), len(x))


def summarize(rows: list[dict[str, Any]]) -> dict[tuple[str, str], dict[str, Any]]:
    """(method, scenario) -> estimates, failure causes, latency, episode count."""
    groups: dict[tuple[str, str], list[dict[str, Any]]] = defaultdict(list)
    for r in rows:
        groups[(r["method"], r["scenario"])].append(r)
    out = {}
    for key, group in groups.items():
        ok = [r for r in group if r["success"]]
        failures = Counter(failure_kind(r) for r in group if not r["success"])
        out[key] = {
            "episodes": len(group),
            "success": wilson(len(ok), len(group)),
            "ceg": bootstrap_mean([r["ceg_m"] for r in ok]),
            "length": bootstrap_mean([r["normalized_length"] for r in group]),
            "heading": bootstrap_mean([r["heading_deviation_rad"] for r in ok]),
            "failures": dict(failures.most_common()),
            "plan_ms": _median_of(group, "plan_ms_median"),
            "plan_ms_p95": _median_of(group, "plan_ms_p95"),
            "map_ms": _median_of(group, "map_ms_median"),
        }
    return out


def _median_of(rows: list[dict[str, Any]], key: str) -> float | None:
    """The median of `key` over the rows that carry it; None when none does (episodes run
    through ROS report no timings of their own)."""
    values = [r[key] for r in rows if r.get(key) is not None]
    return float(np.median(values)) if values else None


def _ms(value: float | None, digits: int) -> str:
    return "n/a" if value is None else f"{value:.{digits}f}"


@dataclass(frozen=True)
class Paired:
    """Two methods on the same episodes of one scenario."""

    a: str
    b: str
    episodes: int  # driven by both
    only_a: int  # a arrived, b did not
    only_b: int
    p: float  # exact McNemar (two-sided binomial test of only_a against only_b)
    ceg_difference: Estimate  # mean CEG of a minus b [m], over episodes both succeeded in


def paired(rows: list[dict[str, Any]]) -> dict[str, list[Paired]]:
    """Scenario -> every pair of methods (METHODS order) on the seeds both drove."""
    by: dict[tuple[str, str], dict[int, dict[str, Any]]] = defaultdict(dict)
    for r in rows:
        by[(r["scenario"], r["method"])][r["seed"]] = r
    out: dict[str, list[Paired]] = {}
    for s in _order({s for s, _ in by}, SCENARIO_LABELS):
        methods = [m for m in _order({m for sc, m in by if sc == s}, METHODS)
                   if not METHODS[m].anchor]  # fmt: skip
        pairs = []
        for i, a in enumerate(methods):
            for b in methods[i + 1 :]:
                ra, rb = by[(s, a)], by[(s, b)]
                seeds = sorted(set(ra) & set(rb))
                only_a = sum(ra[k]["success"] and not rb[k]["success"] for k in seeds)
                only_b = sum(rb[k]["success"] and not ra[k]["success"] for k in seeds)
                both = [k for k in seeds if ra[k]["success"] and rb[k]["success"]]
                diff = bootstrap_mean([ra[k]["ceg_m"] - rb[k]["ceg_m"] for k in both])
                pairs.append(
                    Paired(a, b, len(seeds), only_a, only_b, mcnemar(only_a, only_b), diff)
                )
        out[s] = pairs
    return out


def paired_markdown(pairs: dict[str, list[Paired]], title: str = "Paired comparisons") -> str:
    lines = [f"### {title}", ""]
    lines.append(
        "Every two methods on the episodes both drove. Success: episodes only the first / only "
        "the second arrived in, exact McNemar p. CEG: mean of first minus second [m] over the "
        "episodes both arrived in, bootstrap 95 % CI (n)."
    )
    lines += ["", "| scenario | first | second | episodes | only first | only second | p | "
              "CEG difference |", "|---|---|---|---|---|---|---|---|"]  # fmt: skip
    for s, group in pairs.items():
        for q in group:
            ceg = q.ceg_difference.text(2) + f" ({q.ceg_difference.n})"
            lines.append(
                f"| {SCENARIO_LABELS[s]} | {METHODS[q.a].label} | {METHODS[q.b].label} | "
                f"{q.episodes} | {q.only_a} | {q.only_b} | {q.p:.3g} | {ceg} |"
            )
    return "\n".join(lines) + "\n"


def _order(keys, known) -> list[str]:
    return [k for k in known if k in keys]


def markdown(summary, title: str = "Table I") -> str:
    methods = _order({m for m, _ in summary}, METHODS)
    scenarios = _order({s for _, s in summary}, SCENARIO_LABELS)
    digits = {"success": 0, "ceg": 2, "length": 2, "heading": 1}
    lines = [f"## {title}", ""]
    lines.append(
        "Each cell: ours, mean [95 % CI] (n) / paper. Success: Wilson interval; CEG and "
        "heading deviation over successful episodes, bootstrap interval."
    )
    lines.append("")
    header = "| metric | method | " + " | ".join(SCENARIO_LABELS[s] for s in scenarios) + " |"
    lines += [header, "|" + "---|" * (2 + len(scenarios))]
    for metric, label in METRICS:
        for i, m in enumerate(methods):
            cells = []
            for s in scenarios:
                e = summary.get((m, s), {}).get(metric)
                ours = e.text(digits[metric]) + f" ({e.n})" if e is not None else "-"
                cells.append(f"{ours} / {_paper(m, metric, s)}")
            name = label if i == 0 else ""
            lines.append(f"| {name} | {METHODS[m].label} | " + " | ".join(cells) + " |")
    lines += ["", "### Failures and planning latency", ""]
    lines.append("| method | scenario | episodes | failures | plan ms (median, p95) | map ms |")
    lines.append("|---|---|---|---|---|---|")
    for m in methods:
        for s in scenarios:
            g = summary.get((m, s))
            if g is None:
                continue
            fails = ", ".join(f"{k} {v}" for k, v in g["failures"].items()) or "none"
            lines.append(
                f"| {METHODS[m].label} | {SCENARIO_LABELS[s]} | {g['episodes']} | {fails} | "
                f"{_ms(g['plan_ms'], 2)}, {_ms(g['plan_ms_p95'], 2)} | {_ms(g['map_ms'], 1)} |"
            )
    return "\n".join(lines) + "\n"


def write_csv(summary, path: Path) -> None:
    with Path(path).open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["method", "scenario", "episodes", "metric", "value", "ci_low", "ci_high",
                    "n", "paper"])  # fmt: skip
        for (m, s), g in sorted(summary.items()):
            for metric, _ in METRICS:
                e = g[metric]
                w.writerow([m, s, g["episodes"], metric, _num(e.value), _num(e.low),
                            _num(e.high), e.n, _paper(m, metric, s)])  # fmt: skip


def _num(x: float) -> str:
    return "" if not math.isfinite(x) else f"{x:.6g}"


def median_range(values, digits: int) -> str:
    """ "median [min, max]" of `values`, each with `digits` decimals."""
    x = np.asarray(values, dtype=float)
    return f"{np.median(x):.{digits}f} [{x.min():.{digits}f}, {x.max():.{digits}f}]"


def summaries(rows: list[dict[str, Any]]) -> dict[str, dict[tuple[str, str], dict[str, Any]]]:
    """summarize() of every subset (SUBSETS) of `rows`."""
    return {name: summarize(subset(rows, name)) for name in SUBSETS}


def subsets_markdown(by_subset: dict[str, dict[tuple[str, str], dict[str, Any]]]) -> str:
    """Success, CEG and normalised length on the hazard and on the clear-line subsets, from
    summaries()."""
    keys = {key for part in by_subset.values() for key in part}
    methods = _order({m for m, _ in keys}, METHODS)
    scenarios = _order({s for _, s in keys}, SCENARIO_LABELS)
    lines = []
    for name in ("hazard", "clear"):
        summary = by_subset.get(name, {})
        if not summary:
            continue
        lines += [f"## Table I, {SUBSETS[name]}", ""]
        lines.append(
            "Each cell: success % [Wilson 95 % CI] (n); CEG m over successes; normalised length."
        )
        lines += ["", "| method | " + " | ".join(SCENARIO_LABELS[s] for s in scenarios) + " |",
                  "|" + "---|" * (1 + len(scenarios))]  # fmt: skip
        for m in methods:
            cells = []
            for s in scenarios:
                g = summary.get((m, s))
                if g is None:
                    cells.append("-")
                    continue
                ceg = g["ceg"].text(2) if g["ceg"].n else "-"
                cells.append(
                    f"{g['success'].text(0)} ({g['episodes']}); {ceg}; {g['length'].value:.2f}"
                )
            lines.append(f"| {METHODS[m].label} | " + " | ".join(cells) + " |")
        lines.append("")
    return "\n".join(lines) + ("\n" if lines else "")


def tasks_markdown(rows: list[dict[str, Any]]) -> str:
    """Per scenario, what lies on the tasks' straight lines (one row per task, whichever methods
    drove it): the hazard share, the statistics' medians and ranges, the draws and the
    hazard tasks the oracle could not solve (resampled)."""
    tasks: dict[str, dict[int, dict[str, Any]]] = defaultdict(dict)
    for r in rows:
        if "line" in r:
            tasks[r["scenario"]][r["seed"]] = r["line"]
    if not tasks:
        return ""
    lines = ["## The tasks' straight lines", ""]
    lines.append(
        "Per scenario, from the terrain alone (eval.tasks, sim.straight_line): tasks with a "
        "hazard on the line (a Husky standing on it tilts beyond 30 + 3 deg or the ground rises "
        "more than its 0.136 + 0.03 m clearance under its chassis; the other tasks' lines stay "
        "3 deg and 0.03 m within them), and the median [min, max] of the "
        "line's steepest slope within 0.3 m, largest step between neighbouring samples, and a "
        "Husky's largest tilt and ground protrusion along it; the draws until each task, the "
        "hazard tasks resampled because the oracle found no path, the terrains redrawn."
    )
    lines += ["", "| scenario | tasks | hazard | max slope deg | max step m | max tilt deg | "
              "max protrusion m | draws | unsolvable resampled | redrawn terrains |",
              "|---|---|---|---|---|---|---|---|---|---|"]  # fmt: skip
    for s in _order(set(tasks), SCENARIO_LABELS):
        group = list(tasks[s].values())

        def spread(key: str, digits: int, group=group) -> str:
            return median_range([g[key] for g in group], digits)

        hazards = sum(bool(g["hazard"]) for g in group)
        lines.append(
            f"| {SCENARIO_LABELS[s]} | {len(group)} | {hazards} | {spread('max_slope_deg', 1)} "
            f"| {spread('max_step_m', 2)} | {spread('max_tilt_deg', 1)} | "
            f"{spread('max_protrusion_m', 2)} | "
            f"{sum(g['draws'] for g in group)} | {sum(g['unsolvable'] for g in group)} | "
            f"{sum(g['variant'] > 0 for g in group)} |"
        )
    return "\n".join(lines) + "\n"
