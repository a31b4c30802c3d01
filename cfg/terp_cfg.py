"""Shared by cfg/*.cfg: dynamic_reconfigure parameters from config/param_fields.json, which is
written from the compiled cores' own declarations (terp_training.docs.param_fields), so a default
or a range is stated once, in C++."""

import json
import os

from dynamic_reconfigure.parameter_generator_catkin import (
    ParameterGenerator,
    bool_t,
    double_t,
    int_t,
    str_t,
)

FIELDS = os.path.join(
    os.path.dirname(os.path.abspath(__file__)), "..", "config", "param_fields.json"
)


def generator(component: str) -> ParameterGenerator:
    """A generator with every field of `component` ("costmap" or "planner"); level 1 for all
    (any change rebuilds the core with the new values)."""
    with open(FIELDS, encoding="utf-8") as f:
        fields = json.load(f)[component]
    gen = ParameterGenerator()
    for fd in fields:
        d = fd["default"]
        # dynamic_reconfigure pastes descriptions into C++ string literals unescaped.
        doc = fd["doc"].replace('"', "'") + (f" [{fd['unit']}]" if fd["unit"] else "")
        if isinstance(d, bool):
            gen.add(fd["name"], bool_t, 1, doc, d)
        elif isinstance(d, str):
            gen.add(fd["name"], str_t, 1, doc, d)
        elif isinstance(d, int):
            gen.add(fd["name"], int_t, 1, doc, d, int(fd["min"]), int(fd["max"]))
        else:
            gen.add(fd["name"], double_t, 1, doc, d, fd["min"], fd["max"])  # None: unbounded
    return gen
