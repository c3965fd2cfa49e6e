// OSMesa renders: exact pixel colours (a silent black frame must fail), determinism,
// and golden images of a fixed grid and a fixed 3-D scene.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "core/error.hpp"
#include "eval/frame_renders.hpp"
#include "eval/golden.hpp"
#include "eval/render.hpp"

using ogm::eval::Image;
using ogm::eval::Renderer;
using ogm::eval::Rgb;

namespace {
ogm::core::GridSpec spec(int rows, int cols, double res) {
  ogm::core::GridSpec s;
  s.rows = rows;
  s.cols = cols;
  s.resolution = res;
  return s;
}
bool updateGolden() {
  const char* e = std::getenv("OGM_UPDATE_GOLDEN");
  return e && *e && std::string(e) != "0";
}
std::filesystem::path golden(const std::string& name) {
  return std::filesystem::path(OGM_SOURCE_DIR) / "assets" / "golden" / name;
}
std::filesystem::path failures() { return std::filesystem::path(OGM_BINARY_DIR) / "golden-failures"; }

// A fixed 3-D scene: a grid with a free corridor and occupied walls, a road disc of
// points, a building wall, two agents.
struct FixedScene {
  ogm::core::EvidentialGrid g{spec(64, 64, 0.5)};
  ogm::core::LabeledCloud cloud;
  std::vector<ogm::core::AgentRecord> agents;
  FixedScene() {
    for (int r = 0; r < 64; ++r)
      for (int c = 0; c < 64; ++c) {
        const auto i = g.spec.index(r, c);
        if (r < 20 || r > 44) {
          g.occ[i] = (r == 19 || r == 45) ? 0.95f : 0.f;  // walls on both sides, unknown beyond
        } else {
          g.free[i] = 0.9f;
        }
      }
    for (int k = 0; k < 2000; ++k) {  // ground points on a spiral, labelled road
      const double a = 0.05 * k, rad = 3.0 + 0.008 * k;
      ogm::core::LabeledPoint p;
      p.x = static_cast<float>(rad * std::cos(a));
      p.y = static_cast<float>(0.5 * rad * std::sin(a));
      p.z = 0.f;
      p.label = static_cast<std::uint16_t>(ogm::core::FineClass::kRoad);
      cloud.push_back(p);
    }
    for (int k = 0; k < 600; ++k) {  // a building wall at y = 6.5
      ogm::core::LabeledPoint p;
      p.x = -4.f + 0.05f * static_cast<float>(k % 300);
      p.y = 6.5f;
      p.z = 0.3f * static_cast<float>(k / 300) + 0.5f;
      p.label = static_cast<std::uint16_t>(ogm::core::FineClass::kBuilding);
      cloud.push_back(p);
    }
    ogm::core::AgentRecord car;
    car.x = 8.f;
    car.y = -2.f;
    car.yaw = 0.3f;
    car.length = 4.5f;
    car.width = 1.9f;
    agents.push_back(car);
    ogm::core::AgentRecord ped;
    ped.cls = ogm::core::AgentClass::kPedestrian;
    ped.x = 5.f;
    ped.y = 4.f;
    ped.length = 0.6f;
    ped.width = 0.6f;
    agents.push_back(ped);
  }
  ogm::eval::SceneView view() const {
    ogm::eval::SceneView v;
    v.cloud = &cloud;
    v.agents = &agents;
    v.eogm = &g;
    return v;
  }
};
}  // namespace

TEST(Renderer, EogmColoursAreThePapers) {
  EXPECT_EQ(ogm::eval::eogmColour(1.f, 0.f), (Rgb{255, 0, 0}));
  EXPECT_EQ(ogm::eval::eogmColour(0.f, 1.f), (Rgb{0, 0, 255}));
  EXPECT_EQ(ogm::eval::eogmColour(0.f, 0.f), (Rgb{0, 255, 0}));
  EXPECT_EQ(ogm::eval::eogmColour(0.5f, 0.25f), (Rgb{128, 64, 64}));
}

