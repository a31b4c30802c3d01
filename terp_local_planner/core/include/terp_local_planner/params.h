// Parameters of the TERP local planner core, one struct per component, every field declared once
// in forEachField() with its unit and inclusive range (terp_common/param_fields.h derives setting
// by name, defaults and validation from it); defaults are the in-class initialisers. ROS
// parameters, dynamic_reconfigure and the Python bindings all map onto these structs.
#pragma once

#include <cmath>

#include "terp_common/param_fields.h"

namespace terp_local_planner {

using terp_common::checkRanges;
using terp_common::kUnbounded;
using terp_common::ParameterError;
using terp_common::ParamField;

/// Least-cost waypoint selection on the exploration arc (paper Sec. IV-D, Eq. 13-15).
/// k1, k2 and gamma_explore are not published; the defaults are our choice (docs/planner.md).
struct WaypointParams {
  double gamma_explore = 90.0;   ///< [deg] angle of the arc A1 at the robot, bisected by the goal
  double k1 = 2.0;               ///< [m] Eq. 15 constant term
  double k2 = 50.0;              ///< [m x cost] Eq. 15 gain on 1 / mean(C in the circle)
  double min_radius = 2.0;       ///< [m] clamp of r_explore
  double max_radius = 4.5;       ///< [m] clamp of r_explore; also < r_sense (the map's reach)
  double distance_weight = 1.0;  ///< [cost/m] added to every edge: keeps paths short on flat ground
  double tie_tolerance = 1e-6;   ///< [cost x m] candidates this close to the minimum tie (Eq. 14)
  double inflation_radius = 0.55;  ///< [m] paths keep this clearance from lethal cells
  /// [cost/m] added to a candidate's path cost per metre it leaves to the goal (beyond the
  /// paper, whose Eq. 14 uses that distance only to break ties): 0 = the paper. 5: on validation
  /// episodes the clear lines' arrivals 54 -> 59 of 60 and their normalised length 1.11 -> 0.99
  /// (results/validation/probes/issue22/README.md)
  double progress_weight = 5.0;
  /// [cost/m] of a move at the tilt limit, (tilt / limit)^2 of it below (PathTilt; only where the
  /// map carries its elevation, which also forbids moves beyond the limit); 0 = no cost
  double tilt_weight = 0.0;

