#include <sstream>

#include "terp_common/torchscript_module.h"

namespace terp_common {

std::string formatShape(const std::vector<std::int64_t>& shape) {
  std::ostringstream s;
  s << '[';
  for (std::size_t i = 0; i < shape.size(); ++i) s << (i ? ", " : "") << shape[i];
  s << ']';
  return s.str();
}

}  // namespace terp_common
