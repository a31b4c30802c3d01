// Built instead of torchscript_module.cpp when libtorch is not found: every load fails, saying so.
#include "terp_common/torchscript_module.h"

namespace terp_common {

class TorchScriptModule::Impl {};

bool torchScriptSupported() {
  return false;
}

TorchScriptModule::TorchScriptModule(const std::string& path, TorchScriptContract contract, int)
    : path_(path) {
  throw ModelLoadError("cannot load " + contract.what + " '" + path +
                       "': this build of terp has no libtorch (configure with Torch available)");
}

TorchScriptModule::~TorchScriptModule() = default;

std::vector<float> TorchScriptModule::run(const float*) const {
  return {};
}

}  // namespace terp_common
