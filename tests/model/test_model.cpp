// model::Model: shapes, a hand-checked PredNet, the extrapolation lag, softmax,
// frozen semantic module, overfitting, save/load.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "core/error.hpp"
#include "io/model_yaml.hpp"
#include "predictor/model/model.hpp"
#include "predictor/model/persist.hpp"
#include "predictor/model/version.hpp"
#include "tests/model/synthetic.hpp"

using namespace ogm;
using model::Model;
using model::ModelType;
using model::Stage;

namespace {

core::ModelConfig tinyConfig() {
  auto c = io::loadModelConfig(std::filesystem::path(OGM_SOURCE_DIR) / "predictor/configs/tiny.yaml");
  return c;
}

const std::vector<float>& param(const std::vector<io::NamedTensor>& ps, const std::string& n) {
  for (const auto& p : ps)
    if (p.name == n) return p.data;
  throw std::runtime_error("no param " + n);
}

// ---- an independent scalar PredNet: 1 layer, 1x1 kernels, 2 channels ------------
struct RefNet {
  // lstm: [8][6] over inputs [R0, R1, E0..E3]; gates in chunk order i, f, o, c.
  std::vector<float> Wl, bl, Wa, ba;
  static float hs(float x) { return std::clamp(0.2f * x + 0.5f, 0.0f, 1.0f); }
  /// x: [T][2] one cell; returns Â_0 per step and the error-mode mean(E) per step.
  void run(const std::vector<std::array<float, 2>>& x, int extrap, std::vector<std::array<float, 2>>& ah_out,
           std::vector<float>& err) const {
    std::array<float, 2> R{}, C{}, prev{};
    std::array<float, 4> E{};
    for (std::size_t t = 0; t < x.size(); ++t) {
      float in[6] = {R[0], R[1], E[0], E[1], E[2], E[3]};
      float z[8];
      for (int j = 0; j < 8; ++j) {
        z[j] = bl[static_cast<std::size_t>(j)];
        for (int k = 0; k < 6; ++k) z[j] += Wl[static_cast<std::size_t>(j * 6 + k)] * in[k];
      }
      for (int c = 0; c < 2; ++c) {
        const float i = hs(z[c]), f = hs(z[2 + c]), o = hs(z[4 + c]), g = std::tanh(z[6 + c]);
        C[static_cast<std::size_t>(c)] = f * C[static_cast<std::size_t>(c)] + i * g;
        R[static_cast<std::size_t>(c)] = o * std::tanh(C[static_cast<std::size_t>(c)]);
      }
      std::array<float, 2> ah{};
      for (int c = 0; c < 2; ++c) {
        float v = ba[static_cast<std::size_t>(c)];
        for (int k = 0; k < 2; ++k) v += Wa[static_cast<std::size_t>(c * 2 + k)] * R[static_cast<std::size_t>(k)];
        ah[static_cast<std::size_t>(c)] = std::clamp(v, 0.0f, 1.0f);  // ReLU, clipped at pixel_max = 1
      }
      // The ref code's extrapolation: from extrap_start on, A_0(t) = Â_0(t-1).
      const std::array<float, 2> a = (extrap >= 0 && static_cast<int>(t) >= extrap) ? prev : x[t];
      float esum = 0;
      for (int c = 0; c < 2; ++c) {
        E[static_cast<std::size_t>(c)] =
            std::max(0.0f, ah[static_cast<std::size_t>(c)] - a[static_cast<std::size_t>(c)]);
        E[static_cast<std::size_t>(2 + c)] =
            std::max(0.0f, a[static_cast<std::size_t>(c)] - ah[static_cast<std::size_t>(c)]);
      }
      for (float e : E) esum += e;
      err.push_back(esum / 4.0f);
      ah_out.push_back(ah);
      prev = ah;
    }
  }
};

struct HandCase {
  core::ModelConfig cfg;
  RefNet ref;
  std::vector<io::NamedTensor> params;
  model::Batch batch;
};

HandCase handCase() {
  HandCase h;
  auto& c = h.cfg;
  c.frames = 6;
  c.extrap_start = 2;
  c.occupancy = core::PredNetConfig{{2}, {2}, {}, {1}, {1}, {1}, 1.0f, "hard_sigmoid"};
  io::validateModelConfig(c, "test");
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1, 1), u01(0, 1);
  auto fill = [&](std::size_t n) {
    std::vector<float> v(n);
    for (auto& x : v) x = u(rng);
    return v;
  };
  h.ref.Wl = fill(48);
  h.ref.bl = fill(8);
  h.ref.Wa = fill(4);
  h.ref.ba = fill(2);
  for (auto& b : h.ref.ba) b = std::abs(b) * 0.5f;  // keep Â_0 mostly positive so ReLU and the clip both matter
  h.params = {{"occupancy.lstm0.weight", {8, 6, 1, 1}, h.ref.Wl},
              {"occupancy.lstm0.bias", {8}, h.ref.bl},
              {"occupancy.ahat0.weight", {2, 2, 1, 1}, h.ref.Wa},
              {"occupancy.ahat0.bias", {2}, h.ref.ba}};
  auto& b = h.batch;
  b.n = 1;
  b.frames = c.frames;
  b.rows = b.cols = 2;
  b.eogm.resize(static_cast<std::size_t>(c.frames * 2 * 4));
  for (auto& x : b.eogm) x = u01(rng);
  return h;
}

