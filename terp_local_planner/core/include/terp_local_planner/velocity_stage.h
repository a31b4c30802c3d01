// The DWA-RL velocity stage (paper Sec. IV-E; Patel et al., ICRA 2021): a dynamic window of
// (v, omega) samples, each rolled out and scored by small critics, the DWA-RL observation built
// from those scores, and a policy that picks one feasible sample.
//
// Frame: everything is metric in one planar frame (the "grid frame"), in which the cost-map is
// placed by a CellMapping. TERP's heading-aligned cost-map uses the robot frame of the map's
// time; a costmap_2d window uses the world frame.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "terp_local_planner/grid_dijkstra.h"
#include "terp_local_planner/params.h"

namespace terp_local_planner {

/// Husky defaults from the authors' DWA (REFERENCE.md).
struct VelocityParams {
  double min_v = 0.0;           ///< [m/s]
  double max_v = 0.65;          ///< [m/s]
  double max_omega = 0.4;       ///< [rad/s], symmetric
  double acc_v = 1.0;           ///< [m/s^2]
  double acc_omega = 3.2;       ///< [rad/s^2]
  double control_period = 0.1;  ///< [s] the window spans one period of full acceleration
  int v_samples = 12;           ///< K_v (DWA-RL: 12)
  int omega_samples = 12;       ///< K_omega (DWA-RL: 12)
  double sim_time = 1.5;        ///< [s] rollout horizon
  double sim_dt = 0.1;          ///< [s] rollout step
  double robot_radius = 0.55;   ///< [m] obstacle points closer than this to a rollout collide
  int obstacle_frames = 10;     ///< k: past obstacle frames in the observation
  double goal_scale = 2.4;      ///< weight of the distance from the rollout end to the waypoint
  double path_scale = 0.6;      ///< weight of the distance from the rollout end to the path
  double terrain_scale = 1.0;   ///< weight of the terrain cost along the rollout
  double obstacle_scale = 0.5;  ///< weight of 1 / clearance to the newest obstacle frame
  // Moving-obstacle prediction (the observation's fifth value; see DwaRlObservation).
  double frame_period = 0.1;        ///< [s] time between two obstacle frames
  double prediction_time = 3.0;     ///< [s] horizon of the predicted clearance
  double cluster_gap = 0.3;         ///< [m] points closer than this belong to one obstacle
  double max_obstacle_speed = 1.5;  ///< [m/s] fastest obstacle matched between frames
  double max_obstacle_size = 2.0;   ///< [m] larger clusters (walls, slopes) are held still

