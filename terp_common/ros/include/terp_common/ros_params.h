// Core parameter structs (param_fields.h) from the ROS parameter server: the struct's own
// declaration says which names exist, so the ROS side has no second list of defaults or ranges.
#pragma once

#include <ros/node_handle.h>
#include <ros/package.h>
#include <ros/param.h>

#include <XmlRpcValue.h>
#include <set>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

#include "terp_common/param_fields.h"

namespace terp_common {

/// models/`file` of the 'terp' package found by rospack: what a model parameter (`param`)
/// defaults to on the ROS side. Throws ParameterError naming `param` when the package is not
/// on ROS_PACKAGE_PATH.
inline std::string shippedModelFile(const std::string& file, const std::string& param) {
  const std::string package = ros::package::getPath("terp");
  if (package.empty()) {
    throw ParameterError("the package 'terp' is not on ROS_PACKAGE_PATH, so its shipped " + file +
                         " cannot be found: set " + param);
  }
  return package + "/models/" + file;
}

/// A plugin's name for another plugin of its process (e.g. a planner's `terrain_layer`) as that
/// plugin names itself: relative names are taken in the process's private namespace (inside
/// move_base, /move_base), where costmap layers and planners live; absolute ones and "" as given.
inline std::string inPrivateNamespace(const std::string& name) {
  return name.empty() || name[0] == '/' ? name : ros::NodeHandle("~").getNamespace() + "/" + name;
}

/// A parameter-server value as a ParamValue. Throws ParameterError naming `name` for anything but
/// a bool, an int, a double or a string.
inline ParamValue fromXmlRpc(const std::string& name, XmlRpc::XmlRpcValue& v) {
  switch (v.getType()) {
    case XmlRpc::XmlRpcValue::TypeBoolean:
      return static_cast<bool>(v);
    case XmlRpc::XmlRpcValue::TypeInt:
      return static_cast<long>(static_cast<int>(v));
    case XmlRpc::XmlRpcValue::TypeDouble:
      return static_cast<double>(v);
    case XmlRpc::XmlRpcValue::TypeString:
      return static_cast<std::string>(v);
    default:
      throw ParameterError("parameter '" + name + "': expected a bool, number or string, got " +
                           v.toXml());
  }
}

/// `params` with every field of P that is set under `nh`'s namespace, then validated.
/// Throws ParameterError (wrong type, out of range) naming the parameter.
template <class P>
P readParams(const ros::NodeHandle& nh, P params = P{}) {
  ParamMap values;
  P::forEachField(params, [&](const ParamField& f, auto&) {
    XmlRpc::XmlRpcValue v;
    if (nh.getParam(f.name, v)) values[f.name] = fromXmlRpc(f.name, v);
  });
  applyParams(params, values);
  params.validate();
  return params;
}

/// Sets every field of `params` under `nh`'s namespace `in_force` (e.g. ~in_force/max_step): what
/// a node or plugin runs with, defaults included, for people and the rostests to read back.
/// Setting them changes nothing; rejectUnknownParams() does not look into the sub-namespace.
template <class P>
void publishInForce(const ros::NodeHandle& nh, const P& params) {
  for (const auto& [name, value] : toParamMap(params)) {
    const std::string key = "in_force/" + name;
    std::visit(
        [&](const auto& v) {
          using T = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<T, long>) {
            nh.setParam(key, static_cast<int>(v));  // XmlRpc integers are 32-bit
          } else {
            nh.setParam(key, v);
          }
        },
        value);
  }
}

/// The field names of P.
template <class P>
std::set<std::string> fieldNames() {
  std::set<std::string> out;
  for (const ParamField& f : paramFields<P>()) out.insert(f.name);
  return out;
}

/// Parameters directly under `nh`'s namespace that are not in `known`: a typo in a launch file or
/// YAML must not pass silently. Sub-namespaces (e.g. a plugin's own) are not looked into.
inline std::vector<std::string> unknownParams(const ros::NodeHandle& nh,
                                              const std::set<std::string>& known) {
  std::vector<std::string> names, out;
  if (!ros::param::getParamNames(names)) return out;
  const std::string prefix = nh.getNamespace() == "/" ? "/" : nh.getNamespace() + "/";
  std::set<std::string> seen;
  for (const std::string& full : names) {
    if (full.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string rest = full.substr(prefix.size());
    const std::string key = rest.substr(0, rest.find('/'));
    if (key.empty() || rest.find('/') != std::string::npos || !seen.insert(key).second) continue;
    if (!known.count(key)) out.push_back(key);
  }
  return out;
}

/// Throws ParameterError listing the unknownParams() of `nh` when there are any.
inline void rejectUnknownParams(const ros::NodeHandle& nh, const std::set<std::string>& known) {
  const std::vector<std::string> unknown = unknownParams(nh, known);
  if (unknown.empty()) return;
  std::string list;
  for (const auto& u : unknown) list += (list.empty() ? "" : ", ") + u;
  throw ParameterError("unknown parameter(s) under " + nh.getNamespace() + ": " + list);
}

}  // namespace terp_common
