"""The benchmark runner: methods x scenarios x seeded episodes, in parallel, resumable.

Every method drives the same episodes: episode i of scenario k of a split (validation or test,
``terp_training.protocol``) is terrain seed 2**31 + offset + 1000 k + i, from a seed block no
training episode and no other split can draw, and the task (start, goal; a hazard on the straight
line for even i, a clear line for odd i: ``eval.tasks``) and sensor noise come from a generator
seeded with the same number, so a deterministic method gives the same episode on every run. Each
row records its task's straight-line statistics under "line".
A results folder records its split and the fingerprint of the code that made it, and
refuses to be resumed by other code.

Results go to ``episodes.jsonl`` in the output folder, one line per finished episode, written by
this process only as each episode ends; a re-run reads it and skips what is done (a torn last
line from a killed run is dropped and redone). Episodes run in local worker processes (default)
or as tasks on an existing Ray cluster (``ray_address``): same function, same results.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import time
import warnings
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import asdict, dataclass, field
from multiprocessing import get_context
from pathlib import Path
from typing import Any

import numpy as np
import torch
from tqdm import tqdm

from terp_training import core
from terp_training.eval.methods import METHODS, ROUTED, Method, file_fingerprint, make_method
from terp_training.eval.route import SETTINGS
from terp_training.eval.scenarios import SCENARIOS, scenario_family, scenario_obstacles
from terp_training.eval.tasks import BenchmarkEpisode, benchmark_episode
from terp_training.protocol import EVAL_OFFSETS, SPLITS, code_fingerprint, eval_episodes
from terp_training.sim.navigation import NavigationSim, ObstacleParams, SimConfig
from terp_training.sim.task import TaskParams
from terp_training.sim.terrain import TerrainParams

EVAL_SEED_OFFSET = EVAL_OFFSETS["validation"]  # the seeds of every benchmark before the split
TRAJECTORY_EPISODES = 2  # per method and scenario, the first episodes keep their trajectory
TRAJECTORY_STRIDE = 5  # keep every 5th pose (0.5 s at 10 Hz)


@dataclass(frozen=True)
class Job:
    method: str
    scenario: str
    seed: int
    index: int  # the episode's number within its scenario

    @property
    def key(self) -> str:
        return f"{self.method}/{self.scenario}/{self.seed}"


# The setting each ROS graph runs: the nodes plan to the goal alone (local); move_base always
# follows its global planner's plan, navfn's over the global costmap's memory of the ground
# seen (route; docs/ros.md). In process either setting runs.
RUNNER_SETTINGS = {"ros": "local", "move_base": "route"}


@dataclass(frozen=True)
class Settings:
    """What every episode of one benchmark shares (stored beside the results)."""

    perception: str = "lidar"  # "lidar" (simulated VLP-16 -> OctoMap) or "ground_truth"
    time_limit: float = 120.0  # [s]
    velocity_policy: str = "shipped"  # both TERPs': "shipped" (models/), "classic" or a file
    method_params: dict[str, dict[str, Any]] = field(default_factory=dict)  # per method key
    costmap: dict[str, Any] = field(default_factory=dict)  # cost-map settings over every method's
    split: str = "validation"  # the seed block (protocol.SPLITS): "test" makes Table I only
    laser: bool = True  # both TERPs: obstacle frames from the laser ring, as the ROS nodes get
    # "process" (this process's workers) or through ROS (ros.benchmark): "ros" (the TERP nodes)
    # or "move_base" (TERP's plugins in move_base); through ROS the maps are LiDAR maps.
    runner: str = "process"
    # eval.route.SETTINGS: "local" (the paper's: the goal only) or "route" (move_base's: each
    # method follows a route over the ground it has seen, in its own cost)
    setting: str = "local"
    # [s] before the episode's clock starts, the robot stands while its perception scans the
    # start pose once a control period (the start-up look of standing; under move_base the bridge
    # stands 5 s while move_base makes its first plan); 0 = none. In process only.
    warmup: float = 0.0

    def __post_init__(self) -> None:
        if self.setting not in SETTINGS:
            raise ValueError(f"setting must be one of {', '.join(SETTINGS)}, not {self.setting!r}")
        through = RUNNER_SETTINGS.get(self.runner)
        if through is not None and self.setting != through:
            raise ValueError(
                f"runner {self.runner}: the graph runs the {through} setting, not {self.setting!r}"
                + (" (move_base always follows its global plan)" if through == "route" else "")
            )
        if self.split not in SPLITS:
            raise ValueError(f"split must be one of {', '.join(SPLITS)}, not {self.split!r}")
        if self.perception not in ("lidar", "ground_truth"):
            raise ValueError(
                f"perception must be 'lidar' or 'ground_truth', not {self.perception!r}"
            )
        if not 1.0 <= self.time_limit <= 3600.0:
            raise ValueError(f"time_limit must lie in [1, 3600] s, got {self.time_limit}")
        if self.runner not in ("process", "ros", "move_base"):
            raise ValueError(f"runner must be process, ros or move_base, not {self.runner!r}")
        if not 0.0 <= self.warmup <= 60.0:
            raise ValueError(f"warmup must lie in [0, 60] s, got {self.warmup}")
        if self.runner != "process" and self.warmup:
            raise ValueError(
                f"runner {self.runner}: the bridge's own warmup holds (none for the nodes, 5 s "
                "under move_base); --warmup is for the in-process runner"
            )
        if self.runner != "process" and (
            self.perception != "lidar" or self.velocity_policy != "shipped" or self.costmap
        ):
            raise ValueError(
                f"runner {self.runner}: the robot's graph runs LiDAR maps, the shipped velocity "
                "policy and the cost-map core's defaults (no --costmap)"
            )
        unknown = sorted(set(self.method_params) - set(METHODS))
        if unknown:
            raise ValueError(f"method_params for unknown methods {unknown}")
        known = {f["name"] for f in core.param_fields()}
        unknown = sorted(set(self.costmap) - known)
        if unknown:
            raise ValueError(f"unknown cost-map settings {unknown}; known: {sorted(known)}")

    def method_kwargs(self, key: str) -> dict[str, Any]:
        kwargs: dict[str, Any] = {}
        if key in ("terp", "terp_no_attention"):
            kwargs["velocity_policy"] = self.velocity_policy
            kwargs["laser"] = self.laser
        if key in ROUTED and self.setting == "route":
            kwargs["route"] = True
        if key in self.method_params:
            kwargs["params"] = self.method_params[key]
        return kwargs


def method_configuration(key: str, settings: Settings) -> dict[str, Any]:
    """What `key`'s episodes run with under `settings`, JSON-ready: every cost-map core
    parameter in force (the core's defaults under the method's and the settings' own; model
    files by content) and Method.configuration()."""
    method = make_method(key, **settings.method_kwargs(key))
    costmap = {**core.default_params(), **method.costmap_under(settings.costmap)}
    model = costmap.get("attention_model", "uniform")
    if model != "uniform":
        costmap["attention_model"] = file_fingerprint(model)
    return json.loads(json.dumps({"costmap": costmap, **method.configuration()}))


def episode_seed(split: str, scenario: str, index: int) -> int:
    """The terrain seed of `scenario`'s episode `index` in `split`: the one make_jobs gives it."""
    if index < 0:
        raise ValueError(f"index must be >= 0, got {index}")
    seeds = [e.seed for e in eval_episodes(split, SCENARIOS, index + 1) if e.family == scenario]
    if len(seeds) <= index:
        raise ValueError(f"unknown scenario {scenario!r}; known: {', '.join(SCENARIOS)}")
    return seeds[index]