std::vector<std::array<float, 2>> cellSeries(const model::Batch& b, int cell) {
  std::vector<std::array<float, 2>> x(static_cast<std::size_t>(b.frames));
  for (int t = 0; t < b.frames; ++t)
    for (int ch = 0; ch < 2; ++ch)
      x[static_cast<std::size_t>(t)][static_cast<std::size_t>(ch)] =
          b.eogm[static_cast<std::size_t>((t * 2 + ch) * 4 + cell)];
  return x;
}

}  // namespace

TEST(Model, OutputShapesPerModel) {
  model::setThreads(1);
  const auto cfg = tinyConfig();
  const auto b = test::syntheticModelBatch(2, 16, 5);
  for (ModelType t : {ModelType::kSemantic, ModelType::kPrednet, ModelType::kOurs, ModelType::kDoubleProng}) {
    Model m(t, cfg, 12);
    const auto f = m.predict(b);
    EXPECT_EQ(f.n, 2);
    EXPECT_EQ(f.frames, 15);
    const std::size_t cells = 2u * 15u * 16u * 16u;
    EXPECT_EQ(f.eogm.size(), t == ModelType::kSemantic ? 0u : cells * 2) << model::modelTypeName(t);
    EXPECT_EQ(f.smgm.size(), (t == ModelType::kSemantic || t == ModelType::kOurs) ? cells * 12 : 0u)
        << model::modelTypeName(t);
    for (float v : f.eogm) ASSERT_TRUE(v >= 0.0f && v <= 1.0f);
  }
}

TEST(Model, HandCheckedPredNetStepsAndLoss) {
  HandCase h = handCase();
  Model m(ModelType::kPrednet, h.cfg, 0);
  m.loadParameters(h.params);
  // Next-frame (error mode) loss: sum_t w_t mean(E_0(t)), w = (0, 1/(T-1), ...).
  double expected = 0;
  for (int cell = 0; cell < 4; ++cell) {
    std::vector<std::array<float, 2>> ah;
    std::vector<float> err;
    h.ref.run(cellSeries(h.batch, cell), -1, ah, err);
    for (std::size_t t = 1; t < err.size(); ++t) expected += err[t] / (h.cfg.frames - 1) / 4.0;
  }
  EXPECT_NEAR(m.loss(h.batch, Stage::kNextFrame), expected, 1e-6);
}

TEST(Model, ExtrapolationLagMatchesReferenceCode) {
  HandCase h = handCase();
  Model m(ModelType::kPrednet, h.cfg, 0);
  m.loadParameters(h.params);
  const auto f = m.predict(h.batch);
  ASSERT_EQ(f.frames, h.cfg.frames - h.cfg.extrap_start);
  for (int cell = 0; cell < 4; ++cell) {
    std::vector<std::array<float, 2>> ah;
    std::vector<float> err;
    h.ref.run(cellSeries(h.batch, cell), h.cfg.extrap_start, ah, err);
    for (int p = 0; p < f.frames; ++p)
      for (int ch = 0; ch < 2; ++ch)
        EXPECT_NEAR(f.eogm[static_cast<std::size_t>((p * 2 + ch) * 4 + cell)],
                    ah[static_cast<std::size_t>(h.cfg.extrap_start + p)][static_cast<std::size_t>(ch)], 1e-6)
            << "cell " << cell << " step " << p;
  }
  // Frames from extrap_start on are never read.
  auto b2 = h.batch;
  for (std::size_t i = static_cast<std::size_t>(h.cfg.extrap_start * 2 * 4); i < b2.eogm.size(); ++i)
    b2.eogm[i] = 0.123f;
  EXPECT_EQ(m.predict(b2).eogm, f.eogm);
  // ... while an observed frame is.
  b2.eogm[0] += 0.5f;
  EXPECT_NE(m.predict(b2).eogm, f.eogm);
}

