// Bindings of the cost-map core (terp_costmap_layer): numpy in, numpy out.
#include <optional>

#include "numpy_convert.h"
#include "terp_costmap_layer/attention_model.h"
#include "terp_costmap_layer/cost_map.h"
#include "terp_costmap_layer/scan_simulator.h"
#include "terp_costmap_layer/terrain_costmap.h"
#include "terp_costmap_layer/terrain_features.h"

namespace terp_bindings {

namespace {

py::dict statsToDict(const InsertStats& s) {
  py::dict d;
  d["input_points"] = s.input_points;
  d["non_finite"] = s.non_finite;
  d["out_of_limits"] = s.out_of_limits;
  d["out_of_range"] = s.out_of_range;
  d["self_filtered"] = s.self_filtered;
  d["after_voxel_filter"] = s.after_voxel_filter;
  d["voxels_updated"] = s.voxels_updated;
  d["clearing_rays"] = s.clearing_rays;
  d["voxels_cleared"] = s.voxels_cleared;
  d["motion_clusters"] = s.motion_clusters;
  d["moving_tracks"] = s.moving_tracks;
  d["columns_forgotten"] = s.columns_forgotten;
  d["leaves_forgotten"] = s.leaves_forgotten;
  d["leaves_read"] = s.leaves_read;
  d["filter_ms"] = s.filter_ms;
  d["insert_ms"] = s.insert_ms;
  d["clear_ms"] = s.clear_ms;
  return d;
}

py::dict timingsToDict(const StageTimings& t) {
  py::dict d;
  d["filter_ms"] = t.filter_ms;
  d["insert_ms"] = t.insert_ms;
  d["clear_ms"] = t.clear_ms;
  d["extract_ms"] = t.extract_ms;
  d["fill_ms"] = t.fill_ms;
  d["features_ms"] = t.features_ms;
  d["attention_ms"] = t.attention_ms;
  d["cost_ms"] = t.cost_ms;
  d["memory_ms"] = t.memory_ms;
  d["total_ms"] = t.total();
  return d;
}

py::dict windowToDict(const MemoryWindow& w) {
  py::dict d;
  d["elevation"] = toNumpy<float>(w.elevation);
  d["cost"] = toNumpy<float>(w.cost);
  d["lethal"] = toNumpy<bool>(w.lethal);
  d["observed"] = toNumpy<bool>(w.observed);
  d["mapping"] = w.mapping;
  return d;
}

}  // namespace

void bindCostmap(py::module_& m) {
  m.def("torchscript_supported", &torchScriptSupported,
        "Whether this build links libtorch and can load TorchScript attention models.");

  m.def(
      "param_fields", [] { return fieldsToList<TerrainCostmapParams>(); },
      "Every cost-map parameter: name, unit, inclusive range, documentation and default.");
  m.def(
      "paper_cost_params",
      [] {
        py::dict d;
        for (const auto& [name, value] : terp_common::toParamMap(CostParams::paper())) {
          std::visit([&, key = name](const auto& v) { d[py::str(key)] = v; }, value);
        }
        return d;
      },
      "The cost keys with the paper's scaling (CostParams::paper(): min_cost_span, slope_weight "
      "and max_step 0); the defaults are TERP's evaluated configuration.");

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
      "step_cells",
      [](const py::array& e, const py::array& observed, double max_step, double slope_reach,
         double resolution) {
        const Grid grid = toGrid(e, "elevation");
        return toNumpy<bool>(stepCells(grid, toMask(observed, "observed", grid.rows(), grid.cols()),
                                       max_step, slope_reach, resolution));
      },
      py::arg("elevation"), py::arg("observed"), py::arg("max_step"), py::arg("slope_reach") = 0.0,
      py::arg("resolution") = 0.0,
      "Cells on a step higher than max_step [m] beyond what the ground on either side explains "
      "(kerbs, walls, rocks, ditch edges; not slopes), as TerrainCostmap makes them lethal; "
      "slope_reach [m] > 0 (with the cell size `resolution` [m]) allows that much more times the "
      "ground's slope, as for OctoMap heights (sqrt(2) x octree_resolution).");
  m.def(
      "compute_cost_map",
      [](const py::array& e_n, const py::array& a, const py::dict& params,
         const std::optional<py::array>& g) {
        const CostParams p = paramsFromDict<CostParams>(params);
        const Grid en = toGrid(e_n, "normalized_elevation");
        if (!g && p.slope_weight > 0) {
          throw py::value_error("compute_cost_map: slope_weight > 0 needs the gradient G");
        }
        const Grid grad = g ? toGrid(*g, "gradient") : Grid::Zero(en.rows(), en.cols());
        const CostMap c = computeCostMap(en, grad, toGrid(a, "attention"), p);
        py::dict d;
        d["raw"] = toNumpy<float>(c.raw);
        d["scaled"] = toNumpy<float>(c.scaled);
        d["lethal"] = toNumpy<bool>(c.lethal);
        return d;
      },
      py::arg("normalized_elevation"), py::arg("attention"), py::arg("params") = py::dict(),
      py::arg("gradient") = py::none(),
      "Eq. 11-12: dict(raw=(E_N + slope_weight G)*A, scaled=0..100, lethal=scaled>c_max). "
      "`params`: cost keys; `gradient` G (needed when slope_weight > 0).");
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

