#pragma once
// Synthetic sequences for the model tests: a free road with one or two moving
// "cars" (squares of occupied mass) in an otherwise unknown world, with matching
// SMGMs (road, car, unobserved) and dynamic masks. Deterministic in `seed`.
#include <cstdint>
#include <filesystem>

#include "io/dataset.hpp"
#include "predictor/model/model.hpp"

namespace ogm::test {

/// n sequences of `frames` frames on a size x size grid.
io::SampleBatch syntheticBatch(std::size_t n, int size, std::uint64_t seed, int frames = 20, int max_agents = 4);
/// The same as a model::Batch (full 12-class SMGM ids).
model::Batch syntheticModelBatch(std::size_t n, int size, std::uint64_t seed, int frames = 20);
/// A dataset file with `train`/`val`/`test` of the given sizes (resolution 0.33 m).
void writeSyntheticDataset(const std::filesystem::path& file, int size, std::size_t n_train, std::size_t n_val,
                           std::size_t n_test, std::uint64_t seed = 7);

}  // namespace ogm::test