def make_jobs(
    methods: Iterable[str], scenarios: Iterable[str], episodes: int, split: str = "validation"
) -> list[Job]:
    """Every (method, scenario, episode) of `split`, episode by episode; scenario k's episodes
    keep their seeds whatever the other scenarios are (the seed depends on its place in
    SCENARIOS)."""
    methods, scenarios = list(methods), list(scenarios)
    for m in methods:
        if m not in METHODS:
            raise ValueError(f"unknown method {m!r}; known: {', '.join(METHODS)}")
    for s in scenarios:
        if s not in SCENARIOS:
            raise ValueError(f"unknown scenario {s!r}; known: {', '.join(SCENARIOS)}")
    if episodes < 1:
        raise ValueError(f"episodes must be >= 1, got {episodes}")
    seeds: dict[str, list[int]] = {}
    for e in eval_episodes(split, SCENARIOS, episodes):
        seeds.setdefault(e.family, []).append(e.seed)
    # Episode-major order: a benchmark stopped early still has every method and scenario at
    # (almost) the same count.
    return [Job(m, s, seeds[s][i], i) for i in range(episodes) for s in scenarios for m in methods]


# ---- one episode (runs in a worker) -------------------------------------------------------------
_CACHE: dict[Any, Any] = {}  # per worker process: methods and sims, reused across episodes


def _cached(key: Any, build: Callable[[], Any]) -> Any:
    if key not in _CACHE:
        _CACHE[key] = build()
    return _CACHE[key]


