// Bindings of the local planner core (terp_local_planner): numpy in, numpy out.
#include <optional>

#include "numpy_convert.h"
#include "terp_costmap_layer/costmap_ros_params.h"
#include "terp_local_planner/laser_scan.h"
#include "terp_local_planner/local_planner.h"
#include "terp_local_planner/planner_map.h"
#include "terp_local_planner/planner_ros_params.h"
#include "terp_local_planner/route.h"
#include "terp_local_planner/waypoint_selector.h"

namespace terp_bindings {

namespace {

terp_local_planner::Cell toCell(const py::sequence& s, const char* name) {
  if (py::len(s) != 2) throw py::value_error(std::string(name) + " must be (row, col)");
  return {s[0].cast<int>(), s[1].cast<int>()};
}

py::array_t<int> cellsToNumpy(const std::vector<terp_local_planner::Cell>& cells) {
  py::array_t<int> out({static_cast<py::ssize_t>(cells.size()), py::ssize_t{2}});
  auto m = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < cells.size(); ++i) {
    m(i, 0) = cells[i].row;
    m(i, 1) = cells[i].col;
  }
  return out;
}

namespace tlp = terp_local_planner;

std::vector<Eigen::Vector2d> toPoints2d(const py::handle& h, const char* name) {
  const py::array a = py::array::ensure(h);
  if (!a) throw py::type_error(std::string(name) + " must be an (N, 2) array");
  requireFloat(a, name);
  if (a.ndim() != 2 || a.shape(1) != 2) {
    throw py::value_error(std::string(name) + " must have shape (N, 2), got " + shapeOf(a));
  }
  const auto f = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  std::vector<Eigen::Vector2d> out(static_cast<std::size_t>(a.shape(0)));
  for (py::ssize_t i = 0; i < a.shape(0); ++i) out[i] = {f.at(i, 0), f.at(i, 1)};
  return out;
}

std::vector<std::vector<Eigen::Vector2d>> toFrames(const py::sequence& frames) {
  std::vector<std::vector<Eigen::Vector2d>> out;
  for (const auto& f : frames) out.push_back(toPoints2d(f, "obstacle frame"));
  return out;
}

tlp::RobotState toState(const py::sequence& s) {
  if (py::len(s) != 5) {
    throw py::value_error("state must be (x, y, yaw, v, omega), got " + std::to_string(py::len(s)) +
                          " values");
  }
  return {s[0].cast<double>(), s[1].cast<double>(), s[2].cast<double>(), s[3].cast<double>(),
          s[4].cast<double>()};
}

Eigen::Vector2d toVec2(const py::sequence& s, const char* name) {
  if (py::len(s) != 2) throw py::value_error(std::string(name) + " must be (x, y)");
  return {s[0].cast<double>(), s[1].cast<double>()};
}

py::array_t<double> pointsToNumpy(const std::vector<Eigen::Vector2d>& points) {
  py::array_t<double> out({static_cast<py::ssize_t>(points.size()), py::ssize_t{2}});
  auto m = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < points.size(); ++i) {
    m(i, 0) = points[i].x();
    m(i, 1) = points[i].y();
  }
  return out;
}

// The planner's map from numpy arrays, through makePlannerMap() as every other input of the
// planner (the ROS nodes' TerrainFrame, the move_base plugin's): the same checks everywhere.
tlp::PlannerMap plannerMap(const py::array& c, const py::array& l, const tlp::CellMapping& m,
                           const py::object& e, const py::object& o) {
  Grid cost = toGrid(c, "cost", false);
  MaskGrid lethal = toMask(l, "lethal", cost.rows(), cost.cols());
  std::optional<Grid> elevation;
  std::optional<MaskGrid> observed;
  if (!e.is_none()) elevation = toGrid(e.cast<py::array>(), "elevation", false);
  if (!o.is_none()) observed = toMask(o.cast<py::array>(), "observed", cost.rows(), cost.cols());
  return tlp::makePlannerMap(std::move(cost), std::move(lethal), m, std::move(elevation),
                             std::move(observed));
}

std::unique_ptr<tlp::VelocityPolicy> makePolicy(const py::object& policy,
                                                const tlp::VelocityParams& p) {
  if (policy.is_none()) return nullptr;
  return tlp::loadTorchScriptPolicy(py::str(policy).cast<std::string>(), p.numSamples(),
                                    p.obstacle_frames);
}

