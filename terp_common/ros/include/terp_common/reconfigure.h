// dynamic_reconfigure over a core ...Params struct. The generated Config types (cfg/*.cfg) are
// built from the cores' own field declarations (config/param_fields.json), and the conversion
// here walks the Config's parameter descriptions, so no parameter is named twice.
#pragma once

#include <dynamic_reconfigure/Config.h>
#include <dynamic_reconfigure/config_tools.h>
#include <dynamic_reconfigure/server.h>
#include <ros/ros.h>

#include <boost/any.hpp>
#include <boost/thread/recursive_mutex.hpp>
#include <exception>
#include <functional>
#include <memory>
#include <string>
#include <variant>

#include "terp_common/param_fields.h"

namespace terp_common {

/// The values of a generated dynamic_reconfigure Config, by name.
template <class Config>
ParamMap configToParams(const Config& config) {
  ParamMap out;
  for (const auto& d : Config::__getParamDescriptions__()) {
    boost::any v;
    d->getValue(config, v);
    if (d->type == "int") {
      out[d->name] = static_cast<long>(boost::any_cast<int>(v));
    } else if (d->type == "double") {
      out[d->name] = boost::any_cast<double>(v);
    } else if (d->type == "bool") {
      out[d->name] = boost::any_cast<bool>(v);
    } else {
      out[d->name] = boost::any_cast<std::string>(v);
    }
  }
  return out;
}

/// A Config holding `values` (names the Config does not have are ignored).
template <class Config>
Config paramsToConfig(const ParamMap& values) {
  dynamic_reconfigure::Config msg;
  for (const auto& [name, value] : values) {
    std::visit(
        [&, n = name](const auto& x) {
          using T = std::decay_t<decltype(x)>;
          if constexpr (std::is_same_v<T, bool>) {
            dynamic_reconfigure::ConfigTools::appendParameter(msg, n, x);
          } else if constexpr (std::is_same_v<T, long>) {
            dynamic_reconfigure::ConfigTools::appendParameter(msg, n, static_cast<int>(x));
          } else {
            dynamic_reconfigure::ConfigTools::appendParameter(msg, n, x);
          }
        },
        value);
  }
  Config config = Config::__getDefault__();
  for (const auto& d : Config::__getParamDescriptions__()) d->fromMessage(msg, config);
  return config;
}

/// A dynamic_reconfigure server on `nh` for the Params struct P. It starts from `current` (the
/// values in force, not the Config's defaults); each change is applied to a copy of the values in
/// force, validated and handed to `apply`, which may throw (e.g. a model that does not load). A
/// rejected change is logged with the reason and the server is set back to the values in force.
template <class Config, class P>
class ParamsReconfigure {
 public:
  ParamsReconfigure(ros::NodeHandle nh, const P& current, std::function<void(const P&)> apply)
      : current_(current), apply_(std::move(apply)) {
    server_ = std::make_unique<dynamic_reconfigure::Server<Config>>(mutex_, nh);
    server_->updateConfig(paramsToConfig<Config>(toParamMap(current_)));
    server_->setCallback([this](Config& config, std::uint32_t) { onChange(config); });
  }

 private:
  void onChange(Config& config) {
    P next = current_;
    try {
      applyParams(next, configToParams(config));
      next.validate();
      if (toParamMap(next) == toParamMap(current_)) return;
      apply_(next);
      current_ = next;
      ROS_INFO("%s: reconfigured", ros::this_node::getName().c_str());
    } catch (const std::exception& e) {
      ROS_ERROR("%s: reconfiguration rejected: %s", ros::this_node::getName().c_str(), e.what());
      config = paramsToConfig<Config>(toParamMap(current_));
    }
  }

  P current_;
  std::function<void(const P&)> apply_;
  boost::recursive_mutex mutex_;
  std::unique_ptr<dynamic_reconfigure::Server<Config>> server_;
};

}  // namespace terp_common
