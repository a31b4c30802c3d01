# cmake -P: terp_forbidden_link_items flags PCL, OctoMap, libtorch and the cost-map core, in any
# spelling a link line has, and nothing else.
include(${CMAKE_CURRENT_LIST_DIR}/../../cmake/TerpLinkCheck.cmake)
terp_forbidden_link_items(bad
  terp_common terp_torchscript Eigen3::Eigen /usr/lib/x86_64-linux-gnu/libpthread.so
  pcl_common /usr/lib/x86_64-linux-gnu/libpcl_filters.so.1.13 octomap octomath
  torch c10 $<LINK_ONLY:torch_cpu> /venv/lib/torch/lib/libtorch.so terp_costmap_core)
set(want pcl_common /usr/lib/x86_64-linux-gnu/libpcl_filters.so.1.13 octomap octomath torch c10
  torch_cpu /venv/lib/torch/lib/libtorch.so terp_costmap_core)
if(NOT bad STREQUAL want)
  message(FATAL_ERROR "flagged '${bad}', want '${want}'")
endif()
message(STATUS "link check: ok")
