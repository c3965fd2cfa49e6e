#include "io/dataset.hpp"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <deque>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>

#include "core/error.hpp"
#include "core/labels.hpp"
#include "io/h5_detail.hpp"
#include "io/hash.hpp"

namespace ogm::io {
namespace fs = std::filesystem;

namespace {

constexpr const char* kFormat = "ogmsim-dataset";
constexpr std::int32_t kFormatVersion = 1;
constexpr const char* kAgentFieldNames = "id,class,x,y,yaw,length,width,speed";
// The six grid-like datasets, in EncodedSequence::chunks order.
constexpr std::array<const char*, 6> kArrayNames = {"eogm",     "smgm",   "dynamic_mask",
                                                    "ego_pose", "agents", "agents_valid"};
enum ArrayIndex { kEogm = 0, kSmgm, kMask, kPose, kAgents, kValid };
const std::set<std::string> kReservedAttrs = {
    "format",          "format_version",  "grid_rows",     "grid_cols",     "grid_resolution", "grid_spec",
    "max_agents",      "sequence_length", "sensor_preset", "sensor_config", "grid_config",     "label_map",
    "scenario_hashes", "provenance",      "generation",    "deflate",       "agent_fields"};

std::string orEmptyObject(const std::string& s) { return s.empty() ? "{}" : s; }

// Row shapes (without the leading N axis) of the six arrays.
std::array<h5::Dims, 6> rowDims(const core::GridSpec& g, int max_agents, int frames) {
  const hsize_t T = static_cast<hsize_t>(frames), H = static_cast<hsize_t>(g.rows), W = static_cast<hsize_t>(g.cols),
                M = static_cast<hsize_t>(max_agents);
  return {h5::Dims{T, 2, H, W},
          h5::Dims{T, H, W},
          h5::Dims{T, H, W},
          h5::Dims{T, 3},
          h5::Dims{T, M, static_cast<hsize_t>(kAgentFields)},
          h5::Dims{T, M}};
}
std::array<std::size_t, 6> elementSizes() { return {4, 1, 1, 8, 4, 1}; }

h5::Dims withRows(hsize_t n, const h5::Dims& row) {
  h5::Dims d{n};
  d.insert(d.end(), row.begin(), row.end());
  return d;
}

// Compresses chunks in HDF5's shuffle + deflate filter format (zlib stream, as the
// deflate filter writes it). One per thread: the input and output buffers and the zlib
// state are reused from chunk to chunk (no zero-filled megabytes per window).
class ChunkEncoder {
 public:
  ChunkEncoder() = default;
  ~ChunkEncoder() {
    if (level_ >= 0) deflateEnd(&zs_);
  }
  ChunkEncoder(const ChunkEncoder&) = delete;
  ChunkEncoder& operator=(const ChunkEncoder&) = delete;

  /// Scratch input of `bytes` (contents unspecified until written).
  std::uint8_t* input(std::size_t bytes) {
    if (in_size_ < bytes) {
      in_.reset(new std::uint8_t[bytes]);  // default-initialised: not zeroed
      in_size_ = bytes;
    }
    return in_.get();
  }
  /// Deflate the first `bytes` of input() (already shuffled).
  std::vector<std::uint8_t> deflate(std::size_t bytes, int level) {
    if (level <= 0) return std::vector<std::uint8_t>(in_.get(), in_.get() + bytes);
    if (level_ != level) {
      if (level_ >= 0) deflateEnd(&zs_);
      zs_ = z_stream{};
      if (const int rc = deflateInit(&zs_, level); rc != Z_OK) {
        throw core::Error("encodeSequence(...) : zlib deflateInit at level " + std::to_string(level) + " returned " +
                          std::to_string(rc));
      }
      level_ = level;
    } else if (const int rc = deflateReset(&zs_); rc != Z_OK) {
      throw core::Error("encodeSequence(...) : zlib deflateReset returned " + std::to_string(rc));
    }
    const std::size_t bound = deflateBound(&zs_, static_cast<uLong>(bytes));
    if (out_size_ < bound) {
      out_.reset(new std::uint8_t[bound]);
      out_size_ = bound;
    }
    zs_.next_in = in_.get();
    zs_.avail_in = static_cast<uInt>(bytes);
    zs_.next_out = out_.get();
    zs_.avail_out = static_cast<uInt>(bound);
    if (const int rc = ::deflate(&zs_, Z_FINISH); rc != Z_STREAM_END) {
      throw core::Error("encodeSequence(...) : zlib deflate of " + std::to_string(bytes) + " bytes returned " +
                        std::to_string(rc) + " (expected Z_STREAM_END)");
    }
    return std::vector<std::uint8_t>(out_.get(), out_.get() + zs_.total_out);
  }
  /// Shuffle (byte j of element i goes to j * n + i, HDF5's shuffle filter) and deflate.
  /// (level 0: the plain bytes, as the unfiltered datasets of a deflate-0 file expect).
  std::vector<std::uint8_t> encode(const void* data, std::size_t bytes, std::size_t elem, int level) {
    const auto* src = static_cast<const std::uint8_t*>(data);
    if (level <= 0) return std::vector<std::uint8_t>(src, src + bytes);
    std::uint8_t* dst = input(bytes);
    if (elem <= 1) {
      std::memcpy(dst, src, bytes);
    } else {
      const std::size_t n = bytes / elem;
      for (std::size_t j = 0; j < elem; ++j) {
        std::uint8_t* o = dst + j * n;
        for (std::size_t i = 0; i < n; ++i) o[i] = src[i * elem + j];
      }
    }
    return deflate(bytes, level);
  }

