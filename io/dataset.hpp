#pragma once
// The ogmsim training dataset (DESIGN.md "Dataset layout"): one HDF5 file, groups
// train/val/test, each holding
//   eogm          float32 [N, 20, 2, H, W]   (m(O), m(E))
//   smgm          uint8   [N, 20, H, W]      (the 12 SMGM ids)
//   dynamic_mask  uint8   [N, 20, H, W]
//   ego_pose      float64 [N, 20, 3]         (x, y, yaw in the world)
//   agents        float32 [N, 20, M, 8]      (id, class, x, y, yaw, length, width, speed; ego frame of that frame)
//   agents_valid  uint8   [N, 20, M]
//   scenario      string  [N];  run_seed uint64 [N];  start_step int32 [N]
// chunked one sequence per chunk, shuffle + deflate. Root attributes carry the grid
// spec, sensor preset/config, label map, scenario content hashes and provenance.
// The public API is plain C++: HDF5 stays inside io/.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "core/frame.hpp"
#include "core/grid_spec.hpp"

namespace ogm::io {

enum class Split : std::uint8_t { kTrain = 0, kVal = 1, kTest = 2 };
inline constexpr int kNumSplits = 3;
inline constexpr Split kAllSplits[kNumSplits] = {Split::kTrain, Split::kVal, Split::kTest};
std::string_view splitName(Split s);  ///< "train", "val", "test"
/// Inverse of splitName; throws core::Error naming the value otherwise.
Split splitFromName(std::string_view name);

/// Floats per agent row: id, class, x, y, yaw, length, width, speed.
inline constexpr int kAgentFields = 8;
/// One agent as its kAgentFields floats, in that order.
void packAgent(const core::AgentRecord& a, float* row);
/// Inverse of packAgent.
core::AgentRecord unpackAgent(const float* row);

/// Root attributes. JSON-valued fields hold JSON text ("" = not recorded, written as "{}").
struct DatasetAttributes {
  core::GridSpec grid;                          ///< H = grid.rows, W = grid.cols
  int max_agents = 64;                          ///< M: agent rows per frame (nearest M kept)
  int sequence_length = core::kSequenceLength;  ///< frames per sequence (20)
  std::string sensor_preset;                    ///< e.g. "waymo-top"
  std::string sensor_config;                    ///< JSON: resolved sensor configuration
  std::string grid_config;                      ///< JSON: resolved grid-builder configuration
  std::string label_map;                        ///< JSON; "" = defaultLabelMapJson()
  std::string scenario_hashes;                  ///< JSON object {scenario name: sha256 of its files}
  std::string provenance;                       ///< JSON: pipeline::provenance() (+ anything the writer adds)
  std::string generation;                       ///< JSON: the generate settings / run plan
  std::map<std::string, std::string> extra;     ///< further string attributes, stored under their own names

  bool operator==(const DatasetAttributes& o) const;
};

/// {"smgm_classes": [12 names], "fine_to_smgm": {fine name: smgm id}} from core/labels.
std::string defaultLabelMapJson();

/// Which datasets a read fills (bit mask).
enum Field : unsigned {
  kFieldEogm = 1u,
  kFieldSmgm = 2u,
  kFieldDynamicMask = 4u,
  kFieldEgoPose = 8u,
  kFieldAgents = 16u,  ///< agents and agents_valid
  kFieldMeta = 32u,    ///< scenario, run_seed, start_step
  kFieldAll = 63u,
};

/// A batch of samples as flat row-major arrays in the file's layout (ready for a tensor
/// from_blob); fields not requested stay empty.
struct SampleBatch {
  std::size_t count = 0;
  int frames = core::kSequenceLength;
  int rows = 0, cols = 0;                  ///< H, W
  int max_agents = 0;                      ///< M
  std::vector<float> eogm;                 ///< [count, frames, 2, H, W]
  std::vector<std::uint8_t> smgm;          ///< [count, frames, H, W]
  std::vector<std::uint8_t> dynamic_mask;  ///< [count, frames, H, W]
  std::vector<double> ego_pose;            ///< [count, frames, 3]
  std::vector<float> agents;               ///< [count, frames, M, 8]
  std::vector<std::uint8_t> agents_valid;  ///< [count, frames, M]
  std::vector<std::string> scenario;       ///< [count]
  std::vector<std::uint64_t> run_seed;     ///< [count]
  std::vector<std::int32_t> start_step;    ///< [count]

  std::size_t cells() const { return static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols); }
  /// Sample i as a core::Sequence (fields not read stay empty); throws core::Error if i >= count.
  core::Sequence sequence(std::size_t i, double resolution) const;
};

/// Converts a sequence to one batch row (agents: the nearest `max_agents` to the ego,
/// ties by id). Throws core::Error naming the problem if frames or grid sizes disagree.
SampleBatch toBatch(const core::Sequence& seq, const core::GridSpec& grid, int max_agents,
                    int sequence_length = core::kSequenceLength);

/// One sequence pre-compressed into the file's chunk format (shuffle + deflate), so
/// that compression can happen in worker processes and the single writer only copies
/// bytes. Produced by encodeSequence(), consumed by DatasetWriter::appendEncoded().
struct EncodedSequence {
  std::string scenario;
  std::uint64_t run_seed = 0;
  std::int32_t start_step = 0;
  int deflate = 4;
  /// Compressed chunks of eogm, smgm, dynamic_mask, ego_pose, agents, agents_valid (in that order).
  std::vector<std::vector<std::uint8_t>> chunks;
  /// Serialise to / from a flat byte buffer (for pipes between processes).
  std::vector<std::uint8_t> serialize() const;
  static EncodedSequence deserialize(const std::uint8_t* data, std::size_t size);
};
EncodedSequence encodeSequence(const core::Sequence& seq, const core::GridSpec& grid, int max_agents, int deflate = 4,
                               int sequence_length = core::kSequenceLength);
