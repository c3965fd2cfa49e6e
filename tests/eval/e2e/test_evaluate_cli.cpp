// End to end: the real ogmsim binary's `evaluate` and `render` on a dataset and a
// prediction file written through io, and their bad inputs (one line, exit 2).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/config/sensor.hpp"
#include "eval/image.hpp"
#include "eval/render.hpp"
#include "io/grids_h5.hpp"
#include "io/kitti.hpp"
#include "tests/eval/eval_fixture.hpp"
#include "tests/support/shell.hpp"

using namespace ogm_test;  // NOLINT: test fixture helpers

namespace {
using Result = ogm_test::ShellResult;
Result run(const std::string& args, const std::string& env = "") { return ogm_test::runOgmsim(args, env); }
int lines(const std::string& s) { return ogm_test::countLines(s); }
}  // namespace

TEST(EvaluateCli, PredFileAndBaselines) {
  Fixture fx("test-evaluate-cli");
  const auto pred = fx.persistenceFile("user_model", grid(), 4);
  const auto out = fx.dir / "report";
  const auto r = run("evaluate --data " + fx.data.string() + " --pred " + pred.string() + " --out " + out.string() +
                     " --qualitative 1");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("user_model"), std::string::npos) << r.out;
  std::ifstream f(out / "metrics.json");
  const auto j = nlohmann::json::parse(f);
  EXPECT_EQ(j["model_order"].size(), 5u);  // the file and the four non-learned references
  EXPECT_EQ(j["models"]["oracle_motion"]["kind"], "oracle");
  EXPECT_EQ(j["models"]["user_model"]["mse"]["per_step"].size(), 15u);
  // per-sample scores, in split order: their mean is the table's, for every model
  for (const auto& [name, m] : j["models"].items()) {
    const auto& ps = m["per_sample"]["mse"];
    ASSERT_EQ(ps.size(), j["samples"].get<std::size_t>()) << name;
    double sum = 0;
    for (const auto& v : ps) sum += v.get<double>();
    EXPECT_NEAR(sum / static_cast<double>(ps.size()), m["mse"]["mean"].get<double>(), 1e-12) << name;
    EXPECT_EQ(m["per_sample"]["dynamic_mse"].size(), ps.size()) << name;
  }
  EXPECT_TRUE(j["provenance"].contains("mesa"));
  for (const char* name : {"table.md", "per_step.csv", "index.html", "is.png"}) EXPECT_TRUE(fs::exists(out / name));
  // baselines none + no pred: nothing to score
  const auto none = run("evaluate --data " + fx.data.string() + " --baselines none --out " + out.string() + "2");
  EXPECT_EQ(none.code, 2);
  EXPECT_EQ(lines(none.out), 1) << none.out;
}

