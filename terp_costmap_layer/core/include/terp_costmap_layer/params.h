// Parameters of the TERP cost-map core, one struct per component. Each field is declared once in
// forEachField() with its unit and inclusive range; defaults are the in-class initialisers.
// ROS parameters, dynamic_reconfigure and the Python bindings all map onto these structs.
#pragma once

#include <string>

#include "terp_common/param_fields.h"

namespace terp_costmap_layer {

using terp_common::applyParams;
using terp_common::checkRanges;
using terp_common::kUnbounded;
using terp_common::ParameterError;
using terp_common::ParamField;
using terp_common::paramFields;
using terp_common::ParamMap;
using terp_common::ParamValue;
using terp_common::toParamMap;

/// ElevationMapper: point cloud -> OctoMap -> robot-centred, heading-aligned max-elevation grid.
struct ElevationMapParams {
  int grid_size = 40;               ///< n [cells], even; the paper's 40 x 40
  double resolution = 0.5;          ///< [m/cell] of the n x n grid; authors 0.5 (20 m x 20 m)
  double voxel_leaf_size = 0.1;     ///< [m] voxel-filter leaf (PCL VoxelGrid's) before OctoMap
  double octree_resolution = 0.2;   ///< [m] OctoMap voxel edge (heights are kept exactly per voxel)
  double min_relative_z = -5.0;     ///< [m] points lower than this below the robot are dropped
  double max_relative_z = 5.0;      ///< [m] points higher than this above the robot are dropped
  double self_filter_radius = 0.0;  ///< [m] points horizontally closer to the robot are dropped
  double keep_radius = 30.0;        ///< [m] OctoMap content farther away than this is deleted
  double robot_frame_height = 0.0;  ///< [m] height of the pose frame above the ground below it
  int clearing_rays = 10000;        ///< most rays per cloud that clear what they pass; 0 = off
  double clearing_tolerance = 0.1;  ///< [m] a ray clears a voxel it passes this far below its top
  // What moves is not terrain (motion_tracker.h): clusters of the cloud's obstacle band, tracked
  // from cloud to cloud; where one has moved on, the columns it left are forgotten.
  double motion_band_min = 0.3;     ///< [m] lowest band point above the local ground
  double motion_band_max = 2.5;     ///< [m] highest band point above the local ground
  double motion_cluster_gap = 0.4;  ///< [m] band points closer than this share a cluster
  double motion_max_size = 1.5;     ///< [m] larger clusters (their box's diagonal) are static
  double motion_min_travel = 0.4;   ///< [m] a track that moved this far moves; 0 = off
  double motion_max_speed = 3.0;    ///< [m/s] fastest thing followed from cloud to cloud
  double motion_trail_time = 3.0;   ///< [s] how far back a track's footprints are kept

