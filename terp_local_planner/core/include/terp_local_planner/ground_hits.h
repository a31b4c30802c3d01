// The ground in a level laser ring: on a hill the ring (0.5 m up on the Husky) hits the slope
// ahead, and those points are not obstacles. The cost-map already judges that ground, and the
// velocity stage refused every forward rollout near them (issue 34). Both the ROS nodes' LaserScan
// input and the benchmark's laser ring reach the planner's frames through LocalPlanner, which
// drops such hits here, so robots and the benchmark filter alike.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "terp_local_planner/cost_map_view.h"
#include "terp_local_planner/params.h"

namespace terp_local_planner {

/// Whether the ground explains a ring hit at `point` [m, the map's frame] of a level beam from
/// `robot` at p.ground_hit_height above the robot's ground (the reference of E): E at the hit's
/// cell reaches within p.ground_hit_tolerance of the beam's height, and along the beam, cell by
/// cell from the robot's to the hit's, E never rises by more than p.ground_max_rise (a rise
/// above that is a step: a wall, a rock, an obstacle standing on the ground). False without E,
/// with p.ground_hit_height 0, or for a point off the map.
bool groundExplainsHit(const Eigen::Vector2d& point, const Eigen::Vector2d& robot,
                       const CostMapView& map, const VelocityParams& p);

/// `frames` without the hits the ground explains (groundExplainsHit()); adds the number dropped
/// to `dropped` if given.
std::vector<std::vector<Eigen::Vector2d>> dropGroundHits(
    const std::vector<std::vector<Eigen::Vector2d>>& frames, const Eigen::Vector2d& robot,
    const CostMapView& map, const VelocityParams& p, std::size_t* dropped = nullptr);

}  // namespace terp_local_planner