TEST(EvaluateCli, BadInputIsOneLineExit2) {
  Fixture fx("test-evaluate-cli-bad");
  const auto small = fx.persistenceFile("small", grid(16), 4);
  for (const std::string& args :
       {"evaluate --data " + fx.data.string() + " --pred " + small.string() + " --out " + (fx.dir / "r").string(),
        "evaluate --data " + fx.data.string() + " --out /proc/forbidden/r",
        "evaluate --data " + (fx.dir / "missing.h5").string() + " --out " + (fx.dir / "r").string(),
        "evaluate --data " + fx.data.string() + " --baselines oracle --out " + (fx.dir / "r").string(),
        "render --grids " + fx.data.string() + " --frame 25 --out " + (fx.dir / "x.png").string(),
        "render --grids " + fx.data.string() + " --pred " + small.string() + " --frame 7 --out " +
            (fx.dir / "x.png").string()}) {
    const auto r = run(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.out;
    EXPECT_EQ(lines(r.out), 1) << args << "\n" << r.out;
  }
  EXPECT_FALSE(fs::exists(fx.dir / "r"));
}

TEST(RenderCli, GridsWithPredictionAndScene) {
  Fixture fx("test-render-cli");
  const auto pred = fx.persistenceFile("p", grid(), 4);
  const auto png = fx.dir / "frame.png";
  auto r = run("render --grids " + fx.data.string() + " --pred " + pred.string() +
               " --frame 9 --sample 1 --cell-px 2 --out " + png.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto img = ogm::eval::readPng(png);
  EXPECT_EQ(img.width, 6 + 3 * (64 + 6));  // eOGM | prediction | SMGM, 64 px each
  // the wall row (grid row 4) is occupied: red in the first panel
  EXPECT_EQ(img.rgb(6 + 10, 26 + 6 + 4 * 2), (ogm::eval::Rgb{242, 13, 0}));
  r = run("render --grids " + fx.data.string() + " --frame 3 --view scene --width 320 --height 240 --out " +
          png.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(ogm::eval::readPng(png).width, 320);
}

TEST(RenderCli, MissingOsMesaIsOneLineAndMetricsStillWork) {
  Fixture fx("test-render-cli-noosmesa");
  const std::string env = "OGM_OSMESA_LIBRARY=/nonexistent/libOSMesa.so";
  auto r = run("render --grids " + fx.data.string() + " --frame 3 --out " + (fx.dir / "x.png").string(), env);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(lines(r.out), 1) << r.out;
  EXPECT_NE(r.out.find("OSMesa unavailable"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(fx.dir / "x.png"));
  r = run("--quiet evaluate --data " + fx.data.string() + " --out " + (fx.dir / "r").string(), env);
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(fs::exists(fx.dir / "r" / "metrics.json"));
  EXPECT_FALSE(fs::exists(fx.dir / "r" / "qualitative_0.png"));
}

TEST(RenderCli, GridsFileOfARunWithKittiPoints) {
  // a grids.h5 as `simulate` writes it, and the run's SemanticKITTI sweeps
  Fixture fx("test-render-cli-grids");
  ogm::io::GridsAttributes ga;
  ga.grid = grid();
  ga.max_agents = kM;
  const auto grids = fx.dir / "grids.h5";
  const auto b = batch(1);
  const auto seq = b.sequence(0, grid().resolution);
  {
    ogm::io::GridsWriter w(grids, ga);
    for (const auto& f : seq.frames) w.append(f);
    w.close();
  }
  ogm::core::SensorConfig sensor;
  {
    ogm::io::KittiWriter kw(fx.dir / "kitti", sensor);
    for (int t = 0; t < 20; ++t) {
      ogm::core::LabeledCloud c;
      for (int k = 0; k < 400; ++k) {  // a wall of building points 6 m to the left
        ogm::core::LabeledPoint p;
        p.x = -5.f + 0.05f * static_cast<float>(k % 200);
        p.y = 6.f;
        p.z = 0.5f + 0.5f * static_cast<float>(k / 200);
        p.label = static_cast<std::uint16_t>(ogm::core::FineClass::kBuilding);
        c.push_back(p);
      }
      kw.write(c, {}, 0.0, 0.1 * t);
    }
    kw.finish();
  }
  const auto png = fx.dir / "g.png";
  auto r = run("render --grids " + grids.string() + " --frame 19 --cell-px 2 --out " + png.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(ogm::eval::readPng(png).width, 6 + 2 * (64 + 6));  // eOGM | SMGM
  r = run("render --grids " + grids.string() + " --kitti " + (fx.dir / "kitti").string() +
          " --frame 4 --view scene --width 320 --height 240 --out " + png.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("labeled points"), std::string::npos) << r.out;
  const auto img = ogm::eval::readPng(png);
  const auto building = ogm::eval::smgmPalette()[6];
  int n = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) n += img.rgb(x, y) == building;
  EXPECT_GT(n, 20) << "building points drawn in their class colour";
  r = run("render --grids " + grids.string() + " --frame 20 --out " + png.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(lines(r.out), 1) << r.out;
}
