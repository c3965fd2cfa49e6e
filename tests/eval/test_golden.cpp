// The golden-image tolerance of DESIGN.md and the failure artefacts.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "eval/golden.hpp"

using ogm::eval::compareImages;
using ogm::eval::Image;

TEST(Golden, ToleranceRule) {
  const Image a(100, 100, {100, 100, 100});
  Image b = a;
  EXPECT_TRUE(compareImages(a, b).pass);
  EXPECT_TRUE(std::isinf(compareImages(a, b).psnr_db));
  b.at(5, 5)[0] = 110;  // 1 pixel of 10,000 (0.01 %) off by 10: allowed
  auto r = compareImages(a, b);
  EXPECT_TRUE(r.pass) << r.message;
  EXPECT_EQ(r.max_diff, 10);
  for (int i = 0; i < 20; ++i) b.at(i, 50)[1] = 104;  // 21 pixels (0.21 %) off by > 3
  r = compareImages(a, b);
  EXPECT_FALSE(r.pass);
  EXPECT_NEAR(r.bad_fraction, 0.0021, 1e-12);
  EXPECT_NE(r.message.find("0.2100 %"), std::string::npos) << r.message;
  Image c(100, 100, {102, 98, 102});  // every pixel off by 2: within levels, PSNR 42.1 dB
  EXPECT_TRUE(compareImages(a, c).pass);
  Image d(100, 100, {103, 97, 103});  // off by 3: within levels, but PSNR 38.6 dB < 40
  r = compareImages(a, d);
  EXPECT_FALSE(r.pass) << r.message;
  EXPECT_NEAR(r.psnr_db, 10 * std::log10(255.0 * 255.0 / 9.0), 1e-9);
  EXPECT_FALSE(compareImages(a, Image(50, 100)).pass);
}

TEST(Golden, FailureWritesActualExpectedAndDiff) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(OGM_BINARY_DIR) / "test-golden-tmp";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const Image a(16, 16, {0, 0, 255});
  auto r = ogm::eval::checkGolden(a, dir / "g.png", dir / "fail");
  EXPECT_FALSE(r.pass);
  EXPECT_NE(r.message.find("missing"), std::string::npos) << r.message;
  r = ogm::eval::checkGolden(a, dir / "g.png", dir / "fail", /*update=*/true);
  EXPECT_TRUE(r.pass);
  EXPECT_TRUE(ogm::eval::checkGolden(a, dir / "g.png", dir / "fail").pass);
  const Image b(16, 16, {255, 0, 0});
  r = ogm::eval::checkGolden(b, dir / "g.png", dir / "fail");
  EXPECT_FALSE(r.pass);
  EXPECT_NE(r.message.find("100.0000 %"), std::string::npos) << r.message;
  for (const char* f : {"g.actual.png", "g.expected.png", "g.diff.png"}) EXPECT_TRUE(fs::exists(dir / "fail" / f)) << f;
  const Image diff = ogm::eval::readPng(dir / "fail" / "g.diff.png");
  EXPECT_EQ(diff.rgb(3, 3), (ogm::eval::Rgb{255, 0, 255}));
  fs::remove_all(dir);
}
