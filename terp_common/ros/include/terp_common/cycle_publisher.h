// ~cycle_ms, ~cycle_cpu_ms (std_msgs/Float32) and ~cycle_work (std_msgs/UInt64) of a node: each
// cycle's wall time, the CPU time of the thread that ran it (CycleTimer), and the work it did in
// the node's elementary steps (the same count on any machine), for soak tests and profiling.
#pragma once

#include <ros/ros.h>
#include <std_msgs/Float32.h>
#include <std_msgs/UInt64.h>

#include <cstddef>

#include "terp_common/cycle_timer.h"

namespace terp_common {

class CyclePublisher {
 public:
  CyclePublisher() = default;
  /// Advertises cycle_ms, cycle_cpu_ms and cycle_work in `nh` (the node's private namespace).
  explicit CyclePublisher(ros::NodeHandle& nh)
      : wall_(nh.advertise<std_msgs::Float32>("cycle_ms", 10)),
        cpu_(nh.advertise<std_msgs::Float32>("cycle_cpu_ms", 10)),
        work_(nh.advertise<std_msgs::UInt64>("cycle_work", 10)) {}

  /// Publishes the times since `timer` started and the cycle's `work` (what the node counts:
  /// cost-map columns and OctoMap leaves read, or Dijkstra cells settled, rollout poses and
  /// (pose, point) distances); call it on the thread that started `timer`.
  void publish(const CycleTimer& timer, std::size_t work) const {
    std_msgs::Float32 wall, cpu;
    std_msgs::UInt64 count;
    wall.data = static_cast<float>(timer.wallMs());
    cpu.data = static_cast<float>(timer.cpuMs());
    count.data = work;
    wall_.publish(wall);
    cpu_.publish(cpu);
    work_.publish(count);
  }

 private:
  ros::Publisher wall_, cpu_, work_;
};

}  // namespace terp_common
