#pragma once
// Golden-image comparison with DESIGN.md's tolerance: llvmpipe may differ by 2-3 levels
// across CPUs, so an image passes when no more than 0.1 % of its pixels have a channel
// off by more than 3, and its PSNR is at least 40 dB (a backstop).
#include <filesystem>
#include <string>

#include "eval/image.hpp"

namespace ogm::eval {

struct GoldenTolerance {
  int channel_levels = 3;           ///< a pixel "differs" when a channel is off by more than this
  double max_bad_fraction = 0.001;  ///< share of differing pixels allowed [-]
  double min_psnr_db = 40.0;        ///< backstop [dB]
};

struct GoldenResult {
  bool pass = false;
  bool size_mismatch = false;
  double bad_fraction = 0;  ///< share of pixels with a channel off by more than channel_levels
  int max_diff = 0;         ///< largest channel difference [levels]
  double psnr_db = 0;       ///< infinity for identical images
  std::string message;      ///< one line: what failed and by how much (or "ok ...")
};

/// Compare two images under `tol`.
GoldenResult compareImages(const Image& actual, const Image& expected, const GoldenTolerance& tol = {});

/// Compare `actual` with the PNG `expected`. On failure (or a missing golden) writes
/// `<failure_dir>/<stem>.actual.png`, `.expected.png` and `.diff.png` (per-pixel absolute
/// difference, amplified x16) and names them in the message. With `update`, writes
/// `actual` as the new golden and passes.
GoldenResult checkGolden(const Image& actual, const std::filesystem::path& expected,
                         const std::filesystem::path& failure_dir, bool update = false,
                         const GoldenTolerance& tol = {});

}  // namespace ogm::eval
