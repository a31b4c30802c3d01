"""A roslaunch of this package on a master of its own, as the soak and the crossing search run it.

    with roslaunched(11417, ["sim.launch", "episodes:=0"], Path("out/launch.log")) as (proc, env):
        ...  # env: os.environ with ROS_MASTER_URI pointing at that master

The launch runs in a session of its own (its nodes are one process group); leaving the block
stops them with SIGINT, as Ctrl-C would, and kills them if they have not exited within 30 s.
"""

from __future__ import annotations

import os
import signal
import subprocess
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path


def master_env(port: int) -> dict[str, str]:
    """os.environ with ROS_MASTER_URI at localhost:`port`."""
    return {**os.environ, "ROS_MASTER_URI": f"http://localhost:{port}"}


@contextmanager
def roslaunched(
    port: int, args: list[str], log_path: Path
) -> Iterator[tuple[subprocess.Popen, dict[str, str]]]:
    """`roslaunch -p port terp *args`, its output in `log_path`; yields the process and the
    environment that reaches its master."""
    env = master_env(port)
    with log_path.open("w") as log:
        proc = subprocess.Popen(
            ["roslaunch", "-p", str(port), "terp", *args],
            stdout=log, stderr=subprocess.STDOUT, env=env, start_new_session=True,
        )  # fmt: skip
        try:
            yield proc, env
        finally:
            os.killpg(proc.pid, signal.SIGINT)
            try:
                proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