  template <class Self, class F>
  static void forEachField(Self& s, F&& f) {
    f(ParamField{"min_v", "m/s", -5.0, 5.0, "lowest linear velocity"}, s.min_v);
    f(ParamField{"max_v", "m/s", 0.0, 5.0, "highest linear velocity"}, s.max_v);
    f(ParamField{"max_omega", "rad/s", 0.0, 10.0, "highest absolute angular velocity"},
      s.max_omega);
    f(ParamField{"acc_v", "m/s^2", 0.01, 20.0, "linear acceleration limit"}, s.acc_v);
    f(ParamField{"acc_omega", "rad/s^2", 0.01, 50.0, "angular acceleration limit"}, s.acc_omega);
    f(ParamField{"control_period", "s", 0.01, 2.0, "time to the next command"}, s.control_period);
    f(ParamField{"v_samples", "", 2, 100, "samples of v in the window"}, s.v_samples);
    f(ParamField{"omega_samples", "", 2, 100, "samples of omega in the window"}, s.omega_samples);
    f(ParamField{"sim_time", "s", 0.1, 10.0, "rollout horizon"}, s.sim_time);
    f(ParamField{"sim_dt", "s", 0.01, 1.0, "rollout step"}, s.sim_dt);
    f(ParamField{"robot_radius", "m", 0.0, 5.0, "collision radius"}, s.robot_radius);
    f(ParamField{"obstacle_frames", "", 1, 100, "k past obstacle frames"}, s.obstacle_frames);
    f(ParamField{"goal_scale", "", 0.0, 1e6, "weight: rollout end to waypoint [m]"}, s.goal_scale);
    f(ParamField{"path_scale", "", 0.0, 1e6, "weight: rollout end to path [m]"}, s.path_scale);
    f(ParamField{"terrain_scale", "", 0.0, 1e6, "weight: terrain cost along the rollout"},
      s.terrain_scale);
    f(ParamField{"obstacle_scale", "", 0.0, 1e6, "weight: 1 / obstacle clearance [1/m]"},
      s.obstacle_scale);
    f(ParamField{"frame_period", "s", 0.01, 10.0, "time between obstacle frames"}, s.frame_period);
    f(ParamField{"prediction_time", "s", 0.1, 20.0, "horizon of the predicted clearance"},
      s.prediction_time);
    f(ParamField{"cluster_gap", "m", 0.01, 5.0, "points closer are one obstacle"}, s.cluster_gap);
    f(ParamField{"max_obstacle_speed", "m/s", 0.0, 20.0, "fastest obstacle matched"},
      s.max_obstacle_speed);
    f(ParamField{"max_obstacle_size", "m", 0.0, 100.0, "larger clusters are held still"},
      s.max_obstacle_size);
  }
  void validate() const;
  int numSamples() const { return v_samples * omega_samples; }
};

/// Planar state in the grid frame.
struct RobotState {
  double x = 0, y = 0, yaw = 0;  ///< [m, m, rad]
  double v = 0, omega = 0;       ///< current command [m/s, rad/s]
  bool isFinite() const;
};

/// Where the cost-map cells lie in the grid frame: cell (r, c) is centred at
/// origin + r * row_step + c * col_step ([m]; the steps are orthogonal, of length `resolution`).
struct CellMapping {
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();
  Eigen::Vector2d row_step{-0.5, 0.0};
  Eigen::Vector2d col_step{0.0, -0.5};
  /// TERP's heading-aligned n x n grid of a robot at (x, y, yaw) [m, m, rad]: cell (n/2, n/2) is
  /// centred on the robot, rows decrease ahead, columns decrease to the left. With the default
  /// pose the grid frame is the robot frame of the map.
  static CellMapping headingAligned(int n, double resolution, double x = 0, double y = 0,
                                    double yaw = 0);
  /// A world-aligned grid (costmap_2d): cell (r, c) at (ox + (c + .5) res, oy + (r + .5) res).
  static CellMapping worldAligned(double origin_x, double origin_y, double resolution);
  /// Fractional (row, col) of point p [m].
  Eigen::Vector2d cellCoordinates(const Eigen::Vector2d& p) const;
  /// The cell containing point p (rounded to the nearest centre); may lie outside the grid.
  Cell cellOf(const Eigen::Vector2d& p) const;
  Eigen::Vector2d centreOf(const Cell& c) const;
};

/// The cost-map as the velocity stage reads it.
struct CostMapView {
  const Grid* cost = nullptr;        ///< C >= 0, e.g. scaled 0..100
  const MaskGrid* lethal = nullptr;  ///< impassable cells
  CellMapping mapping;
  bool contains(const Cell& c) const {
    return c.row >= 0 && c.row < cost->rows() && c.col >= 0 && c.col < cost->cols();
  }
};

/// One (v, omega) sample and its rollout.
struct Trajectory {
  double v = 0, omega = 0;
  std::vector<Eigen::Vector3d> poses;  ///< (x, y, yaw) after each sim_dt, the start excluded
};

/// The dynamic window around the current command, clipped to the limits, sampled on a K_v x
/// K_omega grid (v major): sample i has v index i / K_omega and omega index i % K_omega.
std::vector<std::pair<double, double>> dynamicWindowSamples(double v, double omega,
                                                            const VelocityParams& params);

/// Unicycle rollout of a constant (v, omega) from `state` for sim_time at sim_dt.
Trajectory rollout(const RobotState& state, double v, double omega, const VelocityParams& params);

/// One frame of obstacle points [m], sorted by distance to a centre (normally the robot) so that
/// clearance() can stop early; the result is exact whatever the centre.
class ObstacleFrame {
 public:
  ObstacleFrame() = default;
  ObstacleFrame(const std::vector<Eigen::Vector2d>& points, const Eigen::Vector2d& centre);
  /// Smallest distance [m] between the trajectory's poses and the points (+inf if none).
  double clearance(const Trajectory& t) const;
  std::size_t size() const { return points_.size(); }
  const std::vector<Eigen::Vector2d>& points() const { return points_; }

