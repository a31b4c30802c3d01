// Shared by the gtests that compare a float32 computation with a golden file written by the
// Python side: the tolerance the writer derived and stored beside it (a network's golden pair:
// "golden_atol" in its .json, terp_training.export.tolerance; the cost-map chain's grids:
// test/fixtures/terrain_tolerances.json). The derivation lives with the writer, in one place;
// these tests read its result, so both languages compare with the same number.
#pragma once

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace terp_test {

/// The number stored under `"key":` in the flat JSON object of `path`; throws when the file
/// or the key is missing or the value is not a positive number.
inline double jsonNumber(const std::string& path, const std::string& key) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::stringstream text;
  text << in.rdbuf();
  const std::string s = text.str();
  const std::string quoted = "\"" + key + "\"";
  const auto at = s.find(quoted);
  const auto colon = at == std::string::npos ? at : s.find(':', at + quoted.size());
  if (colon == std::string::npos) throw std::runtime_error(path + " has no " + quoted);
  char* end = nullptr;
  const double value = std::strtod(s.c_str() + colon + 1, &end);
  if (end == s.c_str() + colon + 1 || !(value > 0.0)) {
    throw std::runtime_error(path + ": " + quoted + " is not a positive number");
  }
  return value;
}

/// The tolerance of the golden pair of `stem`.pt (its `stem`.json's "golden_atol").
inline float goldenAtol(const std::string& stem) {
  return static_cast<float>(jsonNumber(stem + ".json", "golden_atol"));
}

}  // namespace terp_test
