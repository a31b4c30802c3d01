#!/usr/bin/env python3
"""rostest: the parameters the cost-map and planner nodes run with (~in_force), with the shipped
yaml and with none, are the ones the benchmark's TERP runs with by default: method
terp_no_attention (terp-eval), since TERP's default attention is uniform (docs/ros.md)."""

import time
import unittest

import rospy
import rostest

from terp_training import core
from terp_training.eval.methods import file_fingerprint
from terp_training.eval.runner import Settings, method_configuration

NODES = {"costmap": ("terp_costmap", "bare_costmap"), "planner": ("terp_planner", "bare_planner")}
MODEL_KEYS = {"attention_model", "velocity_policy"}  # files: compared by content


def in_force(node: str, timeout: float = 30.0) -> dict:
    """~in_force of `node`, once it has set it (after loading its models)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if rospy.has_param(f"/{node}/in_force"):
            return rospy.get_param(f"/{node}/in_force")
        time.sleep(0.2)
    raise AssertionError(f"/{node} set no in_force parameters within {timeout} s")


def differences(expected: dict, loaded: dict) -> list[str]:
    out = []
    for key, value in expected.items():
        got = loaded.get(key)
        if key in MODEL_KEYS and value != "uniform" and got is not None:
            got = file_fingerprint(got)
        same = got == value if isinstance(value, str) else abs(float(got) - float(value)) < 1e-9
        if not same:
            out.append(f"{key}: benchmark {value!r}, node {got!r}")
    return out


class ParamsInForce(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("params_in_force", anonymous=True)
        terp = method_configuration("terp_no_attention", Settings())
        cls.expected = {
            "costmap": terp["costmap"],
            "planner": {
                **core.default_planner_params(),
                **terp["planner"],
                "velocity_policy": terp["velocity_policy"],
            },
        }

    def check(self, side: str):
        for node in NODES[side]:
            with self.subTest(node=node):
                self.assertEqual(differences(self.expected[side], in_force(node)), [])

    def test_the_cost_map_nodes_run_the_benchmarks_cost_map(self):
        self.check("costmap")

    def test_the_planner_nodes_run_the_benchmarks_planner(self):
        self.check("planner")

    def test_a_difference_is_seen(self):
        # The comparison itself: a changed value and a changed model are reported.
        loaded = dict(in_force("bare_costmap"), max_step=0.5, attention_model=__file__)
        found = differences(self.expected["costmap"], loaded)
        self.assertEqual(len(found), 2, found)


if __name__ == "__main__":
    rostest.rosrun("terp", "params_in_force", ParamsInForce)