 private:
  Eigen::Vector2d centre_ = Eigen::Vector2d::Zero();
  std::vector<Eigen::Vector2d> points_;  ///< ascending distance to centre_
  std::vector<double> distance_;
};

/// Obstacle points with a velocity each [m, m/s], predicted to move at constant velocity.
struct MovingPoints {
  std::vector<Eigen::Vector2d> points;
  std::vector<Eigen::Vector2d> velocities;
};

/// The newest frame's points, each with the velocity of its obstacle: both frames are split
/// into clusters (single linkage, gaps under cluster_gap), and a newest cluster no larger than
/// max_obstacle_size (its bounding-box diagonal) takes the displacement of the nearest older
/// cluster centroid within max_obstacle_speed * age + cluster_gap, divided by `age` [s] (the
/// time between the two frames). Unmatched and larger clusters get zero velocity.
MovingPoints estimateMotion(const std::vector<Eigen::Vector2d>& newest,
                            const std::vector<Eigen::Vector2d>& older, double age,
                            const VelocityParams& params);

/// Smallest distance [m] between pose k of `t` (at time (k + 1) * dt [s]) and every point
/// moved to that time (+inf if none).
double predictedClearance(const Trajectory& t, double dt, const MovingPoints& obstacles);

/// Frames of raw points, newest first, sorted around `centre`.
std::vector<ObstacleFrame> makeObstacleFrames(
    const std::vector<std::vector<Eigen::Vector2d>>& frames, const Eigen::Vector2d& centre);

/// What a critic sees besides the trajectory (core types only, so tests need no node).
struct CriticContext {
  CostMapView map;
  std::vector<Eigen::Vector2d> path;  ///< the least-cost path to the waypoint, [m]
  Eigen::Vector2d waypoint = Eigen::Vector2d::Zero();
  /// Obstacle frames, newest first, points [m] in the grid frame (see makeObstacleFrames()).
  std::vector<ObstacleFrame> obstacles;
  double robot_radius = 0.55;
};

/// Scores one aspect of a trajectory: lower is better, negative means infeasible.
class TrajectoryCritic {
 public:
  explicit TrajectoryCritic(double scale) : scale_(scale) {}
  virtual ~TrajectoryCritic() = default;
  virtual std::string name() const = 0;
  virtual double score(const Trajectory& t, const CriticContext& context) const = 0;
  double scale() const { return scale_; }

