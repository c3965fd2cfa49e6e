#pragma once
// Line plots through PLplot (pngcairo): one line per series with error bars.
#include <filesystem>
#include <string>
#include <vector>

namespace ogm::eval {

struct PlotSeries {
  std::string name;
  std::vector<double> x, y, err;  ///< err may be empty; NaN y values are skipped
};

struct PlotSpec {
  std::string title, xlabel, ylabel;
  int width = 800, height = 560;  ///< [px]
  bool y_from_zero = true;
};

/// Write a PNG line plot atomically. Throws core::Error when PLplot cannot write it.
void writeLinePlot(const std::vector<PlotSeries>& series, const PlotSpec& spec, const std::filesystem::path& file);

}  // namespace ogm::eval