TEST(Model, SemanticInputReplacesTheSemanticForecastOfOursOnly) {
  model::setThreads(1);
  const auto cfg = tinyConfig();
  const int T = cfg.frames, e = cfg.extrap_start, P = T - e, K = 12, cells = 16 * 16;
  auto b = test::syntheticModelBatch(1, 16, 11);
  for (int c = 0; c < cells; c += 7) b.smgm[static_cast<std::size_t>((e - 1) * cells + c)] = 0;  // occluded last
  Model m(ModelType::kOurs, cfg, K);
  const auto fm = m.predict(b, model::SemanticInput::kModel);
  EXPECT_EQ(fm.eogm, m.predict(b).eogm);
  const auto fo = m.predict(b, model::SemanticInput::kOracle);
  const auto fp = m.predict(b, model::SemanticInput::kPersistence);
  // oracle: one-hot of the true SMGM of each predicted frame
  auto at = [&](const std::vector<float>& v, int p, int k, int c) {
    return v[static_cast<std::size_t>((p * K + k) * cells + c)];
  };
  auto id = [&](int t, int c) { return static_cast<int>(b.smgm[static_cast<std::size_t>(t * cells + c)]); };
  for (int p = 0; p < P; ++p)
    for (int c = 0; c < cells; ++c)
      for (int k = 0; k < K; ++k) ASSERT_EQ(at(fo.smgm, p, k, c), id(e + p, c) == k ? 1.0f : 0.0f);
  // persistence: each cell's latest observed (non-zero) class of frames 0 .. e-1, held
  int held_cells = 0;
  for (int c = 0; c < cells; ++c) {
    int last = 0;
    for (int t = 0; t < e; ++t)
      if (id(t, c) != 0) last = id(t, c);
    held_cells += last != 0 && id(e - 1, c) == 0;  // seen earlier, unobserved in the last frame
    for (int p = 0; p < P; ++p)
      for (int k = 0; k < K; ++k) ASSERT_EQ(at(fp.smgm, p, k, c), last == k ? 1.0f : 0.0f) << c;
  }
  EXPECT_GT(held_cells, 0);  // the case where persistence differs from the last frame occurs
  // the semantic input reaches R_0: each one changes the eOGM forecast
  EXPECT_NE(fo.eogm, fm.eogm);
  EXPECT_NE(fp.eogm, fm.eogm);
  EXPECT_NE(fp.eogm, fo.eogm);
  // only the oracle reads the future SMGMs
  for (int c = 0; c < cells; ++c) b.smgm[static_cast<std::size_t>((T - 1) * cells + c)] = 3;
  EXPECT_NE(m.predict(b, model::SemanticInput::kOracle).eogm, fo.eogm);
  EXPECT_EQ(m.predict(b, model::SemanticInput::kPersistence).eogm, fp.eogm);
  EXPECT_EQ(m.predict(b).eogm, fm.eogm);
  // refused: another model type, an oracle without the future frames, an unknown name
  Model pn(ModelType::kPrednet, cfg, K);
  EXPECT_THROW(pn.predict(b, model::SemanticInput::kOracle), core::Error);
  auto short_b = test::syntheticModelBatch(1, 16, 11, e);
  EXPECT_THROW(m.predict(short_b, model::SemanticInput::kOracle), core::Error);
  EXPECT_NO_THROW(m.predict(short_b, model::SemanticInput::kPersistence));
  EXPECT_EQ(model::semanticInputFromName("oracle"), model::SemanticInput::kOracle);
  EXPECT_THROW(model::semanticInputFromName("truth"), core::Error);
}