def _terrain_and_task(settings: Settings) -> tuple[TerrainParams, TaskParams]:
    """What an episode's terrain and task are drawn with; no method changes them."""
    return TerrainParams(), TaskParams(time_limit=settings.time_limit)


def sim_config(settings: Settings, scenario: str, method: Method) -> SimConfig:
    """The simulation of `method`'s episodes in `scenario` (SimConfig rejects unknown ones)."""
    terrain, task = _terrain_and_task(settings)
    return SimConfig(
        families=(scenario_family(scenario),),
        perception=settings.perception,
        costmap=method.costmap_under(settings.costmap),
        terrain=terrain,
        task=task,
        # The cylinders in every method's maps, ground-truth ones included (the LiDAR's hold them).
        obstacles=ObstacleParams(count=scenario_obstacles(scenario), in_true_maps=True),
    )


def job_episode(job: Job, settings: Settings) -> BenchmarkEpisode:
    """The job's terrain, task and generator, the same for every method."""
    return benchmark_episode(job.scenario, job.seed, job.index, *_terrain_and_task(settings))


def run_job(job: Job, settings: Settings) -> dict[str, Any]:
    """Drives one episode; returns its result row (JSON-ready)."""
    torch.set_num_threads(1)  # workers share the cores: one intra-op thread each
    settings_key = json.dumps(asdict(settings), sort_keys=True)
    method: Method = _cached(
        ("method", job.method, settings_key),
        lambda: make_method(job.method, **settings.method_kwargs(job.method)),
    )
    config = sim_config(settings, job.scenario, method)
    sim: NavigationSim = _cached(("sim", repr(config)), lambda: NavigationSim(config))
    episode = job_episode(job, settings)
    started = time.perf_counter()
    step = sim.reset(episode.rng, terrain=episode.terrain, task=episode.task.task)
    method.start(sim)
    step = warm_up(sim, step, settings.warmup, episode.rng)
    plan_ms: list[float] = []
    map_ms: list[float] = []
    while not sim.done:
        t0 = time.perf_counter()
        v, omega = method.act(sim, step)
        plan_ms.append((time.perf_counter() - t0) * 1e3)
        if not (math.isfinite(v) and math.isfinite(omega)):
            raise RuntimeError(f"{job.key}: {method.label} commanded ({v}, {omega})")
        step = sim.step(v, omega)
        map_ms.append(float(step.frame.timings["total_ms"]))
    metrics = sim.metrics()
    row: dict[str, Any] = {
        "key": job.key,
        "method": job.method,
        "scenario": job.scenario,
        "seed": job.seed,
        "index": job.index,
        **{k: _json_value(v) for k, v in metrics.items()},
        "start": list(sim.task.start),
        "goal": list(sim.task.goal),
        "line": episode.task.as_dict(),
        "plan_ms_median": float(np.median(plan_ms)),
        "plan_ms_p95": float(np.percentile(plan_ms, 95)),
        "map_ms_median": float(np.median(map_ms)),
        "wall_s": time.perf_counter() - started,
    }
    if job.index < TRAJECTORY_EPISODES:
        a = sim.trajectory.arrays()
        row["trajectory"] = {
            k: np.round(a[k][::TRAJECTORY_STRIDE], 3).tolist() for k in ("x", "y", "z")
        }
    return row


def warm_up(sim: NavigationSim, step: Any, seconds: float, rng: np.random.Generator) -> Any:
    """The start-up look of standing: `seconds` of scans of the start pose, one a control period
    (from the episode's generator, as the bridge casts during its warmup), before the episode's
    clock starts; the last frame replaces the reset's. Nothing moves meanwhile."""
    scans = round(seconds * sim.config.husky.control_hz)
    if scans <= 0 or sim.perception is None:
        return step
    for _ in range(scans):
        frame = sim.perception.update(step.state, rng)
    return dataclasses.replace(step, frame=frame)


def _json_value(v: Any) -> Any:
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if isinstance(v, np.generic):
        return v.item()
    return v