 private:
  double scale_;
};

/// Distance [m] from the rollout's end to the waypoint.
class GoalDistanceCritic : public TrajectoryCritic {
 public:
  using TrajectoryCritic::TrajectoryCritic;
  std::string name() const override { return "goal_distance"; }
  double score(const Trajectory& t, const CriticContext& c) const override;
};

/// Distance [m] from the rollout's end to the nearest segment of the least-cost path.
class PathDistanceCritic : public TrajectoryCritic {
 public:
  using TrajectoryCritic::TrajectoryCritic;
  std::string name() const override { return "path_distance"; }
  double score(const Trajectory& t, const CriticContext& c) const override;
};

/// Mean cost-map value (C / 100) under the rollout's poses; infeasible if the robot's footprint
/// (a disc of robot_radius) at any pose covers a lethal cell, or a pose leaves the map.
class TerrainCostCritic : public TrajectoryCritic {
 public:
  using TrajectoryCritic::TrajectoryCritic;
  std::string name() const override { return "terrain_cost"; }
  double score(const Trajectory& t, const CriticContext& c) const override;
};

/// 1 / clearance [1/m] to the newest obstacle frame (0 without obstacles); infeasible if a pose
/// comes closer than robot_radius to a point.
class ObstacleCritic : public TrajectoryCritic {
 public:
  using TrajectoryCritic::TrajectoryCritic;
  std::string name() const override { return "obstacle"; }
  double score(const Trajectory& t, const CriticContext& c) const override;
};

/// Values per (row, frame) of the DWA-RL observation.
constexpr int kObservationFeatures = 5;

/// The DWA-RL observation (Patel et al. 2021), built once here for the planner and the
/// training env: for each sample i and obstacle frame j (newest first), the 5 values
///   (v_i, omega_i, proximity_ij, goal_cost_i / max_i goal_cost, predicted_i),
/// with proximity = min(1, robot_radius / clearance) against frame j (1 when closer than the
/// robot radius, 0 for a missing or empty frame) and goal_cost the weighted non-obstacle critics
/// (an infeasible terrain score counts as 1); rows sorted by the newest frame's total cost
/// (goal_cost + obstacle_scale * obstacle_cost, obstacle_cost = 1 / clearance [1/m], 100 inside
/// the robot radius), ascending, ties by sample index. Deviation: the authors divide the
/// obstacle matrix by its maximum, which hides how close obstacles are whenever one sample
/// collides; proximity keeps that on a fixed scale. A goal column whose maximum is 0 is left at 0.
///
/// predicted_i (our addition, the same in every frame, as v, omega and the goal cost are) is the
/// proximity of sample i rolled out for prediction_time to the newest frame's points moving as
/// estimateMotion() finds between the newest and the oldest frame. Why: a clearance between a
/// whole rollout and a past frame says where an obstacle was, not where it will be when the
/// robot gets there; learners given only the k frames did not anticipate crossing obstacles
/// (models/dwa_rl_card.md).
struct DwaRlObservation {
  int samples = 0;
  int frames = 0;
  std::vector<float> data;     ///< samples x frames x kObservationFeatures, row-major
  std::vector<int> order;      ///< order[row] = index of the sample in that row
  std::vector<char> feasible;  ///< per row (sorted order): every critic >= 0
  std::vector<double> total;   ///< per row: the classic DWA total cost (lower is better)
  float at(int row, int frame, int k) const {
    return data[(row * frames + frame) * kObservationFeatures + k];
  }
};

/// The row the stage executes when a policy picks `row` (sorted order): `row` when it is
/// feasible, else the classic choice (the first feasible row); -1, a stop, when none is feasible.
/// The one safety rule for the planner and the training env: a policy is never trusted with it.
int executedRow(const std::vector<char>& feasible, int row);

/// Picks a row of the observation. Called only with at least one feasible row; must return a
/// feasible row.
class VelocityPolicy {
 public:
  virtual ~VelocityPolicy() = default;
  virtual int choose(const DwaRlObservation& observation) = 0;
  virtual std::string description() const = 0;
};

/// The classic DWA choice: the feasible row of least total cost (the first feasible row).
class ClassicDwaPolicy : public VelocityPolicy {
 public:
  int choose(const DwaRlObservation& observation) override;
  std::string description() const override { return "classic DWA (least total cost)"; }
};

/// Loads a TorchScript module mapping a float32 observation (1, samples, frames, 5) to logits
/// (1, samples); the stage takes the feasible row with the highest logit. Throws
/// terp_costmap_layer::ModelLoadError (missing, corrupt, wrong shapes) naming the file.
std::unique_ptr<VelocityPolicy> loadTorchScriptPolicy(const std::string& path, int samples,
                                                      int frames, int threads = 1);

enum class VelocityStatus {
  kOk,                ///< a feasible sample was chosen
  kNoFeasibleSample,  ///< every sample collides or enters lethal terrain: stop
  kInvalidInput,      ///< see message: stop
};
const char* toString(VelocityStatus status);

struct VelocityCommand {
  VelocityStatus status = VelocityStatus::kInvalidInput;
  std::string message;
  double v = 0, omega = 0;  ///< [m/s, rad/s]; (0, 0) unless kOk
  int sample = -1;          ///< index of the chosen sample in dynamicWindowSamples(), -1 if none
  DwaRlObservation observation;
  std::vector<Trajectory> trajectories;  ///< per sample index
};

/// Generator (dynamic window + rollouts) plus critics plus policy.
/// Call order: construct, then compute() once per control period. Not thread-safe.
class VelocityStage {
 public:
  /// Throws ParameterError for invalid params. A null policy means ClassicDwaPolicy.
  explicit VelocityStage(const VelocityParams& params,
                         std::unique_ptr<VelocityPolicy> policy = nullptr);
  /// Never throws for bad data: returns kInvalidInput with (0, 0).
  VelocityCommand compute(const RobotState& state, const CriticContext& context);
  const VelocityParams& params() const { return params_; }
  const VelocityPolicy& policy() const { return *policy_; }

 private:
  VelocityParams params_;
  std::unique_ptr<VelocityPolicy> policy_;
  GoalDistanceCritic goal_;
  PathDistanceCritic path_;
  TerrainCostCritic terrain_;
  ObstacleCritic obstacle_;
};

}  // namespace terp_local_planner
