"""What runs beside ROS: the simulated Husky as a ROS robot (sim_bridge), the soak of the
closed loop through ROS (soak), and starting a launch file from Python (launching)."""