 private:
  z_stream zs_{};
  int level_ = -1;
  std::unique_ptr<std::uint8_t[]> in_, out_;
  std::size_t in_size_ = 0, out_size_ = 0;
};

ChunkEncoder& chunkEncoder() {
  thread_local ChunkEncoder enc;
  return enc;
}

template <typename T>
void put(std::vector<std::uint8_t>& b, const T& v) {
  const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
  b.insert(b.end(), p, p + sizeof(T));
}
template <typename T>
T get(const std::uint8_t*& p, const std::uint8_t* end) {
  if (static_cast<std::size_t>(end - p) < sizeof(T)) throw core::Error("EncodedSequence::deserialize(...) : truncated");
  T v;
  std::memcpy(&v, p, sizeof(T));
  p += sizeof(T);
  return v;
}

std::string h5msg(const H5::Exception& e) {
  std::string m = e.getDetailMsg();
  return m.empty() ? e.getFuncName() : m;
}

// Attributes <-> file.
void writeAttributes(H5::H5File& f, const DatasetAttributes& a, int deflate) {
  h5::writeStringAttr(f, "format", kFormat);
  h5::writeScalarAttr<std::int32_t>(f, "format_version", kFormatVersion);
  h5::writeScalarAttr<std::int32_t>(f, "grid_rows", a.grid.rows);
  h5::writeScalarAttr<std::int32_t>(f, "grid_cols", a.grid.cols);
  h5::writeScalarAttr<double>(f, "grid_resolution", a.grid.resolution);
  h5::writeStringAttr(f, "grid_spec", a.grid.str());
  h5::writeScalarAttr<std::int32_t>(f, "max_agents", a.max_agents);
  h5::writeScalarAttr<std::int32_t>(f, "sequence_length", a.sequence_length);
  h5::writeScalarAttr<std::int32_t>(f, "deflate", deflate);
  h5::writeStringAttr(f, "agent_fields", kAgentFieldNames);
  h5::writeStringAttr(f, "sensor_preset", a.sensor_preset);
  h5::writeStringAttr(f, "sensor_config", orEmptyObject(a.sensor_config));
  h5::writeStringAttr(f, "grid_config", orEmptyObject(a.grid_config));
  h5::writeStringAttr(f, "label_map", a.label_map.empty() ? defaultLabelMapJson() : a.label_map);
  h5::writeStringAttr(f, "scenario_hashes", orEmptyObject(a.scenario_hashes));
  h5::writeStringAttr(f, "provenance", orEmptyObject(a.provenance));
  h5::writeStringAttr(f, "generation", orEmptyObject(a.generation));
  for (const auto& [k, v] : a.extra) {
    if (kReservedAttrs.count(k)) throw core::Error("DatasetWriter : extra attribute '" + k + "' is a reserved name");
    h5::writeStringAttr(f, k, v);
  }
}

DatasetAttributes readAttributes(const H5::H5File& f, const fs::path& p, int* deflate) {
  if (!h5::hasAttr(f, "format") || h5::readStringAttr(f, "format") != kFormat) {
    throw core::Error(p.string() + ": not an ogmsim dataset (no 'format' = '" + kFormat + "' root attribute)");
  }
  const auto ver = h5::readScalarAttr<std::int32_t>(f, "format_version");
  if (ver != kFormatVersion) {
    throw core::Error(p.string() + ": dataset format version " + std::to_string(ver) + " (this ogmsim reads " +
                      std::to_string(kFormatVersion) + ")");
  }
  DatasetAttributes a;
  a.grid.rows = h5::readScalarAttr<std::int32_t>(f, "grid_rows");
  a.grid.cols = h5::readScalarAttr<std::int32_t>(f, "grid_cols");
  a.grid.resolution = h5::readScalarAttr<double>(f, "grid_resolution");
  a.max_agents = h5::readScalarAttr<std::int32_t>(f, "max_agents");
  a.sequence_length = h5::readScalarAttr<std::int32_t>(f, "sequence_length");
  *deflate = h5::readScalarAttr<std::int32_t>(f, "deflate");
  a.sensor_preset = h5::readStringAttr(f, "sensor_preset");
  a.sensor_config = h5::readStringAttr(f, "sensor_config");
  a.grid_config = h5::readStringAttr(f, "grid_config");
  a.label_map = h5::readStringAttr(f, "label_map");
  a.scenario_hashes = h5::readStringAttr(f, "scenario_hashes");
  a.provenance = h5::readStringAttr(f, "provenance");
  a.generation = h5::readStringAttr(f, "generation");
  const int n = f.getNumAttrs();
  for (int i = 0; i < n; ++i) {
    H5::Attribute at = f.openAttribute(static_cast<unsigned>(i));
    const std::string name = at.getName();
    if (kReservedAttrs.count(name) || at.getTypeClass() != H5T_STRING) continue;
    std::string v;
    at.read(at.getStrType(), v);
    a.extra[name] = v;
  }
  return a;
}

struct SplitSets {
  H5::Group group;
  std::array<H5::DataSet, 6> arrays;
  H5::DataSet scenario, run_seed, start_step;
  std::size_t rows = 0;
  // Writer: metadata of rows appended one at a time, written in one go by flushMeta()
  // (each HDF5 variable-length string write costs a zeroed 1 MiB conversion buffer).
  std::vector<std::string> pending_scenario;
  std::vector<std::uint64_t> pending_seed;
  std::vector<std::int32_t> pending_step;
};

// Simple agent ordering for "nearest M": squared distance, then id.
std::vector<const core::AgentRecord*> nearestAgents(const std::vector<core::AgentRecord>& agents, int m) {
  std::vector<const core::AgentRecord*> v;
  v.reserve(agents.size());
  for (const auto& a : agents) v.push_back(&a);
  std::stable_sort(v.begin(), v.end(), [](const core::AgentRecord* a, const core::AgentRecord* b) {
    const float da = a->x * a->x + a->y * a->y, db = b->x * b->x + b->y * b->y;
    if (da != db) return da < db;
    return a->id < b->id;
  });
  if (static_cast<int>(v.size()) > m) v.resize(static_cast<std::size_t>(m));
  return v;
}

}  // namespace

void packAgent(const core::AgentRecord& a, float* row) {
  row[0] = static_cast<float>(a.id);
  row[1] = static_cast<float>(static_cast<int>(a.cls));
  row[2] = a.x;
  row[3] = a.y;
  row[4] = a.yaw;
  row[5] = a.length;
  row[6] = a.width;
  row[7] = a.speed;
}

core::AgentRecord unpackAgent(const float* row) {
  core::AgentRecord a;
  a.id = static_cast<std::uint32_t>(row[0]);
  a.cls = static_cast<core::AgentClass>(static_cast<int>(row[1]));
  a.x = row[2];
  a.y = row[3];
  a.yaw = row[4];
  a.length = row[5];
  a.width = row[6];
  a.speed = row[7];
  return a;
}

std::string_view splitName(Split s) {
  switch (s) {
    case Split::kTrain:
      return "train";
    case Split::kVal:
      return "val";
    case Split::kTest:
      return "test";
  }
  return "?";
}

Split splitFromName(std::string_view name) {
  for (Split s : kAllSplits) {
    if (splitName(s) == name) return s;
  }
  throw core::Error("splitFromName(...) : unknown split '" + std::string(name) + "' (expected train, val or test)");
}

bool DatasetAttributes::operator==(const DatasetAttributes& o) const {
  return grid == o.grid && max_agents == o.max_agents && sequence_length == o.sequence_length &&
         sensor_preset == o.sensor_preset && sensor_config == o.sensor_config && grid_config == o.grid_config &&
         label_map == o.label_map && scenario_hashes == o.scenario_hashes && provenance == o.provenance &&
         generation == o.generation && extra == o.extra;
}

std::string defaultLabelMapJson() {
  nlohmann::json j;
  nlohmann::json names = nlohmann::json::array();
  for (int i = 0; i < core::kNumSmgmClasses; ++i) {
    names.push_back(std::string(core::smgmClassName(static_cast<core::SmgmClass>(i))));
  }
  j["smgm_classes"] = names;
  nlohmann::json fine = nlohmann::json::object();
  for (int i = 0; i < core::kNumFineClasses; ++i) {
    const auto c = static_cast<core::FineClass>(i);
    fine[std::string(core::fineClassName(c))] = static_cast<int>(core::toSmgm(c));
  }
  j["fine_to_smgm"] = fine;
  return j.dump();
}

// ---------------------------------------------------------------------------------------
// SampleBatch <-> core::Sequence

core::Sequence SampleBatch::sequence(std::size_t i, double resolution) const {
  if (i >= count) {
    throw core::Error("SampleBatch::sequence(" + std::to_string(i) + ") : batch holds " + std::to_string(count) +
                      " samples");
  }
  core::GridSpec g{rows, cols, resolution};
  const std::size_t C = cells(), T = static_cast<std::size_t>(frames), M = static_cast<std::size_t>(max_agents);
  core::Sequence s;
  if (!scenario.empty()) s.scenario = scenario[i];
  if (!run_seed.empty()) s.run_seed = run_seed[i];
  if (!start_step.empty()) s.start_step = start_step[i];
  s.frames.resize(T);
  for (std::size_t t = 0; t < T; ++t) {
    core::Frame& f = s.frames[t];
    f.step = s.start_step + static_cast<int>(t);
    f.time = 0.1 * f.step;
    const std::size_t ft = i * T + t;
    if (!eogm.empty()) {
      f.eogm = core::EvidentialGrid(g);
      const float* base = eogm.data() + ft * 2 * C;
      std::copy(base, base + C, f.eogm.occ.begin());
      std::copy(base + C, base + 2 * C, f.eogm.free.begin());
    }
    if (!smgm.empty()) {
      f.smgm = core::SemanticGrid(g);
      std::copy(smgm.begin() + ft * C, smgm.begin() + (ft + 1) * C, f.smgm.ids.begin());
    }
    if (!dynamic_mask.empty())
      f.dynamic_mask.assign(dynamic_mask.begin() + ft * C, dynamic_mask.begin() + (ft + 1) * C);
    if (!ego_pose.empty()) f.ego_pose = {ego_pose[ft * 3], ego_pose[ft * 3 + 1], ego_pose[ft * 3 + 2]};
    if (!agents.empty()) {
      for (std::size_t m = 0; m < M; ++m) {
        if (!agents_valid[ft * M + m]) continue;
        f.agents.push_back(unpackAgent(agents.data() + (ft * M + m) * kAgentFields));
      }
    }
  }
  return s;
}

SampleBatch toBatch(const core::Sequence& seq, const core::GridSpec& grid, int max_agents, int sequence_length) {
  const std::string who = "toBatch(" + seq.scenario + ", seed " + std::to_string(seq.run_seed) + ")";
  if (static_cast<int>(seq.frames.size()) != sequence_length) {
    throw core::Error(who + " : " + std::to_string(seq.frames.size()) + " frames, expected " +
                      std::to_string(sequence_length));
  }
  if (max_agents < 0) throw core::Error(who + " : negative max_agents");
  SampleBatch b;
  b.count = 1;
  b.frames = sequence_length;
  b.rows = grid.rows;
  b.cols = grid.cols;
  b.max_agents = max_agents;
  const std::size_t C = grid.cellCount(), T = static_cast<std::size_t>(sequence_length),
                    M = static_cast<std::size_t>(max_agents);
  b.eogm.resize(T * 2 * C);
  b.smgm.resize(T * C);
  b.dynamic_mask.resize(T * C);
  b.ego_pose.resize(T * 3);
  b.agents.assign(T * M * kAgentFields, 0.f);
  b.agents_valid.assign(T * M, 0);
  b.scenario = {seq.scenario};
  b.run_seed = {seq.run_seed};
  b.start_step = {seq.start_step};
  for (std::size_t t = 0; t < T; ++t) {
    const core::Frame& f = seq.frames[t];
    if (f.eogm.occ.size() != C || f.eogm.free.size() != C || f.smgm.ids.size() != C || f.dynamic_mask.size() != C) {
      throw core::Error(who + " : frame " + std::to_string(t) + " grids do not match the dataset grid " + grid.str() +
                        " (eogm " + std::to_string(f.eogm.occ.size()) + ", smgm " + std::to_string(f.smgm.ids.size()) +
                        ", mask " + std::to_string(f.dynamic_mask.size()) + " cells)");
    }
    std::copy(f.eogm.occ.begin(), f.eogm.occ.end(), b.eogm.begin() + t * 2 * C);
    std::copy(f.eogm.free.begin(), f.eogm.free.end(), b.eogm.begin() + t * 2 * C + C);
    std::copy(f.smgm.ids.begin(), f.smgm.ids.end(), b.smgm.begin() + t * C);
    std::copy(f.dynamic_mask.begin(), f.dynamic_mask.end(), b.dynamic_mask.begin() + t * C);
    b.ego_pose[t * 3] = f.ego_pose.x;
    b.ego_pose[t * 3 + 1] = f.ego_pose.y;
    b.ego_pose[t * 3 + 2] = f.ego_pose.yaw;
    const auto kept = nearestAgents(f.agents, max_agents);
    for (std::size_t m = 0; m < kept.size(); ++m) {
      const core::AgentRecord& a = *kept[m];
      packAgent(a, b.agents.data() + (t * M + m) * kAgentFields);
      b.agents_valid[t * M + m] = 1;
    }
  }
  return b;
}

// ---------------------------------------------------------------------------------------
// EncodedSequence

EncodedSequence encodeSequence(const core::Sequence& seq, const core::GridSpec& grid, int max_agents, int deflate,
                               int sequence_length) {
  SequenceView v;
  v.scenario = seq.scenario;
  v.run_seed = seq.run_seed;
  v.start_step = seq.start_step;
  v.frames.reserve(seq.frames.size());
  for (const auto& f : seq.frames) v.frames.push_back(&f);
  return encodeSequence(v, grid, max_agents, deflate, sequence_length);
}

EncodedSequence encodeSequence(const SequenceView& seq, const core::GridSpec& grid, int max_agents, int deflate,
                               int sequence_length) {
  const std::string who = "encodeSequence(" + seq.scenario + ", seed " + std::to_string(seq.run_seed) + ")";
  if (static_cast<int>(seq.frames.size()) != sequence_length) {
    throw core::Error(who + " : " + std::to_string(seq.frames.size()) + " frames, expected " +
                      std::to_string(sequence_length));
  }
  if (max_agents < 0) throw core::Error(who + " : negative max_agents");
  const std::size_t C = grid.cellCount(), T = static_cast<std::size_t>(sequence_length);
  for (std::size_t t = 0; t < T; ++t) {
    const core::Frame& f = *seq.frames[t];
    if (f.eogm.occ.size() != C || f.eogm.free.size() != C || f.smgm.ids.size() != C || f.dynamic_mask.size() != C) {
      throw core::Error(who + " : frame " + std::to_string(t) + " grids do not match the dataset grid " + grid.str());
    }
  }
  EncodedSequence e;
  e.scenario = seq.scenario;
  e.run_seed = seq.run_seed;
  e.start_step = seq.start_step;
  e.deflate = deflate;
  e.chunks.reserve(kArrayNames.size());
  ChunkEncoder& enc = chunkEncoder();
  // eogm [T, 2, H, W] float32, shuffled straight from the frames (HDF5's shuffle filter:
  // byte plane j of every element, one plane after the other).
  if (deflate <= 0) {  // no filters: the plain floats
    std::uint8_t* raw = enc.input(T * 2 * C * 4);
    for (std::size_t t = 0; t < T; ++t) {
      std::memcpy(raw + (t * 2) * C * 4, seq.frames[t]->eogm.occ.data(), C * 4);
      std::memcpy(raw + (t * 2 + 1) * C * 4, seq.frames[t]->eogm.free.data(), C * 4);
    }
    e.chunks.push_back(enc.deflate(T * 2 * C * 4, deflate));
  } else {
    const std::size_t n = T * 2 * C;
    std::uint8_t* planes = enc.input(n * 4);
    for (std::size_t t = 0; t < T; ++t) {
      for (int ch = 0; ch < 2; ++ch) {
        const float* src = ch == 0 ? seq.frames[t]->eogm.occ.data() : seq.frames[t]->eogm.free.data();
        const std::size_t base = (t * 2 + static_cast<std::size_t>(ch)) * C;
        std::uint8_t* p0 = planes + base;
        std::uint8_t* p1 = p0 + n;
        std::uint8_t* p2 = p1 + n;
        std::uint8_t* p3 = p2 + n;
        for (std::size_t i = 0; i < C; ++i) {
          std::uint32_t v;
          std::memcpy(&v, src + i, 4);
          p0[i] = static_cast<std::uint8_t>(v);
          p1[i] = static_cast<std::uint8_t>(v >> 8);
          p2[i] = static_cast<std::uint8_t>(v >> 16);
          p3[i] = static_cast<std::uint8_t>(v >> 24);
        }
      }
    }
    e.chunks.push_back(enc.deflate(n * 4, deflate));
  }
  for (int which = 0; which < 2; ++which) {  // smgm, dynamic_mask: uint8, shuffle is the identity
    std::uint8_t* buf = enc.input(T * C);
    for (std::size_t t = 0; t < T; ++t) {
      const std::uint8_t* src = which == 0 ? seq.frames[t]->smgm.ids.data() : seq.frames[t]->dynamic_mask.data();
      std::memcpy(buf + t * C, src, C);
    }
    e.chunks.push_back(enc.deflate(T * C, deflate));
  }
  // The small per-frame arrays: ego_pose [T, 3], agents [T, M, 8] (nearest M, as toBatch),
  // agents_valid [T, M].
  const std::size_t M = static_cast<std::size_t>(max_agents);
  std::vector<double> pose(T * 3);
  std::vector<float> agents(T * M * kAgentFields, 0.f);
  std::vector<std::uint8_t> valid(T * M, 0);
  for (std::size_t t = 0; t < T; ++t) {
    const core::Frame& f = *seq.frames[t];
    pose[t * 3] = f.ego_pose.x;
    pose[t * 3 + 1] = f.ego_pose.y;
    pose[t * 3 + 2] = f.ego_pose.yaw;
    const auto kept = nearestAgents(f.agents, max_agents);
    for (std::size_t m = 0; m < kept.size(); ++m) {
      const core::AgentRecord& a = *kept[m];
      packAgent(a, agents.data() + (t * M + m) * kAgentFields);
      valid[t * M + m] = 1;
    }
  }
  const auto es = elementSizes();
  e.chunks.push_back(enc.encode(pose.data(), pose.size() * 8, es[kPose], deflate));
  e.chunks.push_back(enc.encode(agents.data(), agents.size() * 4, es[kAgents], deflate));
  e.chunks.push_back(enc.encode(valid.data(), valid.size(), es[kValid], deflate));
  return e;
}

// ---------------------------------------------------------------------------------------
// WindowEncoder

struct WindowEncoder::Impl {
  // One frame: its grid segments (eOGM byte planes 0..3 with occ then free, SMGM, mask),
  // each deflated on its own and ended byte-aligned (sync flush), with the Adler-32 of its
  // plain bytes; with deflate 0, seg[0] holds the plain floats (occ, free) and seg[1..3]
  // are empty.
  struct FrameData {
    std::array<std::vector<std::uint8_t>, 6> seg;
    std::array<uLong, 6> adler{};
    core::Pose2 pose;
    std::vector<core::AgentRecord> agents;  // the nearest max_agents, in row order
  };
  core::GridSpec grid;
  int max_agents = 64, deflate = 4, length = core::kSequenceLength;
  std::deque<FrameData> ring;
  std::size_t added = 0;
  z_stream zs{};
  bool zs_open = false;
  std::unique_ptr<std::uint8_t[]> plane;  // scratch: one byte plane of a frame's eOGM
  std::vector<std::uint8_t> out;          // scratch: deflate output