/// A sequence whose frames live elsewhere (e.g. a run's ring of recent frames), so that a
/// window can be encoded without copying its 20 frames.
struct SequenceView {
  std::string scenario;
  std::uint64_t run_seed = 0;
  std::int32_t start_step = 0;
  std::vector<const core::Frame*> frames;
};
EncodedSequence encodeSequence(const SequenceView& seq, const core::GridSpec& grid, int max_agents, int deflate = 4,
                               int sequence_length = core::kSequenceLength);

/// Encodes the windows of one run as its frames arrive, compressing each frame's grids
/// once however many windows hold it (20 / stride of them): every frame's eOGM byte
/// planes, SMGM and mask are deflated on their own as byte-aligned segments that do not
/// refer to earlier data, and a window's chunk is the zlib header, its frames' segments in
/// the order of HDF5's shuffle filter, an empty final block and the Adler-32 of the whole
/// chunk: a valid zlib stream that HDF5's deflate filter (and h5py) reads as usual. The
/// small arrays (ego pose, agents) are encoded per window as in encodeSequence(). With
/// deflate 0 the chunks are the plain bytes, as the unfiltered datasets expect.
class WindowEncoder {
 public:
  WindowEncoder(const core::GridSpec& grid, int max_agents, int deflate = 4,
                int sequence_length = core::kSequenceLength);
  ~WindowEncoder();
  WindowEncoder(const WindowEncoder&) = delete;
  WindowEncoder& operator=(const WindowEncoder&) = delete;

  /// Add the run's next frame (the encoder keeps the last sequence_length frames' segments).
  /// Throws core::Error if its grids do not match the grid.
  void addFrame(const core::Frame& frame);
  /// Frames added so far.
  std::size_t frames() const;
  /// The window of the last sequence_length frames added; throws if fewer were added.
  EncodedSequence window(const std::string& scenario, std::uint64_t run_seed, std::int32_t start_step) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class DatasetReader;

/// Writes a dataset file. Creates (truncates) `path`: callers that need atomicity write
/// to an io::AtomicPath's tmp(). All three split groups always exist (possibly empty).
/// Every method throws core::Error naming the file on failure (disk full included).
class DatasetWriter {
 public:
  /// deflate: 0 (none) .. 9; 4 is the default trade-off. `in_memory`: build the file in
  /// memory (HDF5 core driver) and write it to `path` only in close(), in one go; for
  /// small files (a run's windows) whose write must fail cleanly on a full disk.
  DatasetWriter(const std::filesystem::path& path, const DatasetAttributes& attrs, int deflate = 4,
                bool in_memory = false);
  ~DatasetWriter();
  DatasetWriter(const DatasetWriter&) = delete;
  DatasetWriter& operator=(const DatasetWriter&) = delete;

  void append(Split split, const core::Sequence& seq);
  /// Append all `batch.count` rows; every field must be filled and sizes must match.
  void append(Split split, const SampleBatch& batch);
  /// Append a pre-compressed sequence (must have been encoded for this grid, M and deflate).
  void appendEncoded(Split split, const EncodedSequence& seq);
  /// Copy rows [first, first + count) of `split` from another dataset, compressed chunks
  /// copied as they are when both files use the same layout (grid, M, deflate).
  void copyFrom(const DatasetReader& src, Split src_split, std::size_t first, std::size_t count, Split dst_split);
  /// Replace / add a string root attribute (e.g. bookkeeping).
  void setAttribute(const std::string& name, const std::string& value);
  void removeAttribute(const std::string& name);

  std::size_t size(Split split) const;
  const DatasetAttributes& attributes() const;
  const std::filesystem::path& path() const;
  /// Push everything to disk (H5Fflush); throws on I/O failure.
  void flush();
  /// Close the file; throws on I/O failure. The destructor closes quietly if not done.
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Reads a dataset file. Throws core::Error naming the file when it is missing, not
/// HDF5, or not an ogmsim dataset (missing format attribute, groups or datasets).
/// Reads from several threads are safe (HDF5 here is built thread-safe and serialises).
class DatasetReader {
 public:
  explicit DatasetReader(const std::filesystem::path& path);
  ~DatasetReader();
  DatasetReader(DatasetReader&&) noexcept;
  DatasetReader& operator=(DatasetReader&&) noexcept;

  const DatasetAttributes& attributes() const;
  const std::filesystem::path& path() const;
  /// String root attribute by name (any of them, e.g. "provenance"); throws if missing.
  std::string attribute(const std::string& name) const;
  bool hasAttribute(const std::string& name) const;
  /// Deflate level the file was written with.
  int deflate() const;

  std::size_t size(Split split) const;
  /// Rows [first, first + count); throws core::Error if outside the split.
  SampleBatch read(Split split, std::size_t first, std::size_t count, unsigned fields = kFieldAll) const;
  /// Rows at arbitrary indices, in the given order (for shuffled training batches).
  SampleBatch readIndices(Split split, const std::vector<std::size_t>& indices, unsigned fields = kFieldAll) const;
  /// One sample as a core::Sequence.
  core::Sequence sequence(Split split, std::size_t index) const;
  /// The per-sample metadata of a whole split (cheap: no grids).
  SampleBatch meta(Split split) const { return read(split, 0, size(split), kFieldMeta); }

 private:
  friend class DatasetWriter;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// SHA-256 (hex) of a dataset's contents: every dataset's name, shape and values of
/// every split, and every root attribute except "provenance" (which names the build)
/// — not the file's bytes, so two files written differently with equal contents hash
/// equal. Throws core::Error like DatasetReader.
std::string datasetContentHash(const std::filesystem::path& path);

}  // namespace ogm::io
