#include "terp_costmap_layer/motion_tracker.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <tuple>
#include <unordered_map>

namespace terp_costmap_layer {

namespace {

// Union-find over point indices, with path halving.
struct DisjointSets {
  explicit DisjointSets(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  std::size_t find(std::size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  }
  void join(std::size_t a, std::size_t b) { parent[find(a)] = find(b); }
  std::vector<std::size_t> parent;
};

// The union of sorted unique column lists, sorted and unique.
void mergeInto(std::vector<ColumnKey>& into, const std::vector<ColumnKey>& more) {
  std::vector<ColumnKey> out;
  out.reserve(into.size() + more.size());
  std::set_union(into.begin(), into.end(), more.begin(), more.end(), std::back_inserter(out));
  into.swap(out);
}

}  // namespace

std::vector<BandCluster> bandClusters(const std::vector<Eigen::Vector3f>& points,
                                      const ElevationMapParams& params,
                                      const std::function<int(double)>& key) {
  // The lowest point per ground cell, then per 3 x 3 block around each point.
  const double res = params.resolution;
  std::unordered_map<std::int64_t, float> lowest;
  lowest.reserve(points.size());
  const auto cellOf = [res](double v) { return static_cast<std::int64_t>(std::floor(v / res)); };
  for (const Eigen::Vector3f& p : points) {
    const std::int64_t k = packedKey(cellOf(p.x()), cellOf(p.y()));
    const auto it = lowest.find(k);
    if (it == lowest.end()) {
      lowest.emplace(k, p.z());
    } else {
      it->second = std::min(it->second, p.z());
    }
  }
  std::vector<Eigen::Vector2d> band;
  std::vector<const Eigen::Vector3f*> source;
  for (const Eigen::Vector3f& p : points) {
    const std::int64_t cx = cellOf(p.x()), cy = cellOf(p.y());
    float ground = std::numeric_limits<float>::infinity();
    for (std::int64_t dy = -1; dy <= 1; ++dy) {
      for (std::int64_t dx = -1; dx <= 1; ++dx) {
        const auto it = lowest.find(packedKey(cx + dx, cy + dy));
        if (it != lowest.end()) ground = std::min(ground, it->second);
      }
    }
    const double height = p.z() - ground;
    if (height >= params.motion_band_min && height <= params.motion_band_max) {
      band.emplace_back(p.x(), p.y());
      source.push_back(&p);
    }
  }
  // Single linkage: points of neighbouring hash cells (side gap) closer than the gap.
  const double gap = params.motion_cluster_gap, gap2 = gap * gap;
  const auto hashOf = [gap](double v) { return static_cast<std::int64_t>(std::floor(v / gap)); };
  std::unordered_map<std::int64_t, std::vector<std::size_t>> buckets;
  buckets.reserve(band.size());
  for (std::size_t i = 0; i < band.size(); ++i) {
    buckets[packedKey(hashOf(band[i].x()), hashOf(band[i].y()))].push_back(i);
  }
  DisjointSets sets(band.size());
  for (std::size_t i = 0; i < band.size(); ++i) {
    const std::int64_t hx = hashOf(band[i].x()), hy = hashOf(band[i].y());
    for (std::int64_t dy = -1; dy <= 1; ++dy) {
      for (std::int64_t dx = -1; dx <= 1; ++dx) {
        const auto it = buckets.find(packedKey(hx + dx, hy + dy));
        if (it == buckets.end()) continue;
        for (const std::size_t j : it->second) {
          if (j > i && (band[i] - band[j]).squaredNorm() < gap2) sets.join(i, j);
        }
      }
    }
  }
  std::unordered_map<std::size_t, std::size_t> index;  // set root -> cluster
  std::vector<BandCluster> clusters;
  for (std::size_t i = 0; i < band.size(); ++i) {
    const auto [it, fresh] = index.emplace(sets.find(i), clusters.size());
    if (fresh) clusters.emplace_back();
    BandCluster& c = clusters[it->second];
    c.centroid += band[i];
    c.box.extend(band[i]);
    ++c.points;
    const int kx = key(source[i]->x()), ky = key(source[i]->y());
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) c.footprint.push_back({kx + dx, ky + dy});
    }
  }
  for (BandCluster& c : clusters) {
    c.centroid /= static_cast<double>(c.points);
    std::sort(c.footprint.begin(), c.footprint.end());
    c.footprint.erase(std::unique(c.footprint.begin(), c.footprint.end()), c.footprint.end());
  }
  return clusters;
}

