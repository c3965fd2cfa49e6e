#include "tests/model/synthetic.hpp"

#include <random>

#include "core/labels.hpp"

namespace ogm::test {

io::SampleBatch syntheticBatch(std::size_t n, int size, std::uint64_t seed, int frames, int max_agents) {
  io::SampleBatch b;
  b.count = n;
  b.frames = frames;
  b.rows = b.cols = size;
  b.max_agents = max_agents;
  const std::size_t C = b.cells(), T = static_cast<std::size_t>(frames), M = static_cast<std::size_t>(max_agents);
  b.eogm.assign(n * T * 2 * C, 0.0f);
  b.smgm.assign(n * T * C, 0);
  b.dynamic_mask.assign(n * T * C, 0);
  b.ego_pose.assign(n * T * 3, 0.0);
  b.agents.assign(n * T * M * io::kAgentFields, 0.0f);
  b.agents_valid.assign(n * T * M, 0);
  std::mt19937_64 rng(seed);
  const int road0 = size / 4, road1 = size - size / 4;  // road rows [road0, road1)
  for (std::size_t s = 0; s < n; ++s) {
    b.scenario.push_back("synthetic");
    b.run_seed.push_back(seed);
    b.start_step.push_back(static_cast<std::int32_t>(s));
    const int cars = 1 + static_cast<int>(rng() % 2);
    int r0[2], c0[2], v[2];
    for (int k = 0; k < cars; ++k) {
      r0[k] = road0 + static_cast<int>(rng() % static_cast<std::uint64_t>(road1 - road0 - 3));
      c0[k] = static_cast<int>(rng() % static_cast<std::uint64_t>(size / 2));
      v[k] = 1 + static_cast<int>(rng() % 2);
    }
    for (std::size_t t = 0; t < T; ++t) {
      float* mo = &b.eogm[((s * T + t) * 2 + 0) * C];
      float* me = &b.eogm[((s * T + t) * 2 + 1) * C];
      std::uint8_t* sm = &b.smgm[(s * T + t) * C];
      std::uint8_t* mk = &b.dynamic_mask[(s * T + t) * C];
      for (int r = road0; r < road1; ++r)
        for (int c = 0; c < size; ++c) {
          me[r * size + c] = 0.95f;
          sm[r * size + c] = static_cast<std::uint8_t>(core::SmgmClass::kRoad);
        }
      for (int k = 0; k < cars; ++k) {
        const int cc = (c0[k] + v[k] * static_cast<int>(t)) % size;
        for (int r = r0[k]; r < r0[k] + 3; ++r)
          for (int c = cc; c < std::min(size, cc + 3); ++c) {
            mo[r * size + c] = 0.95f;
            me[r * size + c] = 0.0f;
            sm[r * size + c] = static_cast<std::uint8_t>(core::SmgmClass::kCar);
            mk[r * size + c] = 1;
          }
        float* a = &b.agents[((s * T + t) * M + static_cast<std::size_t>(k)) * io::kAgentFields];
        a[0] = static_cast<float>(k + 2);
        a[1] = 0.0f;                                                // car
        a[2] = static_cast<float>((cc + 1.5 - size / 2.0) * 0.33);  // x
        a[3] = static_cast<float>((size / 2.0 - r0[k] - 1.5) * 0.33);
        a[5] = 1.0f;
        a[6] = 1.0f;
        a[7] = static_cast<float>(v[k] * 0.33 * 10.0);
        b.agents_valid[(s * T + t) * M + static_cast<std::size_t>(k)] = 1;
      }
    }
  }
  return b;
}

model::Batch syntheticModelBatch(std::size_t n, int size, std::uint64_t seed, int frames) {
  io::SampleBatch s = syntheticBatch(n, size, seed, frames);
  model::Batch b;
  b.n = static_cast<int>(n);
  b.frames = frames;
  b.rows = b.cols = size;
  b.eogm = std::move(s.eogm);
  b.smgm = std::move(s.smgm);
  b.mask = std::move(s.dynamic_mask);
  return b;
}

void writeSyntheticDataset(const std::filesystem::path& file, int size, std::size_t n_train, std::size_t n_val,
                           std::size_t n_test, std::uint64_t seed) {
  io::DatasetAttributes a;
  a.grid.rows = a.grid.cols = size;
  a.grid.resolution = 0.33;
  a.max_agents = 4;
  a.sensor_preset = "synthetic";
  io::DatasetWriter w(file, a);
  const std::size_t ns[3] = {n_train, n_val, n_test};
  for (int s = 0; s < 3; ++s)
    if (ns[s] > 0)
      w.append(io::kAllSplits[s], syntheticBatch(ns[s], size, seed + static_cast<std::uint64_t>(s) * 1000));
  w.close();
}

}  // namespace ogm::test