TEST(Model, ZeroSemanticInputInitStartsSilentAndStillLearnsToUseIt) {
  model::setThreads(1);
  auto cfg = tinyConfig();
  cfg.occupancy.semantic_input_init = "zero";
  const int K = 12;
  const auto b = test::syntheticModelBatch(1, 16, 11);
  Model m(ModelType::kOurs, cfg, K);
  // untrained: the eOGM forecast does not depend on what enters R_0
  const auto fm = m.predict(b, model::SemanticInput::kModel);
  EXPECT_EQ(m.predict(b, model::SemanticInput::kOracle).eogm, fm.eogm);
  EXPECT_EQ(m.predict(b, model::SemanticInput::kPersistence).eogm, fm.eogm);
  // the glorot default reads it from the start (SemanticInputReplacesTheSemanticForecastOfOursOnly)
  Model g(ModelType::kOurs, tinyConfig(), K);
  EXPECT_NE(g.predict(b, model::SemanticInput::kOracle).eogm, g.predict(b).eogm);
  // the zeroed weights get a gradient: after a few steps the input matters
  for (int i = 0; i < 3; ++i) m.trainStep(b, Stage::kNextFrame);
  EXPECT_NE(m.predict(b, model::SemanticInput::kOracle).eogm, m.predict(b).eogm);
}

TEST(Model, SemanticOutputSumsToOnePerCell) {
  auto cfg = tinyConfig();
  Model m(ModelType::kSemantic, cfg, 12);
  const auto b = test::syntheticModelBatch(1, 16, 9);
  const auto f = m.predict(b);
  const std::size_t cells = 16 * 16;
  for (int p = 0; p < f.frames; ++p)
    for (std::size_t c = 0; c < cells; ++c) {
      double s = 0;
      for (int k = 0; k < 12; ++k) s += f.smgm[(static_cast<std::size_t>(p * 12 + k)) * cells + c];
      ASSERT_NEAR(s, 1.0, 1e-5);
    }
}

TEST(Model, ClassWeightedCrossEntropyIsAWeightedMean) {
  auto cfg = tinyConfig();
  Model m(ModelType::kSemantic, cfg, 12);
  const auto b = test::syntheticModelBatch(2, 16, 9);
  std::vector<float> w(12, 1.0f);
  w[0] = 0.5f;
  w[1] = 20.0f;  // the synthetic cars
  m.setClassWeights(w);
  // Stage 2's loss by hand from the module's own forecast (the same recursive pass):
  // per predicted frame sum_cells w_y (-log p_y) / sum_cells w_y, then the mean over frames.
  const auto f = m.predict(b);
  const std::size_t cells = 16 * 16, K = 12;
  double expected = 0;
  for (int p = 0; p < f.frames; ++p) {
    double num = 0, den = 0;
    for (int s = 0; s < b.n; ++s)
      for (std::size_t c = 0; c < cells; ++c) {
        const std::size_t y = b.smgm[(static_cast<std::size_t>(s) * 20 + 5 + static_cast<std::size_t>(p)) * cells + c];
        const double prob = f.smgm[((static_cast<std::size_t>(s) * f.frames + p) * K + y) * cells + c];
        num += w[y] * -std::log(prob);
        den += w[y];
      }
    expected += num / den / f.frames;
  }
  EXPECT_NEAR(m.loss(b, Stage::kRecursive), expected, 1e-5 * expected);
  const double weighted = m.loss(b, Stage::kNextFrame);
  m.setClassWeights(std::vector<float>(12, 2.5f));  // equal weights: the plain mean
  const double equal = m.loss(b, Stage::kNextFrame);
  m.setClassWeights({});
  EXPECT_NEAR(equal, m.loss(b, Stage::kNextFrame), 1e-6 * equal);
  EXPECT_NE(weighted, equal);
  EXPECT_THROW(m.setClassWeights(std::vector<float>(5, 1.0f)), core::Error);
  EXPECT_THROW(m.setClassWeights(std::vector<float>(12, -1.0f)), core::Error);
  Model p(ModelType::kPrednet, cfg, 12);
  EXPECT_THROW(p.setClassWeights(std::vector<float>(12, 1.0f)), core::Error);
}

TEST(Model, SemanticModuleFrozenDuringOccupancyTraining) {
  auto cfg = tinyConfig();
  Model sem(ModelType::kSemantic, cfg, 12);
  const auto b = test::syntheticModelBatch(2, 16, 11);
  sem.trainStep(b, Stage::kNextFrame);  // any non-initial weights
  Model ours(ModelType::kOurs, cfg, 12);
  ours.setSemanticModule(sem);
  EXPECT_LT(ours.trainableParameterCount(), ours.parameterCount());
  const auto before = ours.parameters();
  for (int i = 0; i < 3; ++i) {
    ours.trainStep(b, Stage::kNextFrame);
    ours.trainStep(b, Stage::kRecursive);
  }
  const auto after = ours.parameters();
  ASSERT_EQ(before.size(), after.size());
  bool occupancy_changed = false;
  for (std::size_t i = 0; i < before.size(); ++i) {
    const bool same = before[i].data.size() == after[i].data.size() &&
                      std::memcmp(before[i].data.data(), after[i].data.data(), before[i].data.size() * 4) == 0;
    if (before[i].name.rfind("semantic.", 0) == 0)
      EXPECT_TRUE(same) << before[i].name;
    else
      occupancy_changed = occupancy_changed || !same;
  }
  EXPECT_TRUE(occupancy_changed);
  // The semantic module's weights are the given module's, bit for bit.
  for (const auto& p : sem.parameters()) EXPECT_EQ(param(after, p.name), p.data) << p.name;
  // No Adam state exists for the frozen module: it receives no gradient.
  for (const auto& s : ours.optimizerState()) EXPECT_NE(s.name.rfind("semantic.", 0), 0u) << s.name;
}

