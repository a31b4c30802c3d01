"""The pybullet simulation of a Husky on uneven terrain (paper Sec. V).

terrain (families, DEM files) -> world (physics, driving) -> lidar (VLP-16) -> perception (the
C++ cost-map core) -> task (start/goal, outcomes) -> metrics; navigation.NavigationSim ties
them into episodes.
"""
