add_subdirectory(core)
if(catkin_FOUND)
  add_subdirectory(ros)
endif()
