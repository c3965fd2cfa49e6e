#pragma once
// A small synthetic dataset and prediction files written through io/, shared by the
// evaluate tests (in-process and end to end).
#include <filesystem>
#include <string>
#include <vector>

#include "eval/baselines.hpp"
#include "io/dataset.hpp"
#include "io/predictions.hpp"

namespace ogm_test {
namespace fs = std::filesystem;
inline constexpr int kN = 32, kM = 3;
inline ogm::core::GridSpec grid(int n = kN) {
  ogm::core::GridSpec g;
  g.rows = g.cols = n;
  g.resolution = 0.5;
  return g;
}

// 4 test samples: a car box moving +1 column per frame along row 10..12, walls elsewhere.
// SMGMs: the car is car (1), the wall row building (6), the free area road (8); rows 0-3
// are unobserved (0).
inline ogm::io::SampleBatch batch(int count) {
  ogm::io::SampleBatch b;
  b.count = static_cast<std::size_t>(count);
  b.frames = 20;
  b.rows = b.cols = kN;
  b.max_agents = kM;
  const std::size_t cells = kN * kN;
  b.eogm.assign(b.count * 20 * 2 * cells, 0.f);
  b.smgm.assign(b.count * 20 * cells, 0);
  b.dynamic_mask.assign(b.count * 20 * cells, 0);
  b.ego_pose.assign(b.count * 20 * 3, 0.0);
  b.agents.assign(b.count * 20 * kM * 8, 0.f);
  b.agents_valid.assign(b.count * 20 * kM, 0);
  b.scenario.assign(b.count, "synthetic");
  b.run_seed.assign(b.count, 1);
  b.start_step.assign(b.count, 0);
  const auto g = grid();
  for (std::size_t s = 0; s < b.count; ++s)
    for (int t = 0; t < 20; ++t) {
      float* occ = b.eogm.data() + (s * 20 + t) * 2 * cells;
      float* fre = occ + cells;
      const int c0 = 2 + t + static_cast<int>(s);
      for (int r = 0; r < kN; ++r)
        for (int c = 0; c < kN; ++c) {
          const std::size_t i = static_cast<std::size_t>(r) * kN + c;
          const bool car = r >= 10 && r < 13 && c >= c0 && c < c0 + 6;
          if (car || r == 4) {
            occ[i] = 0.95f;
          } else if (r > 4) {
            fre[i] = 0.9f;
          }
          if (car) b.dynamic_mask[(s * 20 + t) * cells + i] = 1;
          if (r >= 4) b.smgm[(s * 20 + t) * cells + i] = car ? 1 : (r == 4 ? 6 : 8);
        }
      // the agent row matching the box: centre of columns c0..c0+5, rows 10..12
      float* a = b.agents.data() + ((s * 20 + t) * kM) * 8;
      const auto ctr = g.cellCentre(11, c0);
      a[0] = 2;
      a[1] = 0;
      a[2] = static_cast<float>(ctr.x() + 1.25);
      a[3] = static_cast<float>(ctr.y());
      a[5] = 2.6f;
      a[6] = 1.1f;
      a[7] = 5.f;
      b.agents_valid[(s * 20 + t) * kM] = 1;
    }
  return b;
}

struct Fixture {
  fs::path dir;
  fs::path data = dir / "data.h5";
  explicit Fixture(const std::string& name) : dir(fs::path(OGM_BINARY_DIR) / name) {
    fs::remove_all(dir);
    fs::create_directories(dir);
    ogm::io::DatasetAttributes a;
    a.grid = grid();
    a.max_agents = kM;
    ogm::io::DatasetWriter w(data, a);
    w.append(ogm::io::Split::kTest, batch(4));
    w.append(ogm::io::Split::kTrain, batch(1));
    w.close();
  }
  ~Fixture() { fs::remove_all(dir); }
  // a prediction file holding the persistence baseline's predictions
  fs::path persistenceFile(const std::string& name, const ogm::core::GridSpec& g, int count) {
    ogm::io::PredictionInfo info;
    info.split = "test";
    info.grid = g;
    info.model_type = "persistence";
    const fs::path f = dir / (name + ".h5");
    ogm::io::PredictionWriter w(f, info);
    const auto b = batch(count);
    const std::size_t frame = 2 * kN * kN;
    for (int s = 0; s < count; ++s) {
      std::vector<float> p = ogm::eval::persistenceBaseline(b.eogm.data() + s * 20 * frame, 5, kN, kN, 15);
      if (g != grid()) p.assign(15 * 2 * g.cellCount(), 0.f);
      w.append(p.data(), nullptr, 3.0f);
    }
    w.commit();
    return f;
  }
};
}  // namespace ogm_test