py::dict commandToDict(const tlp::VelocityCommand& c) {
  py::dict d;
  d["status"] = tlp::toString(c.status);
  d["message"] = c.message;
  d["v"] = c.v;
  d["omega"] = c.omega;
  d["sample"] = c.sample;
  const auto& o = c.observation;
  py::array_t<float> obs({static_cast<py::ssize_t>(o.samples), static_cast<py::ssize_t>(o.frames),
                          py::ssize_t{tlp::kObservationFeatures}});
  if (!o.data.empty())
    std::memcpy(obs.mutable_data(), o.data.data(), o.data.size() * sizeof(float));
  d["observation"] = obs;
  d["order"] = vectorToNumpy(o.order);
  static_assert(sizeof(bool) == sizeof(char), "feasible flags are copied byte for byte");
  d["feasible"] = toNumpy1d(reinterpret_cast<const bool*>(o.feasible.data()), o.feasible.size());
  d["total"] = vectorToNumpy(o.total);
  py::array_t<double> traj(
      {static_cast<py::ssize_t>(c.trajectories.size()),
       static_cast<py::ssize_t>(c.trajectories.empty() ? 0 : c.trajectories[0].poses.size()),
       py::ssize_t{3}});
  auto t = traj.mutable_unchecked<3>();
  py::array_t<double> samples({static_cast<py::ssize_t>(c.trajectories.size()), py::ssize_t{2}});
  auto s = samples.mutable_unchecked<2>();
  for (std::size_t i = 0; i < c.trajectories.size(); ++i) {
    s(i, 0) = c.trajectories[i].v;
    s(i, 1) = c.trajectories[i].omega;
    for (std::size_t k = 0; k < c.trajectories[i].poses.size(); ++k) {
      for (int j = 0; j < 3; ++j) t(i, k, j) = c.trajectories[i].poses[k](j);
    }
  }
  d["trajectories"] = traj;
  d["samples"] = samples;
  return d;
}

// What a planned route says of itself (planRoute's result and RouteTracker.last).
py::dict routeSummary(const tlp::Route& r) {
  py::dict d;
  d["ok"] = r.ok;
  d["reaches_goal"] = r.reaches_goal;
  d["message"] = r.message;
  d["cost"] = r.cost;
  d["kept"] = r.kept;
  return d;
}

}  // namespace