  template <class Self, class F>
  static void forEachField(Self& s, F&& f) {
    f(ParamField{"grid_size", "cells", 8, 1024, "side n of the robot-centred grid (even)"},
      s.grid_size);
    f(ParamField{"resolution", "m/cell", 0.02, 10.0, "edge of one grid cell"}, s.resolution);
    f(ParamField{"voxel_leaf_size", "m", 0.01, 2.0,
                 "voxel filter leaf size (centroid per leaf, as PCL's VoxelGrid)"},
      s.voxel_leaf_size);
    f(ParamField{"octree_resolution", "m", 0.01, 2.0, "OctoMap voxel size (<= resolution)"},
      s.octree_resolution);
    f(ParamField{"min_relative_z", "m", -100.0, 0.0, "lowest kept point, relative to the robot"},
      s.min_relative_z);
    f(ParamField{"max_relative_z", "m", 0.0, 100.0, "highest kept point, relative to the robot"},
      s.max_relative_z);
    f(ParamField{"self_filter_radius", "m", 0.0, 10.0, "drop points this close (robot body)"},
      s.self_filter_radius);
    f(ParamField{"keep_radius", "m", 1.0, 10000.0,
                 "forget the map beyond this distance (>= the grid half-diagonal)"},
      s.keep_radius);
    f(ParamField{"robot_frame_height", "m", -10.0, 10.0, "pose frame height above the ground"},
      s.robot_frame_height);
    f(ParamField{"clearing_rays", "rays", 0, 100000,
                 "rays per cloud (from its sensor origin) that clear the voxels they pass below "
                 "the top of, inside the grid (0 = no clearing)"},
      s.clearing_rays);
    f(ParamField{"clearing_tolerance", "m", 0.0, 2.0,
                 "a ray clears a voxel only where it passes this far below the voxel's top"},
      s.clearing_tolerance);
    f(ParamField{"motion_band_min", "m", 0.0, 10.0,
                 "lowest height above the local ground (the cloud's lowest point within one "
                 "grid cell around) of the points whose clusters are tracked for motion"},
      s.motion_band_min);
    f(ParamField{"motion_band_max", "m", 0.0, 100.0,
                 "highest height above the local ground of the points tracked for motion"},
      s.motion_band_max);
    f(ParamField{"motion_cluster_gap", "m", 0.05, 5.0,
                 "band points horizontally closer than this belong to one cluster"},
      s.motion_cluster_gap);
    f(ParamField{"motion_max_size", "m", 0.1, 50.0,
                 "clusters whose bounding box has a longer diagonal are static (walls, slopes)"},
      s.motion_max_size);
    f(ParamField{"motion_min_travel", "m", 0.0, 50.0,
                 "a track whose centroid travelled this far within motion_trail_time moves, and "
                 "the columns it left are forgotten (0 = no motion tracking)"},
      s.motion_min_travel);
    f(ParamField{"motion_max_speed", "m/s", 0.1, 50.0,
                 "fastest obstacle a track follows from one cloud to the next"},
      s.motion_max_speed);
    f(ParamField{"motion_trail_time", "s", 0.1, 60.0,
                 "how long a track keeps the footprints it left (and the window its travel is "
                 "measured over)"},
      s.motion_trail_time);
  }
  /// Throws ParameterError naming the first invalid field.
  void validate() const;
  /// Side of the square of OctoMap columns the mapper keeps summarised around the robot: every
  /// column within the grid's half-diagonal, and two more each way.
  int windowColumns() const;
  static constexpr int kMaxWindowColumns = 2048;  ///< 32 MiB of column summaries
};

/// How cells that no point ever fell into are written to costmap_2d.
enum class UnknownCellPolicy {
  kFilled,         ///< use the nearest-neighbour filled cost (authors; default)
  kNoInformation,  ///< write costmap_2d NO_INFORMATION (255)
};

/// How E_N and A combine into the raw cost-map before scaling (paper Eq. 11).
enum class CostForm {
  kShifted,  ///< (E_N - min E_N) (element-wise) A / mean|A| (default)
  kAuthors,  ///< E_N (element-wise) A, as the authors
};

/// Cost-map: C = E_N (element-wise) A, scaled to 0..100, C > C_max -> lethal (paper Eq. 11-12).
/// Deviation (cost_form "shifted", the default): E_N is shifted to start at 0 before the
/// weighting. E_N is negative on ground below the clearance, so the authors' product makes a
/// low cell *cheaper* the more it is attended, and on low terrain the per-frame minimum is such a
/// cell: most of the map then scales above C_max. Shifted, a higher attention always means a
/// higher cost; with a uniform mask both forms give the same scaled map. A / mean|A| gives
/// min_cost_span the unit of E_N (metres) for any attention model.
/// The defaults are the configuration TERP was evaluated with (min_cost_span 1, slope_weight 3,
/// max_step 0.13: docs/costmap.md says how each was decided); 0 restores the authors' cost.
/// Addition (slope_weight, 0 = off as the authors): slope_weight x G joins E_N before the
/// weighting. E_N alone makes low ground cheap whatever its slope, and the least-cost path then
/// follows the contour lines of a hillside down into the pits, across the slope.
/// Addition (max_step, 0 = off as the authors): the per-frame min-max scaling decides what is
/// lethal relative to the frame's range, so a kerb on otherwise flat ground may or may not be;
/// a step higher than max_step (terrain_features.h stepCells()) is lethal at any scaling.
/// Addition (unobserved_max_cost, 100 = off as the authors): with LiDAR maps most cells are not
/// observed and are filled from their nearest observed neighbour, so the ground hidden behind a
/// crest takes the crest's height and can turn lethal; capped at or below c_max it stays costly
/// but passable until it is seen.
struct CostParams {
  double ground_clearance = 0.13;  ///< c [m], Husky datasheet (paper Eq. 3)
  double c_max = 80.0;             ///< C_max on the 0..100 scale; authors 80
  double min_cost_span = 1.0;      ///< [m, weighted] floor of max(C) - min(C); 0 = authors
  double slope_weight = 3.0;       ///< [m] cost of G = 1 (45 deg) in metres of E_N; 0 = authors
  double max_step = 0.13;          ///< [m] steps higher than this are lethal (stepCells); 0 = off
  double max_face = 0.15;          ///< [m] faces inside a column higher are lethal; 0 = off
  double unobserved_max_cost = 100.0;    ///< scaled-cost cap of unobserved cells; 100 = authors
  std::string unknown_cells = "filled";  ///< "filled" or "no_information"
  std::string cost_form = "shifted";     ///< "shifted" or "authors"