  py::class_<HeightfieldScene>(
      m, "HeightfieldScene",
      "A height grid triangulated as pybullet's GEOM_HEIGHTFIELD, plus vertical cylinders: a "
      "simulated LiDAR's rays without the physics engine (scan_simulator.h).")
      .def(py::init(
               [](const py::array& heights, double origin_x, double origin_y, double resolution) {
                 return std::make_unique<HeightfieldScene>(toGrid(heights, "heights", false),
                                                           origin_x, origin_y, resolution);
               }),
           py::arg("heights"), py::arg("origin_x"), py::arg("origin_y"), py::arg("resolution"),
           "heights[iy, ix] at world (origin_x + ix * resolution, origin_y + iy * resolution).")
      .def(
          "set_cylinders",
          [](HeightfieldScene& self, const py::array& cylinders) {
            const auto c =
                py::array_t<double, py::array::c_style | py::array::forcecast>(cylinders);
            if (c.ndim() != 2 || c.shape(1) != 5) {
              throw py::value_error("cylinders must be K x 5: x, y, z_bottom, z_top, radius");
            }
            std::vector<SceneCylinder> list;
            for (py::ssize_t i = 0; i < c.shape(0); ++i) {
              list.push_back(
                  SceneCylinder{c.at(i, 0), c.at(i, 1), c.at(i, 2), c.at(i, 3), c.at(i, 4)});
            }
            self.setCylinders(std::move(list));
          },
          py::arg("cylinders"), "K x 5 [m]: x, y, z_bottom, z_top, radius; replaces the old.")
      .def(
          "cast",
          [](const HeightfieldScene& self, const py::sequence& origin, const py::array& directions,
             double max_range) {
            if (py::len(origin) != 3) throw py::value_error("origin must be (x, y, z) in metres");
            const Eigen::Vector3d o(origin[0].cast<double>(), origin[1].cast<double>(),
                                    origin[2].cast<double>());
            const auto d =
                py::array_t<double, py::array::c_style | py::array::forcecast>(directions);
            if (d.ndim() != 2 || d.shape(1) != 3) {
              throw py::value_error("directions must be N x 3 unit vectors");
            }
            const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>> dirs(
                d.data(), d.shape(0), 3);
            RayHits hits;
            {
              py::gil_scoped_release release;
              hits = self.cast(o, dirs, max_range);
            }
            return py::make_tuple(toNumpy1d(hits.range.data(), std::size_t(hits.range.size())),
                                  toNumpy1d(hits.hit.data(), std::size_t(hits.hit.size())));
          },
          py::arg("origin"), py::arg("directions"), py::arg("max_range"),
          "(range [m], max_range where nothing; hit: -1 nothing, 0 terrain, 1 + i cylinder i) "
          "per ray from origin along each unit direction.");