void bindPlanner(py::module_& m) {
  // ---- planner core: least-cost waypoints ---------------------------------------------------
  m.def(
      "grid_dijkstra",
      [](const py::array& cost, const py::array& lethal, const py::sequence& source,
         double resolution, double distance_weight) {
        const Grid c = toGrid(cost, "cost", false);
        const MaskGrid l = toMask(lethal, "lethal", c.rows(), c.cols());
        const auto cell = toCell(source, "source");
        terp_local_planner::DijkstraResult d;
        {
          py::gil_scoped_release release;
          d = terp_local_planner::gridDijkstra(c, l, cell, resolution, distance_weight);
        }
        py::array_t<double> out({d.cost.rows(), d.cost.cols()});
        auto o = out.mutable_unchecked<2>();
        for (Eigen::Index r = 0; r < d.cost.rows(); ++r) {
          for (Eigen::Index k = 0; k < d.cost.cols(); ++k) o(r, k) = d.cost(r, k);
        }
        return out;
      },
      py::arg("cost"), py::arg("lethal"), py::arg("source"), py::arg("resolution"),
      py::arg("distance_weight"),
      "Cumulative Dijkstra cost [cost x m] from source (row, col) over the 8-connected grid; "
      "inf where unreachable. Edge cost: step * (mean C of the two cells + distance_weight).");
  m.def(
      "select_waypoint",
      [](const py::array& cost, const py::array& lethal, double resolution,
         const py::sequence& robot, const py::sequence& goal, const py::dict& params) {
        const Grid c = toGrid(cost, "cost", false);
        const MaskGrid l = toMask(lethal, "lethal", c.rows(), c.cols());
        const auto robot_cell = toCell(robot, "robot");
        if (py::len(goal) != 2) throw py::value_error("goal must be (row, col)");
        const Eigen::Vector2d g(goal[0].cast<double>(), goal[1].cast<double>());
        const auto p = paramsFromDict<terp_local_planner::WaypointParams>(params);
        terp_local_planner::WaypointResult w;
        {
          py::gil_scoped_release release;
          w = terp_local_planner::selectWaypoint(c, l, resolution, robot_cell, g, p);
        }
        py::dict d;
        d["status"] = terp_local_planner::toString(w.status);
        d["ok"] = w.ok();
        d["message"] = w.message;
        d["waypoint"] = py::make_tuple(w.waypoint.row, w.waypoint.col);
        d["path_cost"] = w.path_cost;
        d["path"] = cellsToNumpy(w.path);
        d["candidates"] = cellsToNumpy(w.candidates);
        d["r_explore"] = w.r_explore;
        d["mean_cost"] = w.mean_cost;
        return d;
      },
      py::arg("cost"), py::arg("lethal"), py::arg("resolution"), py::arg("robot"), py::arg("goal"),
      py::arg("params") = py::dict(),
      "Least-cost waypoint on the exploration arc (Eq. 13-15). robot: (row, col); goal: "
      "fractional (row, col), may lie outside the grid. Returns a dict with status "
      "(arc, widened_arc, rear_arc, goal, no_safe_waypoint, invalid_input), waypoint, path (k x "
      "2), "
      "candidates (m x 2), path_cost, r_explore, mean_cost, message.");

  // ---- planner core: velocity stage and local planner ---------------------------------------
  py::class_<tlp::CellMapping>(m, "CellMapping",
                               "Where cost-map cells lie in the planning frame: cell (r, c) is "
                               "centred at origin + r * row_step + c * col_step [m].")
      .def_static("heading_aligned", &tlp::CellMapping::headingAligned, py::arg("n"),
                  py::arg("resolution"), py::arg("x") = 0.0, py::arg("y") = 0.0,
                  py::arg("yaw") = 0.0, "TERP's robot-centred grid of a robot at (x, y, yaw).")
      .def_static("world_aligned", &tlp::CellMapping::worldAligned, py::arg("origin_x"),
                  py::arg("origin_y"), py::arg("resolution"), "A costmap_2d-style grid.")
      .def("cell_of",
           [](const tlp::CellMapping& self, const py::sequence& p) {
             const auto c = self.cellOf(toVec2(p, "point"));
             return py::make_tuple(c.row, c.col);
           })
      .def(
          "cell_coordinates",
          [](const tlp::CellMapping& self, const py::sequence& p) {
            const Eigen::Vector2d c = self.cellCoordinates(toVec2(p, "point"));
            return py::make_tuple(c.x(), c.y());
          },
          "Fractional (row, col) of a point; it may lie outside the grid.")
      .def("centre_of",
           [](const tlp::CellMapping& self, int row, int col) {
             const Eigen::Vector2d p = self.centreOf({row, col});
             return py::make_tuple(p.x(), p.y());
           })
      .def(
          "centres",
          [](const tlp::CellMapping& self, int rows, int cols) {
            if (rows < 0 || cols < 0) throw py::value_error("rows and cols must be >= 0");
            py::array_t<double> out({py::ssize_t{rows}, py::ssize_t{cols}, py::ssize_t{2}});
            auto o = out.mutable_unchecked<3>();
            for (int r = 0; r < rows; ++r) {
              for (int c = 0; c < cols; ++c) {
                const Eigen::Vector2d p = self.centreOf({r, c});
                o(r, c, 0) = p.x();
                o(r, c, 1) = p.y();
              }
            }
            return out;
          },
          py::arg("rows"), py::arg("cols"),
          "(rows, cols, 2): the centre [m] of every cell of a rows x cols grid.");

  m.def(
      "best_feasible_row",
      [](const py::array_t<float, py::array::c_style | py::array::forcecast>& logits,
         const py::array_t<bool, py::array::c_style | py::array::forcecast>& feasible) {
        if (logits.ndim() != 1 || feasible.ndim() != 1 || logits.shape(0) != feasible.shape(0)) {
          throw py::value_error("logits and feasible must be 1-D of one length, got " +
                                shapeOf(logits) + " and " + shapeOf(feasible));
        }
        const std::vector<float> l(logits.data(), logits.data() + logits.shape(0));
        const std::vector<char> f(feasible.data(), feasible.data() + feasible.shape(0));
        return tlp::bestFeasibleRow(l, f);
      },
      py::arg("logits"), py::arg("feasible"),
      "The deployed decision rule of a learnt velocity policy: the feasible row (sorted order) "
      "with the highest logit; -1 when none is feasible.");
  m.def(
      "executed_row",
      [](const py::array_t<bool, py::array::c_style | py::array::forcecast>& feasible, int row) {
        if (feasible.ndim() != 1) throw py::value_error("feasible must be 1-D");
        const bool* f = feasible.data();
        const std::vector<char> flags(f, f + feasible.shape(0));
        return tlp::executedRow(flags, row);
      },
      py::arg("feasible"), py::arg("row"),
      "The row the velocity stage executes when a policy picks `row` (sorted order): `row` when "
      "feasible, else the classic choice; -1 (stop) when no row is feasible.");

  m.def(
      "laser_scan_points",
      [](const py::array_t<float, py::array::c_style | py::array::forcecast>& ranges,
         double angle_min, double angle_increment, double range_min, double range_max,
         const py::array& position, const py::array& rotation, double max_range) {
        if (ranges.ndim() != 1) throw py::value_error("ranges must be 1-D, got " + shapeOf(ranges));
        tlp::PlanarScan scan;
        scan.angle_min = angle_min;
        scan.angle_increment = angle_increment;
        scan.range_min = range_min;
        scan.range_max = range_max;
        const std::vector<float> r(ranges.data(), ranges.data() + ranges.shape(0));
        return pointsToNumpy(
            tlp::planarScanPoints(scan, r, toIsometry(position, rotation, "scan pose"), max_range));
      },
      py::arg("ranges"), py::arg("angle_min"), py::arg("angle_increment"), py::arg("range_min"),
      py::arg("range_max"), py::arg("position"), py::arg("rotation"), py::arg("max_range"),
      "(N, 2) hit points [m] of a planar scan whose frame sits at `position` (3,) with "
      "`rotation` (3, 3) in the planning frame: what the ROS adapters make of a LaserScan "
      "(ranges are rounded to float32 as it carries them; inf or NaN is no return).");

  m.def(
      "estimate_motion",
      [](const py::object& newest, const py::object& older, double age, const py::dict& params) {
        const auto p = paramsFromDict<tlp::VelocityParams>(params);
        const auto m =
            tlp::estimateMotion(toPoints2d(newest, "newest"), toPoints2d(older, "older"), age, p);
        py::array_t<double> out({static_cast<py::ssize_t>(m.velocities.size()), py::ssize_t{2}});
        auto o = out.mutable_unchecked<2>();
        for (std::size_t i = 0; i < m.velocities.size(); ++i) {
          o(i, 0) = m.velocities[i].x();
          o(i, 1) = m.velocities[i].y();
        }
        return out;
      },
      py::arg("newest"), py::arg("older"), py::arg("age"), py::arg("params") = py::dict(),
      "(N, 2) velocities [m/s] of the newest frame's (N, 2) points, from the clusters matched "
      "in a frame `age` [s] older (the velocity stage's obstacle prediction).");

  m.def(
      "dynamic_window_samples",
      [](double v, double omega, const py::dict& params) {
        const auto p = paramsFromDict<tlp::VelocityParams>(params);
        const auto s = tlp::dynamicWindowSamples(v, omega, p);
        py::array_t<double> out({static_cast<py::ssize_t>(s.size()), py::ssize_t{2}});
        auto o = out.mutable_unchecked<2>();
        for (std::size_t i = 0; i < s.size(); ++i) {
          o(i, 0) = s[i].first;
          o(i, 1) = s[i].second;
        }
        return out;
      },
      py::arg("v"), py::arg("omega"), py::arg("params") = py::dict(),
      "The (v, omega) samples of the dynamic window, K_v x K_omega rows, v major.");

  m.attr("OBSERVATION_FEATURES") = tlp::kObservationFeatures;

  py::class_<tlp::VelocityStage>(m, "VelocityStage",
                                 "DWA-RL velocity stage: dynamic window, critics, observation, "
                                 "policy (classic DWA when policy is None).")
      .def(py::init([](const py::dict& params, const py::object& policy) {
             const auto p = paramsFromDict<tlp::VelocityParams>(params);
             return std::make_unique<tlp::VelocityStage>(p, makePolicy(policy, p));
           }),
           py::arg("params") = py::dict(), py::arg("policy") = py::none())
      .def(
          "compute",
          [](tlp::VelocityStage& self, const py::sequence& state, const py::array& cost,
             const py::array& lethal, const tlp::CellMapping& mapping, const py::sequence& waypoint,
             const py::object& path, const py::sequence& obstacles, const py::object& elevation,
             const py::object& observed) {
            const tlp::PlannerMap map = plannerMap(cost, lethal, mapping, elevation, observed);
            tlp::CriticContext c;
            c.map = map.view();
            c.waypoint = toVec2(waypoint, "waypoint");
            if (!path.is_none()) c.path = toPoints2d(path, "path");
            const tlp::RobotState s = toState(state);
            c.obstacles = tlp::makeObstacleFrames(toFrames(obstacles), {s.x, s.y});
            c.robot_radius = self.params().robot_radius;
            tlp::VelocityCommand cmd;
            {
              py::gil_scoped_release release;
              cmd = self.compute(s, c);
            }
            return commandToDict(cmd);
          },
          py::arg("state"), py::arg("cost"), py::arg("lethal"), py::arg("mapping"),
          py::arg("waypoint"), py::arg("path") = py::none(), py::arg("obstacles") = py::list(),
          py::arg("elevation") = py::none(), py::arg("observed") = py::none(),
          "state: (x, y, yaw, v, omega); obstacles: (N, 2) point frames, newest first; elevation: "
          "E [m] of the cost-map's cells for the tilt critic (None: not judged); observed: where "
          "E was measured (None: everywhere). Returns "
          "status, v, omega, sample, observation (S, K, 5), order, feasible, total, samples, "
          "trajectories (S, steps, 3).")
      .def_property_readonly("policy_description", [](const tlp::VelocityStage& self) {
        return self.policy().description();
      });

  py::class_<tlp::LocalPlanner>(m, "LocalPlanner",
                                "TERP local planner: least-cost waypoint + DWA-RL velocities.")
      .def(py::init([](const py::dict& params, const py::object& policy) {
             const auto p = paramsFromDict<tlp::PlannerParams>(params);
             return std::make_unique<tlp::LocalPlanner>(p, makePolicy(policy, p.velocity));
           }),
           py::arg("params") = py::dict(), py::arg("policy") = py::none())
      .def("set_goal",
           [](tlp::LocalPlanner& self, const py::sequence& g) { self.setGoal(toVec2(g, "goal")); })
      .def("clear_goal", &tlp::LocalPlanner::clearGoal)
      .def(
          "set_plan",
          [](tlp::LocalPlanner& self, const py::object& plan) {
            self.setPlan(toPoints2d(plan, "plan"));
          },
          py::arg("plan"),
          "Follows a plan (N x 2) [m]: a global plan or a route (LocalPlanner::setPlan); an "
          "empty one clears the goal.")
      .def_property_readonly(
          "plan", [](const tlp::LocalPlanner& self) { return pointsToNumpy(self.plan()); })
      .def(
          "compute_velocity",
          [](tlp::LocalPlanner& self, const py::array& cost, const py::array& lethal,
             const tlp::CellMapping& mapping, long map_version, const py::sequence& state,
             const py::sequence& obstacles, const py::object& elevation,
             const py::object& observed) {
            const tlp::PlannerMap map = plannerMap(cost, lethal, mapping, elevation, observed);
            const tlp::RobotState s = toState(state);
            const auto frames = toFrames(obstacles);
            tlp::PlannerOutput out;
            {
              py::gil_scoped_release release;
              out = self.computeVelocity(map.view(), map_version, s, frames);
            }
            py::dict d;
            d["status"] = tlp::toString(out.status);
            d["message"] = out.message;
            d["v"] = out.v;
            d["omega"] = out.omega;
            d["replanned"] = out.replanned;
            d["waypoint_status"] = tlp::toString(out.waypoint.status);
            d["waypoint"] =
                self.waypoint()
                    ? py::object(py::make_tuple(self.waypoint()->x(), self.waypoint()->y()))
                    : py::object(py::none());
            d["path"] = pointsToNumpy(self.path());
            d["r_explore"] = out.waypoint.r_explore;
            d["ground_hits"] = out.ground_hits;
            d["work"] = out.work();
            d["pose_point_pairs"] = out.velocity.pose_point_pairs;
            return d;
          },
          py::arg("cost"), py::arg("lethal"), py::arg("mapping"), py::arg("map_version"),
          py::arg("state"), py::arg("obstacles") = py::list(), py::arg("elevation") = py::none(),
          py::arg("observed") = py::none(),
          "One control cycle. state: (x, y, yaw, v, omega) in the mapping's frame; elevation: E "
          "[m] of the cost-map's cells for the tilt critic (None: not judged); observed: where E "
          "was measured (None: everywhere; the tilt is judged on measured ground only, "
          "tilt_observed_only).")
      .def("goal_reached", [](const tlp::LocalPlanner& self, const py::sequence& state) {
        return self.goalReached(toState(state));
      });

  m.def(
      "plan_route",
      [](const py::array& cost, const py::array& lethal, const tlp::CellMapping& mapping,
         const py::sequence& robot, const py::sequence& goal, const py::dict& params,
         const py::object& elevation, const py::object& observed, bool tilt,
         const py::object& current) {
        const tlp::PlannerMap map = plannerMap(cost, lethal, mapping, elevation, observed);
        const auto p = paramsFromDict<tlp::PlannerParams>(params);
        const Eigen::Vector2d from = toVec2(robot, "robot"), to = toVec2(goal, "goal");
        const std::vector<Eigen::Vector2d> followed =
            current.is_none() ? std::vector<Eigen::Vector2d>{} : toPoints2d(current, "current");
        tlp::CostMapView view = map.view();
        if (!tilt) view.elevation = nullptr;  // observed still marks the unknown ground
        tlp::Route r;
        {
          py::gil_scoped_release release;
          r = tlp::planRoute(view, from, to, p, followed);
        }
        py::dict d = routeSummary(r);
        d["points"] = pointsToNumpy(r.points);
        d["cells_settled"] = r.cells_settled;
        return d;
      },
      py::arg("cost"), py::arg("lethal"), py::arg("mapping"), py::arg("robot"), py::arg("goal"),
      py::arg("params") = py::dict(), py::arg("elevation") = py::none(),
      py::arg("observed") = py::none(), py::arg("tilt") = true, py::arg("current") = py::none(),
      "The route (planRoute) from robot to goal (x, y) [m] over a map of the ground seen, e.g. "
      "TerrainCostmap.memory_window(): cost where observed, unknown_cost where not, lethal "
      "cells grown by inflation_radius, and, with `tilt`, the tilt edge cost over the given "
      "elevation; `current` (N x 2, ending at the goal): the route followed, kept unless the new "
      "one is cheaper by route_hysteresis. A dict: ok, reaches_goal, message, points (N x 2) "
      "[m], cost, cells_settled, kept.");
  py::class_<tlp::RouteTracker>(
      m, "RouteTracker",
      "The route of one drive (RouteTracker): planned again every route_period, at once for a "
      "new goal, and when the ground ahead on it turns blocked; what the TERP global planner "
      "keeps inside move_base.")
      .def(py::init([](const py::dict& params) {
             return tlp::RouteTracker(paramsFromDict<tlp::PlannerParams>(params));
           }),
           py::arg("params") = py::dict())
      .def("reset", &tlp::RouteTracker::reset)
      .def(
          "update",
          [](tlp::RouteTracker& self, const py::array& cost, const py::array& lethal,
             const tlp::CellMapping& mapping, const py::sequence& robot, const py::sequence& goal,
             double t, const py::object& elevation, const py::object& observed,
             bool tilt) -> py::object {
            const tlp::PlannerMap map = plannerMap(cost, lethal, mapping, elevation, observed);
            tlp::CostMapView view = map.view();
            if (!tilt) view.elevation = nullptr;  // observed still marks the unknown ground
            const Eigen::Vector2d from = toVec2(robot, "robot"), to = toVec2(goal, "goal");
            std::vector<Eigen::Vector2d> follow;
            {
              py::gil_scoped_release release;
              follow = self.update(view, from, to, t);
            }
            return follow.empty() ? py::object(py::none()) : py::object(pointsToNumpy(follow));
          },
          py::arg("cost"), py::arg("lethal"), py::arg("mapping"), py::arg("robot"), py::arg("goal"),
          py::arg("t"), py::arg("elevation") = py::none(), py::arg("observed") = py::none(),
          py::arg("tilt") = true,
          "What to follow (N x 2) [m] at time t [s], or None while no route could be planned.")
      .def_property_readonly(
          "last", [](const tlp::RouteTracker& self) { return routeSummary(self.last()); },
          "The newest planned route: ok, reaches_goal, message, cost, kept.")
      .def_property_readonly("routes", &tlp::RouteTracker::routes)
      .def_property_readonly("planned", &tlp::RouteTracker::planned);
  m.def(
      "route_box",
      [](const py::sequence& robot, const py::sequence& goal, const py::dict& params) {
        const auto p = paramsFromDict<tlp::PlannerParams>(params);
        const Eigen::AlignedBox2d b =
            tlp::routeBox(toVec2(robot, "robot"), toVec2(goal, "goal"), p.route);
        return py::make_tuple(b.min().x(), b.min().y(), b.max().x(), b.max().y());
      },
      py::arg("robot"), py::arg("goal"), py::arg("params") = py::dict(),
      "(x_min, y_min, x_max, y_max) [m]: the box the route is searched in (routeBox), the box "
      "of the robot and the goal grown by route_margin.");
  m.def(
      "plan_local_goal",
      [](const py::object& plan, const py::sequence& robot, const tlp::CellMapping& mapping,
         int rows, int cols, double lookahead) -> py::object {
        const Grid cells = Grid::Zero(std::max(rows, 0), std::max(cols, 0));
        tlp::CostMapView view;
        view.cost = &cells;
        view.mapping = mapping;
        const auto g =
            tlp::planLocalGoal(toPoints2d(plan, "plan"), toVec2(robot, "robot"), view, lookahead);
        return g ? py::object(py::make_tuple(g->x(), g->y())) : py::object(py::none());
      },
      py::arg("plan"), py::arg("robot"), py::arg("mapping"), py::arg("rows"), py::arg("cols"),
      py::arg("lookahead") = 0.0,
      "The goal (x, y) a plan gives a planner whose map is rows x cols cells placed by mapping "
      "(planLocalGoal): its first point beyond the map, or `lookahead` [m] along it (> 0), from "
      "the point nearest the robot on, or "
      "its end; None for an empty plan.");
  m.def(
      "route_blocked",
      [](const py::object& points, const py::array& cost, const py::array& lethal,
         const tlp::CellMapping& mapping, const py::sequence& robot, const py::dict& params) {
        tlp::Route r;
        r.points = toPoints2d(points, "points");
        r.ok = !r.points.empty();
        const tlp::PlannerMap map = plannerMap(cost, lethal, mapping, py::none(), py::none());
        return tlp::routeBlocked(r, map.view(), toVec2(robot, "robot"),
                                 paramsFromDict<tlp::PlannerParams>(params));
      },
      py::arg("points"), py::arg("cost"), py::arg("lethal"), py::arg("mapping"), py::arg("robot"),
      py::arg("params") = py::dict(),
      "Whether the route's points ahead of the robot cross a cell the map now blocks "
      "(routeBlocked).");
  m.def(
      "planner_param_fields", [] { return fieldsToList<tlp::PlannerParams>(); },
      "Every local-planner parameter (planner, waypoint, velocity): name, unit, range, default.");
  m.def(
      "ros_param_fields",
      [] {
        py::dict d;
        d["costmap"] = fieldsToList<terp_costmap_layer::CostmapRosParams>();
        d["planner"] = fieldsToList<tlp::PlannerRosParams>();
        d["global_planner"] = fieldsToList<tlp::GlobalPlannerRosParams>();
        return d;
      },
      "The ROS side's own parameters (the nodes, the layer, the planner plugin), besides the "
      "cores': {\"costmap\": CostmapRosParams' fields, \"planner\": PlannerRosParams', "
      "\"global_planner\": GlobalPlannerRosParams'}.");
}

}  // namespace terp_bindings
