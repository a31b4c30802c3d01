// Generic machinery behind the `...Params` structs of both cores: every field is declared once, in
// the struct's static `template <class Self, class F> static void forEachField(Self& self, F&& f)`,
// with its name, unit, range and documentation. Setting by name, listing the defaults and range
// validation are derived from that single declaration, so a parameter cannot have a default in one
// place and a range in another.
#pragma once

#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "terp_common/errors.h"

namespace terp_common {

/// A parameter value as it arrives from YAML, the ROS parameter server or a Python dict.
using ParamValue = std::variant<bool, long, double, std::string>;
/// Parameters by name. Keys not known to the target struct are errors (see applyParams()).
using ParamMap = std::map<std::string, ParamValue>;

/// Static description of one parameter.
struct ParamField {
  const char* name;
  const char* unit;  ///< e.g. "m", "cells", "" for dimensionless or strings
  double min;        ///< inclusive lower bound (numbers only)
  double max;        ///< inclusive upper bound (numbers only)
  const char* doc;
};

constexpr double kUnbounded = std::numeric_limits<double>::infinity();

namespace detail {

inline std::string valueToString(const ParamValue& v) {
  std::ostringstream s;
  std::visit(
      [&s](const auto& x) {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, bool>) {
          s << (x ? "true" : "false");
        } else if constexpr (std::is_same_v<T, std::string>) {
          s << '"' << x << '"';
        } else {
          s << x;
        }
      },
      v);
  return s.str();
}

template <class T>
void assign(const ParamField& f, T& field, const ParamValue& v) {
  const auto fail = [&](const char* expected) {
    throw ParameterError(std::string("parameter '") + f.name + "': expected " + expected +
                         ", got " + valueToString(v));
  };
  if constexpr (std::is_same_v<T, bool>) {
    if (!std::holds_alternative<bool>(v)) fail("a bool");
    field = std::get<bool>(v);
  } else if constexpr (std::is_same_v<T, std::string>) {
    if (!std::holds_alternative<std::string>(v)) fail("a string");
    field = std::get<std::string>(v);
  } else if constexpr (std::is_integral_v<T>) {
    if (std::holds_alternative<long>(v)) {
      field = static_cast<T>(std::get<long>(v));
    } else if (std::holds_alternative<double>(v) &&
               std::get<double>(v) == static_cast<double>(static_cast<long>(std::get<double>(v)))) {
      field = static_cast<T>(std::get<double>(v));
    } else {
      fail("an integer");
    }
  } else {
    if (std::holds_alternative<double>(v)) {
      field = std::get<double>(v);
    } else if (std::holds_alternative<long>(v)) {
      field = static_cast<double>(std::get<long>(v));
    } else {
      fail("a number");
    }
  }
}

}  // namespace detail

/// Sets the fields named in `values`; throws ParameterError on an unknown key or a wrong type.
/// Does not validate ranges: call params.validate() once all values are set.
template <class P>
void applyParams(P& params, const ParamMap& values) {
  for (const auto& [key, value] : values) {
    bool found = false;
    P::forEachField(params, [&](const ParamField& f, auto& field) {
      if (key == f.name) {
        detail::assign(f, field, value);
        found = true;
      }
    });
    if (!found) {
      std::string known;
      P::forEachField(params, [&](const ParamField& f, auto&) {
        known += (known.empty() ? "" : ", ") + std::string(f.name);
      });
      throw ParameterError("unknown parameter '" + key + "' (known: " + known + ")");
    }
  }
}

/// The current values of every field, by name.
template <class P>
ParamMap toParamMap(const P& params) {
  ParamMap out;
  P::forEachField(params, [&](const ParamField& f, const auto& field) {
    using T = std::decay_t<decltype(field)>;
    if constexpr (std::is_same_v<T, bool> || std::is_same_v<T, std::string>) {
      out[f.name] = field;
    } else if constexpr (std::is_integral_v<T>) {
      out[f.name] = static_cast<long>(field);
    } else {
      out[f.name] = static_cast<double>(field);
    }
  });
  return out;
}

/// The field descriptions, in declaration order.
template <class P>
std::vector<ParamField> paramFields() {
  std::vector<ParamField> out;
  P p;
  P::forEachField(p, [&](const ParamField& f, auto&) { out.push_back(f); });
  return out;
}

/// Throws ParameterError if a numeric field is NaN or outside [min, max].
template <class P>
void checkRanges(const P& params) {
  P::forEachField(params, [](const ParamField& f, const auto& field) {
    using T = std::decay_t<decltype(field)>;
    if constexpr (std::is_arithmetic_v<T> && !std::is_same_v<T, bool>) {
      const double v = static_cast<double>(field);
      if (!(v >= f.min && v <= f.max)) {  // also rejects NaN
        std::ostringstream s;
        s << "parameter '" << f.name << "' = " << v << " is out of range [" << f.min << ", "
          << f.max << "]" << (f.unit[0] ? " " : "") << f.unit;
        throw ParameterError(s.str());
      }
    }
  });
}

}  // namespace terp_common
