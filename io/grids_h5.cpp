#include "io/grids_h5.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "io/dataset.hpp"
#include "io/h5_detail.hpp"

namespace ogm::io {
namespace {

constexpr const char* kFormat = "ogmsim-grids";
constexpr int kVersion = 1;
constexpr int kFields = kAgentFields;  // the dataset's agent row layout (packAgent)

std::string orEmpty(const std::string& s) { return s.empty() ? "{}" : s; }

}  // namespace

struct GridsWriter::Impl {
  std::filesystem::path path;
  GridsAttributes attrs;
  H5::H5File file;
  H5::DataSet eogm, smgm, mask, pose, agents, valid, step, time, conflict;
  std::size_t frames = 0;
  bool closed = false;
};

GridsWriter::GridsWriter(const std::filesystem::path& path, const GridsAttributes& a)
    : impl_(std::make_unique<Impl>()) {
  a.grid.validate();
  if (a.max_agents < 0) throw core::Error("GridsWriter : negative max_agents " + std::to_string(a.max_agents));
  impl_->path = path;
  impl_->attrs = a;
  impl_->file = h5::createFile(path);
  try {
    H5::H5File& f = impl_->file;
    const hsize_t H = static_cast<hsize_t>(a.grid.rows), W = static_cast<hsize_t>(a.grid.cols),
                  M = static_cast<hsize_t>(a.max_agents);
    impl_->eogm = h5::createExtendible<float>(f, "eogm", {2, H, W}, {1, 2, H, W});
    impl_->smgm = h5::createExtendible<std::uint8_t>(f, "smgm", {H, W}, {1, H, W});
    impl_->mask = h5::createExtendible<std::uint8_t>(f, "dynamic_mask", {H, W}, {1, H, W});
    impl_->pose = h5::createExtendible<double>(f, "ego_pose", {3}, {64, 3});
    impl_->agents = h5::createExtendible<float>(f, "agents", {M, kFields}, {1, std::max<hsize_t>(M, 1), kFields});
    impl_->valid = h5::createExtendible<std::uint8_t>(f, "agents_valid", {M}, {64, std::max<hsize_t>(M, 1)});
    impl_->step = h5::createExtendible<std::int32_t>(f, "step", {}, {64});
    impl_->time = h5::createExtendible<double>(f, "time", {}, {64});
    if (a.conflict) impl_->conflict = h5::createExtendible<float>(f, "conflict", {H, W}, {1, H, W});
    h5::writeStringAttr(f, "format", kFormat);
    h5::writeScalarAttr<std::int32_t>(f, "version", kVersion);
    h5::writeScalarAttr<std::int32_t>(f, "rows", a.grid.rows);
    h5::writeScalarAttr<std::int32_t>(f, "cols", a.grid.cols);
    h5::writeScalarAttr<double>(f, "resolution", a.grid.resolution);
    h5::writeScalarAttr<std::int32_t>(f, "max_agents", a.max_agents);
    h5::writeStringAttr(f, "label_map", a.label_map.empty() ? defaultLabelMapJson() : a.label_map);
    h5::writeStringAttr(f, "grid_config", orEmpty(a.grid_config));
    h5::writeStringAttr(f, "provenance", orEmpty(a.provenance));
    h5::writeStringAttr(f, "source", a.source);
  } catch (const H5::Exception& e) {
    throw core::Error(path.string() + ": cannot write grids file (" + e.getDetailMsg() + ")");
  }
}

GridsWriter::~GridsWriter() {
  try {
    close();
  } catch (...) {
  }
}

std::size_t GridsWriter::frames() const { return impl_->frames; }

void GridsWriter::append(const core::Frame& fr, const std::vector<float>* conflict) {
  Impl& m = *impl_;
  if (m.closed) throw core::Error(m.path.string() + ": GridsWriter::append(...) after close()");
  const std::size_t C = m.attrs.grid.cellCount();
  if (fr.eogm.occ.size() != C || fr.eogm.free.size() != C || fr.smgm.ids.size() != C || fr.dynamic_mask.size() != C) {
    throw core::Error(m.path.string() + ": GridsWriter::append(...) : frame " + std::to_string(fr.step) +
                      " grids do not match the file's grid " + m.attrs.grid.str());
  }
  if (m.attrs.conflict && (!conflict || conflict->size() != C)) {
    throw core::Error(m.path.string() + ": GridsWriter::append(...) : frame " + std::to_string(fr.step) +
                      " lacks the conflict grid the file declares");
  }
  std::vector<float> eogm(2 * C);
  std::copy(fr.eogm.occ.begin(), fr.eogm.occ.end(), eogm.begin());
  std::copy(fr.eogm.free.begin(), fr.eogm.free.end(), eogm.begin() + static_cast<std::ptrdiff_t>(C));
  const double pose[3] = {fr.ego_pose.x, fr.ego_pose.y, fr.ego_pose.yaw};
  // Agents: the nearest M to the ego (ties by id).
  const std::size_t M = static_cast<std::size_t>(m.attrs.max_agents);
  std::vector<const core::AgentRecord*> kept;
  for (const auto& a : fr.agents) kept.push_back(&a);
  std::sort(kept.begin(), kept.end(), [](const core::AgentRecord* a, const core::AgentRecord* b) {
    const float da = a->x * a->x + a->y * a->y, db = b->x * b->x + b->y * b->y;
    return da != db ? da < db : a->id < b->id;
  });
  if (kept.size() > M) kept.resize(M);
  std::vector<float> agents(M * kFields, 0.f);
  std::vector<std::uint8_t> valid(M, 0);
  for (std::size_t k = 0; k < kept.size(); ++k) {
    const core::AgentRecord& a = *kept[k];
    packAgent(a, agents.data() + k * kFields);
    valid[k] = 1;
  }
  const std::int32_t step = fr.step;
  try {
    h5::appendRows(m.eogm, eogm.data(), 1);
    h5::appendRows(m.smgm, fr.smgm.ids.data(), 1);
    h5::appendRows(m.mask, fr.dynamic_mask.data(), 1);
    h5::appendRows(m.pose, pose, 1);
    h5::appendRows(m.agents, agents.data(), 1);
    h5::appendRows(m.valid, valid.data(), 1);
    h5::appendRows(m.step, &step, 1);
    h5::appendRows(m.time, &fr.time, 1);
    if (m.attrs.conflict) h5::appendRows(m.conflict, conflict->data(), 1);
  } catch (const H5::Exception& e) {
    throw core::Error(m.path.string() + ": cannot append frame " + std::to_string(fr.step) + " (" + e.getDetailMsg() +
                      ")");
  }
  ++m.frames;
}

void GridsWriter::close() {
  if (!impl_ || impl_->closed) return;
  impl_->closed = true;
  try {
    impl_->file.flush(H5F_SCOPE_GLOBAL);
    impl_->file.close();
  } catch (const H5::Exception& e) {
    throw core::Error(impl_->path.string() + ": cannot close grids file (" + e.getDetailMsg() + ")");
  }
}

GridsFile readGrids(const std::filesystem::path& path) {
  H5::H5File f = h5::openFile(path);
  GridsFile out;
  try {
    if (!h5::hasAttr(f, "format") || h5::readStringAttr(f, "format") != kFormat) {
      throw core::Error(path.string() + ": not an ogmsim grids file (format attribute missing or not '" +
                        std::string(kFormat) + "')");
    }
    GridsAttributes& a = out.attributes;
    a.grid.rows = h5::readScalarAttr<std::int32_t>(f, "rows");
    a.grid.cols = h5::readScalarAttr<std::int32_t>(f, "cols");
    a.grid.resolution = h5::readScalarAttr<double>(f, "resolution");
    a.max_agents = h5::readScalarAttr<std::int32_t>(f, "max_agents");
    a.label_map = h5::readStringAttr(f, "label_map");
    a.grid_config = h5::readStringAttr(f, "grid_config");
    a.provenance = h5::readStringAttr(f, "provenance");
    a.source = h5::readStringAttr(f, "source");
    a.conflict = h5::hasChild(f, "conflict");
    for (const char* n : {"eogm", "smgm", "dynamic_mask", "ego_pose", "agents", "agents_valid", "step", "time"}) {
      if (!h5::hasChild(f, n)) throw core::Error(path.string() + ": grids file lacks dataset '" + n + "'");
    }
    h5::Dims d;
    const auto eogm = h5::readArray<float>(f.openDataSet("eogm"), &d);
    const std::size_t T = d.empty() ? 0 : static_cast<std::size_t>(d[0]), C = a.grid.cellCount();
    if (d.size() != 4 || d[1] != 2 || d[2] != static_cast<hsize_t>(a.grid.rows) ||
        d[3] != static_cast<hsize_t>(a.grid.cols)) {
      throw core::Error(path.string() + ": dataset 'eogm' shape does not match the grid " + a.grid.str());
    }
    const auto smgm = h5::readArray<std::uint8_t>(f.openDataSet("smgm"));
    const auto mask = h5::readArray<std::uint8_t>(f.openDataSet("dynamic_mask"));
    const auto pose = h5::readArray<double>(f.openDataSet("ego_pose"));
    const auto agents = h5::readArray<float>(f.openDataSet("agents"));
    const auto valid = h5::readArray<std::uint8_t>(f.openDataSet("agents_valid"));
    const auto step = h5::readArray<std::int32_t>(f.openDataSet("step"));
    const auto time = h5::readArray<double>(f.openDataSet("time"));
    std::vector<float> conflict;
    if (a.conflict) conflict = h5::readArray<float>(f.openDataSet("conflict"));
    const std::size_t M = static_cast<std::size_t>(a.max_agents);
    if (smgm.size() != T * C || mask.size() != T * C || pose.size() != T * 3 || agents.size() != T * M * kFields ||
        valid.size() != T * M || step.size() != T || time.size() != T || (a.conflict && conflict.size() != T * C)) {
      throw core::Error(path.string() + ": grids file datasets disagree on the frame count " + std::to_string(T));
    }
    out.frames.resize(T);
    for (std::size_t t = 0; t < T; ++t) {
      core::Frame& fr = out.frames[t];
      fr.step = step[t];
      fr.time = time[t];
      fr.ego_pose = {pose[t * 3], pose[t * 3 + 1], pose[t * 3 + 2]};
      fr.eogm = core::EvidentialGrid(a.grid);
      std::copy(eogm.begin() + static_cast<std::ptrdiff_t>(t * 2 * C),
                eogm.begin() + static_cast<std::ptrdiff_t>(t * 2 * C + C), fr.eogm.occ.begin());
      std::copy(eogm.begin() + static_cast<std::ptrdiff_t>(t * 2 * C + C),
                eogm.begin() + static_cast<std::ptrdiff_t>((t + 1) * 2 * C), fr.eogm.free.begin());
      fr.smgm = core::SemanticGrid(a.grid);
      std::copy(smgm.begin() + static_cast<std::ptrdiff_t>(t * C),
                smgm.begin() + static_cast<std::ptrdiff_t>((t + 1) * C), fr.smgm.ids.begin());
      fr.dynamic_mask.assign(mask.begin() + static_cast<std::ptrdiff_t>(t * C),
                             mask.begin() + static_cast<std::ptrdiff_t>((t + 1) * C));
      for (std::size_t k = 0; k < M; ++k) {
        if (!valid[t * M + k]) continue;
        fr.agents.push_back(unpackAgent(agents.data() + (t * M + k) * kFields));
      }
      if (a.conflict) {
        out.conflict.emplace_back(conflict.begin() + static_cast<std::ptrdiff_t>(t * C),
                                  conflict.begin() + static_cast<std::ptrdiff_t>((t + 1) * C));
      }
    }
  } catch (const H5::Exception& e) {
    throw core::Error(path.string() + ": cannot read grids file (" + e.getDetailMsg() + ")");
  }
  return out;
}

}  // namespace ogm::io
