"""A roslaunch of this package on a master of its own, as the soak and the crossing search run it.

    port = free_port()
    with roslaunched(port, ["sim.launch", "episodes:=0"], Path("out/launch.log")) as (proc, env):
        ...  # env: os.environ with ROS_MASTER_URI pointing at that master

The launch runs in a session of its own (its nodes are one process group); leaving the block
stops them with SIGINT, as Ctrl-C would, and kills them if they have not exited within 30 s.
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path


def free_port() -> int:
    """A TCP port of localhost that nothing listens on now (the system picks it), for a master
    of one's own: two soaks, or a soak and `make test`, on one machine never share a graph."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("localhost", 0))
        return int(s.getsockname()[1])


def port_in_use(port: int) -> bool:
    """Whether something (another master) listens on localhost:`port`."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        return s.connect_ex(("localhost", port)) == 0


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