  ~Impl() {
    if (zs_open) deflateEnd(&zs);
  }

  // Deflate `n` bytes as a segment that can follow any other (fresh dictionary) and ends
  // on a byte boundary without a final block.
  std::vector<std::uint8_t> segment(const std::uint8_t* data, std::size_t n) {
    if (!zs_open) {
      if (deflateInit2(&zs, deflate, Z_DEFLATED, -15, 8, Z_DEFAULT_STRATEGY) != Z_OK)
        throw core::Error("WindowEncoder : zlib initialisation failed");
      zs_open = true;
    } else if (deflateReset(&zs) != Z_OK) {
      throw core::Error("WindowEncoder : zlib reset failed");
    }
    out.resize(deflateBound(&zs, static_cast<uLong>(n)) + 64);
    zs.next_in = const_cast<std::uint8_t*>(data);
    zs.avail_in = static_cast<uInt>(n);
    zs.next_out = out.data();
    zs.avail_out = static_cast<uInt>(out.size());
    if (::deflate(&zs, Z_SYNC_FLUSH) != Z_OK || zs.avail_in != 0 || zs.avail_out == 0)
      throw core::Error("WindowEncoder : zlib compression failed");
    return std::vector<std::uint8_t>(out.data(), out.data() + zs.total_out);
  }

