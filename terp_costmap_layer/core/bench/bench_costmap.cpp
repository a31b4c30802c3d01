// Benchmark (not a test): the cost-map chain's stage times on one thread, side by side with the
// way ROS users build a maximum-height map today, and over a long drive. Prints JSON.
//
//   bench_costmap [attention_model.pt|uniform] [frames] [drive_frames] [drive.csv]
//
// The terrain is rolling hills (a 0.1 m bilinear raster); the robot drives a winding path at
// 0.4 m per frame; each frame one VLP-16-like scan (16 rings, 3750 azimuth samples: ~26 000
// points) is inserted into the persistent map and the cost-map computed. Scans are generated
// before any timing, so frames run back to back.
//  - "chain": n = 40 at 0.5 m, 80 at 0.25 m and 160 at 0.125 m cells (0.2, 0.2 and 0.125 m
//    voxels: octree_resolution may not exceed the cell), with clearing (the default) and
//    without, medians per stage over `frames` frames after 5 warm-up frames.
//  - "reference" (n = 40 at 0.5 m): the same scans through PCL's VoxelGrid (0.1 m), OctoMap's
//    own OcTree::insertPointCloud from the sensor origin (a ray cast per point, as octomap_server
//    does) and a walk over the occupied leaves within the grid's reach for each cell's highest
//    voxel top; with the ratio of its mapping time to the chain's (filter, insert, clearing,
//    extraction: the stages both have).
//  - "drive": `drive_frames` frames at n = 40 with clearing; every frame's stage times and the
//    OctoMap's stored leaves go to drive.csv (plotted by terp_training.bench.costmap_plot).
//    Then the last 100 frames once more on a map that saw only the 20 frames before them: if
//    the map's history cost time, the two medians would differ.
#include <octomap/OcTree.h>
#include <pcl/filters/voxel_grid.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "terp_costmap_layer/scan_simulator.h"
#include "terp_costmap_layer/terrain_costmap.h"

using namespace terp_costmap_layer;

