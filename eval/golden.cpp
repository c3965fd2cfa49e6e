#include "eval/golden.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "core/error.hpp"
#include "io/atomic.hpp"

namespace ogm::eval {

namespace {
std::string fmt(const char* f, double a, double b = 0, double c = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}
}  // namespace

GoldenResult compareImages(const Image& a, const Image& e, const GoldenTolerance& tol) {
  GoldenResult r;
  if (a.width != e.width || a.height != e.height) {
    r.size_mismatch = true;
    r.message = "size " + std::to_string(a.width) + "x" + std::to_string(a.height) + " != expected " +
                std::to_string(e.width) + "x" + std::to_string(e.height);
    return r;
  }
  const std::size_t pixels = static_cast<std::size_t>(a.width) * a.height;
  std::size_t bad = 0;
  double se = 0;
  for (std::size_t i = 0; i < pixels; ++i) {
    int m = 0;
    for (int ch = 0; ch < 3; ++ch) {
      const int d = std::abs(static_cast<int>(a.rgba[4 * i + ch]) - static_cast<int>(e.rgba[4 * i + ch]));
      m = std::max(m, d);
      se += static_cast<double>(d) * d;
    }
    r.max_diff = std::max(r.max_diff, m);
    bad += m > tol.channel_levels;
  }
  r.bad_fraction = pixels ? static_cast<double>(bad) / static_cast<double>(pixels) : 0.0;
  const double mse = pixels ? se / (3.0 * static_cast<double>(pixels)) : 0.0;
  r.psnr_db = mse > 0 ? 10.0 * std::log10(255.0 * 255.0 / mse) : std::numeric_limits<double>::infinity();
  const bool frac_ok = r.bad_fraction <= tol.max_bad_fraction, psnr_ok = r.psnr_db >= tol.min_psnr_db;
  r.pass = frac_ok && psnr_ok;
  r.message = fmt("%.4f %% of pixels off by more than %.0f levels (allowed %.4f %%)", 100.0 * r.bad_fraction,
                  tol.channel_levels, 100.0 * tol.max_bad_fraction) +
              fmt(", max diff %.0f, PSNR %.2f dB (min %.1f)", r.max_diff, r.psnr_db, tol.min_psnr_db);
  r.message = (r.pass ? "ok: " : "golden mismatch: ") + r.message;
  return r;
}

GoldenResult checkGolden(const Image& actual, const std::filesystem::path& expected,
                         const std::filesystem::path& failure_dir, bool update, const GoldenTolerance& tol) {
  namespace fs = std::filesystem;
  if (update) {
    writePng(actual, expected);
    GoldenResult r;
    r.pass = true;
    r.psnr_db = std::numeric_limits<double>::infinity();
    r.message = "updated golden " + expected.string();
    return r;
  }
  GoldenResult r;
  Image exp;
  const bool have = fs::exists(expected);
  if (have) {
    exp = readPng(expected);
    r = compareImages(actual, exp, tol);
    if (r.pass) return r;
  } else {
    r.message = "golden image " + expected.string() + " is missing (run with update to create it)";
  }
  io::ensureWritableDir(failure_dir);
  const std::string stem = expected.stem().string();
  const fs::path pa = failure_dir / (stem + ".actual.png"), pe = failure_dir / (stem + ".expected.png"),
                 pd = failure_dir / (stem + ".diff.png");
  writePng(actual, pa);
  if (have) {
    writePng(exp, pe);
    if (!r.size_mismatch) {
      Image diff(actual.width, actual.height);
      for (std::size_t i = 0; i < diff.rgba.size(); i += 4)
        for (int ch = 0; ch < 3; ++ch)
          diff.rgba[i + ch] = static_cast<std::uint8_t>(
              std::min(255, 16 * std::abs(static_cast<int>(actual.rgba[i + ch]) - static_cast<int>(exp.rgba[i + ch]))));
      writePng(diff, pd);
    }
  }
  r.message += " (actual " + pa.string() + (have ? ", expected " + pe.string() : std::string()) +
               (have && !r.size_mismatch ? ", diff " + pd.string() : std::string()) + ")";
  return r;
}

}  // namespace ogm::eval