  template <class Self, class F>
  static void forEachField(Self& s, F&& f) {
    f(ParamField{"ground_clearance", "m", 0.0, 2.0, "robot ground clearance c (Eq. 3)"},
      s.ground_clearance);
    f(ParamField{"c_max", "", 0.0, 100.0, "cells with scaled cost above this are lethal"}, s.c_max);
    f(ParamField{"min_cost_span", "", 0.0, kUnbounded,
                 "lower bound of the min-max scaling span; keeps near-flat maps from being "
                 "stretched to lethal (0 = pure per-frame min-max as the authors)"},
      s.min_cost_span);
    f(ParamField{"slope_weight", "m", 0.0, 100.0,
                 "adds slope_weight x G (|grad E|, 1 = 45 deg) to E_N before the weighting, so "
                 "steep ground costs as much as that many metres of elevation (0 = authors)"},
      s.slope_weight);
    f(ParamField{"max_step", "m", 0.0, 10.0,
                 "cells on a step (a kerb, wall, rock or ditch edge) higher than this are lethal "
                 "whatever the scaling, e.g. the chassis clearance (0 = off, as the authors)"},
      s.max_step);
    f(ParamField{"max_face", "m", 0.0, 10.0,
                 "cells holding an OctoMap column whose points span more than this in height, "
                 "beyond what the cell's slope explains, are lethal: a face inside the cell, "
                 "such as a ditch's far wall, which its highest point hides (0 = off)"},
      s.max_face);
    f(ParamField{"unobserved_max_cost", "", 0.0, 100.0,
                 "caps the scaled cost of cells no point fell into (their E is filled from the "
                 "nearest observed cell, behind a crest the crest's height); at or below c_max "
                 "they are never lethal (100 = no cap, as the authors)"},
      s.unobserved_max_cost);
    f(ParamField{"unknown_cells", "", 0, 0, "\"filled\" (NN-filled cost) or \"no_information\""},
      s.unknown_cells);
    f(ParamField{"cost_form", "", 0, 0,
                 "\"shifted\": (E_N - min E_N) * A / mean|A|; \"authors\": E_N * A"},
      s.cost_form);
  }
  /// The paper's scaling, without this project's additions: min_cost_span, slope_weight,
  /// max_step and max_face 0 (the shifted cost form, the rest as the defaults). The tests of Eq.
  /// 11-12 and their golden files use it.
  static CostParams paper() {
    CostParams p;
    p.min_cost_span = p.slope_weight = p.max_step = p.max_face = 0.0;
    return p;
  }
  void validate() const;
  UnknownCellPolicy unknownCellPolicy() const;  ///< parsed unknown_cells (validate() first)
  CostForm costForm() const;                    ///< parsed cost_form (validate() first)
};

/// AttentionModel selection.
struct AttentionParams {
  /// "uniform" (A = 1: TERP without attention) or the path of a TorchScript file E_N -> A.
  std::string attention_model = "uniform";
  int attention_threads = 1;  ///< libtorch intra-op threads [1, 64] (process-wide setting)

  template <class Self, class F>
  static void forEachField(Self& s, F&& f) {
    f(ParamField{"attention_model", "", 0, 0, "\"uniform\" or a TorchScript file path"},
      s.attention_model);
    f(ParamField{"attention_threads", "threads", 1, 64, "libtorch intra-op threads"},
      s.attention_threads);
  }
  void validate() const;
};

/// TerrainMemory: the ground seen so far, in world-aligned cells of the grid's resolution (beyond
/// the paper; the route is planned over it).
struct MemoryParams {
  /// [m] side of the square around the robot the memory keeps (tiles wholly outside it are
  /// dropped): 200 m at 0.5 m is at most 64 tiles, 2.4 MB; 0 = no memory
  double memory_extent = 200.0;

  template <class Self, class F>
  static void forEachField(Self& s, F&& f) {
    f(ParamField{"memory_extent", "m", 0.0, 100000.0,
                 "side of the square around the robot whose ground the memory keeps, at least "
                 "the grid's side (0 = no memory)"},
      s.memory_extent);
  }
};

/// Everything the TerrainCostmap pipeline needs. Field names are unique across the
/// components, so a flat ParamMap addresses them without prefixes.
struct TerrainCostmapParams {
  ElevationMapParams elevation;
  CostParams cost;
  AttentionParams attention;
  MemoryParams memory;

  template <class Self, class F>
  static void forEachField(Self& s, F&& f) {
    ElevationMapParams::forEachField(s.elevation, f);
    CostParams::forEachField(s.cost, f);
    AttentionParams::forEachField(s.attention, f);
    MemoryParams::forEachField(s.memory, f);
  }
  void validate() const;
};

}  // namespace terp_costmap_layer