namespace {

constexpr double kStep = 0.4;          // [m] driven per frame
constexpr double kSensorHeight = 0.6;  // [m] above the ground
constexpr int kWarmup = 5;

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

double nowMs() {
  using clock = std::chrono::steady_clock;
  return std::chrono::duration<double, std::milli>(clock::now().time_since_epoch()).count();
}

// Stationary: the same mix of slopes all along the drive, so frame times can be compared.
double hills(double x, double y) {
  return 1.5 * std::sin(0.21 * x) * std::cos(0.17 * y) + 0.8 * std::sin(0.07 * x + 0.11 * y + 1.0) +
         0.3 * std::cos(0.9 * x + 0.3 * y);
}

// The path: along x, winding +-8 m in y; the pose heads along it.
RobotPose poseAt(int k, const HeightField& ground) {
  const double x = kStep * k, y = 8.0 * std::sin(x / 40.0);
  const double yaw = std::atan2(8.0 / 40.0 * std::cos(x / 40.0), 1.0);
  return RobotPose{x, y, ground(x, y), yaw};
}

struct Frame {
  RobotPose pose;
  PointMatrix scan;
  Eigen::Vector3d sensor;
};

std::vector<Frame> makeFrames(int count, const HeightField& ground) {
  ScanPattern pattern;
  pattern.azimuth_samples = 3750;  // about half the rays point above the horizon and miss
  pattern.range_noise = 0.02;
  pattern.ceiling = 2.7;  // the hills stay below 1.5 + 0.8 + 0.3 m
  std::vector<Frame> frames(static_cast<std::size_t>(count));
  for (int k = 0; k < count; ++k) {
    Frame& f = frames[static_cast<std::size_t>(k)];
    f.pose = poseAt(k, ground);
    RobotPose sensor = f.pose;
    sensor.z += kSensorHeight;
    pattern.seed = static_cast<std::uint32_t>(k);
    f.scan = simulateScan(ground, sensor, pattern);
    f.sensor = Eigen::Vector3d(sensor.x, sensor.y, sensor.z);
  }
  return frames;
}

struct Config {
  int n;
  double resolution, octree_resolution, leaf;
};

TerrainCostmapParams paramsFor(const Config& c, bool clearing, const std::string& model) {
  TerrainCostmapParams p;
  p.elevation.grid_size = c.n;
  p.elevation.resolution = c.resolution;
  p.elevation.octree_resolution = c.octree_resolution;
  p.elevation.voxel_leaf_size = c.leaf;
  if (!clearing) p.elevation.clearing_rays = 0;
  p.attention.attention_model = model;
  p.attention.attention_threads = 1;
  return p;
}

struct Stages {
  std::vector<double> filter, insert, clear, extract, fill, features, attention, cost, total,
      mapping;
};

void record(Stages& s, const StageTimings& t) {
  s.filter.push_back(t.filter_ms);
  s.insert.push_back(t.insert_ms);
  s.clear.push_back(t.clear_ms);
  s.extract.push_back(t.extract_ms);
  s.fill.push_back(t.fill_ms);
  s.features.push_back(t.features_ms);
  s.attention.push_back(t.attention_ms);
  s.cost.push_back(t.cost_ms);
  s.total.push_back(t.total());
  s.mapping.push_back(t.filter_ms + t.insert_ms + t.clear_ms + t.extract_ms);
}

// The reference: PCL VoxelGrid -> OcTree::insertPointCloud (ray casting) -> leaf walk.
struct ReferenceTimes {
  std::vector<double> filter, insert, walk, mapping;
  double leaves = 0;
};

ReferenceTimes runReference(const std::vector<Frame>& frames, int count) {
  ReferenceTimes r;
  octomap::OcTree tree(0.2);
  const GridGeometry grid{40, 0.5};
  for (int k = 0; k < count; ++k) {
    const Frame& f = frames[static_cast<std::size_t>(k)];
    const double t0 = nowMs();
    auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    cloud->reserve(static_cast<std::size_t>(f.scan.rows()));
    for (Eigen::Index i = 0; i < f.scan.rows(); ++i) {
      cloud->push_back(pcl::PointXYZ(f.scan(i, 0), f.scan(i, 1), f.scan(i, 2)));
    }
    pcl::VoxelGrid<pcl::PointXYZ> voxel;
    voxel.setLeafSize(0.1f, 0.1f, 0.1f);
    voxel.setInputCloud(cloud);
    pcl::PointCloud<pcl::PointXYZ> filtered;
    voxel.filter(filtered);
    const double t1 = nowMs();
    octomap::Pointcloud points;
    points.reserve(filtered.size());
    for (const auto& p : filtered) points.push_back(p.x, p.y, p.z);
    tree.insertPointCloud(
        points, octomap::point3d(float(f.sensor.x()), float(f.sensor.y()), float(f.sensor.z())));
    const double t2 = nowMs();
    // Each cell's highest occupied voxel top, the grid heading-aligned around the pose.
    Grid top = Grid::Constant(grid.size, grid.size, -std::numeric_limits<float>::infinity());
    const double reach = grid.halfDiagonal(), c = std::cos(f.pose.yaw), s = std::sin(f.pose.yaw);
    const octomap::point3d lo(float(f.pose.x - reach), float(f.pose.y - reach),
                              float(f.pose.z - 5.0));
    const octomap::point3d hi(float(f.pose.x + reach), float(f.pose.y + reach),
                              float(f.pose.z + 5.0));
    for (auto it = tree.begin_leafs_bbx(lo, hi), end = tree.end_leafs_bbx(); it != end; ++it) {
      if (!tree.isNodeOccupied(*it)) continue;
      const double half = it.getSize() / 2.0, z = it.getZ() + half - f.pose.z;
      for (double x = it.getX() - half + 0.1; x < it.getX() + half; x += 0.2) {
        for (double y = it.getY() - half + 0.1; y < it.getY() + half; y += 0.2) {
          const double dx = x - f.pose.x, dy = y - f.pose.y;
          const int row = grid.forwardToRow(c * dx + s * dy);
          const int col = grid.leftToCol(-s * dx + c * dy);
          if (grid.contains(row, col)) top(row, col) = std::max(top(row, col), float(z));
        }
      }
    }
    const double t3 = nowMs();
    if (k < kWarmup) continue;
    r.filter.push_back(t1 - t0);
    r.insert.push_back(t2 - t1);
    r.walk.push_back(t3 - t2);
    r.mapping.push_back(t3 - t0);
    r.leaves += static_cast<double>(tree.getNumLeafNodes()) / (count - kWarmup);
  }
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string model = argc > 1 ? argv[1] : "uniform";
  const int frames = argc > 2 ? std::max(3, std::atoi(argv[2])) : 30;
  const int drive_frames = argc > 3 ? std::max(0, std::atoi(argv[3])) : 0;
  const std::string drive_csv = argc > 4 ? argv[4] : "";

  // The hills along the path, rasterised at 0.1 m (bilinear): scans then cost a grid look-up.
  const int total_frames = std::max(frames + kWarmup, drive_frames);
  const double x_lo = -40.0, x_hi = kStep * total_frames + 40.0, y_lo = -50.0, y_hi = 50.0;
  const double cell = 0.1;
  Grid heights(static_cast<Eigen::Index>((y_hi - y_lo) / cell) + 1,
               static_cast<Eigen::Index>((x_hi - x_lo) / cell) + 1);
  for (Eigen::Index iy = 0; iy < heights.rows(); ++iy) {
    for (Eigen::Index ix = 0; ix < heights.cols(); ++ix) {
      heights(iy, ix) = static_cast<float>(hills(x_lo + cell * ix, y_lo + cell * iy));
    }
  }
  const HeightField ground = gridHeightField(heights, x_lo, y_lo, cell);
  const double gen_start = nowMs();
  const std::vector<Frame> scans = makeFrames(total_frames, ground);
  std::fprintf(stderr, "bench_costmap: %d scans generated in %.1f s\n", total_frames,
               (nowMs() - gen_start) / 1000.0);

  std::printf("{\n  \"attention_model\": \"%s\", \"frames\": %d, \"drive_frames\": %d,\n",
              model.c_str(), frames, drive_frames);
  std::printf("  \"chain\": [\n");
  const Config configs[] = {{40, 0.5, 0.2, 0.1}, {80, 0.25, 0.2, 0.1}, {160, 0.125, 0.125, 0.1}};
  double ours_mapping_n40 = 0;
  for (int run = 0; run < 6; ++run) {
    const Config& c = configs[run / 2];
    const bool clearing = run % 2 == 0;
    TerrainCostmap costmap(paramsFor(c, clearing, model));
    Stages s;
    double points = 0, centroids = 0, voxels = 0, cleared = 0;
    for (int k = 0; k < frames + kWarmup; ++k) {
      const Frame& f = scans[static_cast<std::size_t>(k)];
      const InsertStats stats = costmap.addCloud(f.scan, f.pose, f.sensor);
      const TerrainFrame out = costmap.compute(f.pose);
      if (k < kWarmup) continue;
      record(s, out.timings);
      points += static_cast<double>(stats.input_points) / frames;
      centroids += static_cast<double>(stats.after_voxel_filter) / frames;
      voxels += static_cast<double>(stats.voxels_updated) / frames;
      cleared += static_cast<double>(stats.voxels_cleared) / frames;
    }
    if (run == 0) ours_mapping_n40 = median(s.mapping);
    std::printf(
        "    {\"n\": %d, \"resolution\": %g, \"octree_resolution\": %g, \"voxel_leaf_size\": %g, "
        "\"clearing\": %s,\n     \"mean_points\": %.0f, \"mean_centroids\": %.0f, "
        "\"mean_voxels_updated\": %.0f, \"mean_voxels_cleared\": %.1f,\n     \"median_ms\": "
        "{\"voxel_filter\": %.3f, \"octomap_insert\": %.3f, \"clearing\": %.3f, "
        "\"grid_extract\": %.3f, \"nn_fill\": %.3f, \"features\": %.3f, \"attention\": %.3f, "
        "\"cost\": %.3f, \"mapping\": %.3f, \"total\": %.3f},\n     \"max_total_ms\": %.3f}%s\n",
        c.n, c.resolution, c.octree_resolution, c.leaf, clearing ? "true" : "false", points,
        centroids, voxels, cleared, median(s.filter), median(s.insert), median(s.clear),
        median(s.extract), median(s.fill), median(s.features), median(s.attention), median(s.cost),
        median(s.mapping), median(s.total), *std::max_element(s.total.begin(), s.total.end()),
        run < 5 ? "," : "");
    std::fflush(stdout);
  }
  std::printf("  ],\n");

  const ReferenceTimes ref = runReference(scans, frames + kWarmup);
  std::printf(
      "  \"reference\": {\"n\": 40, \"resolution\": 0.5, \"octree_resolution\": 0.2, "
      "\"voxel_leaf_size\": 0.1, \"mean_octree_leaves\": %.0f,\n    \"median_ms\": "
      "{\"pcl_voxel_grid\": %.3f, \"octomap_insert_point_cloud\": %.3f, \"leaf_walk\": %.3f, "
      "\"mapping\": %.3f},\n    \"mapping_ratio_to_chain_with_clearing\": %.1f},\n",
      ref.leaves, median(ref.filter), median(ref.insert), median(ref.walk), median(ref.mapping),
      median(ref.mapping) / ours_mapping_n40);
  std::fflush(stdout);

  // The long drive: does a frame cost more as the map's history grows?
  std::ofstream csv;
  if (!drive_csv.empty() && drive_frames > 0) {
    csv.open(drive_csv);
    csv << "frame,x,y,points,filter_ms,insert_ms,clear_ms,extract_ms,attention_ms,total_ms,"
           "octree_leaves\n";
  }
  Stages d;
  std::vector<double> leaves;
  if (drive_frames > 0) {
    TerrainCostmap costmap(paramsFor(configs[0], true, model));
    for (int k = 0; k < drive_frames; ++k) {
      const Frame& f = scans[static_cast<std::size_t>(k)];
      costmap.addCloud(f.scan, f.pose, f.sensor);
      const TerrainFrame out = costmap.compute(f.pose);
      const StageTimings& t = out.timings;
      record(d, t);
      leaves.push_back(static_cast<double>(costmap.mapper().numLeaves()));  // untimed
      if (csv) {
        csv << k << ',' << f.pose.x << ',' << f.pose.y << ',' << f.scan.rows() << ',' << t.filter_ms
            << ',' << t.insert_ms << ',' << t.clear_ms << ',' << t.extract_ms << ','
            << t.attention_ms << ',' << t.total() << ',' << leaves.back() << '\n';
      }
    }
  }
  // History control: the drive's last 100 frames again, on a map that saw only the 20 before.
  std::vector<double> fresh, long_history;
  if (drive_frames >= 200) {
    TerrainCostmap costmap(paramsFor(configs[0], true, model));
    for (int k = drive_frames - 120; k < drive_frames; ++k) {
      const Frame& f = scans[static_cast<std::size_t>(k)];
      costmap.addCloud(f.scan, f.pose, f.sensor);
      const TerrainFrame out = costmap.compute(f.pose);
      if (k < drive_frames - 100) continue;
      fresh.push_back(out.timings.total());
      long_history.push_back(d.total[static_cast<std::size_t>(k)]);
    }
  }
  const auto halfMedian = [](const std::vector<double>& v, bool second) {
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    return second ? median(std::vector<double>(mid, v.end()))
                  : median(std::vector<double>(v.begin(), mid));
  };
  if (drive_frames > 1) {
    std::printf(
        "  \"drive\": {\"frames\": %d, \"median_total_ms\": %.3f, "
        "\"median_total_ms_first_half\": %.3f, \"median_total_ms_second_half\": %.3f, "
        "\"max_total_ms\": %.3f, \"max_octree_leaves\": %.0f, \"final_octree_leaves\": %.0f,\n"
        "    \"last_100_frames_median_total_ms\": {\"after_the_whole_drive\": %.3f, "
        "\"on_a_map_of_20_frames\": %.3f}}\n",
        drive_frames, median(d.total), halfMedian(d.total, false), halfMedian(d.total, true),
        *std::max_element(d.total.begin(), d.total.end()),
        *std::max_element(leaves.begin(), leaves.end()), leaves.back(), median(long_history),
        median(fresh));
  } else {
    std::printf("  \"drive\": null\n");
  }
  std::printf("}\n");
  return 0;
}
