// Bindings of the simulators' support in the planner core: the kinematic Husky and the true
// terrain's sampler (kinematic_husky.h), and the stance model they share with the tilt critic.
#include <string>

#include "numpy_convert.h"
#include "terp_local_planner/kinematic_husky.h"

namespace terp_bindings {

namespace {

namespace tlp = terp_local_planner;

tlp::TerrainSampler::Heights toHeights(const py::array& a) {
  requireFloat(a, "heights");
  if (a.ndim() != 2) throw py::value_error("heights must be a 2-D array, got " + shapeOf(a));
  const auto f = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  return Eigen::Map<const tlp::TerrainSampler::Heights>(f.data(), a.shape(0), a.shape(1));
}

/// KinematicHuskyParams from {name: value}; an unknown name is an error that lists the known.
tlp::KinematicHuskyParams huskyParams(const py::dict& d) {
  tlp::KinematicHuskyParams p;
  auto& b = p.body;
  const std::pair<const char*, double*> reals[] = {{"max_v", &p.max_v},
                                                   {"max_omega", &p.max_omega},
                                                   {"control_dt", &p.control_dt},
                                                   {"lateral_friction", &p.lateral_friction},
                                                   {"slip_gain", &p.slip_gain},
                                                   {"wheel_radius", &b.wheel_radius},
                                                   {"wheel_width", &p.wheel_width},
                                                   {"wheel_offset", &p.wheel_offset},
                                                   {"wheelbase", &b.wheels.wheelbase},
                                                   {"track", &b.wheels.track},
                                                   {"chassis_length", &b.chassis_length},
                                                   {"chassis_width", &b.chassis_width},
                                                   {"clearance", &b.clearance}};
  const std::pair<const char*, int*> ints[] = {{"substeps", &p.substeps},
                                               {"samples_along", &b.samples_along},
                                               {"samples_across", &b.samples_across},
                                               {"rim_samples", &b.rim_samples}};
  for (const auto& [key, value] : d) {
    const std::string name = py::str(key);
    bool known = false;
    for (const auto& [n, field] : reals) {
      if (name == n) *field = value.cast<double>(), known = true;
    }
    for (const auto& [n, field] : ints) {
      if (name == n) *field = value.cast<int>(), known = true;
    }
    if (name == "rigid") b.rigid = value.cast<bool>(), known = true;
    if (!known) {
      std::string all;
      for (const auto& r : reals) all += std::string(all.empty() ? "" : ", ") + r.first;
      for (const auto& i : ints) all += std::string(", ") + i.first;
      all += ", rigid";
      throw py::key_error("unknown kinematic Husky parameter '" + name + "'; known: " + all);
    }
  }
  try {
    p.validate();
  } catch (const std::invalid_argument& e) {
    throw py::value_error(e.what());
  }
  return p;
}

}  // namespace

void bindSim(py::module_& m) {
  py::class_<tlp::KinematicHuskyState>(m, "KinematicHuskyState",
                                       "A kinematic Husky's state after a reset or a step.")
      .def_readonly("t", &tlp::KinematicHuskyState::t, "[s] since the reset")
      .def_readonly("x", &tlp::KinematicHuskyState::x, "[m] base_footprint")
      .def_readonly("y", &tlp::KinematicHuskyState::y)
      .def_readonly("z", &tlp::KinematicHuskyState::z)
      .def_readonly("roll", &tlp::KinematicHuskyState::roll, "[rad] ZYX, REP 103")
      .def_readonly("pitch", &tlp::KinematicHuskyState::pitch)
      .def_readonly("yaw", &tlp::KinematicHuskyState::yaw)
      .def_readonly("v", &tlp::KinematicHuskyState::v, "[m/s] along the body's x")
      .def_readonly("omega", &tlp::KinematicHuskyState::omega, "[rad/s] about world z")
      .def_readonly("up_z", &tlp::KinematicHuskyState::up_z)
      .def_readonly("chassis_contact", &tlp::KinematicHuskyState::chassis_contact,
                    "the ground rises above the clearance under the chassis box")
      .def_readonly("protrusion", &tlp::KinematicHuskyState::protrusion, "[m]")
      .def_readonly("touched", &tlp::KinematicHuskyState::touched,
                    "indices of the discs the body touches");

  py::class_<tlp::KinematicHusky>(
      m, "KinematicHusky",
      "A Husky that drives exactly as commanded over a height grid and stands on it by its four "
      "wheel contacts (kinematic_husky.h): the fast training simulator's robot.")
      .def(py::init([](const py::array& heights, double origin_x, double origin_y,
                       double resolution, const py::dict& params) {
             try {
               return std::make_unique<tlp::KinematicHusky>(toGrid(heights, "heights", false),
                                                            origin_x, origin_y, resolution,
                                                            huskyParams(params));
             } catch (const std::invalid_argument& e) {
               throw py::value_error(e.what());
             }
           }),
           py::arg("heights"), py::arg("origin_x"), py::arg("origin_y"), py::arg("resolution"),
           py::arg("params") = py::dict(),
           "heights[iy, ix] at world (origin_x + ix * resolution, origin_y + iy * resolution) "
           "[m]; params: KinematicHuskyParams' fields (max_v, max_omega, control_dt, "
           "lateral_friction, slip_gain, substeps, "
           "wheel_radius, wheel_width, wheel_offset, wheelbase, track, chassis_length, "
           "chassis_width, clearance, samples_along, samples_across, rim_samples, rigid).")
      .def(
          "reset",
          [](tlp::KinematicHusky& self, double x, double y, double yaw) {
            try {
              return self.reset(x, y, yaw);
            } catch (const std::invalid_argument& e) {
              throw py::value_error(e.what());
            }
          },
          py::arg("x"), py::arg("y"), py::arg("yaw"), "Stands it at (x, y) [m] facing yaw [rad].")
      .def(
          "step",
          [](tlp::KinematicHusky& self, double v, double omega) {
            try {
              return self.step(v, omega);
            } catch (const std::invalid_argument& e) {
              throw py::value_error(e.what());
            }
          },
          py::arg("v"), py::arg("omega"), "Drives (v [m/s], omega [rad/s]) for control_dt.")
      .def_property_readonly("state", &tlp::KinematicHusky::state)
      .def(
          "set_discs",
          [](tlp::KinematicHusky& self, const py::array& discs) {
            const auto d = py::array_t<double, py::array::c_style | py::array::forcecast>(discs);
            if (d.ndim() != 2 || d.shape(1) != 3) {
              throw py::value_error("discs must be K x 3: x, y, radius [m]");
            }
            std::vector<tlp::Disc> list;
            for (py::ssize_t i = 0; i < d.shape(0); ++i) {
              list.push_back({d.at(i, 0), d.at(i, 1), d.at(i, 2)});
            }
            try {
              self.setDiscs(std::move(list));
            } catch (const std::invalid_argument& e) {
              throw py::value_error(e.what());
            }
          },
          py::arg("discs"), "The obstacles' footprints, K x 3 [m]: x, y, radius.")
      .def(
          "stances",
          [](const tlp::KinematicHusky& self, const py::array& poses) {
            const auto p = py::array_t<double, py::array::c_style | py::array::forcecast>(poses);
            if (p.ndim() != 2 || p.shape(1) != 3) {
              throw py::value_error("poses must be N x 3: x, y, yaw [m, m, rad]");
            }
            py::array_t<double> out({p.shape(0), py::ssize_t{6}});
            auto o = out.mutable_unchecked<2>();
            for (py::ssize_t i = 0; i < p.shape(0); ++i) {
              const auto s = self.stanceAt(p.at(i, 0), p.at(i, 1), p.at(i, 2));
              const double nan = std::numeric_limits<double>::quiet_NaN();
              const bool box = s && s->protrusion_samples > 0;
              o(i, 0) = s ? s->z : nan;
              o(i, 1) = s ? s->slope_ahead : nan;
              o(i, 2) = s ? s->slope_left : nan;
              o(i, 3) = s ? s->tilt.roll : nan;
              o(i, 4) = s ? s->tilt.pitch : nan;
              o(i, 5) = box ? s->protrusion : nan;
            }
            return out;
          },
          py::arg("poses"),
          "The stance (restOnGround) at each pose, N x 6: z [m], slope ahead and to the left "
          "[m/m], roll and pitch [rad], protrusion [m]; NaN where a wheel stands off the grid.");

  py::class_<tlp::TerrainSampler>(
      m, "TerrainSampler",
      "The true terrain as a max-z map keeps it: the simulators' ground-truth perception.")
      .def(py::init(
               [](const py::array& heights, double origin_x, double origin_y, double resolution) {
                 try {
                   return std::make_unique<tlp::TerrainSampler>(toHeights(heights), origin_x,
                                                                origin_y, resolution);
                 } catch (const std::invalid_argument& e) {
                   throw py::value_error(e.what());
                 }
               }),
           py::arg("heights"), py::arg("origin_x"), py::arg("origin_y"), py::arg("resolution"))
      .def("height_at", &tlp::TerrainSampler::heightAt, py::arg("x"), py::arg("y"),
           "[m] bilinear; NaN outside the sampled area.")
      .def(
          "max_elevation",
          [](const tlp::TerrainSampler& self, int n, double resolution, int k, double x, double y,
             double yaw, double reference_z) {
            tlp::TerrainSampler::Elevation e;
            try {
              e = self.maxElevation(n, resolution, k, x, y, yaw, reference_z);
            } catch (const std::invalid_argument& err) {
              throw py::value_error(err.what());
            }
            return py::make_tuple(toNumpy<float>(e.elevation), toNumpy<bool>(e.observed));
          },
          py::arg("n"), py::arg("resolution"), py::arg("k"), py::arg("x"), py::arg("y"),
          py::arg("yaw"), py::arg("reference_z"),
          "(E [m] less reference_z, float32 n x n; observed, bool n x n) of the heading-aligned "
          "grid at (x, y, yaw): each cell the highest of k x k bilinear samples.");
}

}  // namespace terp_bindings
