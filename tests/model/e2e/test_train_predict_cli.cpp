// End to end: `ogmsim train` / `ogmsim predict` on the tiny_model fixture, and bad
// input (one line on stderr, exit code 2, no checkpoint overwritten).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "io/dataset.hpp"
#include "io/predictions.hpp"
#include "tests/model/synthetic.hpp"
#include "tests/support/shell.hpp"

using namespace ogm;
namespace fs = std::filesystem;

namespace {
using Result = ogm_test::ShellResult;
Result run(const std::string& args, const std::string& env = "") { return ogm_test::runOgmsim(args, env); }
int lines(const std::string& s) { return ogm_test::countLines(s); }
const fs::path kDir = OGM_TINY_MODEL_DIR;
const std::string kTiny = std::string(OGM_SOURCE_DIR) + "/predictor/configs/tiny.yaml";
fs::path tmp(const std::string& n) {
  const fs::path d = fs::path(OGM_BINARY_DIR) / "test_tmp" / "model_e2e";
  fs::create_directories(d);
  return d / n;
}
using ogm_test::slurp;
}  // namespace

TEST(TrainPredictCli, FixtureModelsExist) {
  for (const char* f :
       {"data.h5", "ours.h5", "ours.semantic.h5", "prednet.h5", "double-prong.h5", "ours.log.json", "ours-motion.h5"})
    EXPECT_TRUE(fs::exists(kDir / f)) << f;
}

TEST(TrainPredictCli, PredictWritesTheLayout) {
  for (const char* m : {"ours", "prednet", "double-prong", "ours-motion"}) {
    const fs::path out = tmp(std::string("pred_") + m + ".h5");
    const auto r = run("--quiet predict --model " + (kDir / (std::string(m) + ".h5")).string() + " --data " +
                       (kDir / "data.h5").string() + " --out " + out.string() + " --threads 1");
    ASSERT_EQ(r.code, 0) << r.out;
    io::PredictionReader rd(out);
    EXPECT_EQ(rd.size(), 6u);
    EXPECT_EQ(rd.info().model_type, m);
    EXPECT_EQ(rd.info().predicted_frames, 15);
    EXPECT_EQ(rd.info().num_classes, std::string(m) == "ours" ? 12 : 0);
    EXPECT_EQ(rd.eogm(5).size(), 15u * 2 * 32 * 32);
    for (float v : rd.latencyMs()) EXPECT_GT(v, 0.0f);
  }
}

TEST(TrainPredictCli, BadInputIsOneLineExitTwo) {
  const fs::path data = kDir / "data.h5";
  const fs::path keep = tmp("keep.h5");
  fs::copy_file(kDir / "prednet.h5", keep, fs::copy_options::overwrite_existing);
  const std::string before = slurp(keep);
  auto expectBad = [&](const std::string& args, const std::string& needle) {
    const auto r = run(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.out;
    EXPECT_EQ(lines(r.out), 1) << r.out;
    EXPECT_NE(r.out.find(needle), std::string::npos) << r.out;
    EXPECT_EQ(slurp(keep), before) << args;
  };
  // Missing split.
  const fs::path noval = tmp("noval.h5");
  test::writeSyntheticDataset(noval, 32, 4, 0, 2);
  expectBad("train --data " + noval.string() + " --model prednet --config " + kTiny + " --out " + keep.string(),
            "split 'val'");
  // NaNs, named by sample index.
  const fs::path nan = tmp("nan.h5");
  {
    io::DatasetAttributes a;
    a.grid = core::GridSpec{32, 32, 0.33};
    a.max_agents = 4;
    io::DatasetWriter w(nan, a);
    auto b = test::syntheticBatch(4, 32, 1);
    w.append(io::Split::kTrain, b);
    w.append(io::Split::kVal, b);
    b.eogm[2 * 20 * 2 * 1024 + 5] = std::nanf("");
    w.append(io::Split::kTest, b);
    w.close();
  }
  expectBad("predict --model " + keep.string() + " --data " + nan.string() + " --out " + tmp("p.h5").string(),
            "sample 2");
  EXPECT_FALSE(fs::exists(tmp("p.h5")));
  // Checkpoint of another model type as --semantic.
  expectBad("train --data " + data.string() + " --model ours --semantic " + keep.string() + " --config " + kTiny +
                " --out " + keep.string(),
            "expected 'semantic'");
  // Truncated checkpoint.
  const fs::path trunc = tmp("trunc.h5");
  {
    std::ofstream f(trunc, std::ios::binary);
    f << before.substr(0, before.size() / 3);
  }
  expectBad("predict --model " + trunc.string() + " --data " + data.string() + " --out " + tmp("p.h5").string(),
            trunc.string());
  // A grid the model was not trained on.
  const fs::path big = tmp("big.h5");
  test::writeSyntheticDataset(big, 64, 2, 2, 2);
  expectBad("predict --model " + keep.string() + " --data " + big.string() + " --out " + tmp("p.h5").string(),
            "grid size differs");
  // Unknown model type.
  expectBad("train --data " + data.string() + " --model frob --config " + kTiny + " --out " + keep.string(),
            "unknown model type");
}

TEST(TrainPredictCli, ExportDropsOptimizerStateAndResumeFinishes) {
  const fs::path out = tmp("exp.h5");
  const std::string base = "--quiet train --data " + (kDir / "data.h5").string() + " --model prednet --config " +
                           kTiny + " --out " + out.string() + " --threads 1";
  auto r = run(base + " --stop-after-epochs 1");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_FALSE(fs::exists(out.parent_path() / "exp.h5") && !fs::exists(out.parent_path() / "exp.last.h5"));
  r = run(base + " --resume --export");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_LT(fs::file_size(out), fs::file_size(out.parent_path() / "exp.last.h5"));
}
