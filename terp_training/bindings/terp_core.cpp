// pybind11 bindings of the TERP C++ cores: numpy in, numpy out. This module is the only door
// between Python and the algorithms, so training, evaluation and the robot run the same code.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>
#include <string>

#include "terp_costmap_layer/attention_model.h"
#include "terp_costmap_layer/cost_map.h"
#include "terp_costmap_layer/scan_simulator.h"
#include "terp_costmap_layer/terrain_costmap.h"
#include "terp_costmap_layer/terrain_features.h"
#include "terp_local_planner/local_planner.h"
#include "terp_local_planner/waypoint_selector.h"

namespace py = pybind11;
using namespace terp_costmap_layer;

namespace {

// ---- numpy <-> Eigen, with errors that say what was expected -------------------------------

std::string dtypeName(const py::array& a) {
  return py::str(a.dtype()).cast<std::string>();
}

std::string shapeOf(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

void requireFloat(const py::array& a, const char* name) {
  if (!py::isinstance<py::array_t<float>>(a) && !py::isinstance<py::array_t<double>>(a)) {
    throw py::type_error(std::string(name) + " must be a float32 or float64 array, got dtype " +
                         dtypeName(a));
  }
}

Grid toGrid(const py::array& a, const char* name, bool square = true) {
  requireFloat(a, name);
  if (a.ndim() != 2 || (square && a.shape(0) != a.shape(1))) {
    throw py::value_error(std::string(name) + " must be a 2-D " + (square ? "n x n " : "") +
                          "array, got shape " + shapeOf(a));
  }
  const auto f = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(a);
  return Eigen::Map<const Grid>(f.data(), a.shape(0), a.shape(1));
}

MaskGrid toMask(const py::array& a, const char* name, Eigen::Index rows, Eigen::Index cols) {
  if (!py::isinstance<py::array_t<bool>>(a)) {
    throw py::type_error(std::string(name) + " must be a bool array, got dtype " + dtypeName(a));
  }
  if (a.ndim() != 2 || a.shape(0) != rows || a.shape(1) != cols) {
    throw py::value_error(std::string(name) + " must have shape (" + std::to_string(rows) + ", " +
                          std::to_string(cols) + "), got " + shapeOf(a));
  }
  const auto b = py::array_t<bool, py::array::c_style>::ensure(a);
  return Eigen::Map<const MaskGrid>(b.data(), rows, cols);
}

PointMatrix toPoints(const py::array& a) {
  requireFloat(a, "points");
  if (a.ndim() != 2 || a.shape(1) != 3) {
    throw py::value_error("points must have shape (N, 3), got " + shapeOf(a));
  }
  const auto f = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(a);
  return Eigen::Map<const PointMatrix>(f.data(), a.shape(0), 3);
}

template <class Scalar, class Matrix>
py::array_t<Scalar> toNumpy(const Matrix& m) {
  py::array_t<Scalar> out({m.rows(), m.cols()});
  std::memcpy(out.mutable_data(), m.data(), sizeof(Scalar) * static_cast<std::size_t>(m.size()));
  return out;
}

template <class T>
py::array_t<T> vectorToNumpy(const std::vector<T>& v) {
  // An explicit shape: pybind11 2.10's array_t(count, ptr) constructor leaves a zero stride.
  py::array_t<T> out(py::array::ShapeContainer{static_cast<py::ssize_t>(v.size())});
  if (!v.empty()) std::memcpy(out.mutable_data(), v.data(), sizeof(T) * v.size());
  return out;
}

py::array_t<float> toNumpy(const Eigen::VectorXf& v) {
  // An explicit shape: pybind11 2.10's array_t(count) constructor leaves a zero stride.
  py::array_t<float> out(py::array::ShapeContainer{static_cast<py::ssize_t>(v.size())});
  std::memcpy(out.mutable_data(), v.data(), sizeof(float) * static_cast<std::size_t>(v.size()));
  return out;
}

RobotPose toPose(const py::sequence& s) {
  if (py::len(s) != 4) {
    throw py::value_error("pose must be (x, y, z, yaw) in metres and radians, got " +
                          std::to_string(py::len(s)) + " values");
  }
  return RobotPose{s[0].cast<double>(), s[1].cast<double>(), s[2].cast<double>(),
                   s[3].cast<double>()};
}

// ---- parameters: dict <-> Params ------------------------------------------------------------

ParamValue toParamValue(const std::string& key, const py::handle& v) {
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>();
  if (py::isinstance<py::int_>(v)) return v.cast<long>();
  if (py::isinstance<py::float_>(v)) return v.cast<double>();
  if (py::isinstance<py::str>(v)) return v.cast<std::string>();
  if (py::hasattr(v, "__fspath__")) return py::str(v.attr("__fspath__")()).cast<std::string>();
  throw ParameterError("parameter '" + key + "': unsupported value type " +
                       py::str(py::type::of(v)).cast<std::string>());
}

template <class P>
P paramsFromDict(const py::dict& d) {
  P p;
  ParamMap values;
  for (const auto& [k, v] : d) {
    const std::string key = py::str(k);
    values[key] = toParamValue(key, v);
  }
  applyParams(p, values);
  p.validate();
  return p;
}

template <class P>
py::dict paramsToDict(const P& p) {
  py::dict d;
  for (const auto& [k, v] : toParamMap(p)) {
    std::visit([&](const auto& x) { d[py::str(k)] = x; }, v);
  }
  return d;
}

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

// Keeps the numpy-backed grids alive for as long as a CostMapView points at them.
struct MapArrays {
  Grid cost;
  MaskGrid lethal;
  MapArrays(const py::array& c, const py::array& l)
      : cost(toGrid(c, "cost", false)), lethal(toMask(l, "lethal", cost.rows(), cost.cols())) {}
  tlp::CostMapView view(const tlp::CellMapping& m) const { return {&cost, &lethal, m}; }
};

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
  py::array_t<float> obs(
      {static_cast<py::ssize_t>(o.samples), static_cast<py::ssize_t>(o.frames), py::ssize_t{4}});
  if (!o.data.empty())
    std::memcpy(obs.mutable_data(), o.data.data(), o.data.size() * sizeof(float));
  d["observation"] = obs;
  d["order"] = vectorToNumpy(o.order);
  py::array_t<bool> feasible(
      py::array::ShapeContainer{static_cast<py::ssize_t>(o.feasible.size())});
  if (!o.feasible.empty())
    std::memcpy(feasible.mutable_data(), o.feasible.data(), o.feasible.size());
  d["feasible"] = feasible;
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

template <class P>
py::list fieldsToList() {
  py::list out;
  const py::dict defaults = paramsToDict(P{});
  for (const ParamField& f : paramFields<P>()) {
    py::dict d;
    d["name"] = f.name;
    d["unit"] = f.unit;
    d["min"] = f.min;
    d["max"] = f.max;
    d["doc"] = f.doc;
    d["default"] = defaults[f.name];
    out.append(d);
  }
  return out;
}

py::dict statsToDict(const InsertStats& s) {
  py::dict d;
  d["input_points"] = s.input_points;
  d["non_finite"] = s.non_finite;
  d["out_of_limits"] = s.out_of_limits;
  d["self_filtered"] = s.self_filtered;
  d["after_voxel_filter"] = s.after_voxel_filter;
  d["voxels_updated"] = s.voxels_updated;
  d["filter_ms"] = s.filter_ms;
  d["insert_ms"] = s.insert_ms;
  return d;
}

py::dict timingsToDict(const StageTimings& t) {
  py::dict d;
  d["filter_ms"] = t.filter_ms;
  d["insert_ms"] = t.insert_ms;
  d["extract_ms"] = t.extract_ms;
  d["fill_ms"] = t.fill_ms;
  d["features_ms"] = t.features_ms;
  d["attention_ms"] = t.attention_ms;
  d["cost_ms"] = t.cost_ms;
  d["total_ms"] = t.total();
  return d;
}

}  // namespace

PYBIND11_MODULE(_terp_core, m) {
  m.doc() =
      "TERP C++ cores (cost-map). Grids are n x n, row-major, robot at cell (n/2, n/2), "
      "row index decreasing straight ahead and column index decreasing to the left.";

  py::register_exception<ParameterError>(m, "ParameterError", PyExc_ValueError);
  py::register_exception<ModelLoadError>(m, "ModelLoadError", PyExc_RuntimeError);

  m.def("torchscript_supported", &torchScriptSupported,
        "Whether this build links libtorch and can load TorchScript attention models.");

  m.def(
      "param_fields", [] { return fieldsToList<TerrainCostmapParams>(); },
      "Every cost-map parameter: name, unit, inclusive range, documentation and default.");

  // ---- single operations -------------------------------------------------------------------
  m.def(
      "normalized_elevation",
      [](const py::array& e, double clearance) {
        return toNumpy<float>(normalizedElevation(toGrid(e, "elevation"), clearance));
      },
      py::arg("elevation"), py::arg("ground_clearance"),
      "E_N of paper Eq. 3 [m] for E [m] relative to the robot and ground clearance c [m].");
  m.def(
      "elevation_gradient",
      [](const py::array& e, double res) {
        return toNumpy<float>(elevationGradient(toGrid(e, "elevation"), res));
      },
      py::arg("elevation"), py::arg("resolution"),
      "G = |grad E| [m/m] with numpy.gradient's differences at spacing `resolution` [m].");
  m.def(
      "heading_gradient_vector",
      [](const py::array& g) { return toNumpy(headingGradientVector(toGrid(g, "gradient"))); },
      py::arg("gradient"), "h: the n/2 cells of G straight ahead of the robot, nearest first.");
  m.def(
      "nearest_neighbour_fill",
      [](const py::array& values, const py::array& observed) {
        Grid v = toGrid(values, "values", false);
        nearestNeighbourFill(v, toMask(observed, "observed", v.rows(), v.cols()));
        return toNumpy<float>(v);
      },
      py::arg("values"), py::arg("observed"),
      "Unobserved cells take the value of the nearest observed cell (Euclidean).");
  m.def(
      "compute_cost_map",
      [](const py::array& e_n, const py::array& a, const py::dict& params) {
        const CostParams p = paramsFromDict<CostParams>(params);
        const CostMap c =
            computeCostMap(toGrid(e_n, "normalized_elevation"), toGrid(a, "attention"), p);
        py::dict d;
        d["raw"] = toNumpy<float>(c.raw);
        d["scaled"] = toNumpy<float>(c.scaled);
        d["lethal"] = toNumpy<bool>(c.lethal);
        return d;
      },
      py::arg("normalized_elevation"), py::arg("attention"), py::arg("params") = py::dict(),
      "Eq. 11-12: dict(raw=E_N*A, scaled=0..100, lethal=scaled>c_max). `params`: cost keys.");
  m.def(
      "resample_to_world",
      [](const py::array& values, double resolution, const py::sequence& pose, double origin_x,
         double origin_y, double target_resolution) {
        if (!py::isinstance<py::array_t<std::uint8_t>>(values) || values.ndim() != 2 ||
            values.shape(0) != values.shape(1)) {
          throw py::type_error("values must be an n x n uint8 array of costmap_2d values, got " +
                               dtypeName(values) + " " + shapeOf(values));
        }
        const auto v = py::array_t<std::uint8_t, py::array::c_style>::ensure(values);
        const CostGrid grid =
            Eigen::Map<const CostGrid>(v.data(), values.shape(0), values.shape(1));
        const WorldCostWindow w =
            resampleToWorld(grid, GridGeometry{static_cast<int>(values.shape(0)), resolution},
                            toPose(pose), origin_x, origin_y, target_resolution);
        py::array_t<std::uint8_t> data({w.size_y, w.size_x});
        std::memcpy(data.mutable_data(), w.data.data(), w.data.size());
        py::dict d;
        d["data"] = data;
        d["origin"] = py::make_tuple(w.origin_x, w.origin_y);
        d["resolution"] = w.resolution;
        d["index_bounds"] = py::make_tuple(w.min_ix, w.min_iy, w.max_ix, w.max_iy);
        return d;
      },
      py::arg("values"), py::arg("resolution"), py::arg("pose"), py::arg("origin_x"),
      py::arg("origin_y"), py::arg("target_resolution"),
      "World-aligned window (data[iy, ix], 255 outside the square) of a heading-aligned grid.");

  m.def(
      "simulate_scan",
      [](const py::array& heights, double origin_x, double origin_y, double resolution,
         const py::sequence& sensor_pose, int rings, int azimuth_samples, double min_elevation,
         double max_elevation, double min_range, double max_range, double range_noise,
         std::uint32_t seed) {
        const HeightField field =
            gridHeightField(toGrid(heights, "heights", false), origin_x, origin_y, resolution);
        ScanPattern pattern;
        pattern.rings = rings;
        pattern.azimuth_samples = azimuth_samples;
        pattern.min_elevation = min_elevation;
        pattern.max_elevation = max_elevation;
        pattern.min_range = min_range;
        pattern.max_range = max_range;
        pattern.range_noise = range_noise;
        pattern.seed = seed;
        const RobotPose sensor = toPose(sensor_pose);
        PointMatrix points;
        {
          py::gil_scoped_release release;
          points = simulateScan(field, sensor, pattern);
        }
        return toNumpy<float>(points);
      },
      py::arg("heights"), py::arg("origin_x"), py::arg("origin_y"), py::arg("resolution"),
      py::arg("sensor_pose"), py::arg("rings") = 16, py::arg("azimuth_samples") = 1875,
      py::arg("min_elevation") = -15.0, py::arg("max_elevation") = 15.0, py::arg("min_range") = 0.5,
      py::arg("max_range") = 30.0, py::arg("range_noise") = 0.0, py::arg("seed") = 0,
      "A VLP-16-like scan (N x 3 float32, world frame) of the height grid heights[iy, ix] at "
      "world (origin_x + ix * resolution, origin_y + iy * resolution). Test and demo support.");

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
      "(arc, widened_arc, goal, no_safe_waypoint, invalid_input), waypoint, path (k x 2), "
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
      .def("centre_of", [](const tlp::CellMapping& self, int row, int col) {
        const Eigen::Vector2d p = self.centreOf({row, col});
        return py::make_tuple(p.x(), p.y());
      });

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
             const py::object& path, const py::sequence& obstacles) {
            const MapArrays arrays(cost, lethal);
            tlp::CriticContext c;
            c.map = arrays.view(mapping);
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
          "state: (x, y, yaw, v, omega); obstacles: (N, 2) point frames, newest first. Returns "
          "status, v, omega, sample, observation (S, K, 4), order, feasible, total, samples, "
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
          "compute_velocity",
          [](tlp::LocalPlanner& self, const py::array& cost, const py::array& lethal,
             const tlp::CellMapping& mapping, long map_version, const py::sequence& state,
             const py::sequence& obstacles) {
            const MapArrays arrays(cost, lethal);
            const tlp::RobotState s = toState(state);
            const auto frames = toFrames(obstacles);
            tlp::PlannerOutput out;
            {
              py::gil_scoped_release release;
              out = self.computeVelocity(arrays.view(mapping), map_version, s, frames);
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
            return d;
          },
          py::arg("cost"), py::arg("lethal"), py::arg("mapping"), py::arg("map_version"),
          py::arg("state"), py::arg("obstacles") = py::list(),
          "One control cycle. state: (x, y, yaw, v, omega) in the mapping's frame.")
      .def("goal_reached", [](const tlp::LocalPlanner& self, const py::sequence& state) {
        return self.goalReached(toState(state));
      });

  m.def(
      "planner_param_fields", [] { return fieldsToList<tlp::PlannerParams>(); },
      "Every local-planner parameter (planner, waypoint, velocity): name, unit, range, default.");

  // ---- the whole chain ---------------------------------------------------------------------
  py::class_<TerrainFrame>(m, "TerrainFrame", "One frame of the cost-map chain (numpy copies).")
      .def_property_readonly(
          "elevation", [](const TerrainFrame& f) { return toNumpy<float>(f.elevation.elevation); },
          "E [m], NN-filled")
      .def_property_readonly(
          "observed", [](const TerrainFrame& f) { return toNumpy<bool>(f.elevation.observed); })
      .def_property_readonly("reference_z",
                             [](const TerrainFrame& f) { return f.elevation.reference_z; })
      .def_property_readonly(
          "normalized_elevation",
          [](const TerrainFrame& f) { return toNumpy<float>(f.normalized_elevation); }, "E_N [m]")
      .def_property_readonly(
          "gradient", [](const TerrainFrame& f) { return toNumpy<float>(f.gradient); }, "G [m/m]")
      .def_property_readonly(
          "heading_gradient", [](const TerrainFrame& f) { return toNumpy(f.heading_gradient); },
          "h [m/m]")
      .def_property_readonly(
          "attention", [](const TerrainFrame& f) { return toNumpy<float>(f.attention); }, "A")
      .def_property_readonly(
          "cost_raw", [](const TerrainFrame& f) { return toNumpy<float>(f.cost.raw); },
          "C = E_N * A")
      .def_property_readonly(
          "cost_scaled", [](const TerrainFrame& f) { return toNumpy<float>(f.cost.scaled); },
          "C on 0..100")
      .def_property_readonly("lethal",
                             [](const TerrainFrame& f) { return toNumpy<bool>(f.cost.lethal); })
      .def_property_readonly(
          "costmap_values",
          [](const TerrainFrame& f) { return toNumpy<std::uint8_t>(f.costmap_values); },
          "costmap_2d values")
      .def_property_readonly(
          "timings", [](const TerrainFrame& f) { return timingsToDict(f.timings); },
          "milliseconds per stage");

  py::class_<TerrainCostmap>(m, "TerrainCostmap",
                             "Cloud -> OctoMap -> E -> E_N -> A -> C (paper Sec. IV-A to IV-C).")
      .def(py::init([](const py::dict& params) {
             return std::make_unique<TerrainCostmap>(paramsFromDict<TerrainCostmapParams>(params));
           }),
           py::arg("params") = py::dict(),
           "`params`: any keys of param_fields(); unknown keys raise ParameterError.")
      .def(
          "add_cloud",
          [](TerrainCostmap& self, const py::array& points, const py::sequence& pose) {
            const PointMatrix p = toPoints(points);
            const RobotPose robot = toPose(pose);
            InsertStats stats;
            {
              py::gil_scoped_release release;
              stats = self.addCloud(p, robot);
            }
            return statsToDict(stats);
          },
          py::arg("points"), py::arg("pose"),
          "Inserts N x 3 world-frame points observed at pose (x, y, z, yaw); returns counts.")
      .def(
          "compute",
          [](TerrainCostmap& self, const py::sequence& pose) {
            const RobotPose robot = toPose(pose);
            py::gil_scoped_release release;
            return self.compute(robot);
          },
          py::arg("pose"), "The frame at pose (x, y, z, yaw) from everything inserted so far.")
      .def(
          "compute_from_elevation",
          [](TerrainCostmap& self, const py::array& elevation, const py::object& observed) {
            ElevationMap e;
            e.geometry = self.mapper().geometry();
            e.elevation = toGrid(elevation, "elevation");
            e.observed = observed.is_none()
                             ? MaskGrid::Constant(e.elevation.rows(), e.elevation.cols(), true)
                             : toMask(observed.cast<py::array>(), "observed", e.elevation.rows(),
                                      e.elevation.cols());
            py::gil_scoped_release release;
            return self.computeFromElevation(std::move(e));
          },
          py::arg("elevation"), py::arg("observed") = py::none(),
          "The chain from a given E [m] (n x n); `observed` defaults to all true.")
      .def("clear", &TerrainCostmap::clear, "Forgets the OctoMap.")
      .def_property_readonly("num_octree_leaves",
                             [](const TerrainCostmap& self) { return self.mapper().numLeaves(); })
      .def_property_readonly(
          "attention_description",
          [](const TerrainCostmap& self) { return self.attentionModel().description(); })
      .def_property_readonly(
          "params", [](const TerrainCostmap& self) { return paramsToDict(self.params()); });
}
