// Benchmark (not a test): per-stage and total time of the cost-map chain for a VLP-16-like scan
// of ~30 000 points, at grid sizes n = 40, 80, 160 (0.5 m cells), with and without clearing, on
// one thread. Prints JSON.
//
//   bench_costmap [attention_model.pt|uniform] [frames] [octree_resolution] [voxel_leaf_size]
//
// The robot drives a straight line over rolling hills; each frame inserts one new scan into the
// persistent OctoMap, so the map is in steady state (accumulated, bounded by keep_radius) after
// the warm-up frames. Scans are generated outside the timed region.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "terp_costmap_layer/scan_simulator.h"
#include "terp_costmap_layer/terrain_costmap.h"

using namespace terp_costmap_layer;

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

double hills(double x, double y) {
  return 1.5 * std::sin(0.21 * x) * std::cos(0.17 * y) + 0.8 * std::sin(0.005 * x * y + 1.0) +
         0.3 * std::cos(0.9 * x + 0.3 * y);
}

struct Series {
  std::vector<double> filter, insert, clear, extract, fill, features, attention, cost, total;
  double points = 0, voxels = 0, leaves = 0, cleared = 0;
};

}  // namespace

int main(int argc, char** argv) {
  const TerrainCostmapParams defaults;
  const std::string model = argc > 1 ? argv[1] : "uniform";
  const int frames = argc > 2 ? std::max(3, std::atoi(argv[2])) : 30;
  const double octree_res = argc > 3 ? std::atof(argv[3]) : defaults.elevation.octree_resolution;
  const double leaf = argc > 4 ? std::atof(argv[4]) : defaults.elevation.voxel_leaf_size;
  const int warmup = 5;
  ScanPattern pattern;
  pattern.azimuth_samples = 3750;  // about half the rays point above the horizon and miss
  pattern.range_noise = 0.02;

  std::printf(
      "{\n  \"attention_model\": \"%s\", \"frames\": %d, \"octree_resolution\": %g, "
      "\"voxel_leaf_size\": %g,\n  \"results\": [\n",
      model.c_str(), frames, octree_res, leaf);
  // Each size twice, side by side: with clearing (the default) and without.
  const int sizes[] = {40, 80, 160};
  const int clearing[] = {defaults.elevation.clearing_rays, 0};
  for (int run = 0; run < 6; ++run) {
    const int si = run / 2;
    TerrainCostmapParams p;
    p.elevation.clearing_rays = clearing[run % 2];
    p.elevation.grid_size = sizes[si];
    p.elevation.keep_radius = std::max(30.0, GridGeometry{sizes[si], 0.5}.halfDiagonal() + 5.0);
    p.elevation.octree_resolution = octree_res;
    p.elevation.voxel_leaf_size = leaf;
    p.attention.attention_model = model;
    p.attention.attention_threads = 1;
    TerrainCostmap costmap(p);
    Series s;
    for (int k = 0; k < warmup + frames; ++k) {
      const double x = 0.4 * k, y = 0.1 * k;
      const RobotPose pose{x, y, hills(x, y) + 0.6, 0.25};
      pattern.seed = static_cast<std::uint32_t>(k);
      const PointMatrix scan = simulateScan(hills, pose, pattern);
      // The scan is taken from the pose: that is the sensor origin of the clearing rays.
      const InsertStats stats = costmap.addCloud(scan, pose, Eigen::Vector3d(x, y, pose.z));
      const TerrainFrame f = costmap.compute(pose);
      if (k < warmup) continue;
      const StageTimings& t = f.timings;
      s.filter.push_back(t.filter_ms);
      s.insert.push_back(t.insert_ms);
      s.clear.push_back(t.clear_ms);
      s.extract.push_back(t.extract_ms);
      s.fill.push_back(t.fill_ms);
      s.features.push_back(t.features_ms);
      s.attention.push_back(t.attention_ms);
      s.cost.push_back(t.cost_ms);
      s.total.push_back(t.total());
      s.points += static_cast<double>(scan.rows()) / frames;
      s.voxels += static_cast<double>(stats.after_voxel_filter) / frames;
      s.leaves += static_cast<double>(costmap.mapper().numLeaves()) / frames;
      s.cleared += static_cast<double>(stats.voxels_cleared) / frames;
    }
    std::printf(
        "    {\"n\": %d, \"clearing_rays\": %d, \"mean_points\": %.0f, "
        "\"mean_after_voxel_filter\": %.0f, "
        "\"mean_octree_leaves\": %.0f, \"mean_voxels_cleared\": %.1f,\n     \"median_ms\": "
        "{\"voxel_filter\": %.3f, \"octomap_insert\": %.3f, \"clearing\": %.3f, "
        "\"grid_extract\": %.3f, \"nn_fill\": %.3f, \"features\": %.3f, \"attention\": %.3f, "
        "\"cost\": %.3f, \"total\": %.3f}}%s\n",
        sizes[si], p.elevation.clearing_rays, s.points, s.voxels, s.leaves, s.cleared,
        median(s.filter), median(s.insert), median(s.clear), median(s.extract), median(s.fill),
        median(s.features), median(s.attention), median(s.cost), median(s.total),
        run < 5 ? "," : "");
    std::fflush(stdout);
  }
  std::printf("  ]\n}\n");
  return 0;
}