# ---- results file -------------------------------------------------------------------------------
class Results:
    """episodes.jsonl in `folder`: append-only, one JSON object per episode."""

    def __init__(self, folder: Path) -> None:
        self.folder = Path(folder)
        self.path = self.folder / "episodes.jsonl"

    def load(self) -> list[dict[str, Any]]:
        """Every finished episode. Each row is written with its newline in one call, so text
        after the last newline is a row torn by a kill: it is cut off (and the episode redone)."""
        if not self.path.exists():
            return []
        text = self.path.read_text(encoding="ascii")  # json.dumps escapes everything else
        complete, newline, torn = text.rpartition("\n")
        if torn:
            with self.path.open("r+") as f:
                f.truncate(len(complete) + len(newline))
        rows = []
        for n, line in enumerate(complete.split("\n"), 1):
            if line.strip():
                try:
                    rows.append(json.loads(line))
                except json.JSONDecodeError as error:
                    raise ValueError(f"{self.path}:{n} is not a result row: {error}") from None
        return rows

    def done(self) -> set[str]:
        return {r["key"] for r in self.load()}

    def append(self, row: dict[str, Any]) -> None:
        self.folder.mkdir(parents=True, exist_ok=True)
        with self.path.open("a") as f:
            f.write(json.dumps(row, allow_nan=False) + "\n")
            f.flush()
            os.fsync(f.fileno())


# ---- dispatch -----------------------------------------------------------------------------------
def run_benchmark(
    jobs: list[Job],
    settings: Settings,
    out: Path,
    workers: int = 2,
    ray_address: str | None = None,
    progress: bool = True,
) -> list[dict[str, Any]]:
    """Runs every job not yet in out/episodes.jsonl; returns all rows (old and new)."""
    results = Results(out)
    done = results.done()
    todo = [j for j in jobs if j.key not in done]
    methods = [m for m in METHODS if any(j.method == m for j in jobs)]
    _check_settings(out, settings, methods, adding=bool(todo))
    bar = tqdm(total=len(jobs), initial=len(jobs) - len(todo), desc="episodes", unit="ep",
               disable=not progress)  # fmt: skip
    if settings.runner != "process":
        run = _ros_results
    else:
        run = _ray_results if ray_address else _local_results
    for row in run(todo, settings, workers, ray_address):
        results.append(row)
        bar.set_postfix_str(f"{row['method']}/{row['scenario']}: {row['outcome']}")
        bar.update()
    bar.close()
    return results.load()


def _check_settings(out: Path, settings: Settings, methods: list[str], adding: bool) -> None:
    """Results of one folder share one Settings, each method keeps one configuration
    (method_configuration()), and all come from one code (protocol.code_fingerprint()): a
    resumed run must not mix in others. The folder's settings.json records all three; a method
    new to the folder is added to it. A folder made by other code, or one that does not record
    its code (an older terp-eval), can be reported on (with a warning), not added to
    (`adding`)."""
    path = Path(out) / "settings.json"
    mine = asdict(settings)
    configurations = {m: method_configuration(m, settings) for m in methods}
    code = code_fingerprint()
    if path.exists():
        stored = json.loads(path.read_text())
        recorded = stored.pop("methods", None)
        stored_code = stored.pop("code", None)
        stored.setdefault("split", "validation")  # older folders: the validation seeds
        stored.setdefault("warmup", 0.0)  # older folders: no warmup
        if stored_code is None:
            if adding:
                raise ValueError(
                    f"{path} does not record the code that made its episodes (an older "
                    "terp-eval): new episodes would mix with them; use another --out"
                )
            warnings.warn(
                f"{path} does not record the code that made it (an older terp-eval)",
                stacklevel=3,
            )
            return
        if stored_code["sha256"] != code["sha256"]:
            made_by = (
                f"{out} holds episodes made by other code (commit {stored_code.get('commit')}, "
                f"code sha256 {stored_code['sha256'][:12]}; now {code['sha256'][:12]})"
            )
            if adding:
                raise ValueError(
                    f"{made_by}; use another --out: results of different code are not merged"
                )
            warnings.warn(f"{made_by}: reporting on them as they are", stacklevel=3)
            return
        if stored != mine:
            raise ValueError(
                f"{out} holds results made with other settings ({stored}); use another --out "
                "or the same settings"
            )
        if recorded is None:
            warnings.warn(
                f"{path} does not record the methods' configurations (made by an older "
                "terp-eval): the episodes in it cannot be checked; recording the current ones",
                stacklevel=3,
            )
            recorded = {}
        changed = {
            m: _differences(recorded[m], c)
            for m, c in configurations.items()
            if m in recorded and recorded[m] != c
        }
        if changed:
            what = "; ".join(f"{m}: {', '.join(d)}" for m, d in changed.items())
            raise ValueError(
                f"{out} holds episodes of methods configured otherwise than now ({what}); use "
                "another --out, or restore that configuration"
            )
        configurations = {**recorded, **configurations}
    path.parent.mkdir(parents=True, exist_ok=True)
    record = {**mine, "methods": configurations, "code": code}
    path.write_text(json.dumps(record, indent=2) + "\n")


