# One frame of TERP's cost-map core: the robot-centred, heading-aligned grid the planner plans on
# (docs/ros.md#the-terrain-frame). The grid convention is terp_common/grid.h: size x size cells,
# row-major, the robot at the centre of cell (size/2, size/2), row 0 farthest ahead, column 0
# farthest left, all placed at the pose (x, y, yaw) the frame was computed at.
std_msgs/Header header  # stamp: the newest cloud's; frame_id: the world-fixed frame of the pose
float64 x               # [m] the pose the frame was computed at, in header.frame_id
float64 y               # [m]
float64 yaw             # [rad]
uint32 size             # [cells] per side, even
float64 resolution      # [m/cell]
float32[] cost          # size^2: the scaled cost C, 0..100
uint8[] lethal          # size^2: 1 = lethal (above C_max, or on a step)
float32[] elevation     # size^2: E [m] above the ground below the robot (NN-filled where unseen)
uint8[] observed        # size^2: 1 = a point fell into the cell
