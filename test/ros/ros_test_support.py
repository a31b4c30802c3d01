"""What the rostest scripts share (they import it from their own folder)."""

from __future__ import annotations

import threading
from collections.abc import Callable

import rospy
from geometry_msgs.msg import TransformStamped
from nav_msgs.msg import OccupancyGrid


def transform(parent: str, child: str, z: float) -> TransformStamped:
    """parent -> child, `z` [m] up, no rotation, stamped now."""
    t = TransformStamped()
    t.header.stamp = rospy.Time.now()
    t.header.frame_id, t.child_frame_id = parent, child
    t.transform.translation.z = z
    t.transform.rotation.w = 1.0
    return t


def square_grid(
    cells: int,
    resolution: float,
    value: Callable[[float, float], int] = lambda x, y: 0,
    frame: str = "odom",
) -> OccupancyGrid:
    """A `cells` x `cells` OccupancyGrid centred on the frame's origin; cell (ix, iy) holds
    `value` of its centre (x, y) [m]."""
    g = OccupancyGrid()
    g.header.frame_id = frame
    g.info.resolution = resolution
    g.info.width = g.info.height = cells
    half = cells * resolution / 2
    g.info.origin.position.x = g.info.origin.position.y = -half
    g.info.origin.orientation.w = 1.0
    centre = [-half + (i + 0.5) * resolution for i in range(cells)]
    g.data = [value(x, y) for y in centre for x in centre]
    return g


def terrain_frame(cells: int, resolution: float, lethal: bool = False, frame: str = "odom"):
    """A flat terp/TerrainFrame of `cells` x `cells` around a robot at the origin, heading +x:
    cost 0, every cell observed at E = 0, and every cell lethal if `lethal`."""
    from terp.msg import TerrainFrame

    m = TerrainFrame()
    m.header.frame_id = frame
    m.size, m.resolution = cells, resolution
    n = cells * cells
    m.cost, m.elevation = [0.0] * n, [0.0] * n
    m.lethal, m.observed = bytes([1 if lethal else 0] * n), bytes([1] * n)
    return m


class Feed:
    """Calls `step()` at `hz` on a thread until stop() (or ROS shuts down)."""

    def __init__(self, step: Callable[[], None], hz: float):
        self._step, self._hz, self._running = step, hz, True
        self._thread = threading.Thread(target=self._loop, daemon=True)
        self._thread.start()

    def _loop(self) -> None:
        rate = rospy.Rate(self._hz)
        while self._running and not rospy.is_shutdown():
            self._step()
            rate.sleep()

    def stop(self) -> None:
        self._running = False
        self._thread.join()