  // ---- the whole chain ---------------------------------------------------------------------
  py::class_<TerrainFrame>(m, "TerrainFrame", "One frame of the cost-map chain (numpy copies).")
      .def_property_readonly(
          "elevation", [](const TerrainFrame& f) { return toNumpy<float>(f.elevation.elevation); },
          "E [m], NN-filled")
      .def_property_readonly(
          "observed", [](const TerrainFrame& f) { return toNumpy<bool>(f.elevation.observed); })
      .def_property_readonly(
          "column_span",
          [](const TerrainFrame& f) { return toNumpy<float>(f.elevation.column_span); },
          "[m] per cell, the largest height span of one OctoMap column in it (0 x 0 for a map "
          "handed in from E onwards)")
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
          "milliseconds per stage")
      .def_property_readonly(
          "work",
          [](const TerrainFrame& f) {
            py::dict d;
            d["columns_read"] = f.elevation.columns_read;
            d["leaves_visited"] = f.elevation.leaves_visited;
            d["merged_leaves"] = f.elevation.merged_leaves;
            return d;
          },
          "what reading the map took: column summaries read, OctoMap leaves read from the tree, "
          "of them larger than a voxel");

  py::class_<TerrainMemory>(m, "TerrainMemory",
                            "The ground seen so far in world-aligned cells (TerrainMemory): the "
                            "cost-map core keeps one of its frames; the benchmark's route setting "
                            "keeps one of each baseline's own grids.")
      .def(py::init<double, double>(), py::arg("resolution"), py::arg("extent"))
      .def(
          "update",
          [](TerrainMemory& self, const CellMapping& mapping, const py::array& elevation,
             double reference_z, const py::array& cost, const py::array& lethal,
             const py::array& observed, const py::sequence& robot) {
            const Grid e = toGrid(elevation, "elevation");
            const Grid c = toGrid(cost, "cost");
            const MaskGrid l = toMask(lethal, "lethal", c.rows(), c.cols());
            const MaskGrid o = toMask(observed, "observed", c.rows(), c.cols());
            if (py::len(robot) != 2) throw py::value_error("robot must be (x, y) in metres");
            const Eigen::Vector2d at(robot[0].cast<double>(), robot[1].cast<double>());
            py::gil_scoped_release release;
            self.update(mapping, e, reference_z, c, l, o, at);
          },
          py::arg("mapping"), py::arg("elevation"), py::arg("reference_z"), py::arg("cost"),
          py::arg("lethal"), py::arg("observed"), py::arg("robot"),
          "Writes one frame (its cells placed by `mapping`; E relative to reference_z) and drops "
          "the tiles outside the extent around robot (x, y) [m].")
      .def(
          "window",
          [](const TerrainMemory& self, double x_min, double y_min, double x_max, double y_max) {
            MemoryWindow w;
            {
              py::gil_scoped_release release;
              w = self.window(Eigen::AlignedBox2d(Eigen::Vector2d(x_min, y_min),
                                                  Eigen::Vector2d(x_max, y_max)));
            }
            return windowToDict(w);
          },
          py::arg("x_min"), py::arg("y_min"), py::arg("x_max"), py::arg("y_max"),
          "As TerrainCostmap.memory_window().")
      .def("clear", &TerrainMemory::clear)
      .def_property_readonly("tiles", &TerrainMemory::tiles)
      .def_property_readonly("bytes", &TerrainMemory::bytes)
      .def_property_readonly("max_tiles", &TerrainMemory::maxTiles);

  py::class_<TerrainCostmap>(m, "TerrainCostmap",
                             "Cloud -> OctoMap -> E -> E_N -> A -> C (paper Sec. IV-A to IV-C).")
      .def(py::init([](const py::dict& params) {
             return std::make_unique<TerrainCostmap>(paramsFromDict<TerrainCostmapParams>(params));
           }),
           py::arg("params") = py::dict(),
           "`params`: any keys of param_fields(); unknown keys raise ParameterError.")
      .def(
          "add_cloud",
          [](TerrainCostmap& self, const py::array& points, const py::sequence& pose,
             const py::object& sensor, std::optional<double> stamp) {
            const PointMatrix p = toPoints(points);
            const RobotPose robot = toPose(pose);
            std::optional<Eigen::Vector3d> origin;
            if (!sensor.is_none()) {
              const auto s = sensor.cast<py::sequence>();
              if (py::len(s) != 3) throw py::value_error("sensor must be (x, y, z) in metres");
              origin =
                  Eigen::Vector3d(s[0].cast<double>(), s[1].cast<double>(), s[2].cast<double>());
            }
            InsertStats stats;
            {
              py::gil_scoped_release release;
              stats = self.addCloud(p, robot, origin, stamp);
            }
            return statsToDict(stats);
          },
          py::arg("points"), py::arg("pose"), py::arg("sensor") = py::none(),
          py::arg("stamp") = py::none(),
          "Inserts N x 3 world-frame points observed at pose (x, y, z, yaw), seen from `sensor` "
          "(x, y, z) [m, world] if given, which enables clearing, taken at `stamp` [s] if given, "
          "which (with the sensor) enables motion tracking; returns counts.")
      .def(
          "add_sensor_cloud",
          [](TerrainCostmap& self, const py::array& points, const py::array& sensor_position,
             const py::array& sensor_rotation, const py::sequence& pose,
             std::optional<double> stamp) {
            const PointMatrix p = toPoints(points);
            const Eigen::Isometry3d sensor =
                toIsometry(sensor_position, sensor_rotation, "sensor pose");
            const RobotPose robot = toPose(pose);
            InsertStats stats;
            {
              py::gil_scoped_release release;
              stats = self.addSensorCloud(p, sensor, robot, stamp);
            }
            return statsToDict(stats);
          },
          py::arg("points"), py::arg("sensor_position"), py::arg("sensor_rotation"),
          py::arg("pose"), py::arg("stamp") = py::none(),
          "Inserts N x 3 points in the sensor's frame (rounded to float32, as a PointCloud2 "
          "carries them) from a sensor at `sensor_position` (3,) [m, world] with "
          "`sensor_rotation` (3, 3), the robot at pose (x, y, z, yaw): what the ROS cost-map "
          "node does with a cloud and its tf. Clearing rays start at the sensor; `stamp` [s], when "
          "the cloud was taken, enables motion tracking; returns counts.")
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
          [](TerrainCostmap& self, const py::array& elevation, const py::object& observed,
             const py::object& pose, const py::object& reference_z) {
            ElevationMap e;
            e.geometry = self.mapper().geometry();
            if (!pose.is_none()) e.pose = toPose(pose.cast<py::sequence>());
            e.reference_z = reference_z.is_none() ? e.pose.z : reference_z.cast<double>();
            e.elevation = toGrid(elevation, "elevation");
            e.observed = observed.is_none()
                             ? MaskGrid::Constant(e.elevation.rows(), e.elevation.cols(), true)
                             : toMask(observed.cast<py::array>(), "observed", e.elevation.rows(),
                                      e.elevation.cols());
            py::gil_scoped_release release;
            return self.computeFromElevation(std::move(e));
          },
          py::arg("elevation"), py::arg("observed") = py::none(), py::arg("pose") = py::none(),
          py::arg("reference_z") = py::none(),
          "The chain from a given E [m] (n x n); `observed` defaults to all true. The frame "
          "is written into the memory at `pose` (x, y, z, yaw) [m, rad] (default the origin), "
          "its E relative to `reference_z` [m] (default the pose's z).")
      .def(
          "reference_elevation",
          [](const TerrainCostmap& self, const py::sequence& pose) {
            const RobotPose robot = toPose(pose);
            ElevationMap e;
            {
              py::gil_scoped_release release;
              e = self.mapper().extractReference(robot);
            }
            return py::make_tuple(toNumpy<float>(e.elevation), toNumpy<bool>(e.observed));
          },
          py::arg("pose"),
          "(E, observed) at pose by walking the OctoMap's leaves, as the mapper did before its "
          "column window: compute(pose) must give the same (tests and make fuzz compare them).")
      .def("clear", &TerrainCostmap::clear, "Forgets the OctoMap and the memory.")
      .def(
          "memory_window",
          [](const TerrainCostmap& self, double x_min, double y_min, double x_max,
             double y_max) -> py::object {
            const TerrainMemory* memory = self.memory();
            if (memory == nullptr) return py::none();
            MemoryWindow w;
            {
              py::gil_scoped_release release;
              w = memory->window(Eigen::AlignedBox2d(Eigen::Vector2d(x_min, y_min),
                                                     Eigen::Vector2d(x_max, y_max)));
            }
            return py::object(windowToDict(w));
          },
          py::arg("x_min"), py::arg("y_min"), py::arg("x_max"), py::arg("y_max"),
          "The memory's world-aligned cells covering the box [m] (row r along +y, column c along "
          "+x): dict of elevation (world height; 0 where never observed), cost, lethal, observed "
          "and mapping (a CellMapping); None without memory (memory_extent 0).")
      .def_property_readonly(
          "memory_bytes",
          [](const TerrainCostmap& self) { return self.memory() ? self.memory()->bytes() : 0; },
          "bytes the memory's tiles hold")
      .def_property_readonly(
          "memory_tiles",
          [](const TerrainCostmap& self) { return self.memory() ? self.memory()->tiles() : 0; },
          "tiles of the memory")
      .def_property_readonly(
          "memory_max_tiles",
          [](const TerrainCostmap& self) { return self.memory() ? self.memory()->maxTiles() : 0; },
          "the most tiles the memory can hold, wherever the robot drives")
      .def_property_readonly(
          "window_columns",
          [](const TerrainCostmap& self) { return self.mapper().params().windowColumns(); },
          "side of the square of OctoMap column summaries the mapper keeps around the robot")
      .def_property_readonly("num_octree_leaves",
                             [](const TerrainCostmap& self) { return self.mapper().numLeaves(); })
      .def_property_readonly(
          "attention_description",
          [](const TerrainCostmap& self) { return self.attentionModel().description(); })
      .def_property_readonly(
          "params", [](const TerrainCostmap& self) { return paramsToDict(self.params()); });
}

}  // namespace terp_bindings
