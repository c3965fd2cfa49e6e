#include "eval/plot.hpp"

#include <plplot.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>

#include "core/error.hpp"
#include "io/atomic.hpp"

namespace ogm::eval {

void writeLinePlot(const std::vector<PlotSeries>& series, const PlotSpec& spec, const std::filesystem::path& file) {
  static std::mutex m;  // PLplot keeps global state
  std::lock_guard<std::mutex> lock(m);
  io::AtomicPath out(file);
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const auto& s : series)
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.y[i])) continue;
      const double e = i < s.err.size() && std::isfinite(s.err[i]) ? s.err[i] : 0.0;
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i] - e);
      y1 = std::max(y1, s.y[i] + e);
    }
  if (!std::isfinite(x0)) x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  if (spec.y_from_zero) y0 = std::min(0.0, y0);
  if (y1 <= y0) y1 = y0 + 1;
  if (x1 <= x0) x1 = x0 + 1;
  const double pad = 0.05 * (y1 - y0);

  plsdev("pngcairo");
  plsfnam(out.tmp().c_str());
  plspage(0, 0, spec.width, spec.height, 0, 0);
  plscolbg(255, 255, 255);
  // colour map 0: black axes, then distinguishable line colours
  static const int pal[][3] = {{0, 0, 0},       {31, 119, 180},  {255, 127, 14}, {44, 160, 44},
                               {214, 39, 40},   {148, 103, 189}, {140, 86, 75},  {227, 119, 194},
                               {127, 127, 127}, {188, 189, 34},  {23, 190, 207}};
  const int npal = static_cast<int>(sizeof pal / sizeof pal[0]);
  plscmap0n(npal + 1);
  plscol0(0, 255, 255, 255);
  for (int i = 0; i < npal; ++i) plscol0(i + 1, pal[i][0], pal[i][1], pal[i][2]);
  plinit();
  plfontld(1);
  plcol0(1);
  plenv(x0 - 0.02 * (x1 - x0), x1 + 0.02 * (x1 - x0), y0, y1 + pad + 0.12 * (y1 - y0), 0, 0);
  pllab(spec.xlabel.c_str(), spec.ylabel.c_str(), spec.title.c_str());
  std::vector<PLINT> opts, colours, styles;
  std::vector<PLFLT> widths;
  std::vector<std::string> names;
  for (std::size_t k = 0; k < series.size(); ++k) {
    const auto& s = series[k];
    const int col = 2 + static_cast<int>(k % (npal - 1));
    plcol0(col);
    plwidth(2.0);
    std::vector<PLFLT> xs, ys, lo, hi;
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.y[i])) continue;
      xs.push_back(s.x[i]);
      ys.push_back(s.y[i]);
      const double e = i < s.err.size() && std::isfinite(s.err[i]) ? s.err[i] : 0.0;
      lo.push_back(s.y[i] - e);
      hi.push_back(s.y[i] + e);
    }
    if (!xs.empty()) {
      plline(static_cast<PLINT>(xs.size()), xs.data(), ys.data());
      plwidth(1.0);
      if (!s.err.empty()) plerry(static_cast<PLINT>(xs.size()), xs.data(), lo.data(), hi.data());
      plpoin(static_cast<PLINT>(xs.size()), xs.data(), ys.data(), 17);
    }
    opts.push_back(PL_LEGEND_LINE);
    colours.push_back(col);
    styles.push_back(1);
    widths.push_back(2.0);
    names.push_back(s.name);
  }
  if (!series.empty()) {
    std::vector<const char*> texts;
    for (const auto& n : names) texts.push_back(n.c_str());
    std::vector<PLINT> zeros(series.size(), 0), tcol(series.size(), 1);
    std::vector<PLFLT> fzeros(series.size(), 0.0);
    PLFLT lw = 0, lh = 0;
    plcol0(1);
    pllegend(&lw, &lh, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX,
             PL_POSITION_TOP | PL_POSITION_LEFT | PL_POSITION_INSIDE, 0.02, 0.02, 0.1, 0, 1, 1, 0, 0,
             static_cast<PLINT>(series.size()), opts.data(), 1.0, 1.0, 1.5, 1.0, tcol.data(), texts.data(), nullptr,
             nullptr, nullptr, nullptr, colours.data(), styles.data(), widths.data(), nullptr, nullptr, nullptr,
             nullptr);
  }
  plend();
  std::error_code ec;
  if (!std::filesystem::exists(out.tmp(), ec) || std::filesystem::file_size(out.tmp(), ec) == 0)
    throw core::Error("eval::writeLinePlot: PLplot wrote nothing for " + file.string());
  out.commit();
}

}  // namespace ogm::eval
