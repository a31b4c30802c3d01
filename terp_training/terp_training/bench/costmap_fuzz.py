"""Random sequences of clouds and poses through the cost-map core (``make fuzz``).

The input class that once stalled the core for a minute (a cloud forgotten at once, then a point
at the origin) and its neighbours: empty clouds, single points, duplicates, points at the origin,
far and non-finite points, float32 and float64 arrays, and robot poses that jump, lie far away or
are not finite; clouds come with a sensor origin (so clearing runs) or without. ``run_sequence``
checks one sequence: every call returns a finite frame or raises the documented error, the map
read from the column window equals the OctoMap's tree walk (``reference_elevation``), and the
work per call is bounded by what was inserted and the window (leaves and columns, not wall
time). The pytest runs a few hundred sequences; ``python -m terp_training.bench.costmap_fuzz``
runs many more and prints what happened.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import seed as hypothesis_seed
from hypothesis import strategies as st
from tqdm import tqdm

from terp_training import core

# What a refused pose says (ElevationMapper::requireRepresentable).
DOCUMENTED = ("the robot pose is not finite", "beyond what the OctoMap represents")
# Beyond this the default map (0.2 m voxels: +-6553.6 m less the grid's reach) refuses a pose.
SAFE_RANGE = 6000.0

coordinate = st.one_of(
    st.floats(-40.0, 40.0),
    st.sampled_from([0.0, SAFE_RANGE, -SAFE_RANGE, 1e7, 1e12]),
    st.floats(-1e4, 1e4),
)
near_pose = st.tuples(
    st.floats(-40.0, 40.0), st.floats(-40.0, 40.0), st.floats(-3.0, 3.0), st.floats(-10.0, 10.0)
)
wild_pose = st.tuples(
    coordinate,
    coordinate,
    st.one_of(st.floats(-3.0, 3.0), st.sampled_from([0.0, 1e6])),
    st.floats(-10.0, 10.0),
)
non_finite_pose = st.sampled_from(
    [(math.nan, 0.0, 0.0, 0.0), (0.0, math.inf, 0.0, 0.0), (0.0, 0.0, 0.0, -math.inf)]
)
# Mostly poses near the points, so that most calls build and read a map; jumps, far and
# non-finite poses in between.
pose = st.one_of(near_pose, near_pose, near_pose, wild_pose, non_finite_pose)
point_value = st.one_of(
    st.floats(-30.0, 30.0),
    st.sampled_from([0.0, 0.0, 1e4, -1e7, math.nan, math.inf]),
)


@st.composite
def cloud(draw) -> np.ndarray:
    """An N x 3 array: empty, one point, points at the origin, duplicates, random values
    (far and non-finite among them) or a patch of ground."""
    kind = draw(st.sampled_from(["empty", "one", "origin", "duplicates", "random", "patch"]))
    dtype = draw(st.sampled_from([np.float32, np.float64]))
    if kind == "empty":
        return np.zeros((0, 3), dtype)
    if kind == "origin":
        return np.zeros((draw(st.integers(1, 5)), 3), dtype)
    row = [draw(point_value) for _ in range(3)]
    if kind == "one":
        return np.array([row], dtype)
    if kind == "duplicates":
        return np.array([row] * draw(st.integers(2, 20)), dtype)
    if kind == "patch":  # a seeded patch of ground, up to 2 000 points around a random centre
        rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
        n = draw(st.integers(1, 2000))
        centre = np.array([draw(st.floats(-30.0, 30.0)), draw(st.floats(-30.0, 30.0)), 0.0])
        return (centre + rng.normal(0.0, [5.0, 5.0, 0.5], size=(n, 3))).astype(dtype)
    n = draw(st.integers(1, 60))
    return np.array([[draw(point_value) for _ in range(3)] for _ in range(n)], dtype)


operation = st.one_of(
    st.tuples(st.just("add"), cloud(), pose, st.booleans()),  # True: seen from 0.6 m above pose
    st.tuples(st.just("compute"), st.none(), pose),
)
sequence = st.lists(operation, min_size=1, max_size=8)


@dataclass
class Counts:
    """What a run of sequences did."""

    sequences: int = 0
    calls: int = 0
    documented_errors: int = 0
    nan_outputs: int = 0
    slowest_call_ms: float = 0.0
    max_leaves_visited: int = 0
    max_columns_read: int = 0
    failures: list[str] = field(default_factory=list)


def run_sequence(ops, counts: Counts | None = None) -> None:
    """Runs one sequence on a fresh core; raises AssertionError on an undocumented error, a
    non-finite frame or unbounded work."""
    counts = counts if counts is not None else Counts()
    counts.sequences += 1
    cm = core.TerrainCostmap({})
    window = cm.window_columns  # the side of the square of column summaries kept
    inserted = 0  # voxels the core says it updated, over the whole sequence
    for op in ops:
        kind, points, p = op[:3]
        sensor = (p[0], p[1], p[2] + 0.6) if len(op) > 3 and op[3] else None
        counts.calls += 1
        start = time.perf_counter()
        try:
            if kind == "add":
                inserted += cm.add_cloud(points, p, sensor)["voxels_updated"]
                frame = None
                # No more leaves than voxels ever inserted (checked before any read).
                assert cm.num_octree_leaves <= inserted, (cm.num_octree_leaves, inserted)
            else:
                frame = cm.compute(p)
        except ValueError as error:
            counts.documented_errors += 1
            assert any(text in str(error) for text in DOCUMENTED), str(error)
            if all(math.isfinite(v) for v in p):
                assert max(abs(p[0]), abs(p[1]), abs(p[2])) > SAFE_RANGE, str(error)
            continue
        finally:
            counts.slowest_call_ms = max(
                counts.slowest_call_ms, 1000.0 * (time.perf_counter() - start)
            )
        if frame is None:
            continue
        # No more leaves than voxels ever inserted; reading visits no more than are stored, none
        # of them larger than a voxel.
        assert cm.num_octree_leaves <= inserted, (cm.num_octree_leaves, inserted)
        # Reading re-reads a stored leaf at most twice: once to move the window or repair a
        # column, once for a column that reaches out of the height band.
        visited, stored = frame.work["leaves_visited"], cm.num_octree_leaves
        counts.max_leaves_visited = max(counts.max_leaves_visited, visited)
        assert visited <= 2 * stored, f"{visited} leaves read, {stored} stored"
        assert frame.work["merged_leaves"] == 0, "a leaf larger than a voxel"
        counts.max_columns_read = max(counts.max_columns_read, frame.work["columns_read"])
        assert frame.work["columns_read"] <= window * window, "more columns than the window"
        elevation, observed = cm.reference_elevation(p)
        assert np.array_equal(frame.observed, observed), "the column window misses cells"
        assert np.array_equal(frame.elevation, elevation), "the column window's E differs"
        grids = (frame.elevation, frame.normalized_elevation, frame.attention, frame.cost_scaled)
        if not all(np.isfinite(g).all() for g in grids):
            counts.nan_outputs += 1
            raise AssertionError("a frame with non-finite values")


def fuzz(n: int, seed: int = 0) -> Counts:
    """Runs `n` generated sequences (seeded), counting instead of stopping at the first failure."""
    counts = Counts()
    bar = tqdm(total=n, desc="cost-map sequences", unit="seq", disable=n < 100)

    @hypothesis_seed(seed)
    @settings(
        max_examples=n,
        deadline=None,
        database=None,
        suppress_health_check=list(HealthCheck),
        phases=[Phase.generate],  # no shrinking: count every failure as generated
    )
    @given(sequence)
    def one(ops):
        try:
            run_sequence(ops, counts)
        except AssertionError as error:
            counts.failures.append(f"{error}: {ops!r}"[:2000])
        bar.update(1)

    one()
    bar.close()
    return counts


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sequences", type=int, default=10_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=None, help="write the counts as JSON here")
    args = parser.parse_args(argv)
    if args.sequences < 1:
        parser.error("--sequences must be at least 1")
    counts = fuzz(args.sequences, args.seed)
    report = asdict(counts)
    report["failures"] = len(counts.failures)
    print(json.dumps(report, indent=1))
    for f in counts.failures[:5]:
        print("FAILURE", f)
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(asdict(counts), indent=1) + "\n", encoding="utf-8")
    return 1 if counts.failures else 0


if __name__ == "__main__":
    raise SystemExit(main())
