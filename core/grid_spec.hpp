#pragma once
// Ego-centred grid geometry (DESIGN.md "Frames and conventions"): ego heading to the
// right of the image (+column), left of the ego up (-row). For an N x N grid a point
// (x, y) falls in row r = floor(N/2 - y/res), column c = floor(N/2 + x/res).
#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <string>

namespace ogm::core {

struct Cell {
  int row = 0;
  int col = 0;
  bool operator==(const Cell& o) const { return row == o.row && col == o.col; }
};

struct GridSpec {
  int rows = 128;            ///< cells along the ego's y axis
  int cols = 128;            ///< cells along the ego's x axis
  double resolution = 0.33;  ///< cell size [m/cell]

  /// Grid covering extent_m x extent_m at `resolution`; throws core::Error when the
  /// extent does not divide into whole cells.
  static GridSpec fromExtent(double extent_x_m, double extent_y_m, double resolution);

  /// Throws core::Error for non-positive sizes or resolution.
  void validate() const;
  std::size_t cellCount() const { return static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols); }
  double extentX() const { return cols * resolution; }  ///< [m]
  double extentY() const { return rows * resolution; }  ///< [m]

  /// Cell of an ego-frame point, or std::nullopt outside the grid (hot-path variant).
  std::optional<Cell> cell(double x, double y) const;
  /// Cell of an ego-frame point; throws core::Error outside the grid.
  Cell cellOrThrow(double x, double y) const;
  /// Ego-frame centre of a cell [m].
  Eigen::Vector2d cellCentre(int row, int col) const;
  bool contains(int row, int col) const { return row >= 0 && row < rows && col >= 0 && col < cols; }
  std::size_t index(int row, int col) const {
    return static_cast<std::size_t>(row) * static_cast<std::size_t>(cols) + static_cast<std::size_t>(col);
  }
  bool operator==(const GridSpec& o) const { return rows == o.rows && cols == o.cols && resolution == o.resolution; }
  bool operator!=(const GridSpec& o) const { return !(*this == o); }
  std::string str() const;  ///< "128x128@0.33m"
};

}  // namespace ogm::core
