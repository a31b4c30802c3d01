"""Random sequences of clouds and poses through the cost-map core
(terp_training.bench.costmap_fuzz): every call returns a finite frame or raises the documented
error, and the work per call is bounded by what was inserted."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings

from terp_training.bench import costmap_fuzz
from terp_training.bench.costmap_fuzz import Counts, run_sequence, sequence


@settings(
    max_examples=300,
    deadline=None,
    derandomize=True,  # the same examples every run
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
@given(sequence)
def test_every_call_returns_a_finite_frame_or_the_documented_error(ops):
    run_sequence(ops)


def test_the_stall_sequence_passes_and_a_refused_pose_is_counted():
    near = np.array([[0.001, 0.002, 0.003], [0.0, 0.001, 0.0]], np.float32)
    counts = Counts()
    run_sequence(
        [
            ("add", near, (-5.8, 40.0, 0.57, -6.26)),
            ("compute", None, (-2.66, 1.78, -0.06, -5.52)),
            ("add", np.zeros((1, 3), np.float32), (0.63, 0.18, 0.10, -1.85)),
            ("compute", None, (0.99, -4.71, -0.04, -1.04)),
            ("compute", None, (1e12, 0.0, 0.0, 0.0)),
            ("add", near, (math.nan, 0.0, 0.0, 0.0)),
        ],
        counts,
    )
    assert counts.calls == 6
    assert counts.documented_errors == 2
    assert counts.max_leaves_visited <= 1  # the one voxel, if the window re-reads its column


def test_an_undocumented_error_fails_the_sequence():
    with pytest.raises(AssertionError, match="pose must be"):
        run_sequence([("compute", None, (0.0, 0.0, 0.0))])  # three values: the binding's error


def test_fuzz_counts_a_small_run():
    counts = costmap_fuzz.fuzz(20, seed=1)
    assert counts.sequences == 20
    assert counts.calls >= 20
    assert not counts.failures
