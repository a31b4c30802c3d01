// ~cycle_ms and ~cycle_cpu_ms (std_msgs/Float32) of a node: each cycle's wall time and the CPU
// time of the thread that ran it (CycleTimer), for soak tests and profiling.
#pragma once

#include <ros/ros.h>
#include <std_msgs/Float32.h>

#include "terp_common/cycle_timer.h"

namespace terp_common {

class CyclePublisher {
 public:
  CyclePublisher() = default;
  /// Advertises cycle_ms and cycle_cpu_ms in `nh` (the node's private namespace).
  explicit CyclePublisher(ros::NodeHandle& nh)
      : wall_(nh.advertise<std_msgs::Float32>("cycle_ms", 10)),
        cpu_(nh.advertise<std_msgs::Float32>("cycle_cpu_ms", 10)) {}

  /// Publishes the times since `timer` started; call it on the thread that started it.
  void publish(const CycleTimer& timer) const {
    std_msgs::Float32 wall, cpu;
    wall.data = static_cast<float>(timer.wallMs());
    cpu.data = static_cast<float>(timer.cpuMs());
    wall_.publish(wall);
    cpu_.publish(cpu);
  }

 private:
  ros::Publisher wall_, cpu_;
};

}  // namespace terp_common
