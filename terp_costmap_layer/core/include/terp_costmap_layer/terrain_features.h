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

/// Cells on a step: a kerb, a wall, a rock or a ditch edge, where the height changes between two
/// neighbouring cells (along a row or a column) by more than `max_step` [m] beyond what the
/// ground on either side explains. For the difference d_i = E(i + 1) - E(i) of one edge, its step
/// is |d_i - mean(d_(i-1), d_(i+1))| over the neighbouring differences that exist (0 if none):
/// a kerb of height s on flat ground is a step of s, a one-cell rock of height s one of 1.5 s,
/// while a plane or any quadratic hill is none, however steep (a slope is the tilt check's job,
/// and at a 0.5 m cell a drivable 25 deg slope already differs by 0.23 m between neighbours).
/// Both cells of a step edge are marked. Only edges between observed cells count, and only
/// observed differences enter the mean (a filled region is not a measurement). max_step <= 0
/// marks nothing.
///
/// `slope_reach` [m] (0: none) is how far a cell's height may lie off its top along the ground,
/// for heights measured by sparse points: an edge is a step only where it passes
/// max_step + slope_reach s, s the ground's slope at the edge judged without the edge itself
/// (the mean neighbouring difference along the line over `resolution` [m], and across it the
/// mean of the two cells' differences between their observed neighbours). A kerb on level
/// ground has s = 0 and stays a step of its height. Throws std::invalid_argument if the shapes
/// differ, or if slope_reach is negative or not finite, or slope_reach > 0 without resolution > 0.
MaskGrid stepCells(const Grid& elevation, const MaskGrid& observed, double max_step,
                   double slope_reach = 0.0, double resolution = 0.0);

/// Cells holding a face: an OctoMap column inside the cell whose points span more than
/// `max_face` [m] in height beyond what the cell's slope explains across the column, i.e.
/// column_span > max_face + sqrt(2) column_size G (the column's diagonal on a plane of gradient
/// G). `column_span` is ElevationMap::column_span, `gradient` G of the same grid, `column_size`
/// the OctoMap voxel edge [m]. A ditch seen from afar is one: its floor gets no point, its far
/// wall's highest point is the rim, and the cells' highest points (stepCells()) see level ground.
/// max_face <= 0 or an empty `column_span` marks nothing. Throws std::invalid_argument if the
/// shapes differ.
MaskGrid faceCells(const Grid& column_span, const Grid& gradient, double column_size,
                   double max_face);

/// The heading gradient vector h (paper Eq. 4): the n/2 cells of G straight ahead of the robot,
/// nearest first, i.e. G(n/2 - 1, n/2), G(n/2 - 2, n/2), ..., G(0, n/2).
Eigen::VectorXf headingGradientVector(const Grid& gradient);

}  // namespace terp_costmap_layer
