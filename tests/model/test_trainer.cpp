// model::train and model::predictSplit on small synthetic datasets: resume equals an
// uninterrupted run, ours trains and freezes its semantic module, bad input refused.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <vector>

#include "core/error.hpp"
#include "io/checkpoint.hpp"
#include "io/dataset.hpp"
#include "io/model_yaml.hpp"
#include "io/predictions.hpp"
#include "predictor/model/persist.hpp"
#include "predictor/model/predict_run.hpp"
#include "predictor/model/trainer.hpp"
#include "tests/model/synthetic.hpp"
#include "tests/support/shell.hpp"

using namespace ogm;
namespace fs = std::filesystem;

namespace {

// ctest runs each test in its own process, two at a time: every folder, the shared
// dataset's included, carries the process id so no test removes another's files; all
// of them go when the process exits.
struct ProcessDirs {
  std::vector<fs::path> dirs;
  ~ProcessDirs() {
    std::error_code ec;
    for (const auto& d : dirs) fs::remove_all(d, ec);
  }
};

fs::path tmpDir(const std::string& name) {
  static ProcessDirs created;
  const fs::path d = fs::temp_directory_path() / ("ogm_test_trainer_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  created.dirs.push_back(d);
  return d;
}

core::ModelConfig tiny() {
  auto c = io::loadModelConfig(fs::path(OGM_SOURCE_DIR) / "predictor/configs/tiny.yaml");
  c.train.val_samples = 2;
  return c;
}

model::TrainOptions opts(const fs::path& data, const fs::path& out, model::ModelType t) {
  model::TrainOptions o;
  o.data = data;
  o.out = out;
  o.type = t;
  o.cfg = tiny();
  o.threads = 1;
  return o;
}

const fs::path& dataset() {
  static const fs::path p = [] {
    const fs::path d = tmpDir("data") / "data.h5";
    test::writeSyntheticDataset(d, 16, 8, 2, 3);
    return d;
  }();
  return p;
}

using ogm_test::slurp;

std::string errorOf(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const core::Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Trainer, ResumeEqualsUninterruptedRun) {
  const fs::path a = tmpDir("full"), b = tmpDir("resumed");
  auto oa = opts(dataset(), a / "m.h5", model::ModelType::kPrednet);
  const auto ra = model::train(oa);
  EXPECT_TRUE(ra.finished);
  EXPECT_EQ(ra.epochs_run, 3);  // 2 stage-1 + 1 stage-2 epochs

  auto ob = opts(dataset(), b / "m.h5", model::ModelType::kPrednet);
  ob.max_epochs = 1;
  const auto r1 = model::train(ob);
  EXPECT_FALSE(r1.finished);
  EXPECT_EQ(r1.epochs_run, 1);
  ob.max_epochs = -1;
  ob.resume = true;
  const auto r2 = model::train(ob);
  EXPECT_TRUE(r2.finished);
  EXPECT_EQ(r2.epochs_run, 2);

  const auto ca = io::readCheckpoint(a / "m.h5"), cb = io::readCheckpoint(b / "m.h5");
  ASSERT_EQ(ca.params.size(), cb.params.size());
  for (std::size_t i = 0; i < ca.params.size(); ++i) {
    EXPECT_EQ(ca.params[i].name, cb.params[i].name);
    EXPECT_EQ(ca.params[i].data, cb.params[i].data) << ca.params[i].name;  // bit-identical
  }
  EXPECT_EQ(ca.header.at("training").at("val_loss"), cb.header.at("training").at("val_loss"));
  // The JSON log has one entry per epoch, continued across the resume.
  std::ifstream lf(b / "m.log.json");
  const auto log = nlohmann::json::parse(lf);
  EXPECT_EQ(log.at("epochs").size(), 3u);
  EXPECT_EQ(log.at("epochs")[2].at("stage"), 2);
}

TEST(Trainer, ResumeChecksOnlyTheSectionsTheModelTrainsWith) {
  const fs::path d = tmpDir("resume_config");
  auto o = opts(dataset(), d / "m.h5", model::ModelType::kPrednet);
  o.max_epochs = 1;
  ASSERT_FALSE(model::train(o).finished);
  // Another module's section of the same file changed: PredNet resumes.
  o.cfg.semantic.stack_sizes.back() += 4;
  o.max_epochs = 1;
  o.resume = true;
  EXPECT_EQ(model::train(o).epochs_run, 1);
  // Its own section changed: refused, naming the checkpoint.
  o.cfg.occupancy.stack_sizes.back() += 4;
  const std::string err = errorOf([&] { model::train(o); });
  EXPECT_NE(err.find("m.last.h5 was trained with a different configuration"), std::string::npos) << err;
}

TEST(Trainer, OursTrainsSemanticFirstAndKeepsItFrozen) {
  const fs::path d = tmpDir("ours");
  const auto r = model::train(opts(dataset(), d / "ours.h5", model::ModelType::kOurs));
  ASSERT_TRUE(r.finished);
  ASSERT_TRUE(fs::exists(d / "ours.semantic.h5"));
  const auto sem = io::readCheckpoint(d / "ours.semantic.h5");
  const auto ours = io::readCheckpoint(d / "ours.h5");
  EXPECT_EQ(ours.header.at("model_type"), "ours");
  EXPECT_EQ(ours.header.at("semantic_module").at("hash").get<std::string>().size(), 64u);
  std::size_t matched = 0;
  for (const auto& p : ours.params) {
    if (p.name.rfind("semantic.", 0) != 0) continue;
    for (const auto& q : sem.params)
      if (q.name == p.name) {
        EXPECT_EQ(p.data, q.data) << p.name;  // bit-identical after occupancy training
        ++matched;
      }
  }
  EXPECT_EQ(matched, sem.params.size());
  // predict writes both pred_eogm and pred_smgm with the hashes.
  model::PredictOptions po;
  po.model = d / "ours.h5";
  po.data = dataset();
  po.out = d / "pred.h5";
  po.threads = 1;
  const auto pr = model::predictSplit(po);
  EXPECT_EQ(pr.samples, 3u);
  io::PredictionReader rd(po.out);
  EXPECT_EQ(rd.size(), 3u);
  EXPECT_EQ(rd.info().num_classes, 12);
  EXPECT_EQ(rd.info().split, "test");
  EXPECT_EQ(rd.info().checkpoint_hash.size(), 64u);
  EXPECT_EQ(rd.info().source_data_hash, io::datasetContentHash(dataset()));
  EXPECT_EQ(rd.eogm(0).size(), 15u * 2 * 16 * 16);
  EXPECT_EQ(rd.smgm(2).size(), 15u * 12 * 16 * 16);
  EXPECT_EQ(rd.latencyMs().size(), 3u);
  // --semantic reuses a trained module.
  auto o2 = opts(dataset(), d / "ours2.h5", model::ModelType::kOurs);
  o2.semantic_ckpt = d / "ours.semantic.h5";
  o2.cfg.train.stage1.epochs = 1;
  o2.cfg.train.stage2.epochs = 0;
  ASSERT_TRUE(model::train(o2).finished);
  EXPECT_FALSE(fs::exists(d / "ours2.semantic.h5"));
}

TEST(Trainer, InitFineTunesFromATrainedCheckpoint) {
  const fs::path d = tmpDir("init");
  auto base = opts(dataset(), d / "base.h5", model::ModelType::kPrednet);
  ASSERT_TRUE(model::train(base).finished);
  const auto init = io::readCheckpoint(d / "base.h5");

  // Stage 2 only, at a learning rate that cannot move the weights measurably: the result
  // starts from the trained weights, not from the seeded initialisation.
  auto ft = opts(dataset(), d / "ft.h5", model::ModelType::kPrednet);
  ft.cfg.train.stage1.epochs = 0;
  ft.cfg.train.stage2.lr = ft.cfg.train.stage2.lr_late = 1e-9;
  ft.init_ckpt = d / "base.h5";
  const auto r = model::train(ft);
  ASSERT_TRUE(r.finished);
  EXPECT_EQ(r.epochs_run, 1);  // stage 2's one epoch
  auto fresh = ft;
  fresh.init_ckpt.clear();
  fresh.out = d / "fresh.h5";
  ASSERT_TRUE(model::train(fresh).finished);
  const auto a = io::readCheckpoint(d / "ft.h5"), b = io::readCheckpoint(d / "fresh.h5");
  ASSERT_EQ(a.params.size(), init.params.size());
  float ft_diff = 0, fresh_diff = 0;
  for (std::size_t i = 0; i < init.params.size(); ++i)
    for (std::size_t k = 0; k < init.params[i].data.size(); ++k) {
      ft_diff = std::max(ft_diff, std::abs(a.params[i].data[k] - init.params[i].data[k]));
      fresh_diff = std::max(fresh_diff, std::abs(b.params[i].data[k] - init.params[i].data[k]));
    }
  // base took 5 Adam steps at 1e-3 (up to 5e-3 per weight) from the seeded start a fresh run has
  EXPECT_LT(ft_diff, 1e-6f);
  EXPECT_GT(fresh_diff, 1e-3f);
  EXPECT_EQ(a.header.at("init").at("hash").get<std::string>().size(), 64u);
  std::ifstream lf(d / "ft.log.json");
  const auto log = nlohmann::json::parse(lf);
  ASSERT_EQ(log.at("epochs").size(), 1u);
  EXPECT_EQ(log.at("epochs")[0].at("stage"), 2);

  // ours: the semantic module comes with the checkpoint, no semantic phase runs.
  auto ob = opts(dataset(), d / "ours.h5", model::ModelType::kOurs);
  ob.cfg.train.stage2.epochs = 0;
  ASSERT_TRUE(model::train(ob).finished);
  auto of = opts(dataset(), d / "ours-ft" / "ours.h5", model::ModelType::kOurs);
  fs::create_directories(d / "ours-ft");
  of.cfg.train.stage1.epochs = 0;
  of.init_ckpt = d / "ours.h5";
  ASSERT_TRUE(model::train(of).finished);
  EXPECT_FALSE(fs::exists(d / "ours-ft" / "ours.semantic.h5"));
  const auto oi = io::readCheckpoint(d / "ours.h5"), oo = io::readCheckpoint(d / "ours-ft" / "ours.h5");
  EXPECT_EQ(oo.header.at("semantic_module").at("module_of"), "init");
  for (std::size_t i = 0; i < oi.params.size(); ++i)
    if (oi.params[i].name.rfind("semantic.", 0) == 0) {
      EXPECT_EQ(oi.params[i].data, oo.params[i].data) << oi.params[i].name;
    }

  // Another model type, or other sizes: refused, naming the file.
  auto bad = opts(dataset(), d / "bad.h5", model::ModelType::kDoubleProng);
  bad.init_ckpt = d / "base.h5";
  std::string err = errorOf([&] { model::train(bad); });
  EXPECT_NE(err.find("base.h5: checkpoint holds a 'prednet' model"), std::string::npos) << err;
  bad = ft;
  bad.out = d / "bad.h5";
  bad.cfg.occupancy.stack_sizes.back() += 4;
  err = errorOf([&] { model::train(bad); });
  EXPECT_NE(err.find("--init " + (d / "base.h5").string() + ": parameter"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(d / "bad.h5"));
}

TEST(Trainer, MinDynamicCellsDrawsOnlyTheSequencesWithMovingObjects) {
  const fs::path d = tmpDir("dynamic");
  const fs::path full = d / "full.h5", subset = d / "subset.h5";
  test::writeSyntheticDataset(full, 16, 12, 2, 0);
  // Dynamic cells in the predicted frames (5..19) of each training sequence.
  io::DatasetReader reader(full);
  const auto all = reader.read(io::Split::kTrain, 0, 12, io::kFieldDynamicMask);
  std::vector<long> count(12, 0);
  for (std::size_t i = 0; i < 12; ++i)
    for (std::size_t t = 5; t < 20; ++t)
      for (std::size_t c = 0; c < all.cells(); ++c) count[i] += all.dynamic_mask[(i * 20 + t) * all.cells() + c];
  std::vector<long> sorted = count;
  std::sort(sorted.begin(), sorted.end());
  const long threshold = sorted[6];  // the upper half, ties included
  std::vector<std::size_t> pool;
  for (std::size_t i = 0; i < 12; ++i)
    if (count[i] >= threshold) pool.push_back(i);
  ASSERT_GT(pool.size(), 1u);
  ASSERT_LT(pool.size(), 12u);
  {  // the same sequences as a dataset of their own, in file order
    io::DatasetWriter w(subset, reader.attributes());
    w.append(io::Split::kTrain, reader.readIndices(io::Split::kTrain, pool, io::kFieldAll));
    w.append(io::Split::kVal, reader.read(io::Split::kVal, 0, 2, io::kFieldAll));
    w.close();
  }
  auto sel = opts(full, d / "sel.h5", model::ModelType::kPrednet);
  sel.cfg.train.min_dynamic_cells = static_cast<int>(threshold);
  ASSERT_TRUE(model::train(sel).finished);
  std::ifstream lf(d / "sel.log.json");
  const auto log = nlohmann::json::parse(lf);
  EXPECT_EQ(log.at("train_sequences").at("used"), pool.size());
  EXPECT_EQ(log.at("train_sequences").at("of"), 12u);
  // Drawing from the selection trains exactly as the subset file does, bit for bit.
  auto sub = opts(subset, d / "sub.h5", model::ModelType::kPrednet);
  ASSERT_TRUE(model::train(sub).finished);
  const auto a = io::readCheckpoint(d / "sel.h5"), b = io::readCheckpoint(d / "sub.h5");
  ASSERT_EQ(a.params.size(), b.params.size());
  for (std::size_t i = 0; i < a.params.size(); ++i) EXPECT_EQ(a.params[i].data, b.params[i].data) << a.params[i].name;

  sel.cfg.train.min_dynamic_cells = 100000;
  sel.out = d / "none.h5";
  const std::string err = errorOf([&] { model::train(sel); });
  EXPECT_NE(err.find("no training sequence has train.min_dynamic_cells = 100000"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(d / "none.h5"));
}

TEST(Trainer, MedianFrequencyClassWeightsFromTheTrainingSplit) {
  const fs::path d = tmpDir("class_weights");
  auto o = opts(dataset(), d / "sem.h5", model::ModelType::kSemantic);
  o.cfg.train.class_weights = "median_frequency";
  o.cfg.train.stage2.epochs = 0;
  ASSERT_TRUE(model::train(o).finished);
  // the synthetic SMGMs hold unobserved (0), car (1) and road (8) cells only
  io::DatasetReader reader(dataset());
  const auto b = reader.read(io::Split::kTrain, 0, reader.size(io::Split::kTrain), io::kFieldSmgm);
  std::vector<double> n(12, 0.0);
  for (auto id : b.smgm) n[id] += 1;
  std::vector<double> f = {n[0], n[1], n[8]};
  std::sort(f.begin(), f.end());  // median of the three present classes' counts
  std::ifstream lf(d / "sem.log.json");
  const auto log = nlohmann::json::parse(lf);
  const auto w = log.at("class_weights").at("weights").get<std::vector<float>>();
  ASSERT_EQ(w.size(), 12u);
  for (int c : {0, 1, 8}) EXPECT_NEAR(w[static_cast<std::size_t>(c)], f[1] / n[static_cast<std::size_t>(c)], 1e-5);
  EXPECT_EQ(w[6], 0.0f);  // building never occurs
  EXPECT_GT(w[1], w[8]);  // cars are rarer than road
  // the config round-trips through the checkpoint; an unknown method is refused
  EXPECT_EQ(io::readCheckpoint(d / "sem.h5").header.at("config").at("train").at("class_weights"), "median_frequency");
  o.cfg.train.class_weights = "inverse";
  EXPECT_NE(errorOf([&] { model::train(o); }).find("train.class_weights must be 'none' or 'median_frequency'"),
            std::string::npos);
}

TEST(Trainer, DoubleProngTrainsAndPredicts) {
  const fs::path d = tmpDir("dp");
  auto o = opts(dataset(), d / "dp.h5", model::ModelType::kDoubleProng);
  o.cfg.train.stage1.epochs = 1;
  ASSERT_TRUE(model::train(o).finished);
  model::PredictOptions po;
  po.model = d / "dp.h5";
  po.data = dataset();
  po.out = d / "pred.h5";
  po.split = "val";
  po.threads = 1;
  EXPECT_EQ(model::predictSplit(po).samples, 2u);
  EXPECT_EQ(io::PredictionReader(po.out).info().num_classes, 0);
}

TEST(Trainer, BadInputIsRefusedWithoutTouchingCheckpoints) {
  const fs::path d = tmpDir("bad");
  // A checkpoint that must survive every failed run byte for byte.
  const fs::path out = d / "keep.h5";
  auto good = opts(dataset(), out, model::ModelType::kPrednet);
  good.cfg.train.stage1.epochs = 1;
  good.cfg.train.stage2.epochs = 0;
  ASSERT_TRUE(model::train(good).finished);
  const std::string before = slurp(out);

  // Missing split.
  const fs::path noval = d / "noval.h5";
  test::writeSyntheticDataset(noval, 16, 4, 0, 2);
  auto o = opts(noval, out, model::ModelType::kPrednet);
  EXPECT_NE(errorOf([&] { model::train(o); }).find("split 'val' is missing or empty"), std::string::npos);

  // NaNs: refused with the sample index.
  const fs::path nan = d / "nan.h5";
  {
    io::DatasetAttributes a;
    a.grid = core::GridSpec{16, 16, 0.33};
    a.max_agents = 4;
    io::DatasetWriter w(nan, a);
    auto b = test::syntheticBatch(6, 16, 3);
    b.eogm[3 * 20 * 2 * 256 + 2 * 2 * 256 + 17] = std::nanf("");  // sample 3, frame 2
    w.append(io::Split::kTrain, b);
    w.append(io::Split::kVal, test::syntheticBatch(2, 16, 4));
    w.close();
  }
  o = opts(nan, out, model::ModelType::kPrednet);
  const std::string m = errorOf([&] { model::train(o); });
  EXPECT_NE(m.find("sample 3 frame 2"), std::string::npos) << m;
  EXPECT_NE(m.find("non-finite"), std::string::npos) << m;

  // Grid the model cannot pool (3 layers need sides divisible by 4).
  const fs::path odd = d / "odd.h5";
  test::writeSyntheticDataset(odd, 18, 4, 2, 2);
  o = opts(odd, out, model::ModelType::kPrednet);
  EXPECT_NE(errorOf([&] { model::train(o); }).find("divisible by 2^(layers-1)"), std::string::npos);
  EXPECT_EQ(slurp(out), before);

  // predict: checkpoint and data of different grid sizes; a missing split name.
  const fs::path big = d / "big.h5";
  test::writeSyntheticDataset(big, 32, 2, 2, 2);
  model::PredictOptions po;
  po.model = out;
  po.data = big;
  po.out = d / "pred.h5";
  po.threads = 1;
  EXPECT_NE(errorOf([&] { model::predictSplit(po); }).find("grid size differs"), std::string::npos);
  po.data = dataset();
  po.split = "bogus";
  EXPECT_FALSE(errorOf([&] { model::predictSplit(po); }).empty());
  EXPECT_FALSE(fs::exists(po.out));

  // A checkpoint of another type, and a truncated one.
  EXPECT_NE(errorOf([&] { model::loadModel(out, model::ModelType::kOurs); }).find("holds a 'prednet' model"),
            std::string::npos);
  const fs::path trunc = d / "trunc.h5";
  {
    std::ofstream f(trunc, std::ios::binary);
    f << before.substr(0, before.size() / 2);
  }
  const std::string t = errorOf([&] { model::loadModel(trunc); });
  EXPECT_NE(t.find(trunc.string()), std::string::npos) << t;
  EXPECT_FALSE(t.empty());
  EXPECT_EQ(slurp(out), before);
}