def _differences(old: Any, new: Any, prefix: str = "") -> list[str]:
    """'key.sub: old -> new' for every leaf where two JSON values differ."""
    if isinstance(old, dict) and isinstance(new, dict):
        return [
            d
            for k in sorted(set(old) | set(new))
            for d in _differences(old.get(k), new.get(k), f"{prefix}{k}.")
        ]
    return [] if old == new else [f"{prefix.rstrip('.')}: {old!r} -> {new!r}"]


def _local_results(
    jobs: list[Job], settings: Settings, workers: int, _address: str | None
) -> Iterator[dict[str, Any]]:
    if workers < 1:
        raise ValueError(f"workers must be >= 1, got {workers}")
    if workers == 1:
        for job in jobs:
            yield run_job(job, settings)
        return
    with ProcessPoolExecutor(workers, mp_context=get_context("spawn")) as pool:
        pending = {pool.submit(run_job, job, settings) for job in jobs}
        while pending:
            finished, pending = wait(pending, return_when=FIRST_COMPLETED)
            for future in finished:
                yield future.result()


def run_ros_job(job: Job, settings: Settings, log_dir: Path | None = None) -> dict[str, Any]:
    """The job's episode through ROS (settings.runner: ros.benchmark); its result row, with the
    fields of run_job's that the bridge reports (no plan or map timings, no trajectory)."""
    from terp_training.ros.benchmark import run_episode

    started = time.perf_counter()
    m = run_episode(
        settings.runner, job.method, job.scenario, settings.split, job.index, settings.laser,
        settings.method_params.get(job.method), log_dir=log_dir,
    )  # fmt: skip
    if m.get("seed") != job.seed or m.get("index") != job.index:
        raise RuntimeError(f"{job.key}: the bridge drove seed {m.get('seed')}, {m.get('index')}")
    reported = {"episode", "seed", "index", "start", "goal", "line"}
    return {
        "key": job.key, "method": job.method, "scenario": job.scenario, "seed": job.seed,
        "index": job.index,
        **{k: v for k, v in m.items() if k not in reported},
        "start": m["start"], "goal": m["goal"], "line": m["line"],
        "runner": settings.runner,
        "wall_s": time.perf_counter() - started,
    }  # fmt: skip


# Through the nodes, more attempts at an episode in which the bridge's lockstep wait for the
# planner's command ran out (the machine was too busy): the bridge then stepped on without the
# planner, so the episode measured the load, not TERP. Under move_base such waits are the stack's
# own (its threads), and count.
LOCKSTEP_RETRIES = 2


def run_ros_job_retrying(job: Job, settings: Settings, retries: int = LOCKSTEP_RETRIES,
                         log_dir: Path | None = None) -> dict[str, Any]:  # fmt: skip
    """run_ros_job, repeated up to `retries` times while a --runner ros episode reports
    lockstep_timeouts; the row of the last attempt, with `attempts` and the waits that ran out
    in the attempts set aside (`lockstep_timeouts_set_aside`)."""
    row, attempts, set_aside = run_ros_job(job, settings, log_dir), 1, 0
    while settings.runner == "ros" and row.get("lockstep_timeouts") and attempts <= retries:
        set_aside += int(row["lockstep_timeouts"])
        row, attempts = run_ros_job(job, settings, log_dir), attempts + 1
    return row | {"attempts": attempts, "lockstep_timeouts_set_aside": set_aside}


def _ros_results(
    jobs: list[Job], settings: Settings, _workers: int, _address: str | None
) -> Iterator[dict[str, Any]]:
    from terp_training.ros.benchmark import METHODS as ROS_METHODS

    unknown = sorted({j.method for j in jobs} - set(ROS_METHODS))
    if unknown:
        raise ValueError(f"runner {settings.runner}: only {', '.join(ROS_METHODS)}, not {unknown}")
    for job in jobs:  # one at a time: an episode's nodes share the cores already
        yield run_ros_job_retrying(job, settings)


def _ray_results(
    jobs: list[Job], settings: Settings, _workers: int, address: str | None
) -> Iterator[dict[str, Any]]:
    try:
        import ray
    except ImportError as error:  # pragma: no cover - ray is in the pinned requirements
        raise RuntimeError("--ray needs the ray package (tools/requirements.txt)") from error
    ray.init(address=address, ignore_reinit_error=True, log_to_driver=False)
    try:
        remote = ray.remote(num_cpus=1)(run_job)
        pending = [remote.remote(job, settings) for job in jobs]
        while pending:
            finished, pending = ray.wait(pending, num_returns=1)
            for ref in finished:
                yield ray.get(ref)
    finally:
        ray.shutdown()
