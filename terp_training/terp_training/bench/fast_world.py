"""The fast world against pybullet: how far its episodes agree, and how much faster it runs.

``agreement``: trajectories on the validation block's agreement episodes
(`AGREEMENT_OFFSET`, the benchmark's own tasks: hazard lines at even indices, clear ones at
odd, four families in turn). Each is driven in pybullet by a go-to-goal law with a seeded
weave (speed and weave drawn per trajectory), and its commands are recorded; the kinematic
world then replays the same commands, open loop. Compared: |roll| and |pitch| errors at every
control step both episodes are still running (pooled medians), the planar gap between the two
robots, and the outcome class of each episode (arrival, tip-over, chassis contact, stuck,
timeout, off the map); where the recording runs out before the replay has ended, the law drives
on for at most `GRACE_S` (an end a few steps later is the same end). The same law driven in
closed loop on the kinematic world is reported beside it (its own states steer it, as a
policy's would in training). agreement.json keeps the summary and each trajectory,
agreement_steps.npz the errors at every control step, agreement.png draws them.

``slip``: the side-slip gain of the kinematic world (`HuskyParams.slip_gain`), fitted to
pybullet's Husky on training-block episodes (high and medium ground, the same law): the
least-squares c in v_downhill = c max(0, |tan roll| - mu) over the control steps, mu the wheels'
friction along their axles.

``speed``: control steps per second of the Attn-DRL env (ground-truth observation, reward,
outcome rules, episode resets; seeded random actions drawn beforehand) on each world,
interleaved rounds in one process on one thread, medians reported. A benchmark, not a test:
this machine is shared.

    python -m terp_training.bench.fast_world agreement --out results/training/fast_world
    python -m terp_training.bench.fast_world slip --out results/training/fast_world
    python -m terp_training.bench.fast_world speed --out results/training/fast_world
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import os
import time
from collections import Counter
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from terp_training.eval.tasks import benchmark_episode
from terp_training.protocol import block_of, code_fingerprint
from terp_training.sim.navigation import NavigationSim, SimConfig, StepResult
from terp_training.sim.task import Outcome
from terp_training.sim.terrain import FAMILIES
from terp_training.train.heldout import HELD_OUT_BASE

AGREEMENT_OFFSET = 35_000  # the validation block's agreement episodes (protocol.py)
SCENARIOS = FAMILIES[:4]
# What the comparison tells apart: the outcome rules' ends, tip-overs as one.
OUTCOME_CLASS = {
    Outcome.SUCCESS: "arrival",
    Outcome.UNSTABLE: "tip-over",
    Outcome.FLIPPED: "tip-over",
    Outcome.COLLISION: "chassis contact",
    Outcome.STUCK: "stuck",
    Outcome.TIMEOUT: "timeout",
    Outcome.OFF_MAP: "off the map",
}


@dataclass(frozen=True)
class Law:
    """go-to-goal at `speed` [m/s], with a weave of `weave` [rad/s] and `period` [s]."""

    speed: float
    weave: float
    period: float
    phase: float

    @classmethod
    def draw(cls, seed: int) -> Law:
        rng = np.random.default_rng([seed, 7])
        return cls(
            float(rng.uniform(0.3, 0.9)),
            float(rng.uniform(0.0, 0.4)),
            float(rng.uniform(4.0, 12.0)),
            float(rng.uniform(0, 2 * math.pi)),
        )

    def __call__(self, step: StepResult) -> tuple[float, float]:
        t = step.state.t
        weave = self.weave * math.sin(2 * math.pi * t / self.period + self.phase)
        return self.speed, float(np.clip(1.5 * step.alpha_goal + weave, -0.6, 0.6))


def trajectory_seed(index: int) -> tuple[str, int, int]:
    """(scenario, terrain seed, episode index) of agreement trajectory `index`."""
    family = SCENARIOS[index % len(SCENARIOS)]
    i = index // len(SCENARIOS)
    seed = HELD_OUT_BASE + AGREEMENT_OFFSET + 1000 * SCENARIOS.index(family) + i
    if block_of(seed) != "validation":
        raise ValueError(f"agreement trajectory {index} leaves the validation block")
    return family, seed, i


GRACE_S = 1.0  # [s] a replay's outcome counts this long after its recording ends


def _run(sim: NavigationSim, episode, law: Law, commands=None):
    """Drives one episode by `law`, or replaying `commands` and then by `law` for at most
    GRACE_S (the recorded episode ended there; the replayed one may end a little later).
    (states, commands, outcome or None when the replay had not ended by then)."""
    step = sim.reset(episode.rng, terrain=episode.terrain, task=episode.task.task)
    states, applied = [step.state], []
    grace = round(GRACE_S * sim.config.husky.control_hz)
    while not sim.done:
        if commands is not None and len(applied) < len(commands):
            command = commands[len(applied)]
        elif commands is not None and len(applied) >= len(commands) + grace:
            break
        else:
            command = law(step)
        step = sim.step(*command)
        states.append(step.state)
        applied.append(command)
    return states, applied, sim.outcome if sim.done else None


def compare_one(index: int) -> dict[str, Any]:
    """One agreement trajectory: pybullet, its replay on the kinematic world, and the law in
    closed loop on the kinematic world."""
    family, seed, i = trajectory_seed(index)
    law = Law.draw(seed)
    worlds = {}
    for physics in ("pybullet", "kinematic"):
        worlds[physics] = NavigationSim(SimConfig(physics=physics), perceive=False)
    try:
        bullet_states, commands, bullet_outcome = _run(
            worlds["pybullet"], benchmark_episode(family, seed, i), law
        )
        kin_states, _, kin_outcome = _run(
            worlds["kinematic"], benchmark_episode(family, seed, i), law, commands
        )
        _, _, loop_outcome = _run(worlds["kinematic"], benchmark_episode(family, seed, i), law)
    finally:
        for sim in worlds.values():
            sim.close()
    n = min(len(bullet_states), len(kin_states))
    b, k = bullet_states[1:n], kin_states[1:n]  # the reset poses are not driven yet
    roll = [math.degrees(abs(x.roll - y.roll)) for x, y in zip(b, k, strict=True)]
    pitch = [math.degrees(abs(x.pitch - y.pitch)) for x, y in zip(b, k, strict=True)]
    gap = [math.hypot(x.x - y.x, x.y - y.y) for x, y in zip(b, k, strict=True)]
    return {
        "index": index,
        "family": family,
        "seed": seed,
        "hazard": i % 2 == 0,
        "law": law.__dict__,
        "steps": len(commands),
        "pybullet": OUTCOME_CLASS[bullet_outcome],
        "kinematic_replay": OUTCOME_CLASS[kin_outcome] if kin_outcome else "replay ended",
        "kinematic_closed_loop": OUTCOME_CLASS[loop_outcome],
        "roll_error_deg": roll,
        "pitch_error_deg": pitch,
        "gap_m": gap,
        "max_abs_roll_deg": {
            "pybullet": max(math.degrees(abs(s.roll)) for s in b) if b else 0.0,
            "kinematic": max(math.degrees(abs(s.roll)) for s in k) if k else 0.0,
        },
    }


def agreement(count: int, workers: int, progress: bool) -> dict[str, Any]:
    with ProcessPoolExecutor(max_workers=workers) as pool:
        rows = list(
            tqdm(
                pool.map(compare_one, range(count)),
                total=count,
                desc="trajectories",
                unit="trajectory",
                disable=not progress,
            )
        )
    roll = np.concatenate([r["roll_error_deg"] for r in rows])
    pitch = np.concatenate([r["pitch_error_deg"] for r in rows])
    gap = np.concatenate([r["gap_m"] for r in rows])
    same_replay = sum(r["pybullet"] == r["kinematic_replay"] for r in rows)
    same_loop = sum(r["pybullet"] == r["kinematic_closed_loop"] for r in rows)
    summary = {
        "trajectories": count,
        "step_pairs": len(roll),
        "median_roll_error_deg": float(np.median(roll)),
        "median_pitch_error_deg": float(np.median(pitch)),
        "p90_roll_error_deg": float(np.percentile(roll, 90)),
        "p90_pitch_error_deg": float(np.percentile(pitch, 90)),
        "median_gap_m": float(np.median(gap)),
        "p90_gap_m": float(np.percentile(gap, 90)),
        "same_outcome_replay": same_replay,
        "same_outcome_replay_share": same_replay / count,
        "same_outcome_closed_loop": same_loop,
        "same_outcome_closed_loop_share": same_loop / count,
        "outcomes": {
            key: dict(Counter(r[key] for r in rows))
            for key in ("pybullet", "kinematic_replay", "kinematic_closed_loop")
        },
        "disagreements_replay": dict(
            Counter(
                f"{r['pybullet']} -> {r['kinematic_replay']}"
                for r in rows
                if r["pybullet"] != r["kinematic_replay"]
            )
        ),
    }
    steps = {  # every control step both ran, for the figure (agreement_steps.npz)
        "trajectory": np.concatenate([np.full(len(r["gap_m"]), r["index"]) for r in rows]),
        "roll_error_deg": roll,
        "pitch_error_deg": pitch,
        "gap_m": gap,
    }
    for r in rows:  # the JSON keeps each trajectory's statistics
        for key in ("roll_error_deg", "pitch_error_deg", "gap_m"):
            values = np.asarray(r.pop(key))
            r[key] = {
                "median": float(np.median(values)) if len(values) else 0.0,
                "max": float(values.max()) if len(values) else 0.0,
            }
    return {"summary": summary, "rows": rows, "steps": steps}


SLIP_SEED = 7_000  # training-block terrain seeds of the slip fit


def _slip_samples(index: int) -> list[tuple[float, float]]:
    """(roll [rad], downhill lateral speed [m/s]) at the control steps of one pybullet episode."""
    family = ("high", "medium")[index % 2]
    seed = SLIP_SEED + index
    if block_of(seed) != "training":
        raise ValueError(f"slip episode {index} leaves the training block")
    sim = NavigationSim(SimConfig(physics="pybullet"), perceive=False)
    try:
        states, _, _ = _run(sim, benchmark_episode(family, seed, index), Law.draw(seed))
    finally:
        sim.close()
    dt = 1.0 / SimConfig().husky.control_hz
    out = []
    for a, b in itertools.pairwise(states[1:]):  # from the first driven step
        yaw = a.yaw + 0.5 * math.remainder(b.yaw - a.yaw, 2 * math.pi)
        lateral = (-(b.x - a.x) * math.sin(yaw) + (b.y - a.y) * math.cos(yaw)) / dt
        out.append((a.roll, -lateral * math.copysign(1.0, a.roll)))  # left side up: slides right
    return out


def slip(count: int, workers: int, progress: bool) -> dict[str, Any]:
    with ProcessPoolExecutor(max_workers=workers) as pool:
        samples = [
            s
            for rows in tqdm(
                pool.map(_slip_samples, range(count)),
                total=count,
                desc="episodes",
                unit="episode",
                disable=not progress,
            )
            for s in rows
        ]
    roll, down = np.array(samples).T
    husky = SimConfig().husky
    mu = husky.friction * husky.lateral_friction_scale
    excess = np.maximum(0.0, np.abs(np.tan(roll)) - mu)
    sliding = excess > 0
    gain = float(excess[sliding] @ down[sliding] / (excess[sliding] @ excess[sliding]))
    bins = {}
    for lo in range(0, 30, 4):
        m = (np.degrees(np.abs(roll)) >= lo) & (np.degrees(np.abs(roll)) < lo + 4)
        if m.any():
            bins[f"{lo}-{lo + 4} deg"] = {
                "steps": int(m.sum()),
                "median_downhill_m_s": float(np.median(down[m])),
                "model_m_s": float(np.median(gain * excess[m])),
            }
    return {
        "episodes": count,
        "steps": len(roll),
        "sliding_steps": int(sliding.sum()),
        "axle_friction": mu,
        "slip_gain_m_s": gain,
        "by_roll": bins,
    }


CLASSES = ("arrival", "tip-over", "chassis contact", "stuck", "timeout", "off the map")


def figure(result: dict[str, Any], path: Path) -> None:
    """The agreement at a glance: the tilt errors' distributions, and pybullet's outcome
    against the kinematic world's, replayed and in closed loop."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = result["rows"]
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.4))
    bins = np.linspace(0, 10, 51)
    for key, label in (("roll_error_deg", "|roll error|"), ("pitch_error_deg", "|pitch error|")):
        errors = np.asarray(result["steps"][key])
        axes[0].hist(np.clip(errors, 0, 10), bins, histtype="step", label=label, density=True)
    axes[0].set_yscale("log")
    axes[0].set_xlabel("error at the same control step [deg] (last bin: 10 and above)")
    axes[0].set_title(f"same commands, {len(rows)} trajectories")
    axes[0].legend()
    for ax, key, title in (
        (axes[1], "kinematic_replay", "same commands (open loop)"),
        (axes[2], "kinematic_closed_loop", "same law (closed loop)"),
    ):
        cols = [*CLASSES, "replay ended"] if key == "kinematic_replay" else list(CLASSES)
        counts = np.zeros((len(CLASSES), len(cols)), int)
        for r in rows:
            counts[CLASSES.index(r["pybullet"]), cols.index(r[key])] += 1
        used_rows = [i for i in range(len(CLASSES)) if counts[i].any()]
        used_cols = [j for j in range(len(cols)) if counts[:, j].any()]
        m = counts[np.ix_(used_rows, used_cols)]
        ax.imshow(m, cmap="Blues")
        for (i, j), v in np.ndenumerate(m):
            ax.text(
                j,
                i,
                str(v),
                ha="center",
                va="center",
                color="black" if v < m.max() / 2 else "white",
            )
        ax.set_xticks(range(len(used_cols)), [cols[j] for j in used_cols], rotation=30)
        ax.set_yticks(range(len(used_rows)), [CLASSES[i] for i in used_rows])
        ax.set_xlabel("kinematic world")
        ax.set_ylabel("pybullet")
        same = int(np.trace(counts[:, : len(CLASSES)]))
        ax.set_title(f"{title}: same outcome {same} / {len(rows)}")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def env_speed(physics: str, steps: int, seed: int) -> float:
    """Control steps per second of TerpAttnDrlEnv on `physics` with random actions."""
    from terp_training.envs.attn_drl import TerpAttnDrlEnv

    env = TerpAttnDrlEnv(sim={"physics": physics})
    # Drawn before the clock starts: gymnasium's Box.sample() alone costs ~50 us.
    actions = np.random.default_rng(seed).uniform(-1.0, 1.0, (steps, 2)).astype(np.float32)
    env.reset(seed=seed)
    t0 = time.perf_counter()
    for k in range(steps):
        _, _, terminated, truncated, _ = env.step(actions[k])
        if terminated or truncated:
            env.reset(seed=seed + k + 1)
    elapsed = time.perf_counter() - t0
    env.close()
    return steps / elapsed


