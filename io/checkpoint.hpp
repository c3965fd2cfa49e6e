#pragma once
// Model checkpoints: an HDF5 file of named float32 tensors as plain arrays plus a JSON
// header, so they load in any LibTorch version and in Python with h5py:
//   f = h5py.File("model.h5"); hdr = json.loads(f.attrs["header"]); w = f["params/<name>"][()]
// Layout: root attributes "format" ("ogmsim-checkpoint/1") and "header" (JSON: model
// type, config, label variant and classes, grid spec, training data hash, provenance,
// training state); group "params" (weights); optional group "optimizer" (Adam moments,
// dropped by `--export`). Written under a temporary name and renamed.
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace ogm::io {

/// A float32 tensor as a plain array (row-major).
struct NamedTensor {
  std::string name;
  std::vector<std::int64_t> shape;
  std::vector<float> data;
  std::size_t numel() const;
};

struct Checkpoint {
  nlohmann::json header;               ///< see the file comment
  std::vector<NamedTensor> params;     ///< model weights
  std::vector<NamedTensor> optimizer;  ///< optimizer state; may be empty
};

inline constexpr const char* kCheckpointFormat = "ogmsim-checkpoint/1";

/// Write atomically (temporary name, then rename). Throws core::Error naming the path.
void writeCheckpoint(const std::filesystem::path& file, const Checkpoint& ckpt, bool with_optimizer = true);
/// Read a checkpoint. Throws core::Error naming the path for a missing file, a file
/// that is not a checkpoint, or a truncated/corrupt one.
Checkpoint readCheckpoint(const std::filesystem::path& file, bool with_optimizer = true);
/// Only the JSON header (cheap).
nlohmann::json readCheckpointHeader(const std::filesystem::path& file);

}  // namespace ogm::io
