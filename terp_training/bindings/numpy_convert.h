// Shared by the binding files: numpy <-> Eigen conversions whose errors say what was expected,
// and dict <-> Params conversions. Internal to the _terp_core module.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "terp_common/param_fields.h"
#include "terp_costmap_layer/grid.h"

namespace terp_bindings {

namespace py = pybind11;
using namespace terp_common;
using namespace terp_costmap_layer;

// ---- numpy <-> Eigen, with errors that say what was expected -------------------------------

inline std::string dtypeName(const py::array& a) {
  return py::str(a.dtype()).cast<std::string>();
}

inline std::string shapeOf(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

inline void requireFloat(const py::array& a, const char* name) {
  if (!py::isinstance<py::array_t<float>>(a) && !py::isinstance<py::array_t<double>>(a)) {
    throw py::type_error(std::string(name) + " must be a float32 or float64 array, got dtype " +
                         dtypeName(a));
  }
}

inline Grid toGrid(const py::array& a, const char* name, bool square = true) {
  requireFloat(a, name);
  if (a.ndim() != 2 || (square && a.shape(0) != a.shape(1))) {
    throw py::value_error(std::string(name) + " must be a 2-D " + (square ? "n x n " : "") +
                          "array, got shape " + shapeOf(a));
  }
  const auto f = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(a);
  return Eigen::Map<const Grid>(f.data(), a.shape(0), a.shape(1));
}

inline MaskGrid toMask(const py::array& a, const char* name, Eigen::Index rows, Eigen::Index cols) {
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

inline PointMatrix toPoints(const py::array& a) {
  requireFloat(a, "points");
  if (a.ndim() != 2 || a.shape(1) != 3) {
    throw py::value_error("points must have shape (N, 3), got " + shapeOf(a));
  }
  const auto f = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(a);
  return Eigen::Map<const PointMatrix>(f.data(), a.shape(0), 3);
}

/// A rigid transform from a position (3,) [m] and a rotation matrix (3, 3) of finite values;
/// a matrix more than 1e-6 from a rotation is refused.
inline Eigen::Isometry3d toIsometry(const py::array& position, const py::array& rotation,
                                    const char* name) {
  requireFloat(position, name);
  requireFloat(rotation, name);
  const std::string what(name);
  if (position.ndim() != 1 || position.shape(0) != 3) {
    throw py::value_error(what + " position must have shape (3,), got " + shapeOf(position));
  }
  if (rotation.ndim() != 2 || rotation.shape(0) != 3 || rotation.shape(1) != 3) {
    throw py::value_error(what + " rotation must have shape (3, 3), got " + shapeOf(rotation));
  }
  const auto t = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(position);
  const auto r = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(rotation);
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.translation() = Eigen::Map<const Eigen::Vector3d>(t.data());
  out.linear() = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(r.data());
  if (!out.matrix().allFinite()) throw py::value_error(what + " must be finite");
  const Eigen::Matrix3d rot = out.linear();
  if ((rot.transpose() * rot - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6 ||
      std::abs(rot.determinant() - 1.0) > 1e-6) {
    throw py::value_error(what + " rotation is not a rotation matrix");
  }
  return out;
}

template <class Scalar, class Matrix>
py::array_t<Scalar> toNumpy(const Matrix& m) {
  py::array_t<Scalar> out({m.rows(), m.cols()});
  std::memcpy(out.mutable_data(), m.data(), sizeof(Scalar) * static_cast<std::size_t>(m.size()));
  return out;
}

/// A 1-D numpy copy of n values. The explicit shape matters: pybind11 2.10's array_t(count, ptr)
/// constructor leaves a zero stride (every element reads as the first).
template <class T>
py::array_t<T> toNumpy1d(const T* data, std::size_t n) {
  py::array_t<T> out(py::array::ShapeContainer{static_cast<py::ssize_t>(n)});
  if (n > 0) std::memcpy(out.mutable_data(), data, sizeof(T) * n);
  return out;
}

template <class T>
py::array_t<T> vectorToNumpy(const std::vector<T>& v) {
  return toNumpy1d(v.data(), v.size());
}

inline py::array_t<float> toNumpy(const Eigen::VectorXf& v) {
  return toNumpy1d(v.data(), static_cast<std::size_t>(v.size()));
}

inline RobotPose toPose(const py::sequence& s) {
  if (py::len(s) != 4) {
    throw py::value_error("pose must be (x, y, z, yaw) in metres and radians, got " +
                          std::to_string(py::len(s)) + " values");
  }
  return RobotPose{s[0].cast<double>(), s[1].cast<double>(), s[2].cast<double>(),
                   s[3].cast<double>()};
}

// ---- parameters: dict <-> Params ------------------------------------------------------------

inline ParamValue toParamValue(const std::string& key, const py::handle& v) {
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

}  // namespace terp_bindings