def speed(rounds: int, steps: dict[str, int]) -> dict[str, Any]:
    rates: dict[str, list[float]] = {p: [] for p in steps}
    for r in range(rounds):
        for physics, n in steps.items():
            rates[physics].append(env_speed(physics, n, 100 + r))
    medians = {p: float(np.median(v)) for p, v in rates.items()}
    return {
        "rounds": rounds,
        "steps_per_round": steps,
        "steps_per_s": rates,
        "median_steps_per_s": medians,
        "ratio_kinematic_over_pybullet": medians["kinematic"] / medians["pybullet"],
        "threads": os.environ.get("OMP_NUM_THREADS"),
    }


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("what", choices=("agreement", "slip", "speed"))
    parser.add_argument("--out", type=Path, required=True, help="folder for the JSON")
    parser.add_argument(
        "--trajectories", type=int, default=200, help="agreement trajectories / slip episodes"
    )
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--no-progress", action="store_true")
    args = parser.parse_args(argv)
    if args.trajectories < 1 or args.workers < 1 or args.rounds < 1:
        parser.error("--trajectories, --workers and --rounds must be >= 1")
    args.out.mkdir(parents=True, exist_ok=True)
    code = code_fingerprint()  # the code this process runs, before anyone edits it
    started = time.time()
    if args.what == "agreement":
        result = agreement(args.trajectories, args.workers, not args.no_progress)
        print(json.dumps(result["summary"], indent=2))
        figure(result, args.out / "agreement.png")
        steps = result.pop("steps")
        np.savez_compressed(
            args.out / "agreement_steps.npz",
            trajectory=steps["trajectory"].astype(np.int16),
            **{k: np.asarray(v, np.float32) for k, v in steps.items() if k != "trajectory"},
        )
    elif args.what == "slip":
        result = slip(args.trajectories, args.workers, not args.no_progress)
        print(json.dumps(result, indent=2))
    else:
        result = speed(args.rounds, {"pybullet": 300, "kinematic": 6000})
        print(json.dumps({k: v for k, v in result.items() if k != "steps_per_s"}, indent=2))
    result["wall_s"] = round(time.time() - started, 1)
    result["code"] = code
    path = args.out / f"{args.what}.json"
    path.write_text(json.dumps(result, indent=1) + "\n")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