MotionTracker::MotionTracker(const ElevationMapParams& params) : params_(params) {
  params_.validate();
}

void MotionTracker::clear() {
  tracks_.clear();
  present_.clear();
  started_ = false;
}

std::size_t MotionTracker::confirmedTracks() const {
  return static_cast<std::size_t>(std::count_if(tracks_.begin(), tracks_.end(), [&](const auto& t) {
    return t.confirmed && t.last_stamp == last_stamp_;
  }));
}

std::vector<ColumnKey> MotionTracker::leftBy(std::size_t i) const {
  std::vector<ColumnKey> left;
  for (const auto& [when, footprint] : tracks_.at(i).left) mergeInto(left, footprint);
  return left;
}

std::vector<ColumnKey> MotionTracker::release(std::size_t i) {
  const std::vector<ColumnKey> left = leftBy(i);
  tracks_.at(i).left.clear();
  std::vector<ColumnKey> gone;
  std::set_difference(left.begin(), left.end(), present_.begin(), present_.end(),
                      std::back_inserter(gone));
  return gone;
}

void MotionTracker::update(const std::vector<BandCluster>& clusters, double stamp) {
  if (started_ && !(stamp > last_stamp_)) tracks_.clear();
  started_ = true;
  last_stamp_ = stamp;
  tracks_.erase(
      std::remove_if(tracks_.begin(), tracks_.end(),
                     [&](const MotionTrack& t) { return stamp - t.last_stamp > kLostTime; }),
      tracks_.end());

  // Candidate pairs within each track's gate, nearest first.
  std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;  // distance, track, cluster
  for (std::size_t t = 0; t < tracks_.size(); ++t) {
    const MotionTrack& track = tracks_[t];
    const double age = stamp - track.last_stamp;
    const Eigen::Vector2d predicted = track.centroid + track.velocity * age;
    const double gate = params_.motion_max_speed * age + params_.motion_cluster_gap;
    for (std::size_t c = 0; c < clusters.size(); ++c) {
      if (clusters[c].size() > params_.motion_max_size) continue;
      const double d = (clusters[c].centroid - predicted).norm();
      if (d <= gate) pairs.emplace_back(d, t, c);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  std::vector<int> cluster_track(clusters.size(), -1);
  std::vector<bool> track_taken(tracks_.size(), false);
  for (const auto& [d, t, c] : pairs) {
    if (track_taken[t] || cluster_track[c] >= 0) continue;
    track_taken[t] = true;
    cluster_track[c] = static_cast<int>(t);
  }

  const double window = params_.motion_trail_time;
  for (std::size_t c = 0; c < clusters.size(); ++c) {
    const BandCluster& cluster = clusters[c];
    if (cluster.size() > params_.motion_max_size) continue;
    if (cluster_track[c] < 0) {
      MotionTrack fresh;
      fresh.id = next_id_++;
      tracks_.push_back(std::move(fresh));
      cluster_track[c] = static_cast<int>(tracks_.size() - 1);
    }
    MotionTrack& track = tracks_[static_cast<std::size_t>(cluster_track[c])];
    if (!track.footprint.empty()) track.left.emplace_back(track.last_stamp, track.footprint);
    track.footprint = cluster.footprint;
    track.centroid = cluster.centroid;
    track.last_stamp = stamp;
    track.path.emplace_back(stamp, cluster.centroid);
    while (stamp - track.path.front().first > window) track.path.pop_front();
    while (!track.left.empty() && stamp - track.left.front().first > window) track.left.pop_front();
    const auto& [t0, c0] = track.path.front();
    const double duration = stamp - t0;
    const Eigen::Vector2d travel = cluster.centroid - c0;
    track.velocity = duration > 0 ? Eigen::Vector2d(travel / duration) : Eigen::Vector2d::Zero();
    if (!track.moving && duration >= kMinTrackTime && travel.norm() >= params_.motion_min_travel &&
        track.velocity.norm() <= params_.motion_max_speed) {
      track.moving = true;
    }
  }

  present_.clear();
  for (const BandCluster& cluster : clusters) mergeInto(present_, cluster.footprint);
}

}  // namespace terp_costmap_layer