  static void zlibHeader(std::vector<std::uint8_t>& b, int level) {
    // As zlib writes it: CMF 0x78 (deflate, 32 KiB window), FLEVEL from the level, FCHECK.
    const unsigned flevel = level < 2 ? 0 : level < 6 ? 1 : level == 6 ? 2 : 3;
    unsigned h = (0x78u << 8) | (flevel << 6);
    h += 31 - h % 31;
    b.push_back(static_cast<std::uint8_t>(h >> 8));
    b.push_back(static_cast<std::uint8_t>(h & 0xff));
  }
  static void zlibTrailer(std::vector<std::uint8_t>& b, uLong adler) {
    b.push_back(0x03);  // an empty final block (fixed Huffman): ends the deflate stream
    b.push_back(0x00);
    for (int k = 3; k >= 0; --k) b.push_back(static_cast<std::uint8_t>(adler >> (8 * k)));
  }
};

WindowEncoder::WindowEncoder(const core::GridSpec& grid, int max_agents, int deflate, int sequence_length)
    : impl_(std::make_unique<Impl>()) {
  grid.validate();
  if (max_agents < 0 || sequence_length < 1 || deflate < 0 || deflate > 9) {
    throw core::Error("WindowEncoder : bad max_agents " + std::to_string(max_agents) + ", sequence length " +
                      std::to_string(sequence_length) + " or deflate level " + std::to_string(deflate));
  }
  impl_->grid = grid;
  impl_->max_agents = max_agents;
  impl_->deflate = deflate;
  impl_->length = sequence_length;
}
WindowEncoder::~WindowEncoder() = default;
std::size_t WindowEncoder::frames() const { return impl_->added; }

void WindowEncoder::addFrame(const core::Frame& f) {
  Impl& I = *impl_;
  const std::size_t C = I.grid.cellCount();
  if (f.eogm.occ.size() != C || f.eogm.free.size() != C || f.smgm.ids.size() != C || f.dynamic_mask.size() != C) {
    throw core::Error("WindowEncoder::addFrame(step " + std::to_string(f.step) + ") : grids do not match " +
                      I.grid.str());
  }
  Impl::FrameData d;
  if (I.deflate <= 0) {
    d.seg[0].resize(C * 8);
    std::memcpy(d.seg[0].data(), f.eogm.occ.data(), C * 4);
    std::memcpy(d.seg[0].data() + C * 4, f.eogm.free.data(), C * 4);
    d.seg[4].assign(f.smgm.ids.begin(), f.smgm.ids.end());
    d.seg[5].assign(f.dynamic_mask.begin(), f.dynamic_mask.end());
  } else {
    if (!I.plane) I.plane.reset(new std::uint8_t[2 * C]);
    std::uint8_t* p = I.plane.get();
    for (int j = 0; j < 4; ++j) {  // byte plane j of the frame's 2C floats (occ, then free)
      const int shift = 8 * j;
      for (int ch = 0; ch < 2; ++ch) {
        const float* src = ch == 0 ? f.eogm.occ.data() : f.eogm.free.data();
        std::uint8_t* o = p + static_cast<std::size_t>(ch) * C;
        for (std::size_t i = 0; i < C; ++i) {
          std::uint32_t v;
          std::memcpy(&v, src + i, 4);
          o[i] = static_cast<std::uint8_t>(v >> shift);
        }
      }
      d.seg[static_cast<std::size_t>(j)] = I.segment(p, 2 * C);
      d.adler[static_cast<std::size_t>(j)] = adler32(adler32(0, nullptr, 0), p, static_cast<uInt>(2 * C));
    }
    d.seg[4] = I.segment(f.smgm.ids.data(), C);
    d.adler[4] = adler32(adler32(0, nullptr, 0), f.smgm.ids.data(), static_cast<uInt>(C));
    d.seg[5] = I.segment(f.dynamic_mask.data(), C);
    d.adler[5] = adler32(adler32(0, nullptr, 0), f.dynamic_mask.data(), static_cast<uInt>(C));
  }
  d.pose = f.ego_pose;
  for (const core::AgentRecord* a : nearestAgents(f.agents, I.max_agents)) d.agents.push_back(*a);
  I.ring.push_back(std::move(d));
  if (static_cast<int>(I.ring.size()) > I.length) I.ring.pop_front();
  ++I.added;
}

EncodedSequence WindowEncoder::window(const std::string& scenario, std::uint64_t run_seed,
                                      std::int32_t start_step) const {
  const Impl& I = *impl_;
  if (static_cast<int>(I.ring.size()) < I.length) {
    throw core::Error("WindowEncoder::window(" + scenario + ") : " + std::to_string(I.ring.size()) +
                      " frames added, a window has " + std::to_string(I.length));
  }
  const std::size_t C = I.grid.cellCount(), T = static_cast<std::size_t>(I.length);
  EncodedSequence e;
  e.scenario = scenario;
  e.run_seed = run_seed;
  e.start_step = start_step;
  e.deflate = I.deflate;
  e.chunks.resize(kArrayNames.size());
  // The grids: segments in chunk order (eOGM: plane by plane, frame by frame).
  const auto concat = [&](std::vector<std::uint8_t>& b, std::initializer_list<std::size_t> segs,
                          std::size_t seg_bytes) {
    std::size_t total = 8;
    for (std::size_t k : segs)
      for (const auto& d : I.ring) total += d.seg[k].size();
    b.reserve(total);
    if (I.deflate > 0) Impl::zlibHeader(b, I.deflate);
    uLong adler = adler32(0, nullptr, 0);
    for (std::size_t k : segs) {
      for (const auto& d : I.ring) {
        b.insert(b.end(), d.seg[k].begin(), d.seg[k].end());
        adler = adler32_combine(adler, d.adler[k], static_cast<z_off_t>(seg_bytes));
      }
    }
    if (I.deflate > 0) Impl::zlibTrailer(b, adler);
  };
  if (I.deflate > 0) {
    concat(e.chunks[kEogm], {0, 1, 2, 3}, 2 * C);
  } else {
    concat(e.chunks[kEogm], {0}, 8 * C);
  }
  concat(e.chunks[kSmgm], {4}, C);
  concat(e.chunks[kMask], {5}, C);
  // The small arrays, per window.
  const std::size_t M = static_cast<std::size_t>(I.max_agents);
  std::vector<double> pose(T * 3);
  std::vector<float> agents(T * M * kAgentFields, 0.f);
  std::vector<std::uint8_t> valid(T * M, 0);
  for (std::size_t t = 0; t < T; ++t) {
    const Impl::FrameData& d = I.ring[t];
    pose[t * 3] = d.pose.x;
    pose[t * 3 + 1] = d.pose.y;
    pose[t * 3 + 2] = d.pose.yaw;
    for (std::size_t m = 0; m < d.agents.size(); ++m) {
      const core::AgentRecord& a = d.agents[m];
      packAgent(a, agents.data() + (t * M + m) * kAgentFields);
      valid[t * M + m] = 1;
    }
  }
  ChunkEncoder& enc = chunkEncoder();
  const auto es = elementSizes();
  e.chunks[kPose] = enc.encode(pose.data(), pose.size() * 8, es[kPose], I.deflate);
  e.chunks[kAgents] = enc.encode(agents.data(), agents.size() * 4, es[kAgents], I.deflate);
  e.chunks[kValid] = enc.encode(valid.data(), valid.size(), es[kValid], I.deflate);
  return e;
}

std::vector<std::uint8_t> EncodedSequence::serialize() const {
  std::vector<std::uint8_t> b;
  std::size_t total = 64 + scenario.size();
  for (const auto& c : chunks) total += 8 + c.size();
  b.reserve(total);
  put<std::uint32_t>(b, 0x4f474d45u);  // "EMGO"
  put<std::uint64_t>(b, scenario.size());
  b.insert(b.end(), scenario.begin(), scenario.end());
  put(b, run_seed);
  put(b, start_step);
  put<std::int32_t>(b, deflate);
  put<std::uint32_t>(b, static_cast<std::uint32_t>(chunks.size()));
  for (const auto& c : chunks) {
    put<std::uint64_t>(b, c.size());
    b.insert(b.end(), c.begin(), c.end());
  }
  return b;
}

EncodedSequence EncodedSequence::deserialize(const std::uint8_t* data, std::size_t size) {
  const std::uint8_t* p = data;
  const std::uint8_t* end = data + size;
  if (get<std::uint32_t>(p, end) != 0x4f474d45u) throw core::Error("EncodedSequence::deserialize(...) : bad magic");
  EncodedSequence e;
  const auto n = get<std::uint64_t>(p, end);
  if (static_cast<std::uint64_t>(end - p) < n) throw core::Error("EncodedSequence::deserialize(...) : truncated");
  e.scenario.assign(reinterpret_cast<const char*>(p), n);
  p += n;
  e.run_seed = get<std::uint64_t>(p, end);
  e.start_step = get<std::int32_t>(p, end);
  e.deflate = get<std::int32_t>(p, end);
  const auto nc = get<std::uint32_t>(p, end);
  if (nc != kArrayNames.size()) throw core::Error("EncodedSequence::deserialize(...) : bad chunk count");
  for (std::uint32_t i = 0; i < nc; ++i) {
    const auto len = get<std::uint64_t>(p, end);
    if (static_cast<std::uint64_t>(end - p) < len) throw core::Error("EncodedSequence::deserialize(...) : truncated");
    e.chunks.emplace_back(p, p + len);
    p += len;
  }
  return e;
}

// ---------------------------------------------------------------------------------------
// Reader

struct DatasetReader::Impl {
  fs::path path;
  H5::H5File file;
  DatasetAttributes attrs;
  int deflate = 4;
  std::array<SplitSets, kNumSplits> splits;
  mutable std::mutex mu;