  template <class Self, class F>
  static void forEachField(Self& s, F&& f) {
    f(ParamField{"gamma_explore", "deg", 1.0, 180.0, "arc angle A1 (A2 is twice it)"},
      s.gamma_explore);
    f(ParamField{"k1", "m", 0.0, 100.0, "r_explore = k1 + k2 / mean(C) (Eq. 15)"}, s.k1);
    f(ParamField{"k2", "m", 0.0, 1e6, "gain of 1 / mean(C) in Eq. 15"}, s.k2);
    f(ParamField{"min_radius", "m", 0.1, 1000.0, "smallest r_explore"}, s.min_radius);
    f(ParamField{"max_radius", "m", 0.1, 1000.0, "largest r_explore"}, s.max_radius);
    f(ParamField{"distance_weight", "cost/m", 0.0, 1e6, "per-metre edge cost besides C"},
      s.distance_weight);
    f(ParamField{"tie_tolerance", "", 0.0, kUnbounded, "cost difference that counts as a tie"},
      s.tie_tolerance);
    f(ParamField{"inflation_radius", "m", 0.0, 10.0, "clearance of paths from lethal cells"},
      s.inflation_radius);
    f(ParamField{"progress_weight", "cost/m", 0.0, 1e6,
                 "per metre a candidate leaves to the goal, added to its path cost (0 = paper)"},
      s.progress_weight);
    f(ParamField{"tilt_weight", "cost/m", 0.0, 1e6,
                 "per metre of a path move at the tilt limit, (tilt / limit)^2 of it below"},
      s.tilt_weight);
  }
  void validate() const;
};

/// The velocity stage: dynamic window, rollouts, critic weights, obstacle frames and their
/// prediction. Husky defaults from the authors' DWA (docs/planner.md).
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
  /// [m] the prediction compares the rollouts with discs no wider than this that cover an
  /// obstacle's points (MovingPoints::coverWithDiscs()): its work grows with the discs, not with
  /// the laser's hits; the clearance is underestimated by at most this. 0 = every point.
  double obstacle_cover_radius = 0.1;
  /// The prediction follows at most this many discs, those whose paths come nearest the robot
  /// (MovingPoints::keepNearest()): a cycle's prediction work is at most rollouts x poses x this
  /// however cluttered the scene. The frames' clearance still judges every point. 0 = all.
  int max_predicted_discs = 8;
  // Ground hits of a level laser ring (dropGroundHits(); beyond the paper). A ring 0.5 m up hits
  // slopes over ~20 deg within ~1.4 m: those points are ground the cost-map already judges.
  double ground_hit_height = 0.5;      ///< [m] the ring above the robot's ground; 0 = keep all
  double ground_hit_tolerance = 0.15;  ///< [m] E this close below the ring explains a hit
  double ground_max_rise = 0.35;       ///< [m] per cell along the beam: a higher rise is a step
  // Stability along the rollouts (TiltCritic; beyond the paper, docs/planner.md). Judged only
  // where the cost-map view carries the elevation grid.
  double tilt_scale = 0.0;   ///< weight of the mean (tilt / limit)^2 along the rollout
  double max_roll = 30.0;    ///< [deg] |roll| limit (the benchmark's, after the authors)
  double max_pitch = 30.0;   ///< [deg] |pitch| limit (the benchmark's, after the authors)
  double tilt_margin = 5.0;  ///< [deg] rollouts keep this far inside both limits
  double wheelbase = 0.512;  ///< [m] front to rear wheel contact (husky.urdf)
  double track = 0.5708;     ///< [m] left to right wheel contact (husky.urdf)
  /// Judge the tilt on measured ground only, where the view carries the observed mask: a wheel
  /// contact on filled-in cells is completed from the other three, two such contacts leave the
  /// pose unjudged (predictTilt()). With LiDAR maps the fill gives the ground behind a crest the
  /// crest's height, and the check refused poses that were not dangerous
  /// (results/validation/probes/lidar_no_tilt).
  bool tilt_observed_only = true;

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
    f(ParamField{"obstacle_cover_radius", "m", 0.0, 1.0,
                 "the predicted clearance is taken to discs of at most this radius covering the "
                 "obstacle points (fewer comparisons; clearance at most this short); 0 = every "
                 "point"},
      s.obstacle_cover_radius);
    f(ParamField{"max_predicted_discs", "", 0, 10000,
                 "the prediction follows at most this many discs, nearest path first (bounds "
                 "its work per cycle; the newest frame still judges every point); 0 = all"},
      s.max_predicted_discs);
    f(ParamField{"ground_hit_height", "m", 0.0, 5.0,
                 "the laser ring's height above the robot's ground (the Husky's and the "
                 "simulation's: 0.5 m): obstacle points where the ground rises to it without a "
                 "step are dropped (0 = keep every point)"},
      s.ground_hit_height);
    f(ParamField{"ground_hit_tolerance", "m", 0.0, 2.0,
                 "E within this below the ring's height explains a hit as ground"},
      s.ground_hit_tolerance);
    f(ParamField{"ground_max_rise", "m", 0.0, 5.0,
                 "along the beam, a rise between neighbouring cells above this is a step (an "
                 "obstacle), not ground"},
      s.ground_max_rise);
    f(ParamField{"tilt_scale", "", 0.0, 1e6, "weight: mean (tilt / limit)^2 along the rollout"},
      s.tilt_scale);
    f(ParamField{"max_roll", "deg", 1.0, 90.0, "|roll| limit of the robot"}, s.max_roll);
    f(ParamField{"max_pitch", "deg", 1.0, 90.0, "|pitch| limit of the robot"}, s.max_pitch);
    f(ParamField{"tilt_margin", "deg", 0.0, 89.0,
                 "rollouts rolling or pitching beyond the limit minus this are infeasible"},
      s.tilt_margin);
    f(ParamField{"wheelbase", "m", 0.05, 5.0, "front to rear wheel contact"}, s.wheelbase);
    f(ParamField{"track", "m", 0.05, 5.0, "left to right wheel contact"}, s.track);
    f(ParamField{"tilt_observed_only", "", 0, 0,
                 "judge the tilt on measured cells only (where the observed mask is given)"},
      s.tilt_observed_only);
  }
  void validate() const;
  int numSamples() const { return v_samples * omega_samples; }
  /// [rad] the |roll| and |pitch| a rollout or a path move may reach: the limits minus the margin
  double rollLimit() const { return (max_roll - tilt_margin) * M_PI / 180.0; }
  double pitchLimit() const { return (max_pitch - tilt_margin) * M_PI / 180.0; }
};