TEST(Renderer, OneOccupiedCellIsRedAtExactlyItsPixels) {
  Renderer r;
  ogm::core::EvidentialGrid g(spec(8, 10, 0.33));
  for (auto& f : g.free) f = 1.f;  // empty: blue
  const int row = 2, col = 7;
  g.free[g.spec.index(row, col)] = 0.f;
  g.occ[g.spec.index(row, col)] = 1.f;
  for (int c = 0; c < 10; ++c) g.free[g.spec.index(7, c)] = 0.f;  // bottom row unknown: green
  const int px = 4;
  const Image img = r.eogm(g, px);
  ASSERT_EQ(img.width, 40);
  ASSERT_EQ(img.height, 32);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const int cr = y / px, cc = x / px;
      const Rgb want = (cr == row && cc == col) ? Rgb{255, 0, 0} : (cr == 7 ? Rgb{0, 255, 0} : Rgb{0, 0, 255});
      ASSERT_EQ(img.rgb(x, y), want) << "pixel " << x << "," << y;
    }
}

TEST(Renderer, SmgmUsesThePalette) {
  Renderer r;
  const std::vector<std::uint8_t> ids = {0, 1, 8, 10, 4, 200};
  const Image img = r.smgm(ids.data(), 2, 3, 1);
  const auto& pal = ogm::eval::smgmPalette();
  EXPECT_EQ(img.rgb(0, 0), pal[0]);
  EXPECT_EQ(img.rgb(1, 0), pal[1]);
  EXPECT_EQ(img.rgb(2, 0), pal[8]);
  EXPECT_EQ(img.rgb(0, 1), pal[10]);
  EXPECT_EQ(img.rgb(1, 1), pal[4]);
  EXPECT_EQ(img.rgb(2, 1), pal[11]);  // out of range -> others
}

TEST(Renderer, SceneDrawsTheGroundGridAndBackground) {
  Renderer r;
  ogm::core::EvidentialGrid g(spec(128, 128, 0.33));
  for (auto& o : g.occ) o = 1.f;
  ogm::eval::SceneView v;
  v.eogm = &g;
  const Image img = r.scene(v, 256, 192);
  // the view centre looks at the ground 8 m ahead: an occupied (red) cell
  EXPECT_EQ(img.rgb(128, 96), (Rgb{255, 0, 0}));
  // the top row looks above the horizon: the clear colour
  EXPECT_EQ(img.rgb(0, 0), (Rgb{31, 31, 36}));
  // the ego box (white top) sits below the centre
  bool white = false;
  for (int y = 96; y < 192 && !white; ++y) white = img.rgb(128, y) == Rgb{255, 255, 255};
  EXPECT_TRUE(white);
}

TEST(Renderer, DeterministicAndReusable) {
  Renderer r;
  FixedScene s;
  const Image a = r.scene(s.view(), 320, 240);
  const Image b = r.eogm(s.g, 2);
  const Image c = r.scene(s.view(), 320, 240);
  EXPECT_EQ(a.rgba, c.rgba);
  EXPECT_EQ(b.width, 128);
  EXPECT_FALSE(r.glVersion().empty());
  EXPECT_THROW(r.eogm(s.g, 0), ogm::core::Error);
}

TEST(Renderer, GoldenGrid) {
  Renderer r;
  FixedScene s;
  const auto res = ogm::eval::checkGolden(r.eogm(s.g, 4), golden("grid_fixed.png"), failures(), updateGolden());
  EXPECT_TRUE(res.pass) << res.message;
}

TEST(Renderer, GoldenScene) {
  Renderer r;
  FixedScene s;
  const auto res =
      ogm::eval::checkGolden(r.scene(s.view(), 480, 360), golden("scene_fixed.png"), failures(), updateGolden());
  EXPECT_TRUE(res.pass) << res.message;
}

TEST(Renderer, FrameRendersForARun) {
  Renderer r;
  FixedScene s;
  ogm::core::Frame f;
  f.eogm = s.g;
  f.smgm = ogm::core::SemanticGrid(s.g.spec);
  f.smgm.ids[0] = 8;
  f.agents = s.agents;
  const auto dir = std::filesystem::path(OGM_BINARY_DIR) / "test-frame-renders";
  std::filesystem::remove_all(dir);
  ogm::eval::FrameRenderOptions o;
  o.scene_width = 160;
  o.scene_height = 120;
  const auto files = ogm::eval::writeFrameRenders(r, f, &s.cloud, dir, 42, o);
  ASSERT_EQ(files.size(), 3u);
  EXPECT_EQ(files[2].filename(), "scene_000042.png");
  EXPECT_EQ(ogm::eval::readPng(files[1]).rgb(0, 0), ogm::eval::smgmPalette()[8]);
  EXPECT_EQ(ogm::eval::readPng(files[2]).width, 160);
  std::filesystem::remove_all(dir);
}