  std::string who() const { return path.string(); }
};

DatasetReader::DatasetReader(const fs::path& path) : impl_(std::make_unique<Impl>()) {
  Impl& I = *impl_;
  I.path = path;
  I.file = h5::openFile(path);
  try {
    I.attrs = readAttributes(I.file, path, &I.deflate);
    const auto rd = rowDims(I.attrs.grid, I.attrs.max_agents, I.attrs.sequence_length);
    for (Split s : kAllSplits) {
      const std::string g = std::string(splitName(s));
      if (!h5::hasChild(I.file, g)) throw core::Error(path.string() + ": dataset has no group '" + g + "'");
      SplitSets& S = I.splits[static_cast<int>(s)];
      S.group = I.file.openGroup(g);
      for (std::size_t k = 0; k < kArrayNames.size(); ++k) {
        if (!h5::hasChild(S.group, kArrayNames[k])) {
          throw core::Error(path.string() + ": group '" + g + "' has no dataset '" + kArrayNames[k] + "'");
        }
        S.arrays[k] = S.group.openDataSet(kArrayNames[k]);
        const h5::Dims d = h5::dimsOf(S.arrays[k]);
        if (d.size() != rd[k].size() + 1 || !std::equal(rd[k].begin(), rd[k].end(), d.begin() + 1)) {
          throw core::Error(path.string() + ": " + g + "/" + kArrayNames[k] +
                            " has a shape that does not match the root attributes");
        }
        if (k == 0) S.rows = d[0];
        if (d[0] != S.rows) throw core::Error(path.string() + ": " + g + " datasets have different lengths");
      }
      for (const char* n : {"scenario", "run_seed", "start_step"}) {
        if (!h5::hasChild(S.group, n))
          throw core::Error(path.string() + ": group '" + g + "' has no dataset '" + n + "'");
      }
      S.scenario = S.group.openDataSet("scenario");
      S.run_seed = S.group.openDataSet("run_seed");
      S.start_step = S.group.openDataSet("start_step");
      for (const H5::DataSet* ds : {&S.scenario, &S.run_seed, &S.start_step}) {
        const h5::Dims d = h5::dimsOf(*ds);
        if (d.size() != 1 || d[0] != S.rows)
          throw core::Error(path.string() + ": " + g + " datasets have different lengths");
      }
    }
  } catch (const H5::Exception& e) {
    throw core::Error(path.string() + ": cannot read dataset (" + h5msg(e) + ")");
  }
}

DatasetReader::~DatasetReader() = default;
DatasetReader::DatasetReader(DatasetReader&&) noexcept = default;
DatasetReader& DatasetReader::operator=(DatasetReader&&) noexcept = default;

const DatasetAttributes& DatasetReader::attributes() const { return impl_->attrs; }
const fs::path& DatasetReader::path() const { return impl_->path; }
int DatasetReader::deflate() const { return impl_->deflate; }
std::size_t DatasetReader::size(Split s) const { return impl_->splits[static_cast<int>(s)].rows; }

bool DatasetReader::hasAttribute(const std::string& name) const {
  std::lock_guard<std::mutex> lk(impl_->mu);
  return h5::hasAttr(impl_->file, name);
}

std::string DatasetReader::attribute(const std::string& name) const {
  std::lock_guard<std::mutex> lk(impl_->mu);
  if (!h5::hasAttr(impl_->file, name)) throw core::Error(impl_->who() + ": no root attribute '" + name + "'");
  return h5::readStringAttr(impl_->file, name);
}

namespace {
template <typename T>
void readRowsInto(const H5::DataSet& ds, hsize_t first, hsize_t count, T* out) {
  h5::Dims d = h5::dimsOf(ds);
  H5::DataSpace fs = ds.getSpace();
  h5::Dims offset(d.size(), 0), cnt = d;
  offset[0] = first;
  cnt[0] = count;
  fs.selectHyperslab(H5S_SELECT_SET, cnt.data(), offset.data());
  H5::DataSpace ms(static_cast<int>(cnt.size()), cnt.data());
  if (h5::product(cnt) > 0) ds.read(out, h5::predType<T>(), ms, fs);
}

void prepare(SampleBatch& b, std::size_t n, unsigned fields) {
  const std::size_t C = b.cells(), T = static_cast<std::size_t>(b.frames), M = static_cast<std::size_t>(b.max_agents);
  b.count = n;
  if (fields & kFieldEogm) b.eogm.resize(n * T * 2 * C);
  if (fields & kFieldSmgm) b.smgm.resize(n * T * C);
  if (fields & kFieldDynamicMask) b.dynamic_mask.resize(n * T * C);
  if (fields & kFieldEgoPose) b.ego_pose.resize(n * T * 3);
  if (fields & kFieldAgents) {
    b.agents.resize(n * T * M * kAgentFields);
    b.agents_valid.resize(n * T * M);
  }
  if (fields & kFieldMeta) {
    b.run_seed.resize(n);
    b.start_step.resize(n);
  }
}

// Reads `count` consecutive rows starting at `first` of every requested field into row
// `at` onwards of `b`.
void readRange(const SplitSets& S, std::size_t first, std::size_t count, std::size_t at, unsigned fields,
               SampleBatch& b) {
  const std::size_t C = b.cells(), T = static_cast<std::size_t>(b.frames), M = static_cast<std::size_t>(b.max_agents);
  if (fields & kFieldEogm) readRowsInto(S.arrays[kEogm], first, count, b.eogm.data() + at * T * 2 * C);
  if (fields & kFieldSmgm) readRowsInto(S.arrays[kSmgm], first, count, b.smgm.data() + at * T * C);
  if (fields & kFieldDynamicMask) readRowsInto(S.arrays[kMask], first, count, b.dynamic_mask.data() + at * T * C);
  if (fields & kFieldEgoPose) readRowsInto(S.arrays[kPose], first, count, b.ego_pose.data() + at * T * 3);
  if (fields & kFieldAgents) {
    readRowsInto(S.arrays[kAgents], first, count, b.agents.data() + at * T * M * kAgentFields);
    readRowsInto(S.arrays[kValid], first, count, b.agents_valid.data() + at * T * M);
  }
  if (fields & kFieldMeta) {
    readRowsInto(S.run_seed, first, count, b.run_seed.data() + at);
    readRowsInto(S.start_step, first, count, b.start_step.data() + at);
  }
}
}  // namespace

SampleBatch DatasetReader::read(Split split, std::size_t first, std::size_t count, unsigned fields) const {
  const Impl& I = *impl_;
  const SplitSets& S = I.splits[static_cast<int>(split)];
  if (first + count > S.rows || first + count < first) {
    throw core::Error("DatasetReader::read(" + std::string(splitName(split)) + ", " + std::to_string(first) + ", " +
                      std::to_string(count) + ") : " + I.who() + " split has " + std::to_string(S.rows) + " samples");
  }
  SampleBatch b;
  b.frames = I.attrs.sequence_length;
  b.rows = I.attrs.grid.rows;
  b.cols = I.attrs.grid.cols;
  b.max_agents = I.attrs.max_agents;
  prepare(b, count, fields);
  std::lock_guard<std::mutex> lk(I.mu);
  try {
    readRange(S, first, count, 0, fields, b);
    if ((fields & kFieldMeta) && count > 0) {
      const auto all = h5::readStrings(S.scenario);
      b.scenario.assign(all.begin() + static_cast<std::ptrdiff_t>(first),
                        all.begin() + static_cast<std::ptrdiff_t>(first + count));
    }
  } catch (const H5::Exception& e) {
    throw core::Error(I.who() + ": cannot read " + std::string(splitName(split)) + " samples (" + h5msg(e) + ")");
  }
  return b;
}

SampleBatch DatasetReader::readIndices(Split split, const std::vector<std::size_t>& indices, unsigned fields) const {
  const Impl& I = *impl_;
  const SplitSets& S = I.splits[static_cast<int>(split)];
  for (auto i : indices) {
    if (i >= S.rows) {
      throw core::Error("DatasetReader::readIndices(" + std::string(splitName(split)) + ", ...) : index " +
                        std::to_string(i) + " outside " + I.who() + " split of " + std::to_string(S.rows) + " samples");
    }
  }
  SampleBatch b;
  b.frames = I.attrs.sequence_length;
  b.rows = I.attrs.grid.rows;
  b.cols = I.attrs.grid.cols;
  b.max_agents = I.attrs.max_agents;
  prepare(b, indices.size(), fields);
  std::lock_guard<std::mutex> lk(I.mu);
  try {
    for (std::size_t k = 0; k < indices.size(); ++k) readRange(S, indices[k], 1, k, fields, b);
    if ((fields & kFieldMeta) && !indices.empty()) {
      const auto all = h5::readStrings(S.scenario);
      for (auto i : indices) b.scenario.push_back(all[i]);
    }
  } catch (const H5::Exception& e) {
    throw core::Error(I.who() + ": cannot read " + std::string(splitName(split)) + " samples (" + h5msg(e) + ")");
  }
  return b;
}

core::Sequence DatasetReader::sequence(Split split, std::size_t index) const {
  return read(split, index, 1).sequence(0, impl_->attrs.grid.resolution);
}

// ---------------------------------------------------------------------------------------
// Writer

struct DatasetWriter::Impl {
  fs::path path;
  H5::H5File file;
  DatasetAttributes attrs;
  int deflate = 4;
  std::array<h5::Dims, 6> row_dims;
  std::array<SplitSets, kNumSplits> splits;
  bool open = false;
  bool in_memory = false;

