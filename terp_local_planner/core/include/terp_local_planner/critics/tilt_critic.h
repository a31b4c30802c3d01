#pragma once

#include "terp_local_planner/critics/trajectory_critic.h"
#include "terp_local_planner/params.h"
#include "terp_local_planner/stability.h"

namespace terp_local_planner {

/// The stability check beyond the paper: the robot's roll and pitch (predictTilt()) at every
/// rollout pose, for the heading it has there, from the context's elevation grid
/// (CostMapView::elevation). A pose rolling beyond max_roll - tilt_margin or pitching beyond
/// max_pitch - tilt_margin makes the rollout infeasible; where the robot already stands beyond
/// a limit, that limit is its present tilt, so that a way off the slope stays open. The cost is
/// the mean over the poses of max((roll / roll limit)^2, (pitch / pitch limit)^2), at most 1.
/// Without an elevation grid it scores 0: there is nothing to judge. Poses whose wheels leave
/// the grid are not judged (the terrain cost critic refuses poses off the map); with
/// tilt_observed_only and the view's observed mask, contacts on filled-in cells are not read
/// (predictTilt()).
class TiltCritic : public TrajectoryCritic {
 public:
  TiltCritic(double scale, const VelocityParams& params);
  std::string name() const override { return "tilt"; }
  /// This period's limits: the configured ones, raised to the tilt at `start` where it is beyond.
  void prepare(const CriticContext& c, const RobotState& start) override;
  double score(const Trajectory& t, const CriticContext& c) const override;
  double infeasibleCost() const override { return 1.0; }
  double rollLimit() const { return roll_limit_; }    ///< [rad] this period's
  double pitchLimit() const { return pitch_limit_; }  ///< [rad] this period's

 private:
  /// The view's observed mask when the tilt is judged on measured ground only, else null.
  const MaskGrid* observed(const CriticContext& c) const {
    return observed_only_ ? c.map.observed : nullptr;
  }

  WheelContacts wheels_;
  bool observed_only_;
  double base_roll_, base_pitch_;    ///< [rad] the limits minus the margin
  double roll_limit_, pitch_limit_;  ///< [rad]
};

}  // namespace terp_local_planner
