// The parameter machinery on a struct of its own: set by name, types, ranges, unknown keys.
#include <gtest/gtest.h>

#include <cmath>

#include "terp_common/param_fields.h"

namespace terp_common {
namespace {

struct ToyParams {
  double speed = 1.0;  ///< [m/s]
  int count = 3;
  bool on = true;
  std::string mode = "a";
  template <class Self, class F>
  static void forEachField(Self& s, F&& f) {
    f(ParamField{"speed", "m/s", 0.0, 2.0, "a speed"}, s.speed);
    f(ParamField{"count", "", 1, 10, "a count"}, s.count);
    f(ParamField{"on", "", 0, 0, "a switch"}, s.on);
    f(ParamField{"mode", "", 0, 0, "a mode"}, s.mode);
  }
};

std::string errorOf(ToyParams& p, const ParamMap& m) {
  try {
    applyParams(p, m);
    checkRanges(p);
  } catch (const ParameterError& e) {
    return e.what();
  }
  return "";
}

TEST(ParamFields, SetsByNameAndRoundTrips) {
  ToyParams p;
  applyParams(p, {{"speed", 1.5}, {"count", 4L}, {"on", false}, {"mode", std::string("b")}});
  EXPECT_DOUBLE_EQ(p.speed, 1.5);
  EXPECT_EQ(p.count, 4);
  EXPECT_FALSE(p.on);
  EXPECT_EQ(p.mode, "b");
  applyParams(p, {{"count", 5.0}, {"speed", 1L}});  // a whole double is an integer, a long a number
  EXPECT_EQ(p.count, 5);
  EXPECT_DOUBLE_EQ(p.speed, 1.0);
  ToyParams q;
  applyParams(q, toParamMap(p));
  EXPECT_EQ(toParamMap(q), toParamMap(p));
  EXPECT_EQ(paramFields<ToyParams>().size(), 4u);
}

TEST(ParamFields, ErrorsNameTheParameterAndTheValue) {
  ToyParams p;
  EXPECT_NE(errorOf(p, {{"sped", 1.0}}).find("unknown parameter 'sped' (known: speed, count"),
            std::string::npos);
  EXPECT_NE(errorOf(p, {{"count", 2.5}}).find("'count': expected an integer, got 2.5"),
            std::string::npos);
  EXPECT_NE(errorOf(p, {{"on", 1L}}).find("'on': expected a bool"), std::string::npos);
  EXPECT_NE(errorOf(p, {{"speed", 3.0}}).find("'speed' = 3 is out of range [0, 2] m/s"),
            std::string::npos);
  ToyParams nan;
  EXPECT_NE(errorOf(nan, {{"speed", std::nan("")}}).find("'speed' = nan"), std::string::npos);
}

}  // namespace
}  // namespace terp_common
