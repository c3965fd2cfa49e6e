#pragma once
// `ogmsim merge`: join the N shard files of one `ogmsim generate --shard I/N` plan into
// the file a single machine would have written (same datasets, same order, same
// attributes except provenance, which notes the merge).
#include <filesystem>
#include <vector>

namespace ogm::pipeline {

struct MergeOptions {
  std::vector<std::filesystem::path> shards;  ///< any order
  std::filesystem::path out;
  bool force = false;  ///< overwrite an existing OUT
};

struct MergeResult {
  std::filesystem::path out;
  std::size_t shards = 0;
  std::size_t samples = 0;
  std::string content_hash;
};

/// Throws core::Error (one line naming the file) for a missing, corrupt or foreign file,
/// a file that is not a shard, shards of different plans or settings, a missing or
/// duplicated shard index, shards whose sample counts do not match the plan, and an
/// existing OUT without `force`. OUT appears only when complete.
MergeResult mergeShards(const MergeOptions& opts);

}  // namespace ogm::pipeline
