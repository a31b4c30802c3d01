// Grid operations on the elevation map E (paper Sec. III-C, IV-A). All grids follow grid.h.
#pragma once

#include <Eigen/Core>

#include "terp_costmap_layer/grid.h"

namespace terp_costmap_layer {

/// Replaces every cell where `observed` is false by the value of the nearest observed cell
/// (Euclidean distance between cell centres; exact, O(n^2) via a separable distance transform).
/// Ties go to the observed cell with the smaller (row, column). If no cell is observed, `values`
/// is left unchanged. Throws std::invalid_argument if the shapes differ.
void nearestNeighbourFill(Grid& values, const MaskGrid& observed);

/// Normalised elevation E_N (paper Eq. 3). `elevation` is E [m] relative to the robot,
/// `ground_clearance` is c [m]; e_max / e_min are taken over the whole grid:
///   E_N = (E - c) + 0.1 (e_max - e_min)   where E - c > 0,
///   E_N = (E - c)                          otherwise (a cell exactly at c is "otherwise").
/// Returns [m].
Grid normalizedElevation(const Grid& elevation, double ground_clearance);

/// G = ||grad E||_2 (paper Eq. 4), dimensionless slope [m/m]. Derivatives as numpy.gradient with
/// spacing `resolution` [m]: central differences inside, one-sided first differences on the border.
Grid elevationGradient(const Grid& elevation, double resolution);

/// The heading gradient vector h (paper Eq. 4): the n/2 cells of G straight ahead of the robot,
/// nearest first, i.e. G(n/2 - 1, n/2), G(n/2 - 2, n/2), ..., G(0, n/2).
Eigen::VectorXf headingGradientVector(const Grid& gradient);

}  // namespace terp_costmap_layer
