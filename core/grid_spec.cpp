#include "core/grid_spec.hpp"

#include <cmath>
#include <cstdio>

#include "core/error.hpp"

namespace ogm::core {

GridSpec GridSpec::fromExtent(double ex, double ey, double res) {
  if (!(res > 0.0)) throw Error("GridSpec::fromExtent(...) : resolution " + std::to_string(res) + " m is not positive");
  const double nx = ex / res, ny = ey / res;
  if (std::abs(nx - std::round(nx)) > 1e-6 || std::abs(ny - std::round(ny)) > 1e-6) {
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "GridSpec::fromExtent(...) : extent %.4g x %.4g m is not a whole number of %.4g m cells", ex, ey,
                  res);
    throw Error(buf);
  }
  GridSpec g{static_cast<int>(std::lround(ny)), static_cast<int>(std::lround(nx)), res};
  g.validate();
  return g;
}

void GridSpec::validate() const {
  if (rows <= 0 || cols <= 0) {
    throw Error("GridSpec::validate() : size " + std::to_string(rows) + "x" + std::to_string(cols) +
                " is not positive");
  }
  if (!(resolution > 0.0) || !std::isfinite(resolution)) {
    throw Error("GridSpec::validate() : resolution " + std::to_string(resolution) + " m is not positive");
  }
}

std::optional<Cell> GridSpec::cell(double x, double y) const {
  const double r = std::floor(rows * 0.5 - y / resolution);
  const double c = std::floor(cols * 0.5 + x / resolution);
  if (!(r >= 0.0 && r < rows && c >= 0.0 && c < cols)) return std::nullopt;
  return Cell{static_cast<int>(r), static_cast<int>(c)};
}

Cell GridSpec::cellOrThrow(double x, double y) const {
  if (auto c = cell(x, y)) return *c;
  char buf[128];
  std::snprintf(buf, sizeof buf, "GridSpec::cell(...) : point (%.3f, %.3f) outside the grid", x, y);
  throw Error(buf);
}

Eigen::Vector2d GridSpec::cellCentre(int row, int col) const {
  return {(col + 0.5 - cols * 0.5) * resolution, (rows * 0.5 - row - 0.5) * resolution};
}

std::string GridSpec::str() const {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%dx%d@%.4gm", rows, cols, resolution);
  return buf;
}

}  // namespace ogm::core
