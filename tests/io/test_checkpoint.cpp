#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <thread>

#include "core/error.hpp"
#include "io/checkpoint.hpp"

using namespace ogm;
namespace fs = std::filesystem;

namespace {
io::Checkpoint sample() {
  io::Checkpoint c;
  c.header = {{"model_type", "prednet"}, {"grid", {{"rows", 8}}}};
  c.params = {{"occupancy.lstm0.weight", {2, 3}, {1, 2, 3, 4, 5, 6}}, {"occupancy.lstm0.bias", {2}, {-1.5f, 0.25f}}};
  c.optimizer = {{"adam.step", {2}, {0, 7}}};
  return c;
}
}  // namespace

TEST(Checkpoint, RoundTripWithAndWithoutOptimizer) {
  const fs::path f = fs::temp_directory_path() / "ogm_test_ckpt.h5";
  io::writeCheckpoint(f, sample());
  auto c = io::readCheckpoint(f);
  EXPECT_EQ(c.header, sample().header);
  ASSERT_EQ(c.params.size(), 2u);
  for (const auto& p : c.params) {
    if (p.name == "occupancy.lstm0.weight") {
      EXPECT_EQ(p.shape, (std::vector<std::int64_t>{2, 3}));
      EXPECT_EQ(p.data, (std::vector<float>{1, 2, 3, 4, 5, 6}));
    }
  }
  EXPECT_EQ(c.optimizer.size(), 1u);
  EXPECT_EQ(io::readCheckpointHeader(f).at("model_type"), "prednet");
  io::writeCheckpoint(f, sample(), false);  // --export
  EXPECT_TRUE(io::readCheckpoint(f).optimizer.empty());
  fs::remove(f);
}

TEST(Checkpoint, TruncatedOrForeignFilesAreRefusedByName) {
  const fs::path f = fs::temp_directory_path() / "ogm_test_ckpt_trunc.h5";
  io::writeCheckpoint(f, sample());
  std::string bytes;
  {
    std::ifstream in(f, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  {
    std::ofstream out(f, std::ios::binary | std::ios::trunc);
    out << bytes.substr(0, bytes.size() / 2);
  }
  try {
    io::readCheckpoint(f);
    FAIL() << "no error";
  } catch (const core::Error& e) {
    EXPECT_NE(std::string(e.what()).find(f.string()), std::string::npos) << e.what();
  }
  {
    std::ofstream out(f, std::ios::trunc);
    out << "not hdf5";
  }
  EXPECT_THROW(io::readCheckpoint(f), core::Error);
  fs::remove(f);
  EXPECT_THROW(io::readCheckpoint(f), core::Error);
}

TEST(Checkpoint, FailedWriteLeavesTheOldFile) {
  const fs::path f = fs::temp_directory_path() / "ogm_test_ckpt_keep.h5";
  io::writeCheckpoint(f, sample());
  auto bad = sample();
  bad.params[0].data.pop_back();  // shape/value mismatch
  EXPECT_THROW(io::writeCheckpoint(f, bad), core::Error);
  EXPECT_EQ(io::readCheckpoint(f).params.size(), 2u);
  fs::remove(f);
}

TEST(Checkpoint, SameContentGivesTheSameBytes) {
  // HDF5 stamps objects with their modification time (1 s resolution) unless told not to:
  // two writes a second apart must still give identical files (exports, SHA-256 in MODELS.md).
  const fs::path a = fs::temp_directory_path() / "ogm_test_ckpt_a.h5",
                 b = fs::temp_directory_path() / "ogm_test_ckpt_b.h5";
  io::writeCheckpoint(a, sample());
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  io::writeCheckpoint(b, sample());
  auto bytes = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  EXPECT_EQ(bytes(a), bytes(b));
  fs::remove(a);
  fs::remove(b);
}