TEST(Model, TinyOverfitsOneSequence) {
  model::setThreads(1);
  auto cfg = tinyConfig();
  Model m(ModelType::kPrednet, cfg, 12);
  m.setLearningRate(1e-2);
  const auto b = test::syntheticModelBatch(1, 16, 21);
  const double first = m.loss(b, Stage::kNextFrame);
  double last = first;
  for (int i = 0; i < 500 && last > 0.08 * first; ++i) last = m.trainStep(b, Stage::kNextFrame);
  last = m.loss(b, Stage::kNextFrame);
  EXPECT_LE(last, 0.1 * first) << "first " << first << " last " << last;
}

TEST(Model, SaveLoadGivesIdenticalOutputs) {
  auto cfg = tinyConfig();
  const auto b = test::syntheticModelBatch(1, 16, 4);
  for (ModelType t : {ModelType::kOurs, ModelType::kDoubleProng}) {
    Model m(t, cfg, 12);
    m.trainStep(b, Stage::kNextFrame);
    const auto f = std::filesystem::temp_directory_path() / ("ogm_test_model_" + model::modelTypeName(t) + ".h5");
    model::CheckpointMeta meta;
    meta.grid = core::GridSpec{16, 16, 0.33};
    model::saveModel(f, m, meta);
    auto lm = model::loadModel(f, t);
    const auto a = m.predict(b), c = lm.model.predict(b);
    EXPECT_EQ(a.eogm, c.eogm);
    EXPECT_EQ(a.smgm, c.smgm);
    EXPECT_EQ(lm.meta.grid, meta.grid);
    // Another model type is refused, naming both.
    try {
      model::loadModel(f, ModelType::kSemantic);
      FAIL() << "no error";
    } catch (const core::Error& e) {
      EXPECT_NE(std::string(e.what()).find("expected 'semantic'"), std::string::npos) << e.what();
    }
    std::filesystem::remove(f);
  }
}

TEST(Model, GridThatCannotBePooledIsRefused) {
  auto cfg = tinyConfig();  // 3 layers: sides divisible by 4
  Model m(ModelType::kPrednet, cfg, 12);
  EXPECT_NO_THROW(m.checkGrid(32, 16));
  try {
    m.checkGrid(30, 32);
    FAIL();
  } catch (const core::Error& e) {
    EXPECT_NE(std::string(e.what()).find("divisible by 2^(layers-1) = 4"), std::string::npos) << e.what();
  }
}

TEST(Model, DoubleProngFusesValidMasses) {
  auto cfg = tinyConfig();
  Model m(ModelType::kDoubleProng, cfg, 12);
  const auto b = test::syntheticModelBatch(1, 16, 8);
  for (int i = 0; i < 3; ++i) m.trainStep(b, Stage::kNextFrame);
  const auto f = m.predict(b);
  const std::size_t cells = 16 * 16;
  for (int p = 0; p < f.frames; ++p)
    for (std::size_t c = 0; c < cells; ++c) {
      const float o = f.eogm[static_cast<std::size_t>(p * 2) * cells + c],
                  e = f.eogm[static_cast<std::size_t>(p * 2 + 1) * cells + c];
      ASSERT_GE(o, 0.0f);
      ASSERT_GE(e, 0.0f);
      ASSERT_LE(o + e, 1.0f + 1e-5f);
    }
}

TEST(Model, WrongChannelCountIsRefused) {
  auto cfg = tinyConfig();
  Model m(ModelType::kPrednet, cfg, 12);
  auto b = test::syntheticModelBatch(1, 16, 8);
  b.eogm.resize(b.eogm.size() / 2 * 3);
  EXPECT_THROW(m.predict(b), core::Error);
}
