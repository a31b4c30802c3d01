#include "terp_local_planner/planner_conversions.h"

#include <tf2/utils.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

namespace terp_local_planner {

namespace {
/// A world-aligned planner map from row-major cell values: `lethal(v)` cells are lethal (cost
/// 100), the others cost `cost(v)`.
template <class T, class IsLethal, class Cost>
PlannerMap toPlannerMap(const T* data, int size_x, int size_y, double origin_x, double origin_y,
                        double resolution, IsLethal lethal, Cost cost) {
  if (size_x <= 0 || size_y <= 0 || !(resolution > 0)) {
    throw std::invalid_argument("cost grid: empty or with a non-positive resolution");
  }
  Grid c(size_y, size_x);
  MaskGrid l(size_y, size_x);
  for (int i = 0; i < size_x * size_y; ++i) {
    l.data()[i] = lethal(data[i]);
    c.data()[i] = l.data()[i] ? 100.f : cost(data[i]);
  }
  return makePlannerMap(std::move(c), std::move(l),
                        CellMapping::worldAligned(origin_x, origin_y, resolution));
}

/// A message array of `n` values as a row-major size x size grid; throws naming `name`.
template <class G, class V>
G toSquare(const std::vector<V>& values, std::uint32_t size, const char* name) {
  if (values.size() != static_cast<std::size_t>(size) * size) {
    throw std::invalid_argument(std::string("terrain frame: ") + name + " has " +
                                std::to_string(values.size()) + " values for " +
                                std::to_string(size) + " x " + std::to_string(size) + " cells");
  }
  G g(size, size);
  for (std::size_t i = 0; i < values.size(); ++i) {
    g.data()[i] = static_cast<typename G::Scalar>(values[i]);
  }
  return g;
}
}  // namespace

PlannerMap fromTerrainFrame(const terp::TerrainFrame& msg) {
  if (msg.size == 0 || msg.size % 2 != 0 || msg.size > 4096) {
    throw std::invalid_argument("terrain frame: size " + std::to_string(msg.size) +
                                " is not an even number of cells in 2..4096");
  }
  if (!std::isfinite(msg.resolution) || !(msg.resolution > 0)) {
    throw std::invalid_argument("terrain frame: resolution " + std::to_string(msg.resolution) +
                                " is not a positive number");
  }
  if (!std::isfinite(msg.x) || !std::isfinite(msg.y) || !std::isfinite(msg.yaw)) {
    throw std::invalid_argument("terrain frame: its pose is not finite");
  }
  const auto n = msg.size;
  try {
    return makePlannerMap(
        toSquare<Grid>(msg.cost, n, "cost"), toSquare<MaskGrid>(msg.lethal, n, "lethal"),
        CellMapping::headingAligned(static_cast<int>(n), msg.resolution, msg.x, msg.y, msg.yaw),
        toSquare<Grid>(msg.elevation, n, "elevation"),
        toSquare<MaskGrid>(msg.observed, n, "observed"));
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    if (what.rfind("terrain frame", 0) == 0) throw;
    throw std::invalid_argument("terrain frame: " + what);
  }
}

PlannerMap fromOccupancyGrid(const nav_msgs::OccupancyGrid& grid, double c_max) {
  const auto& q = grid.info.origin.orientation;
  if (std::abs(tf2::getYaw(q)) > 1e-6) {
    throw std::invalid_argument("cost grid: a rotated origin is not supported");
  }
  const int w = static_cast<int>(grid.info.width), h = static_cast<int>(grid.info.height);
  if (grid.data.size() != static_cast<std::size_t>(w) * h) {
    throw std::invalid_argument("cost grid: " + std::to_string(grid.data.size()) + " values for " +
                                std::to_string(w) + " x " + std::to_string(h));
  }
  const float per_value = static_cast<float>(c_max / 99.0);
  return toPlannerMap(
      grid.data.data(), w, h, grid.info.origin.position.x, grid.info.origin.position.y,
      grid.info.resolution, [](std::int8_t v) { return v < 0 || v >= 100; },
      [per_value](std::int8_t v) { return static_cast<float>(v) * per_value; });
}

PlannerMap fromCostmapValues(const std::uint8_t* data, int size_x, int size_y, double origin_x,
                             double origin_y, double resolution, double c_max) {
  const float per_value = static_cast<float>(c_max / 252.0);
  return toPlannerMap(
      data, size_x, size_y, origin_x, origin_y, resolution, [](std::uint8_t v) { return v > 252; },
      [per_value](std::uint8_t v) { return static_cast<float>(v) * per_value; });
}

std::size_t addLethalCells(PlannerMap& map, const std::uint8_t* values, int size_x, int size_y,
                           double origin_x, double origin_y, double resolution) {
  const CellMapping grid = CellMapping::worldAligned(origin_x, origin_y, resolution);
  constexpr std::uint8_t kLethalObstacle = 254;  // costmap_2d::LETHAL_OBSTACLE
  std::size_t added = 0;
  for (int r = 0; r < map.lethal.rows(); ++r) {
    for (int c = 0; c < map.lethal.cols(); ++c) {
      if (map.lethal(r, c)) continue;
      const Cell g = grid.cellOf(map.mapping.centreOf({r, c}));  // row = y, column = x
      if (g.row < 0 || g.row >= size_y || g.col < 0 || g.col >= size_x) continue;
      if (values[static_cast<std::size_t>(g.row) * size_x + g.col] == kLethalObstacle) {
        map.lethal(r, c) = true;
        ++added;
      }
    }
  }
  return added;
}

RobotState stateFromOdometry(const nav_msgs::Odometry& odom) {
  RobotState s;
  s.x = odom.pose.pose.position.x;
  s.y = odom.pose.pose.position.y;
  s.yaw = tf2::getYaw(odom.pose.pose.orientation);
  s.v = odom.twist.twist.linear.x;
  s.omega = odom.twist.twist.angular.z;
  return s;
}

geometry_msgs::Twist safeTwist(double v, double omega, const PlannerParams& limits) {
  geometry_msgs::Twist t;
  std::tie(t.linear.x, t.angular.z) = commandWithinLimits(v, omega, limits);
  return t;
}

visualization_msgs::MarkerArray planMarkers(const PlannerOutput& out, const LocalPlanner& planner,
                                            const CellMapping& mapping, const std::string& frame,
                                            const ros::Time& stamp) {
  visualization_msgs::MarkerArray array;
  const auto marker = [&](int id, const char* ns, int type, float r, float g, float b) {
    visualization_msgs::Marker m;
    m.header.frame_id = frame;
    m.header.stamp = stamp;
    m.ns = ns;
    m.id = id;
    m.type = type;
    m.action = visualization_msgs::Marker::ADD;
    m.pose.orientation.w = 1.0;
    m.scale.x = m.scale.y = m.scale.z = 0.15;
    m.color.r = r, m.color.g = g, m.color.b = b, m.color.a = 1.0;
    return m;
  };
  const auto point = [](const Eigen::Vector2d& p) {
    geometry_msgs::Point q;
    q.x = p.x(), q.y = p.y(), q.z = 0.1;
    return q;
  };
  auto candidates = marker(0, "arc_candidates", visualization_msgs::Marker::POINTS, 0.2, 0.4, 1.0);
  for (const Cell& c : out.waypoint.candidates)
    candidates.points.push_back(point(mapping.centreOf(c)));
  auto path = marker(1, "least_cost_path", visualization_msgs::Marker::LINE_STRIP, 1.0, 0.5, 0.0);
  path.scale.x = 0.05;
  for (const auto& p : planner.path()) path.points.push_back(point(p));
  auto waypoint = marker(2, "waypoint", visualization_msgs::Marker::SPHERE, 1.0, 0.0, 0.0);
  waypoint.scale.x = waypoint.scale.y = waypoint.scale.z = 0.4;
  if (planner.waypoint()) {
    waypoint.pose.position = point(*planner.waypoint());
  } else {
    waypoint.action = visualization_msgs::Marker::DELETE;
  }
  // A line strip needs two points and POINTS at least one; empty ones are deleted instead.
  if (candidates.points.empty()) candidates.action = visualization_msgs::Marker::DELETE;
  if (path.points.size() < 2) path.action = visualization_msgs::Marker::DELETE;
  array.markers = {candidates, path, waypoint};
  return array;
}

}  // namespace terp_local_planner