  std::string who() const { return path.string(); }
  [[noreturn]] void fail(const std::string& what, const H5::Exception& e) const {
    throw core::Error(who() + ": " + what + " failed (" + h5msg(e) + "; disk full or file system not writable?)");
  }
  void requireOpen(const char* m) const {
    if (!open) throw core::Error("DatasetWriter::" + std::string(m) + " : " + who() + " is closed");
  }

  // Extends the six arrays and the 1-D metadata by one row; returns the new row index.
  hsize_t growAll(SplitSets& S) {
    const hsize_t r = S.rows;
    for (std::size_t k = 0; k < 6; ++k) {
      h5::Dims d = withRows(r + 1, row_dims[k]);
      S.arrays[k].extend(d.data());
    }
    return r;
  }
  void appendMeta(SplitSets& S, const std::string& scenario, std::uint64_t seed, std::int32_t step) {
    S.pending_scenario.push_back(scenario);
    S.pending_seed.push_back(seed);
    S.pending_step.push_back(step);
    ++S.rows;
  }
  void flushMeta(SplitSets& S) {
    if (S.pending_seed.empty()) return;
    h5::appendStrings(S.scenario, S.pending_scenario);
    h5::appendRows(S.run_seed, S.pending_seed.data(), S.pending_seed.size());
    h5::appendRows(S.start_step, S.pending_step.data(), S.pending_step.size());
    S.pending_scenario.clear();
    S.pending_seed.clear();
    S.pending_step.clear();
  }
  void flushMeta() {
    for (auto& S : splits) flushMeta(S);
  }
  void writeChunk(H5::DataSet& ds, hsize_t row, std::size_t ndims, std::uint32_t filter_mask, const void* buf,
                  std::size_t bytes) {
    h5::Dims offset(ndims, 0);
    offset[0] = row;
    if (H5Dwrite_chunk(ds.getId(), H5P_DEFAULT, filter_mask, offset.data(), bytes, buf) < 0) {
      throw core::Error(who() + ": writing a compressed chunk failed (disk full or file system not writable?)");
    }
  }
};

DatasetWriter::DatasetWriter(const fs::path& path, const DatasetAttributes& attrs, int deflate, bool in_memory)
    : impl_(std::make_unique<Impl>()) {
  Impl& I = *impl_;
  I.path = path;
  I.attrs = attrs;
  if (I.attrs.label_map.empty()) I.attrs.label_map = defaultLabelMapJson();
  for (std::string* s : {&I.attrs.sensor_config, &I.attrs.grid_config, &I.attrs.scenario_hashes, &I.attrs.provenance,
                         &I.attrs.generation}) {
    if (s->empty()) *s = "{}";
  }
  if (deflate < 0 || deflate > 9) {
    throw core::Error("DatasetWriter(" + path.string() + ") : deflate level " + std::to_string(deflate) +
                      " outside 0..9");
  }
  attrs.grid.validate();
  if (attrs.max_agents < 0 || attrs.sequence_length <= 0) {
    throw core::Error("DatasetWriter(" + path.string() + ") : bad max_agents " + std::to_string(attrs.max_agents) +
                      " or sequence_length " + std::to_string(attrs.sequence_length));
  }
  I.deflate = deflate;
  I.row_dims = rowDims(attrs.grid, attrs.max_agents, attrs.sequence_length);
  if (in_memory) {
    // HDF5's core driver: the file lives in memory until close() writes it out in one go,
    // so a full disk is a plain write error here instead of a half-closed HDF5 file.
    h5::quiet();
    try {
      H5::FileAccPropList fapl;
      fapl.setCore(1 << 20, false);  // grow in 1 MiB steps (the driver zeroes each step)
      I.file = H5::H5File(path.string() + ".in-memory", H5F_ACC_TRUNC, H5::FileCreatPropList::DEFAULT, fapl);
    } catch (const H5::Exception& e) {
      throw core::Error(path.string() + ": cannot create in-memory HDF5 file (" + h5msg(e) + ")");
    }
    I.in_memory = true;
  } else {
    I.file = h5::createFile(path);
  }
  try {
    writeAttributes(I.file, I.attrs, deflate);
    for (Split s : kAllSplits) {
      SplitSets& S = I.splits[static_cast<int>(s)];
      S.group = h5::createGroup(I.file, std::string(splitName(s)));
      for (std::size_t k = 0; k < 6; ++k) {
        h5::Dims chunk = withRows(1, I.row_dims[k]);
        switch (k) {
          case kEogm:
            S.arrays[k] = h5::createExtendible<float>(S.group, kArrayNames[k], I.row_dims[k], chunk, deflate);
            break;
          case kPose:
            S.arrays[k] = h5::createExtendible<double>(S.group, kArrayNames[k], I.row_dims[k], chunk, deflate);
            break;
          case kAgents:
            S.arrays[k] = h5::createExtendible<float>(S.group, kArrayNames[k], I.row_dims[k], chunk, deflate);
            break;
          default:
            S.arrays[k] = h5::createExtendible<std::uint8_t>(S.group, kArrayNames[k], I.row_dims[k], chunk, deflate);
        }
      }
      S.scenario = h5::createExtendibleStrings(S.group, "scenario");
      S.run_seed = h5::createExtendible<std::uint64_t>(S.group, "run_seed", {}, {1024}, deflate);
      S.start_step = h5::createExtendible<std::int32_t>(S.group, "start_step", {}, {1024}, deflate);
    }
  } catch (const H5::Exception& e) {
    I.fail("creating the dataset layout", e);
  }
  I.open = true;
}

DatasetWriter::~DatasetWriter() {
  try {
    if (impl_ && impl_->open) close();
  } catch (...) {
  }
}

const DatasetAttributes& DatasetWriter::attributes() const { return impl_->attrs; }
const fs::path& DatasetWriter::path() const { return impl_->path; }
std::size_t DatasetWriter::size(Split s) const { return impl_->splits[static_cast<int>(s)].rows; }

void DatasetWriter::append(Split split, const core::Sequence& seq) {
  append(split, toBatch(seq, impl_->attrs.grid, impl_->attrs.max_agents, impl_->attrs.sequence_length));
}

void DatasetWriter::append(Split split, const SampleBatch& b) {
  Impl& I = *impl_;
  I.requireOpen("append(...)");
  const std::size_t n = b.count;
  const std::size_t C = b.cells(), T = static_cast<std::size_t>(b.frames), M = static_cast<std::size_t>(b.max_agents);
  if (b.rows != I.attrs.grid.rows || b.cols != I.attrs.grid.cols || b.frames != I.attrs.sequence_length ||
      b.max_agents != I.attrs.max_agents || b.eogm.size() != n * T * 2 * C || b.smgm.size() != n * T * C ||
      b.dynamic_mask.size() != n * T * C || b.ego_pose.size() != n * T * 3 ||
      b.agents.size() != n * T * M * kAgentFields || b.agents_valid.size() != n * T * M || b.scenario.size() != n ||
      b.run_seed.size() != n || b.start_step.size() != n) {
    throw core::Error("DatasetWriter::append(" + std::string(splitName(split)) + ", batch) : " + I.who() +
                      ": batch sizes do not match the dataset layout (grid " + I.attrs.grid.str() + ", M " +
                      std::to_string(I.attrs.max_agents) + ") or a field is missing");
  }
  SplitSets& S = I.splits[static_cast<int>(split)];
  try {
    I.flushMeta(S);
    h5::appendRows(S.arrays[kEogm], b.eogm.data(), n);
    h5::appendRows(S.arrays[kSmgm], b.smgm.data(), n);
    h5::appendRows(S.arrays[kMask], b.dynamic_mask.data(), n);
    h5::appendRows(S.arrays[kPose], b.ego_pose.data(), n);
    h5::appendRows(S.arrays[kAgents], b.agents.data(), n);
    h5::appendRows(S.arrays[kValid], b.agents_valid.data(), n);
    h5::appendStrings(S.scenario, b.scenario);
    h5::appendRows(S.run_seed, b.run_seed.data(), n);
    h5::appendRows(S.start_step, b.start_step.data(), n);
    S.rows += n;
  } catch (const H5::Exception& e) {
    I.fail("appending to " + std::string(splitName(split)), e);
  }
}

void DatasetWriter::appendEncoded(Split split, const EncodedSequence& e) {
  Impl& I = *impl_;
  I.requireOpen("appendEncoded(...)");
  if (e.chunks.size() != 6 || e.deflate != I.deflate) {
    throw core::Error("DatasetWriter::appendEncoded(...) : " + I.who() + ": sequence encoded with deflate " +
                      std::to_string(e.deflate) + ", file uses " + std::to_string(I.deflate));
  }
  SplitSets& S = I.splits[static_cast<int>(split)];
  try {
    const hsize_t r = I.growAll(S);
    for (std::size_t k = 0; k < 6; ++k) {
      I.writeChunk(S.arrays[k], r, I.row_dims[k].size() + 1, 0, e.chunks[k].data(), e.chunks[k].size());
    }
    I.appendMeta(S, e.scenario, e.run_seed, e.start_step);
  } catch (const H5::Exception& ex) {
    I.fail("appending to " + std::string(splitName(split)), ex);
  }
}

void DatasetWriter::copyFrom(const DatasetReader& src, Split src_split, std::size_t first, std::size_t count,
                             Split dst_split) {
  Impl& I = *impl_;
  I.requireOpen("copyFrom(...)");
  const DatasetReader::Impl& R = *src.impl_;
  if (R.attrs.grid != I.attrs.grid || R.attrs.max_agents != I.attrs.max_agents ||
      R.attrs.sequence_length != I.attrs.sequence_length) {
    throw core::Error("DatasetWriter::copyFrom(" + R.who() + ") : layout " + R.attrs.grid.str() + ", M " +
                      std::to_string(R.attrs.max_agents) + " differs from " + I.who() + " (" + I.attrs.grid.str() +
                      ", M " + std::to_string(I.attrs.max_agents) + ")");
  }
  const SplitSets& RS = R.splits[static_cast<int>(src_split)];
  if (first + count > RS.rows) {
    throw core::Error("DatasetWriter::copyFrom(" + R.who() + ") : rows [" + std::to_string(first) + ", " +
                      std::to_string(first + count) + ") outside its " + std::string(splitName(src_split)) +
                      " split of " + std::to_string(RS.rows));
  }
  if (count == 0) return;
  SplitSets& S = I.splits[static_cast<int>(dst_split)];
  std::lock_guard<std::mutex> lk(R.mu);
  try {
    std::vector<std::uint8_t> buf;
    const std::vector<std::string> names = h5::readStrings(RS.scenario);
    const auto seeds = h5::readRows<std::uint64_t>(RS.run_seed, first, count);
    const auto steps = h5::readRows<std::int32_t>(RS.start_step, first, count);
    for (std::size_t i = 0; i < count; ++i) {
      const hsize_t r = I.growAll(S);
      for (std::size_t k = 0; k < 6; ++k) {
        const std::size_t nd = I.row_dims[k].size() + 1;
        h5::Dims off(nd, 0);
        off[0] = first + i;
        hsize_t bytes = 0;
        if (H5Dget_chunk_storage_size(RS.arrays[k].getId(), off.data(), &bytes) < 0) {
          throw core::Error(R.who() + ": cannot locate a chunk of " + std::string(splitName(src_split)) + "/" +
                            kArrayNames[k]);
        }
        std::uint32_t mask = 0;
        if (bytes == 0) {
          // Never-written chunk (fill value): read and write it the ordinary way.
          const h5::Dims rd = withRows(1, I.row_dims[k]);
          buf.resize(h5::product(rd) * elementSizes()[k]);
          H5::DataSpace fs = RS.arrays[k].getSpace();
          h5::Dims cnt = rd;
          fs.selectHyperslab(H5S_SELECT_SET, cnt.data(), off.data());
          H5::DataSpace ms(static_cast<int>(cnt.size()), cnt.data());
          const H5::DataType t = RS.arrays[k].getDataType();
          RS.arrays[k].read(buf.data(), t, ms, fs);
          H5::DataSpace dfs = S.arrays[k].getSpace();
          h5::Dims doff(nd, 0);
          doff[0] = r;
          dfs.selectHyperslab(H5S_SELECT_SET, cnt.data(), doff.data());
          S.arrays[k].write(buf.data(), t, ms, dfs);
          continue;
        }
        buf.resize(bytes);
        if (H5Dread_chunk(RS.arrays[k].getId(), H5P_DEFAULT, off.data(), &mask, buf.data()) < 0) {
          throw core::Error(R.who() + ": cannot read a chunk of " + std::string(splitName(src_split)) + "/" +
                            kArrayNames[k] + " (file corrupt?)");
        }
        I.writeChunk(S.arrays[k], r, nd, mask, buf.data(), buf.size());
      }
      I.appendMeta(S, names.at(first + i), seeds[i], steps[i]);
    }
  } catch (const H5::Exception& e) {
    throw core::Error(I.who() + ": copying samples from " + R.who() + " failed (" + h5msg(e) + ")");
  }
}

void DatasetWriter::setAttribute(const std::string& name, const std::string& value) {
  Impl& I = *impl_;
  I.requireOpen("setAttribute(...)");
  if (kReservedAttrs.count(name)) throw core::Error("DatasetWriter::setAttribute(" + name + ") : reserved name");
  try {
    h5::writeStringAttr(I.file, name, value);
    I.attrs.extra[name] = value;
  } catch (const H5::Exception& e) {
    I.fail("writing attribute " + name, e);
  }
}

void DatasetWriter::removeAttribute(const std::string& name) {
  Impl& I = *impl_;
  I.requireOpen("removeAttribute(...)");
  try {
    if (I.file.attrExists(name)) I.file.removeAttr(name);
    I.attrs.extra.erase(name);
  } catch (const H5::Exception& e) {
    I.fail("removing attribute " + name, e);
  }
}

void DatasetWriter::flush() {
  Impl& I = *impl_;
  I.requireOpen("flush()");
  try {
    I.flushMeta();
    I.file.flush(H5F_SCOPE_GLOBAL);
  } catch (const H5::Exception& e) {
    I.fail("flushing", e);
  }
}

void DatasetWriter::close() {
  Impl& I = *impl_;
  if (!I.open) return;
  I.open = false;
  std::vector<std::uint8_t> image;
  try {
    I.flushMeta();
    I.file.flush(H5F_SCOPE_GLOBAL);
    for (auto& S : I.splits) {
      for (auto& a : S.arrays) a.close();
      S.scenario.close();
      S.run_seed.close();
      S.start_step.close();
      S.group.close();
    }
    if (I.in_memory) {
      const ssize_t n = H5Fget_file_image(I.file.getId(), nullptr, 0);
      if (n < 0) throw core::Error(I.who() + ": cannot take the in-memory HDF5 image");
      image.resize(static_cast<std::size_t>(n));
      if (H5Fget_file_image(I.file.getId(), image.data(), image.size()) != n) {
        throw core::Error(I.who() + ": cannot take the in-memory HDF5 image");
      }
    }
    I.file.close();
  } catch (const H5::Exception& e) {
    I.fail("closing", e);
  }
  if (I.in_memory) {
    std::FILE* f = std::fopen(I.path.c_str(), "wb");
    if (!f) throw core::Error(I.who() + ": cannot create file: " + std::strerror(errno));
    const std::size_t w = std::fwrite(image.data(), 1, image.size(), f);
    const int e1 = w == image.size() ? 0 : errno;
    const int rc = std::fclose(f);
    if (w != image.size() || rc != 0) {
      std::error_code ec;
      fs::remove(I.path, ec);
      throw core::Error(I.who() + ": writing " + std::to_string(image.size()) + " bytes failed (" +
                        std::strerror(e1 ? e1 : errno) + "; disk full?)");
    }
  }
}

// ---------------------------------------------------------------------------------------
// Content hash

std::string datasetContentHash(const fs::path& path) {
  DatasetReader r(path);
  const DatasetAttributes& a = r.attributes();
  Sha256 h;
  h.updateField("ogmsim-dataset-content-v1");
  h.updateValue<std::int32_t>(a.grid.rows);
  h.updateValue<std::int32_t>(a.grid.cols);
  h.updateValue<double>(a.grid.resolution);
  h.updateValue<std::int32_t>(a.max_agents);
  h.updateValue<std::int32_t>(a.sequence_length);
  for (const std::string* s :
       {&a.sensor_preset, &a.sensor_config, &a.grid_config, &a.label_map, &a.scenario_hashes, &a.generation}) {
    h.updateField(*s);
  }
  h.updateValue<std::uint64_t>(a.extra.size());
  for (const auto& [k, v] : a.extra) {
    h.updateField(k);
    h.updateField(v);
  }
  for (Split s : kAllSplits) {
    const std::size_t n = r.size(s);
    h.updateField(splitName(s));
    h.updateValue<std::uint64_t>(n);
    const SampleBatch meta = r.meta(s);
    for (std::size_t i = 0; i < n; ++i) {
      h.updateField(meta.scenario[i]);
      h.updateValue(meta.run_seed[i]);
      h.updateValue(meta.start_step[i]);
    }
    for (std::size_t i = 0; i < n; ++i) {
      const SampleBatch b = r.read(s, i, 1, kFieldAll & ~kFieldMeta);
      h.update(b.eogm.data(), b.eogm.size() * sizeof(float));
      h.update(b.smgm.data(), b.smgm.size());
      h.update(b.dynamic_mask.data(), b.dynamic_mask.size());
      h.update(b.ego_pose.data(), b.ego_pose.size() * sizeof(double));
      h.update(b.agents.data(), b.agents.size() * sizeof(float));
      h.update(b.agents_valid.data(), b.agents_valid.size());
    }
  }
  return h.hex();
}

}  // namespace ogm::io