/// Goal and waypoint handling of LocalPlanner, and its recovery (beyond the paper).
struct LocalPlannerParams {
  double goal_tolerance = 1.0;      ///< [m] goal reached within this distance (paper: 1 m)
  double waypoint_tolerance = 0.5;  ///< [m] re-plan when this close to the waypoint (authors)
  double recovery_window = 5.0;     ///< [s] recover when the robot moved less than ...
  double recovery_progress = 0.3;   ///< [m] ... this far within recovery_window; 0 = never
  double backoff_speed = 0.2;       ///< [m/s] backing off (straight back) and yielding backwards
  // 1.2 m and 100: more hazard arrivals than 0.6 m and 50 on validation episodes
  // (results/validation/probes/issue22/README.md).
  double backoff_distance = 1.2;  ///< [m] how far to back off
  double trap_radius = 1.5;       ///< [m] around a spot recovered from, the path's cost ...
  double trap_cost = 100.0;       ///< [cost] ... is raised by this (C is 0..100)
  int max_traps = 5;              ///< the spots remembered (the oldest is forgotten)
  double yield_clearance = 1.0;   ///< [m] an obstacle predicted this close: get out of its way
  /// [m/s] a command slower than this (turning in place) stands in an obstacle's way as
  /// standing does: it yields too, where a way out is free
  double yield_speed = 0.05;

  template <class Self, class F>
  static void forEachField(Self& s, F&& f) {
    f(ParamField{"goal_tolerance", "m", 0.01, 100.0, "goal reached within this distance"},
      s.goal_tolerance);
    f(ParamField{"waypoint_tolerance", "m", 0.01, 100.0, "re-plan this close to the waypoint"},
      s.waypoint_tolerance);
    f(ParamField{"recovery_window", "s", 0.5, 600.0, "no progress for this long: recover"},
      s.recovery_window);
    f(ParamField{"recovery_progress", "m", 0.0, 100.0,
                 "the progress within recovery_window that is not stuck (0 = never recover)"},
      s.recovery_progress);
    f(ParamField{"backoff_speed", "m/s", 0.01, 5.0, "speed backing off, and yielding backwards"},
      s.backoff_speed);
    f(ParamField{"backoff_distance", "m", 0.0, 10.0, "distance backed off"}, s.backoff_distance);
    f(ParamField{"trap_radius", "m", 0.0, 100.0, "radius of the cost raised at a spot left"},
      s.trap_radius);
    f(ParamField{"trap_cost", "", 0.0, 1e6, "cost added within trap_radius of a spot left"},
      s.trap_cost);
    f(ParamField{"max_traps", "", 0, 1000, "spots left that are remembered"}, s.max_traps);
    f(ParamField{"yield_clearance", "m", 0.0, 10.0,
                 "no sample feasible and a moving obstacle predicted this close to the standing "
                 "robot: move out of its way (backwards at backoff_speed, forwards at max_v), "
                 "or stop and say so where no way out is free (0 = never)"},
      s.yield_clearance);
    f(ParamField{"yield_speed", "m/s", 0.0, 1.0,
                 "the velocity stage's command slower than this (turning in place) yields as "
                 "standing does, where a way out is free (0 = only when nothing is feasible)"},
      s.yield_speed);
  }
  void validate() const { checkRanges(*this); }
};

/// The route over the ground seen so far (route.h; beyond the paper) and how the local planner
/// follows a route or a global plan (LocalPlanner::setPlan).
struct RouteParams {
  double unknown_cost = 30.0;  ///< C of ground never observed, on the 0..100 scale
  /// [cost/m] the route's per-metre edge cost besides C (the waypoint search has its own,
  /// WaypointParams::distance_weight): higher takes a shorter route over dearer ground.
  double route_distance_weight = 1.0;
  double route_period = 1.0;     ///< [s] the route is planned again at least this often
  double route_margin = 10.0;    ///< [m] the route's map: the robot-goal box grown by this
  double local_goal_step = 0.5;  ///< [m] the local goal moves when the plan's moved this far
  /// [m] the local goal lies at most this far along the plan (planLocalGoal()); 0 = where the
  /// plan leaves the map.
  double plan_lookahead = 4.0;
  /// A route planned again replaces the one followed only where it costs less than (1 - this)
  /// times what the one followed costs over the same map (planRoute()); 0 = always replaced.
  double route_hysteresis = 0.0;

  template <class Self, class F>
  static void forEachField(Self& s, F&& f) {
    f(ParamField{"unknown_cost", "", 0.0, 100.0,
                 "cost of ground never observed, for the route (C is 0..100)"},
      s.unknown_cost);
    f(ParamField{"route_distance_weight", "cost/m", 0.0, 1e6,
                 "per-metre edge cost of the route besides C (higher: shorter over dearer ground)"},
      s.route_distance_weight);
    f(ParamField{"route_period", "s", 0.1, 60.0,
                 "the route is planned again this often, and whenever the ground ahead on it "
                 "turns lethal"},
      s.route_period);
    f(ParamField{"route_margin", "m", 0.0, 1000.0,
                 "the route is searched in the box of the robot and the goal grown by this"},
      s.route_margin);
    f(ParamField{"local_goal_step", "m", 0.0, 100.0,
                 "following a plan, the goal moves to the plan's newest local goal when that is "
                 "this far from it (or is the plan's end)"},
      s.local_goal_step);
    f(ParamField{"plan_lookahead", "m", 0.0, 100.0,
                 "following a plan, the local goal is its point this far along from the point "
                 "nearest the robot, if that comes before the map's edge (0 = the edge)"},
      s.plan_lookahead);
    f(ParamField{"route_hysteresis", "", 0.0, 0.9,
                 "a route planned again replaces the one followed only where it costs less than "
                 "(1 - this) times the one followed, over the same map (0 = always)"},
      s.route_hysteresis);
  }
  void validate() const { checkRanges(*this); }
};

/// Everything the planner needs; field names are unique across the structs.
struct PlannerParams {
  LocalPlannerParams planner;
  WaypointParams waypoint;
  VelocityParams velocity;
  RouteParams route;

  template <class Self, class F>
  static void forEachField(Self& s, F&& f) {
    LocalPlannerParams::forEachField(s.planner, f);
    WaypointParams::forEachField(s.waypoint, f);
    VelocityParams::forEachField(s.velocity, f);
    RouteParams::forEachField(s.route, f);
  }
  void validate() const {
    planner.validate();
    waypoint.validate();
    velocity.validate();
    route.validate();
  }
};

}  // namespace terp_local_planner
